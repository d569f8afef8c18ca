// The causal order of the structure stage: the matching problem, index reduction,
// BLT blocks with their tearing, and equations solved explicitly for their variable.
#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <sstream>

#include "engine/structure/compiler.h"
#include "engine/structure/mode_coefficients.h"

namespace pneumo::structure::detail {

namespace {

// A loop whose torn form is denser than the loop itself is torn again with each inner variable
// depending on at most this many tearing variables (tearing.h, maxFill) before it goes to IDA
// whole.
constexpr int kMaxFill = 4;

// Values at the start for the tearing's test of coefficients: parameters and constants from
// their bindings, unknowns and discrete variables from their start values (0 without one), time
// from the experiment's start. Derivatives and anything else have no value here.
class StartValues {
 public:
  StartValues(const flat::Model& fm, const std::vector<VarInfo>& varInfo)
      : fm_(fm), varInfo_(varInfo), state_(fm.variables.size(), 0), values_(state_.size()) {}

  // True when c is zero or not finite at the start values; false when it has no value there.
  bool zero(Ex c) {
    try {
      const double v = fm_.graph.evaluate(c, [this](SymbolId s) { return value(s); });
      return v == 0.0 || !std::isfinite(v);
    } catch (const NoValue&) {
      return false;
    }
  }

 private:
  struct NoValue {};
  double value(SymbolId s) {
    if (s == kTimeSymbol) return fm_.experiment.startTime.value_or(0.0);
    if (!isVarSymbol(s) || isDerSymbol(s) || varOfSymbol(s) >= state_.size()) throw NoValue{};
    const std::size_t var = varOfSymbol(s);
    if (state_[var] == 2) return values_[var];
    // A cycle of bindings or start values: no value.
    if (state_[var] == 1) throw NoValue{};
    const flat::Variable& v = fm_.variables[var];
    const VarRole role = var < varInfo_.size() ? varInfo_[var].role : VarRole::Eliminated;
    std::optional<Ex> from;
    if (role == VarRole::Parameter) {
      from = v.binding;
    } else if (role == VarRole::Unknown || role == VarRole::Discrete) {
      from = v.start;
    } else {
      throw NoValue{};
    }
    state_[var] = 1;
    double x = 0.0;
    try {
      if (from) x = fm_.graph.evaluate(*from, [this](SymbolId t) { return value(t); });
    } catch (const NoValue&) {
      state_[var] = 0;
      throw;
    }
    if (role == VarRole::Parameter && !from) {
      state_[var] = 0;
      throw NoValue{};
    }
    state_[var] = 2;
    values_[var] = x;
    return x;
  }

  const flat::Model& fm_;
  const std::vector<VarInfo>& varInfo_;
  std::vector<char> state_;
  std::vector<double> values_;
};

}  // namespace

// Equations and unknowns to match (without the blocks that go to IDA whole), with
// states known and their derivatives to be determined.
Incidence Compiler::matchingProblem() {
  equations_.clear();
  roots_.clear();
  for (std::size_t i = 0; i < residual_.size(); ++i) {
    if (!removed_[i] && !dynamicEquation_.count(static_cast<int>(i)))
      equations_.push_back(static_cast<int>(i));
  }
  for (int v : unknowns_) {
    if (cm_.varInfo[v].role == VarRole::Unknown && !dynamicVariable_.count(v)) roots_.push_back(v);
  }
  column_.clear();
  for (std::size_t j = 0; j < roots_.size(); ++j) column_[roots_[j]] = static_cast<int>(j);
  std::vector<bool> isState(fm().variables.size(), false);
  for (int e : equations_) {
    for (SymbolId s : g().symbols(residual_[e])) {
      if (isDerSymbol(s)) isState[varOfSymbol(s)] = true;
    }
  }
  for (std::size_t k = 0; k < ir_.dynamicVariables.size(); ++k)
    isState[ir_.dynamicVariables[k]] = ir_.dynamicStates[k];
  isState_ = isState;
  Incidence inc;
  inc.numEquations = static_cast<int>(equations_.size());
  inc.numVariables = static_cast<int>(roots_.size());
  inc.adj.resize(equations_.size());
  for (std::size_t i = 0; i < equations_.size(); ++i) {
    for (SymbolId s : g().symbols(residual_[equations_[i]])) {
      if (!isUnknownSymbol(s) || dynamicVariable_.count(static_cast<int>(varOfSymbol(s)))) continue;
      int v = static_cast<int>(varOfSymbol(s));
      // States are known in the matching; their derivatives are what an equation determines.
      if (isState[v] != isDerSymbol(s)) continue;
      int c = column_.at(v);
      if (std::find(inc.adj[i].begin(), inc.adj[i].end(), c) == inc.adj[i].end())
        inc.adj[i].push_back(c);
    }
  }
  return inc;
}

// Pantelides, symbolic differentiation and dummy derivatives (index_reduction.h).
void Compiler::runIndexReduction(const Matching& m) {
  if (beforeIndexReduction_) *beforeIndexReduction_ = std::make_shared<const flat::Model>(fm());
  std::size_t before = cm_.varInfo.size();
  IndexReductionInput in{fm(),       cm_.varInfo, cm_.parameterVar, residual_, removed_,
                         equations_, roots_,      isState_,         m};
  ir_ = reduceIndex(in);
  cm_.indexReductionMotion.assign(cm_.varInfo.size(), true);
  for (std::size_t v = 0; v < before; ++v)
    cm_.indexReductionMotion[v] = v < isState_.size() && isState_[v];
  // The derivative variables are unknowns like the others.
  for (std::size_t v = before; v < cm_.varInfo.size(); ++v) {
    if (cm_.varInfo[v].role == VarRole::Unknown) unknowns_.push_back(static_cast<int>(v));
  }
  dynamicEquation_.insert(ir_.dynamicEquations.begin(), ir_.dynamicEquations.end());
  dynamicVariable_.insert(ir_.dynamicVariables.begin(), ir_.dynamicVariables.end());
  if (ir_.dynamicEquations.size() != ir_.dynamicVariables.size()) {
    throw std::logic_error("pneumo internal error: a dynamic state selection block is not square");
  }
  StructureReport& r = cm_.report;
  r.index = ir_.index;
  r.differentiations = ir_.differentiations;
  r.differentiatedEquations = ir_.differentiated;
  r.dummyDerivatives = ir_.dummyDerivatives;
  r.stateSelection = ir_.stateSetSummaries;
}

// Match each equation to the variable it determines (der(x) for states), sort into BLT
// blocks, and solve single explicit equations for their variable.
void Compiler::matchAndSort() {
  Incidence inc = matchingProblem();
  Matching m = maximumMatching(inc);
  if (m.size != inc.numEquations) {
    // High index: differentiate constraints and choose states (index_reduction.h), then match
    // again.
    runIndexReduction(m);
    inc = matchingProblem();
    m = maximumMatching(inc);
  }
  if (m.size != inc.numEquations) reportHighIndex(inc, m);
  const std::vector<bool>& isState = isState_;
  std::vector<BltBlock> blocks = bltDecomposition(inc, m);
  std::unordered_map<SymbolId, Ex> solved;
  const std::vector<char> needed = blocksTheStatesNeed(inc, blocks);
  StartValues startValues(fm(), cm_.varInfo);
  const CoefficientTest zeroAtStart = [&startValues](Ex c) { return startValues.zero(c); };
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const BltBlock& block = blocks[b];
    cm_.report.blockSizes.push_back(static_cast<int>(block.equations.size()));
    // Tear algebraic loops: IDA (and generated code) keep the tearing variables, and the inner
    // variables that cannot be solved explicitly, unless the torn form is the denser one.
    cm_.report.blockTears.push_back(0);
    if (block.equations.size() > 1) {
      std::vector<Ex> rs;
      std::vector<SymbolId> xs;
      std::vector<int> eqs, vars;
      for (std::size_t k = 0; k < block.equations.size(); ++k) {
        eqs.push_back(equations_[block.equations[k]]);
        vars.push_back(roots_[block.variables[k]]);
        rs.push_back(g().substitute(residual_[eqs.back()], solved));
        xs.push_back(isState[vars.back()] ? derSymbol(vars.back()) : valueSymbol(vars.back()));
      }
      TornBlock& torn =
          cm_.report.tornBlocks.emplace_back(tearBltBlock(g(), rs, xs, eqs, vars, 0, zeroAtStart));
      bool kept = eliminateInner(torn, rs, solved);
      // Too dense torn: again with each inner variable in at most kMaxFill tearing variables.
      if (!kept && torn.tearVariables.size() > static_cast<std::size_t>(kMaxFill)) {
        torn = tearBltBlock(g(), rs, xs, eqs, vars, kMaxFill, zeroAtStart);
        kept = eliminateInner(torn, rs, solved);
      }
      cm_.report.blockTears.back() = static_cast<int>(torn.tearVariables.size());
      if (!kept) {
        torn.torn = false;
        daeEquations_.insert(daeEquations_.end(), eqs.begin(), eqs.end());
        daeVariables_.insert(daeVariables_.end(), vars.begin(), vars.end());
        continue;
      }
      solveLinearLoop(needed[b] != 0, solved);
      continue;
    }
    if (block.equations.size() == 1 && !isState[roots_[block.variables[0]]]) {
      int eq = equations_[block.equations[0]];
      int var = roots_[block.variables[0]];
      if (eliminate(eq, var, solved)) {
        ++cm_.report.eliminated;
        continue;
      }
    }
    for (std::size_t k = 0; k < block.equations.size(); ++k) {
      daeEquations_.push_back(equations_[block.equations[k]]);
      daeVariables_.push_back(roots_[block.variables[k]]);
    }
  }
  // Blocks with dynamic state selection go to IDA whole (index_reduction.h).
  daeEquations_.insert(daeEquations_.end(), ir_.dynamicEquations.begin(),
                       ir_.dynamicEquations.end());
  daeVariables_.insert(daeVariables_.end(), ir_.dynamicVariables.begin(),
                       ir_.dynamicVariables.end());
  solved_ = std::move(solved);
  // Discrete-valued variables cannot be IDA unknowns.
  for (int v : mustEliminate_) {
    const VarInfo& info = cm_.varInfo[findAlias(v).first];
    if (info.role != VarRole::Eliminated && info.role != VarRole::Discrete &&
        info.role != VarRole::Parameter) {
      const flat::Variable& var = fm().variables[v];
      throw ModelError(var.loc, "'" + var.name + "' is a discrete (" +
                                    std::string(flat::baseTypeName(var.type)) +
                                    ") variable: give it an explicit equation ('" + var.name +
                                    " = ...;') or assign it in a when-equation");
    }
  }
}

// The inner equations of a torn loop solved for their variables in the tearing's order (each
// uses only tearing variables and inner variables before it, so none depends on its own
// variable); the residual equations, and inner equations whose coefficient varies or that
// determine a derivative, stay in the DAE with their variables. When the torn residuals would
// reference more unknowns than the whole block does (a chain of stream mixings couples every
// tearing variable to every other: the Jacobian would grow with the square of the chain), the
// elimination is undone and false returned.
bool Compiler::eliminateInner(const TornBlock& torn, std::span<const Ex> blockResiduals,
                              std::unordered_map<SymbolId, Ex>& solved) {
  const std::size_t firstDae = daeEquations_.size();
  // Incidences of the whole block (before any of its variables is eliminated) against those of
  // the torn residuals (stopping once larger).
  std::size_t whole = 0;
  for (Ex r : blockResiduals) whole += unknownsIn(r);
  std::vector<int> eliminated;
  for (auto [eq, var] : torn.inner) {
    if (!isState_[var] && eliminate(eq, var, solved)) {
      eliminated.push_back(var);
      continue;
    }
    daeEquations_.push_back(eq);
    daeVariables_.push_back(var);
  }
  daeEquations_.insert(daeEquations_.end(), torn.residualEquations.begin(),
                       torn.residualEquations.end());
  daeVariables_.insert(daeVariables_.end(), torn.tearVariables.begin(), torn.tearVariables.end());
  std::size_t tornCount = 0;
  for (std::size_t k = firstDae; k < daeEquations_.size() && tornCount <= whole; ++k) {
    tornCount += unknownsIn(g().substitute(residual_[daeEquations_[k]], solved));
  }
  if (tornCount <= whole) {
    cm_.report.eliminated += static_cast<int>(eliminated.size());
    cm_.report.eliminatedInLoops += static_cast<int>(eliminated.size());
    return true;
  }
  for (int var : eliminated) {
    solved.erase(valueSymbol(var));
    solvedFollowsTime_.erase(valueSymbol(var));
    cm_.varInfo[var].role = VarRole::Unknown;
  }
  daeEquations_.resize(firstDae);
  daeVariables_.resize(firstDae);
  return false;
}

// Which BLT blocks the state derivatives depend on, directly or through other blocks (the
// blocks come in dependency order), or the blocks of dynamic state selection read; the others
// only feed outputs.
std::vector<char> Compiler::blocksTheStatesNeed(const Incidence& inc,
                                                const std::vector<BltBlock>& blocks) {
  std::vector<int> blockOf(roots_.size(), -1);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    for (int v : blocks[b].variables) blockOf[v] = static_cast<int>(b);
  }
  std::vector<char> needed(blocks.size(), 0);
  for (int e : ir_.dynamicEquations) {
    for (SymbolId s : g().symbols(residual_[e])) {
      if (!isUnknownSymbol(s)) continue;
      auto it = column_.find(static_cast<int>(varOfSymbol(s)));
      if (it != column_.end()) needed[blockOf[it->second]] = 1;
    }
  }
  for (std::size_t b = blocks.size(); b-- > 0;) {
    for (int v : blocks[b].variables) needed[b] = needed[b] || isState_[roots_[v]];
    if (!needed[b]) continue;
    for (int e : blocks[b].equations) {
      for (int v : inc.adj[e]) needed[blockOf[v]] = 1;
    }
  }
  return needed;
}

// A torn loop left with one tearing variable t whose residual R is linear in it (the loops of
// mixed enthalpies: each outflow a flow-weighted mean of others) is solved in closed form,
// t = -R(0)/R', when every inner equation was solved explicitly: IDA does not carry t. R' must
// be free of unknowns, as for single equations, unless no state depends on the loop: then a
// vanishing R' can only spoil outputs (a mixing loop's R' = 1 - its product of mixing fractions,
// never zero while some member feeds it).
void Compiler::solveLinearLoop(bool statesNeedIt, std::unordered_map<SymbolId, Ex>& solved) {
  TornBlock& torn = cm_.report.tornBlocks.back();
  if (!torn.torn || torn.tearVariables.size() != 1 || daeVariables_.empty() ||
      daeVariables_.back() != torn.tearVariables[0])
    return;
  const int t = torn.tearVariables[0];
  if (isState_[t]) return;
  for (const auto& [eq, var] : torn.inner) {
    if (cm_.varInfo[var].role != VarRole::Eliminated) return;
  }
  const SymbolId x = valueSymbol(t);
  const Ex r = g().substitute(residual_[torn.residualEquations[0]], solved);
  const Ex slope = g().diff(r, x);
  if (g().isZero(slope) || vanishesInSomeMode(g(), slope)) return;
  const std::vector<SymbolId> slopeSymbols = g().symbols(slope);
  if (std::find(slopeSymbols.begin(), slopeSymbols.end(), x) != slopeSymbols.end()) return;
  if (statesNeedIt && unknownsIn(slope) > 0) return;
  const Ex value = g().neg(g().div(g().substitute(r, {{x, g().zero()}}), slope));
  const std::unordered_map<SymbolId, Ex> closed{{x, value}};
  for (const auto& [eq, var] : torn.inner) {
    Ex& inner = solved[valueSymbol(var)];
    inner = g().substitute(inner, closed);
  }
  solved[x] = value;
  solvedFollowsTime_[x] = valueFollowsTimeOrEvents(value);
  cm_.varInfo[t].role = VarRole::Eliminated;
  daeEquations_.pop_back();
  daeVariables_.pop_back();
  torn.closedForm = true;
  ++cm_.report.eliminated;
  ++cm_.report.eliminatedInLoops;
}

// Solves equation eq for the algebraic variable var into solved when it is explicit in it.
bool Compiler::eliminate(int eq, int var, std::unordered_map<SymbolId, Ex>& solved) {
  std::optional<Ex> x = solveExplicitly(residual_[eq], var, solved);
  if (!x) return false;
  solved[valueSymbol(var)] = *x;
  cm_.varInfo[var].role = VarRole::Eliminated;
  return true;
}

// Whether a value with the symbol follows time or events: time, initial(), pre(), an event
// relation or sample(), or a variable solved to an expression of those (a sine source, a
// switch's mode). Such a coefficient may pass through zero while the model runs.
bool Compiler::followsTimeOrEvents(SymbolId s) const {
  if (!isVarSymbol(s)) return s < flat::kStartTimeSymbol;
  if (cm_.varInfo[varOfSymbol(s)].role != VarRole::Eliminated) return false;
  auto it = solvedFollowsTime_.find(s);
  return it != solvedFollowsTime_.end() && it->second;
}

bool Compiler::valueFollowsTimeOrEvents(Ex e) {
  for (SymbolId s : g().symbols(e)) {
    if (followsTimeOrEvents(s)) return true;
  }
  return false;
}

// How many distinct unknowns (values or derivatives) e references.
std::size_t Compiler::unknownsIn(Ex e) {
  std::size_t count = 0;
  for (SymbolId s : g().symbols(e)) count += isUnknownSymbol(s) ? 1 : 0;
  return count;
}

// x from a residual linear in x with a coefficient that cannot vanish while the model runs,
// in terms of states, parameters and IDA unknowns (solved's closed values substituted); nullopt
// otherwise. A coefficient is fixed when it involves only parameters and constants: one that
// involves time, an input, a discrete variable or an unknown (directly or through a closed
// value that does) may pass through zero (a sine source, a switch that opens), so dividing by it
// would give NaN at that instant and the equation stays a residual, as Modelica tools keep it.
// The residual is differentiated before substitution: the variables solved so far come
// earlier in BLT order and so do not depend on x, and their closed values, which nest
// along chains of components, are not walked again for every equation.
std::optional<Ex> Compiler::solveExplicitly(Ex r, int var,
                                            const std::unordered_map<SymbolId, Ex>& solved) {
  SymbolId x = valueSymbol(var);
  Ex c = g().diff(r, x);
  if (g().isZero(c)) return std::nullopt;
  Ex closedC = g().substitute(c, solved);
  if (g().isZero(closedC)) return std::nullopt;
  // A coefficient that is zero in some mode (if locked then 0 else 1) stays implicit.
  if (vanishesInSomeMode(g(), c)) return std::nullopt;
  if (!g().isConst(closedC)) {
    for (SymbolId s : g().symbols(c)) {
      if (isUnknownSymbol(s) || followsTimeOrEvents(s)) return std::nullopt;
    }
  }
  Ex value = g().neg(g().div(g().substitute(r, {{x, g().zero()}}), c));
  solvedFollowsTime_[x] = valueFollowsTimeOrEvents(value);
  return g().substitute(value, solved);
}

[[noreturn]] void Compiler::reportHighIndex(const Incidence& inc, const Matching& m) {
  DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
  std::vector<Note> notes;
  std::vector<int> eqs;
  for (int e : dm.overEquations) eqs.push_back(equations_[e]);
  std::ostringstream msg;
  if (!eqs.empty()) {
    msg << "model '" << fm().name
        << "' has index > 1 and index reduction could not reduce it: " << eqs.size()
        << " equation(s) still constrain states algebraically after differentiation, so their "
           "derivatives "
        << "are not determined (a differentiated equation lost the variables it constrains)";
    listInto(notes, eqs, [this](int e) { return equationNote(e); });
  } else {
    msg << "model '" << fm().name << "' is structurally singular after alias elimination";
  }
  std::vector<int> vars;
  for (int c : dm.underVariables) vars.push_back(roots_[c]);
  if (!vars.empty()) {
    msg << "; undetermined: ";
    for (std::size_t k = 0; k < vars.size() && k < kMaxListed; ++k)
      msg << (k ? ", " : "")
          << (isState_[vars[k]] ? "der(" + fm().variables[vars[k]].name + ")"
                                : fm().variables[vars[k]].name);
  }
  throw ModelError(fm().loc, msg.str(), notes);
}

}  // namespace pneumo::structure::detail
