#include <algorithm>
#include <functional>
#include <map>
#include <sstream>
#include <span>
#include <unordered_map>
#include <unordered_set>

#include "engine/lang/diagnostics.h"
#include "engine/structure/blt.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/index_reduction.h"
#include "engine/structure/matching.h"
#include "engine/structure/tearing.h"

namespace pneumo::structure {

using flat::derSymbol;
using flat::isDerSymbol;
using flat::isVarSymbol;
using flat::kTimeSymbol;
using flat::valueSymbol;
using flat::varOfSymbol;
using lang::ModelError;
using lang::Note;
using sym::Ex;
using sym::SymbolId;

namespace {

// At most this many equations or variables are listed in one message.
constexpr std::size_t kMaxListed = 12;
// A loop whose torn form is denser than the loop itself is torn again with each inner variable
// depending on at most this many tearing variables (tearing.h, maxFill) before it goes to IDA
// whole.
constexpr int kMaxFill = 4;

class Compiler {
 public:
  explicit Compiler(flat::Model model) { cm_.flat = std::move(model); }

  CompiledModel run() {
    classifyVariables();
    buildResiduals();
    checkBalance();
    eliminateAliases();
    matchAndSort();
    assembleDae();
    return std::move(cm_);
  }

 private:
  flat::Model& fm() { return cm_.flat; }
  sym::Graph& g() { return cm_.flat.graph; }

  std::string equationText(int eq) {
    const flat::Equation& e = fm().equations[eq];
    auto name = [this](SymbolId s) { return fm().symbolName(s); };
    std::string text = g().toString(e.lhs, name) + " = " + g().toString(e.rhs, name);
    if (text.size() > 120) text = text.substr(0, 117) + "...";
    return text;
  }
  std::string equationWhere(int eq) {
    const flat::Equation& e = fm().equations[eq];
    std::string where = e.origin.empty() ? "" : " in " + e.origin;
    if (!e.kind.empty()) where += " (" + e.kind + ")";
    return where;
  }
  Note equationNote(int eq) { return {fm().equations[eq].loc, "equation '" + equationText(eq) + "'" + equationWhere(eq)}; }
  Note variableNote(int var) {
    const flat::Variable& v = fm().variables[var];
    return {v.loc, "variable '" + v.name + "' declared here"};
  }

  // Parameters, constants and top-level inputs go to the parameter bank; Real variables are unknowns.
  void classifyVariables() {
    cm_.varInfo.resize(fm().variables.size());
    // Variables assigned in when-clauses are discrete: held between events.
    std::vector<int> assignedBy(fm().variables.size(), -1);
    for (std::size_t c = 0; c < fm().whenClauses.size(); ++c) {
      for (const flat::WhenAction& a : fm().whenClauses[c].branches.front().actions) {
        if (a.kind != flat::WhenAction::Kind::Assign) continue;
        if (assignedBy[a.var] >= 0) {
          throw ModelError(a.loc, "'" + fm().variables[a.var].name + "' is assigned in two when-equations; merge them with elsewhen",
                           {{fm().whenClauses[assignedBy[a.var]].loc, "the other when-equation"}});
        }
        assignedBy[a.var] = static_cast<int>(c);
      }
    }
    for (std::size_t i = 0; i < fm().variables.size(); ++i) {
      const flat::Variable& v = fm().variables[i];
      VarInfo& info = cm_.varInfo[i];
      bool isValue = v.variability == flat::Variability::Parameter || v.variability == flat::Variability::Constant;
      if (isValue || v.topLevelInput || assignedBy[i] >= 0) {
        info.role = isValue ? VarRole::Parameter : assignedBy[i] >= 0 ? VarRole::Discrete : VarRole::Input;
        info.parameter = static_cast<int>(cm_.parameterVar.size());
        cm_.parameterVar.push_back(static_cast<int>(i));
        continue;
      }
      // Integer, Boolean and discrete Real variables outside when-clauses must be explicit.
      if (v.type != flat::BaseType::Real || v.variability == flat::Variability::Discrete) mustEliminate_.push_back(static_cast<int>(i));
      info.role = VarRole::Unknown;
      unknowns_.push_back(static_cast<int>(i));
    }
  }

  bool isUnknownSymbol(SymbolId s) const {
    return isVarSymbol(s) && cm_.varInfo[varOfSymbol(s)].role == VarRole::Unknown;
  }

  void buildResiduals() {
    for (std::size_t i = 0; i < fm().equations.size(); ++i) {
      const flat::Equation& e = fm().equations[i];
      Ex r = g().sub(e.lhs, e.rhs);
      residual_.push_back(r);
      bool any = false;
      for (SymbolId s : g().symbols(r)) any = any || isUnknownSymbol(s);
      if (!any) {
        throw ModelError(e.loc, "equation '" + equationText(static_cast<int>(i)) + "'" + equationWhere(static_cast<int>(i)) +
                                    " involves no unknown variable (only parameters, constants or time): it cannot determine anything; "
                                    "remove it, or make one side a variable");
      }
    }
  }

  // Incidence of equations on unknown variables (x or der(x) both count).
  Incidence fullIncidence() {
    std::unordered_map<int, int> column;
    for (std::size_t j = 0; j < unknowns_.size(); ++j) column[unknowns_[j]] = static_cast<int>(j);
    Incidence inc;
    inc.numEquations = static_cast<int>(residual_.size());
    inc.numVariables = static_cast<int>(unknowns_.size());
    inc.adj.resize(residual_.size());
    for (std::size_t i = 0; i < residual_.size(); ++i) {
      for (SymbolId s : g().symbols(residual_[i])) {
        if (!isUnknownSymbol(s)) continue;
        int c = column[static_cast<int>(varOfSymbol(s))];
        if (std::find(inc.adj[i].begin(), inc.adj[i].end(), c) == inc.adj[i].end()) inc.adj[i].push_back(c);
      }
    }
    return inc;
  }

  template <typename F>
  void listInto(std::vector<Note>& notes, const std::vector<int>& items, F note) {
    for (std::size_t k = 0; k < items.size() && k < kMaxListed; ++k) notes.push_back(note(items[k]));
    if (items.size() > kMaxListed) notes.push_back({{}, "... and " + std::to_string(items.size() - kMaxListed) + " more"});
  }

  // Equal counts and a structurally non-singular system, or a message naming the culprits.
  void checkBalance() {
    Incidence inc = fullIncidence();
    Matching m = maximumMatching(inc);
    int neq = inc.numEquations, nvar = inc.numVariables;
    cm_.report.variables = nvar;
    cm_.report.equations = neq;
    if (m.size == neq && m.size == nvar) return;
    DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
    std::vector<Note> notes;
    std::ostringstream msg;
    auto count = [](int n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); };
    msg << "model '" << fm().name << "' ";
    if (neq > nvar) {
      msg << "is over-determined: " << count(neq, "equation") << " for " << count(nvar, "unknown");
    } else if (neq < nvar) {
      msg << "is under-determined: " << count(neq, "equation") << " for " << count(nvar, "unknown");
    } else {
      msg << "is structurally singular: " << count(neq, "equation") << " for " << count(nvar, "unknown") << ", but they cannot all be solved";
    }
    if (!dm.overEquations.empty()) {
      msg << "; " << dm.overEquations.size() << " equation(s) compete for " << dm.overVariables.size()
          << " variable(s) (remove one of them, or a connect() that duplicates an equation)";
      listInto(notes, dm.overEquations, [this](int e) { return equationNote(e); });
    }
    if (!dm.underVariables.empty()) {
      std::vector<int> vars;
      for (int c : dm.underVariables) vars.push_back(unknowns_[c]);
      msg << "; no equation determines " << (vars.size() == 1 ? "'" + fm().variables[vars[0]].name + "'" : std::to_string(vars.size()) + " variables")
          << " (add an equation, a binding, or connect the component)";
      listInto(notes, vars, [this](int v) { return variableNote(v); });
    }
    throw ModelError(fm().loc, msg.str(), notes);
  }

  // Alias representative of var with sign: var = sign * root.
  std::pair<int, double> findAlias(int var) {
    double sign = 1.0;
    int v = var;
    while (aliasParent_.count(v)) {
      auto [p, s] = aliasParent_[v];
      sign *= s;
      v = p;
    }
    return {v, sign};
  }

  // a = b and a = -b between unknowns are removed; one variable stands for both.
  void eliminateAliases() {
    std::vector<bool> isState(fm().variables.size(), false);
    for (Ex r : residual_) {
      for (SymbolId s : g().symbols(r)) {
        if (isDerSymbol(s)) isState[varOfSymbol(s)] = true;
      }
    }
    removed_.assign(residual_.size(), false);
    for (std::size_t i = 0; i < residual_.size(); ++i) {
      Ex r = residual_[i];
      std::vector<SymbolId> syms = g().symbols(r);
      if (syms.size() != 2 || isDerSymbol(syms[0]) || isDerSymbol(syms[1]) || !isUnknownSymbol(syms[0]) ||
          !isUnknownSymbol(syms[1])) {
        continue;
      }
      double ca = 0, cb = 0, r0 = 1;
      if (!g().isConst(g().diff(r, syms[0]), &ca) || !g().isConst(g().diff(r, syms[1]), &cb)) continue;
      if (std::abs(ca) != 1.0 || std::abs(cb) != 1.0) continue;
      Ex rest = g().substitute(r, {{syms[0], g().zero()}, {syms[1], g().zero()}});
      if (!g().isConst(rest, &r0) || r0 != 0.0) continue;
      int a = static_cast<int>(varOfSymbol(syms[0])), b = static_cast<int>(varOfSymbol(syms[1]));
      auto [ra, sa] = findAlias(a);
      auto [rb, sb] = findAlias(b);
      if (ra == rb) continue;
      if (isState[ra] && isState[rb]) continue;
      // a = -(cb/ca) b, so ra = s rb.
      double s = -(cb / ca) * sb * sa;
      // Keep the state, then the variable with a start value, then the first declared.
      auto score = [&](int v) {
        const flat::Variable& var = fm().variables[v];
        return (isState[v] ? 4 : 0) + (var.fixed.value_or(false) ? 2 : 0) + (var.start ? 1 : 0);
      };
      bool keepA = score(ra) > score(rb) || (score(ra) == score(rb) && ra < rb);
      if (keepA) {
        aliasParent_[rb] = {ra, s};
      } else {
        aliasParent_[ra] = {rb, s};
      }
      isState[ra] = isState[rb] = isState[ra] || isState[rb];
      removed_[i] = true;
      ++cm_.report.aliases;
    }
    // Rewrite the remaining equations in terms of representatives.
    std::unordered_map<SymbolId, Ex> map;
    for (const auto& [v, unused] : aliasParent_) {
      auto [root, sign] = findAlias(v);
      Ex rootValue = g().symbol(valueSymbol(root));
      Ex rootDer = g().symbol(derSymbol(root));
      map[valueSymbol(v)] = sign > 0 ? rootValue : g().neg(rootValue);
      map[derSymbol(v)] = sign > 0 ? rootDer : g().neg(rootDer);
      cm_.varInfo[v].role = VarRole::Alias;
      cm_.varInfo[v].aliasRoot = root;
      cm_.varInfo[v].aliasSign = sign;
    }
    if (!map.empty()) {
      for (std::size_t i = 0; i < residual_.size(); ++i) {
        if (!removed_[i]) residual_[i] = g().substitute(residual_[i], map);
      }
    }
    aliasMap_ = std::move(map);
  }

  // Equations and unknowns to match (without the blocks that go to IDA whole), with
  // states known and their derivatives to be determined.
  Incidence matchingProblem() {
    equations_.clear();
    roots_.clear();
    for (std::size_t i = 0; i < residual_.size(); ++i) {
      if (!removed_[i] && !dynamicEquation_.count(static_cast<int>(i))) equations_.push_back(static_cast<int>(i));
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
    for (std::size_t k = 0; k < ir_.dynamicVariables.size(); ++k) isState[ir_.dynamicVariables[k]] = ir_.dynamicStates[k];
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
        if (std::find(inc.adj[i].begin(), inc.adj[i].end(), c) == inc.adj[i].end()) inc.adj[i].push_back(c);
      }
    }
    return inc;
  }

  // Pantelides, symbolic differentiation and dummy derivatives (index_reduction.h).
  void runIndexReduction(const Matching& m) {
    std::size_t before = cm_.varInfo.size();
    IndexReductionInput in{fm(), cm_.varInfo, cm_.parameterVar, residual_, removed_, equations_, roots_, isState_, m};
    ir_ = reduceIndex(in);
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
  void matchAndSort() {
    Incidence inc = matchingProblem();
    Matching m = maximumMatching(inc);
    if (m.size != inc.numEquations) {
      // High index: differentiate constraints and choose states (index_reduction.h), then match again.
      runIndexReduction(m);
      inc = matchingProblem();
      m = maximumMatching(inc);
    }
    if (m.size != inc.numEquations) reportHighIndex(inc, m);
    const std::vector<bool>& isState = isState_;
    std::vector<BltBlock> blocks = bltDecomposition(inc, m);
    std::unordered_map<SymbolId, Ex> solved;
    const std::vector<char> needed = blocksTheStatesNeed(inc, blocks);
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
        TornBlock& torn = cm_.report.tornBlocks.emplace_back(tearBltBlock(g(), rs, xs, eqs, vars));
        bool kept = eliminateInner(torn, rs, solved);
        // Too dense torn: again with each inner variable in at most kMaxFill tearing variables.
        if (!kept && torn.tearVariables.size() > static_cast<std::size_t>(kMaxFill)) {
          torn = tearBltBlock(g(), rs, xs, eqs, vars, kMaxFill);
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
    daeEquations_.insert(daeEquations_.end(), ir_.dynamicEquations.begin(), ir_.dynamicEquations.end());
    daeVariables_.insert(daeVariables_.end(), ir_.dynamicVariables.begin(), ir_.dynamicVariables.end());
    solved_ = std::move(solved);
    // Discrete-valued variables cannot be IDA unknowns.
    for (int v : mustEliminate_) {
      const VarInfo& info = cm_.varInfo[findAlias(v).first];
      if (info.role != VarRole::Eliminated && info.role != VarRole::Discrete && info.role != VarRole::Parameter) {
        const flat::Variable& var = fm().variables[v];
        throw ModelError(var.loc, "'" + var.name + "' is a discrete (" + std::string(flat::baseTypeName(var.type)) +
                                      ") variable: give it an explicit equation ('" + var.name + " = ...;') or assign it in a when-equation");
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
  bool eliminateInner(const TornBlock& torn, std::span<const Ex> blockResiduals,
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
    daeEquations_.insert(daeEquations_.end(), torn.residualEquations.begin(), torn.residualEquations.end());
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
      solvedVaries_.erase(valueSymbol(var));
      cm_.varInfo[var].role = VarRole::Unknown;
    }
    daeEquations_.resize(firstDae);
    daeVariables_.resize(firstDae);
    return false;
  }

  // Which BLT blocks the state derivatives depend on, directly or through other blocks (the
  // blocks come in dependency order), or the blocks of dynamic state selection read; the others
  // only feed outputs.
  std::vector<char> blocksTheStatesNeed(const Incidence& inc, const std::vector<BltBlock>& blocks) {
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
  void solveLinearLoop(bool statesNeedIt, std::unordered_map<SymbolId, Ex>& solved) {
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
    if (g().isZero(slope)) return;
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
    solvedVaries_[x] = unknownsIn(value) > 0;
    cm_.varInfo[t].role = VarRole::Eliminated;
    daeEquations_.pop_back();
    daeVariables_.pop_back();
    torn.closedForm = true;
    ++cm_.report.eliminated;
    ++cm_.report.eliminatedInLoops;
  }

  // Solves equation eq for the algebraic variable var into solved when it is explicit in it.
  bool eliminate(int eq, int var, std::unordered_map<SymbolId, Ex>& solved) {
    std::optional<Ex> x = solveExplicitly(residual_[eq], var, solved);
    if (!x) return false;
    solved[valueSymbol(var)] = *x;
    cm_.varInfo[var].role = VarRole::Eliminated;
    return true;
  }

  // How many distinct unknowns (values or derivatives) e references.
  std::size_t unknownsIn(Ex e) {
    std::size_t count = 0;
    for (SymbolId s : g().symbols(e)) count += isUnknownSymbol(s) ? 1 : 0;
    return count;
  }

  // x from a residual linear in x with a coefficient free of unknowns, in terms of states,
  // parameters and IDA unknowns (solved's closed values substituted); nullopt otherwise.
  // The residual is differentiated before substitution: the variables solved so far come
  // earlier in BLT order and so do not depend on x, and their closed values, which nest
  // along chains of components, are not walked again for every equation.
  std::optional<Ex> solveExplicitly(Ex r, int var, const std::unordered_map<SymbolId, Ex>& solved) {
    SymbolId x = valueSymbol(var);
    Ex c = g().diff(r, x);
    if (g().isZero(c)) return std::nullopt;
    Ex closedC = g().substitute(c, solved);
    if (g().isZero(closedC)) return std::nullopt;
    for (SymbolId s : g().symbols(c)) {
      if (!isUnknownSymbol(s)) continue;
      auto it = solvedVaries_.find(s);
      if ((it == solvedVaries_.end() || it->second) && !g().isConst(closedC)) return std::nullopt;
    }
    Ex value = g().neg(g().div(g().substitute(r, {{x, g().zero()}}), c));
    // Whether the closed value still involves unknowns, for the coefficients of later equations.
    bool varies = false;
    for (SymbolId s : g().symbols(value)) {
      if (!isUnknownSymbol(s)) continue;
      auto it = solvedVaries_.find(s);
      varies = varies || it == solvedVaries_.end() || it->second;
    }
    solvedVaries_[x] = varies;
    return g().substitute(value, solved);
  }

  [[noreturn]] void reportHighIndex(const Incidence& inc, const Matching& m) {
    DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
    std::vector<Note> notes;
    std::vector<int> eqs;
    for (int e : dm.overEquations) eqs.push_back(equations_[e]);
    std::ostringstream msg;
    if (!eqs.empty()) {
      msg << "model '" << fm().name << "' has index > 1 and index reduction could not reduce it: "
          << eqs.size() << " equation(s) still constrain states algebraically after differentiation, so their derivatives "
          << "are not determined (a differentiated equation lost the variables it constrains)";
      listInto(notes, eqs, [this](int e) { return equationNote(e); });
    } else {
      msg << "model '" << fm().name << "' is structurally singular after alias elimination";
    }
    std::vector<int> vars;
    for (int c : dm.underVariables) vars.push_back(roots_[c]);
    if (!vars.empty()) {
      msg << "; undetermined: ";
      for (std::size_t k = 0; k < vars.size() && k < kMaxListed; ++k) msg << (k ? ", " : "") << (isState_[vars[k]] ? "der(" + fm().variables[vars[k]].name + ")" : fm().variables[vars[k]].name);
    }
    throw ModelError(fm().loc, msg.str(), notes);
  }

  // Tapes for F, dF/dy + cj dF/dy', and every variable's value.
  void assembleDae() {
    for (std::size_t k = 0; k < daeVariables_.size(); ++k) {
      cm_.varInfo[daeVariables_[k]].unknown = static_cast<int>(k);
      cm_.unknownVar.push_back(daeVariables_[k]);
      cm_.differential.push_back(isState_[daeVariables_[k]]);
      if (isState_[daeVariables_[k]]) {
        ++cm_.report.states;
        cm_.report.stateNames.push_back(fm().variables[daeVariables_[k]].name);
      }
    }
    auto slotOf = [this](SymbolId s) { return structure::slotOf(cm_, s); };
    // Residuals.
    std::vector<Ex> residuals;
    for (int eq : daeEquations_) {
      residuals.push_back(g().substitute(residual_[eq], solved_));
      cm_.residualOrigin.push_back(eq);
    }
    cm_.residualTape = sym::Tape::compile(g(), residuals, slotOf, kInvariantBanks);
    cm_.residualExpr = residuals;
    // Jacobian entries column by column.
    std::vector<std::map<int, Ex>> columns(daeVariables_.size());
    Ex cj = g().symbol(kCjSymbol);
    for (std::size_t row = 0; row < residuals.size(); ++row) {
      for (SymbolId s : g().symbols(residuals[row])) {
        if (!isUnknownSymbol(s)) continue;
        int col = cm_.varInfo[varOfSymbol(s)].unknown;
        Ex d = g().diff(residuals[row], s);
        if (g().isZero(d)) continue;
        if (isDerSymbol(s)) d = g().mul(cj, d);
        auto [it, inserted] = columns[col].emplace(static_cast<int>(row), d);
        if (!inserted) it->second = g().add(it->second, d);
      }
    }
    rejectCancelledRows(columns);
    cm_.pattern.n = static_cast<int>(daeVariables_.size());
    cm_.pattern.colPtr.push_back(0);
    std::vector<Ex> entries;
    for (const auto& column : columns) {
      for (const auto& [row, d] : column) {
        cm_.pattern.rowIdx.push_back(row);
        entries.push_back(d);
      }
      cm_.pattern.colPtr.push_back(static_cast<int>(cm_.pattern.rowIdx.size()));
    }
    cm_.jacobianTape = sym::Tape::compile(g(), entries, slotOf, kInvariantBanks);
    cm_.report.daeSize = cm_.pattern.n;
    cm_.report.jacobianNonZeros = cm_.pattern.nonZeros();
    // Every variable's value, then the assertion conditions.
    std::unordered_map<SymbolId, Ex> finalMap = solved_;
    for (const auto& [s, e] : aliasMap_) finalMap[s] = g().substitute(e, solved_);
    for (std::size_t v = 0; v < fm().variables.size(); ++v) {
      Ex value = g().symbol(valueSymbol(v));
      cm_.outputExpr.push_back(cm_.varInfo[v].role == VarRole::Unknown || cm_.varInfo[v].role == VarRole::Parameter ||
                                       cm_.varInfo[v].role == VarRole::Input || cm_.varInfo[v].role == VarRole::Discrete
                                   ? value
                                   : g().substitute(value, finalMap));
    }
    for (const flat::Assertion& a : fm().assertions) cm_.outputExpr.push_back(g().substitute(a.condition, finalMap));
    cm_.outputTape = sym::Tape::compile(g(), cm_.outputExpr, slotOf, kInvariantBanks);
    // The selection matrices of index reduction's state sets (state_sets.h).
    std::vector<Ex> setEntries;
    for (Ex e : ir_.entries) setEntries.push_back(g().substitute(e, finalMap));
    cm_.stateSetTape = sym::Tape::compile(g(), setEntries, slotOf);
    cm_.stateSets = std::move(ir_.sets);
    assembleEvents(finalMap, slotOf);
  }

  // A loop's equation whose unknowns cancel once the others are solved into it depends
  // linearly on them; IDA would only find its Jacobian row empty.
  void rejectCancelledRows(const std::vector<std::map<int, Ex>>& columns) {
    std::vector<bool> used(daeEquations_.size(), false);
    for (const auto& column : columns) {
      for (const auto& entry : column) used[entry.first] = true;
    }
    for (std::size_t row = 0; row < used.size(); ++row) {
      if (used[row]) continue;
      int eq = daeEquations_[row];
      const flat::Variable& v = fm().variables[daeVariables_[row]];
      throw ModelError(fm().equations[eq].loc,
                       "equation '" + equationText(eq) + "'" + equationWhere(eq) +
                           " no longer involves any unknown once the other equations of its algebraic loop are solved into it: it "
                           "depends linearly on them, so '" + v.name + "' is not determined; remove or change one of the dependent equations",
                       {variableNote(daeVariables_[row])});
    }
  }

  // Assignments in dependency order (a when-branch is a small sorted system), then the rest.
  std::vector<std::size_t> actionOrder(const flat::WhenBranch& branch, const std::function<Ex(Ex)>& closed) {
    std::vector<std::size_t> order, assigns, others;
    std::unordered_map<SymbolId, std::size_t> assignedBy;
    for (std::size_t i = 0; i < branch.actions.size(); ++i) {
      if (branch.actions[i].kind == flat::WhenAction::Kind::Assign) {
        assigns.push_back(i);
        assignedBy[valueSymbol(branch.actions[i].var)] = i;
      } else {
        others.push_back(i);
      }
    }
    std::vector<int> state(branch.actions.size(), 0);
    std::function<void(std::size_t)> visit = [&](std::size_t i) {
      if (state[i] == 2) return;
      if (state[i] == 1) {
        throw ModelError(branch.actions[i].loc, "the assignments of this when-branch depend on each other in a loop; use pre() for the previous value");
      }
      state[i] = 1;
      // Dependencies through eliminated variables count too, so use the closed expression.
      for (SymbolId s : g().symbols(closed(branch.actions[i].value))) {
        auto it = assignedBy.find(s);
        if (it != assignedBy.end() && it->second != i) visit(it->second);
      }
      state[i] = 2;
      order.push_back(i);
    };
    for (std::size_t i : assigns) visit(i);
    order.insert(order.end(), others.begin(), others.end());
    return order;
  }

  // Tapes for relations, samples and when-clauses.
  template <typename SlotOf>
  void assembleEvents(const std::unordered_map<SymbolId, Ex>& finalMap, const SlotOf& slotOf) {
    CompiledModel::Events& ev = cm_.events;
    auto closed = [&](Ex e) { return g().substitute(e, finalMap); };
    std::vector<Ex> literal, crossing, timeParts, samples, when;
    for (std::size_t k = 0; k < fm().relations.size(); ++k) {
      const flat::Relation& r = fm().relations[k];
      Ex a = closed(r.a), b = closed(r.b);
      literal.push_back(g().make(r.op, a, b));
      Ex diff = g().sub(a, b);
      // Linear in time with nothing else continuous: an exactly scheduled time event.
      bool timeOnly = true;
      for (SymbolId s : g().symbols(diff)) timeOnly = timeOnly && !isUnknownSymbol(s);
      Ex slope = g().diff(diff, kTimeSymbol);
      if (timeOnly && !g().dependsOn(slope, kTimeSymbol) && g().dependsOn(diff, kTimeSymbol)) {
        ev.timeRelations.push_back(static_cast<int>(k));
        timeParts.push_back(slope);
        timeParts.push_back(g().substitute(diff, {{kTimeSymbol, g().zero()}}));
      } else {
        ev.crossingRelations.push_back(static_cast<int>(k));
        crossing.push_back(diff);
      }
    }
    for (const flat::Sample& smp : fm().samples) {
      samples.push_back(smp.start);
      samples.push_back(smp.interval);
    }
    // Conditions first, then the values the actions need.
    for (const flat::WhenClause& clause : fm().whenClauses) {
      for (const flat::WhenBranch& branch : clause.branches) {
        for (Ex c : branch.conditions) when.push_back(closed(c));
      }
    }
    ev.numConditions = static_cast<int>(when.size());
    int condition = 0;
    for (const flat::WhenClause& clause : fm().whenClauses) {
      std::vector<CompiledModel::Events::Branch> branches;
      for (const flat::WhenBranch& branch : clause.branches) {
        CompiledModel::Events::Branch b;
        b.firstCondition = condition;
        b.numConditions = static_cast<int>(branch.conditions.size());
        condition += b.numConditions;
        for (std::size_t i : actionOrder(branch, closed)) {
          const flat::WhenAction& a = branch.actions[i];
          CompiledModel::Events::Action act;
          act.kind = a.kind;
          act.var = a.var;
          act.message = a.message;
          act.loc = a.loc;
          if (a.kind == flat::WhenAction::Kind::Assign) act.slot = cm_.varInfo[a.var].parameter;
          double sign = 1.0;
          if (a.kind == flat::WhenAction::Kind::Reinit) {
            auto [root, s] = findAlias(a.var);
            sign = s;
            const VarInfo& info = cm_.varInfo[root];
            if (info.role != VarRole::Unknown || !isState_[root]) {
              throw ModelError(a.loc, "reinit(" + fm().variables[a.var].name + ", ...) needs a state (a variable that appears differentiated, der(" +
                                          fm().variables[a.var].name + "))");
            }
            act.slot = info.unknown;
          }
          if (a.kind != flat::WhenAction::Kind::Terminate) {
            Ex value = sign > 0 ? closed(a.value) : g().neg(closed(a.value));
            act.value = sym::Tape::compile(g(), std::vector<Ex>{value}, slotOf);
          }
          b.actions.push_back(std::move(act));
        }
        branches.push_back(std::move(b));
      }
      ev.clauses.push_back(std::move(branches));
    }
    ev.relationTape = sym::Tape::compile(g(), literal, slotOf);
    ev.crossingTape = sym::Tape::compile(g(), crossing, slotOf, kInvariantBanks);
    ev.timeRelationTape = sym::Tape::compile(g(), timeParts, slotOf);
    ev.sampleTape = sym::Tape::compile(g(), samples, slotOf);
    ev.whenTape = sym::Tape::compile(g(), when, slotOf);
  }

  CompiledModel cm_;
  std::vector<int> unknowns_;
  std::vector<int> mustEliminate_;
  std::vector<Ex> residual_;
  std::vector<bool> removed_;
  std::unordered_map<int, std::pair<int, double>> aliasParent_;
  std::unordered_map<SymbolId, Ex> aliasMap_;
  std::vector<int> equations_;
  std::vector<int> roots_;
  // The matching problem's column of each variable in roots_.
  std::unordered_map<int, int> column_;
  std::vector<bool> isState_;
  std::vector<int> daeEquations_, daeVariables_;
  std::unordered_map<SymbolId, Ex> solved_;
  // For each variable solved explicitly: true when its closed value involves unknowns.
  std::unordered_map<SymbolId, bool> solvedVaries_;
  IndexReductionResult ir_;
  std::unordered_set<int> dynamicEquation_, dynamicVariable_;
};

}  // namespace

sym::InputSlot slotOf(const CompiledModel& model, SymbolId s) {
  if (s == kTimeSymbol) return {kBankScalars, 0};
  if (s == kCjSymbol) return {kBankScalars, 1};
  if (s == flat::kInitialSymbol) return {kBankScalars, 2};
  if (flat::isPreSymbol(s)) return {kBankPre, s - flat::kPreBase};
  if (flat::isRelationSymbol(s)) return {kBankRelations, s - flat::kRelationBase};
  if (flat::isSampleSymbol(s)) return {kBankSamples, s - flat::kSampleBase};
  const VarInfo& info = model.varInfo[varOfSymbol(s)];
  if (info.role == VarRole::Unknown) return {isDerSymbol(s) ? kBankYp : kBankY, static_cast<std::uint32_t>(info.unknown)};
  if ((info.role == VarRole::Parameter || info.role == VarRole::Input || info.role == VarRole::Discrete) && !isDerSymbol(s)) {
    return {kBankParams, static_cast<std::uint32_t>(info.parameter)};
  }
  throw std::logic_error("pneumo internal error: symbol " + model.flat.symbolName(s) + " has no slot");
}

CompiledModel compile(flat::Model model) {
  CompiledModel cm = Compiler(std::move(model)).run();
  // The initialisation problem over the finished DAE (initial_problem.h).
  buildInitialProblem(cm);
  return cm;
}

}  // namespace pneumo::structure
