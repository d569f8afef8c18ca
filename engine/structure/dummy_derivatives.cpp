// The dummy-derivative method (Mattsson-Soederlind): per reduced block, the states chosen at
// the start and the link equations, fixed or switchable (dynamic state selection).
#include <algorithm>
#include <cmath>

#include "engine/structure/index_reduction_impl.h"

namespace pneumo::structure::index_detail {

namespace {

// Largest coefficient matrix (links x candidates) of one dynamic block; a bigger block
// keeps its static choice, which the simulation checks for singularity.
constexpr std::size_t kMaxDynamicCoefficients = 4096;

int stateSelectLevel(flat::StateSelect s) {
  switch (s) {
    case flat::StateSelect::Never:
      return kSelectNever;
    case flat::StateSelect::Avoid:
      return kSelectAvoid;
    case flat::StateSelect::Default:
      return kSelectDefault;
    case flat::StateSelect::Prefer:
      return kSelectPrefer;
    case flat::StateSelect::Always:
      return kSelectAlways;
  }
  return kSelectDefault;
}

}  // namespace

void Reducer::selectStates(const ReducedBlock& block) {
  StateSet set;
  for (int e : block.equations) {
    if (eqOrder(e) < 1) continue;
    set.rowEquation.push_back(e);
    set.rowOrder.push_back(eqOrder(e));
  }
  std::vector<int> algebraic;
  for (int v : block.variables) {
    if (varOrder(v) < 1) {
      algebraic.push_back(v);
      continue;
    }
    const flat::Variable& var = fm_.variables[v];
    set.colOrder.push_back(varOrder(v));
    set.chain.push_back(chains_.at(v));
    set.colStateSelect.push_back(stateSelectLevel(var.stateSelect));
    set.colFixed.push_back(var.fixed.value_or(false));
    double scale =
        var.nominal
            ? std::abs(g_.evaluate(*var.nominal, [this](SymbolId x) { return startValue(x); }))
            : 1.0;
    set.colScale.push_back(std::isfinite(scale) && scale > 0.0 ? scale : 1.0);
  }
  // A[r][k] = d e_r / d v_k^(d_k - c_r), from the undifferentiated equation (only the
  // columns whose variables it contains).
  std::unordered_map<int, std::pair<int, int>> columnOf;  // chain variable -> (k, j)
  for (std::size_t k = 0; k < set.chain.size(); ++k) {
    for (std::size_t j = 0; j < set.chain[k].size(); ++j)
      columnOf[set.chain[k][j]] = {static_cast<int>(k), static_cast<int>(j)};
  }
  std::vector<Ex> entries;
  bool dependent = false;
  for (std::size_t r = 0; r < set.rowEquation.size(); ++r) {
    Ex residual = in_.residual[set.rowEquation[r]];
    for (SymbolId s : g_.symbols(residual)) {
      auto it = columnOf.find(static_cast<int>(varOfSymbol(s)));
      if (!isUnknown(s) || isDerSymbol(s) || it == columnOf.end()) continue;
      auto [k, j] = it->second;
      if (j != set.colOrder[k] - set.rowOrder[r]) continue;
      Ex a = g_.diff(residual, s);
      if (g_.isZero(a)) continue;
      set.entries.push_back(
          {static_cast<int>(r), static_cast<int>(k), static_cast<int>(entries.size())});
      entries.push_back(a);
      for (SymbolId s : g_.symbols(a)) dependent = dependent || s == kTimeSymbol || isUnknown(s);
    }
  }
  std::vector<double> start, generic;
  for (Ex a : entries)
    start.push_back(g_.evaluate(a, [this](SymbolId x) { return startValue(x); }));
  StateChoice choice = chooseStates(set, start, SelectionPhase::Initial);
  if (!choice.ok) {
    for (Ex a : entries)
      generic.push_back(g_.evaluate(a, [this](SymbolId x) { return genericValue(x); }));
    choice = chooseStates(set, generic, SelectionPhase::Initial);
  }
  if (!choice.ok) {
    std::vector<Note> notes;
    for (std::size_t r = 0; r < set.rowEquation.size() && r < kMaxListed; ++r)
      notes.push_back(equationNote(set.rowEquation[r]));
    throw ModelError(fm_.loc,
                     "model '" + fm_.name +
                         "': index reduction cannot choose states for these constraint "
                         "equations: their Jacobian with respect to the candidate variables (" +
                         names(stateCandidates(set)) +
                         ") is singular, so the constraints are not independent",
                     notes);
  }
  set.trueDerivatives = choice.trueDerivatives;
  for (std::size_t k = 0; k < set.chain.size(); ++k) {
    for (int j = 1; j <= set.colOrder[k]; ++j) set.pool.push_back({static_cast<int>(k), j});
  }
  set.links = static_cast<int>(selectedPoolEntries(set, set.trueDerivatives).size());
  set.dynamic = dependent && set.links > 0 &&
                static_cast<std::size_t>(set.links) * set.pool.size() <= kMaxDynamicCoefficients;
  std::size_t dynamicBefore = result_.dynamicVariables.size();
  if (set.dynamic) {
    addDynamicLinks(set, block, algebraic);
  } else {
    addStaticLinks(set);
  }
  // Report: the choice, the candidates, the dummy derivatives at the start.
  std::vector<int> states = selectedStates(set, set.trueDerivatives);
  std::string summary;
  if (set.dynamic) {
    std::size_t size = result_.dynamicVariables.size() - dynamicBefore;
    summary = "dynamic: " + std::to_string(states.size()) + " of " + names(stateCandidates(set)) +
              "; at the start " + names(states) + " (IDA solves the block's " +
              std::to_string(size) + " equations together)";
  } else {
    summary = std::string(dependent ? "static, checked while simulating: " : "static: ") +
              (states.empty() ? "none" : names(states)) + " of " + names(stateCandidates(set));
  }
  if (set.links > 0) result_.stateSetSummaries.push_back(summary);
  for (std::size_t k = 0; k < set.chain.size(); ++k) {
    for (int j = set.trueDerivatives[k] + 1; j <= set.colOrder[k]; ++j) {
      result_.dummyDerivatives.push_back(fm_.variables[set.chain[k][j]].name);
    }
  }
  // Blocks whose choice depends on the solution are watched (or switched) at run time.
  if (dependent && set.links > 0) {
    int offset = static_cast<int>(result_.entries.size());
    for (StateSet::Entry& e : set.entries) e.value += offset;
    result_.entries.insert(result_.entries.end(), entries.begin(), entries.end());
    result_.sets.push_back(std::move(set));
  }
}

void Reducer::addStaticLinks(const StateSet& set) {
  for (std::size_t k = 0; k < set.chain.size(); ++k) {
    for (int j = 1; j <= set.trueDerivatives[k]; ++j) {
      flat::Equation like;
      like.loc = fm_.variables[set.chain[k][0]].loc;
      addEquation(g_.symbol(derSymbol(set.chain[k][j - 1])),
                  g_.symbol(valueSymbol(set.chain[k][j])), like, "derivative, index reduction");
    }
  }
}

int Reducer::newCoefficient(const std::string& name, double value, lang::SourceLoc loc) {
  flat::Variable p;
  p.name = name;
  p.variability = flat::Variability::Parameter;
  p.binding = g_.constant(value);
  p.structural = true;
  p.loc = loc;
  p.description = "selection coefficient of a dynamic state selection (index reduction)";
  fm_.variables.push_back(std::move(p));
  int var = static_cast<int>(fm_.variables.size()) - 1;
  VarInfo info;
  info.role = VarRole::Parameter;
  info.parameter = static_cast<int>(in_.parameterVar.size());
  in_.parameterVar.push_back(var);
  in_.varInfo.push_back(info);
  return info.parameter;
}

void Reducer::addDynamicLinks(StateSet& set, const ReducedBlock& block,
                              const std::vector<int>& algebraic) {
  int setIndex = static_cast<int>(result_.sets.size()) + 1;
  std::size_t poolSize = set.pool.size();
  std::vector<double> p = selectionCoefficients(set, set.trueDerivatives);
  set.coefficientSlot.assign(static_cast<std::size_t>(set.links) * poolSize, -1);
  // A copy: adding equations moves the flat equations.
  flat::Equation first = fm_.equations[set.rowEquation.front()];
  lang::SourceLoc loc = first.loc;
  std::vector<int> rows;
  for (int l = 0; l < set.links; ++l) {
    Ex row = g_.zero();
    for (std::size_t c = static_cast<std::size_t>(l);
         c <= static_cast<std::size_t>(l) + poolSize - set.links; ++c) {
      auto [k, j] = set.pool[c];
      std::string name = "$stateSelect" + std::to_string(setIndex) + ".P[" + std::to_string(l + 1) +
                         "," + std::to_string(c + 1) + "]";
      int slot = newCoefficient(name, p[l * poolSize + c], loc);
      set.coefficientSlot[l * poolSize + c] = slot;
      Ex link = g_.sub(g_.symbol(derSymbol(set.chain[k][j - 1])),
                       g_.symbol(valueSymbol(set.chain[k][j])));
      row = g_.add(row, g_.mul(g_.symbol(valueSymbol(in_.parameterVar[slot])), link));
    }
    rows.push_back(addEquation(row, g_.zero(), first, "dynamic state selection, index reduction"));
  }
  // IDA gets the block as it is: every equation (all derivatives) and every chain variable.
  for (int e : block.equations) {
    result_.dynamicEquations.push_back(e);
    for (int d : derivatives_[e]) result_.dynamicEquations.push_back(d);
  }
  result_.dynamicEquations.insert(result_.dynamicEquations.end(), rows.begin(), rows.end());
  std::vector<int> states = selectedStates(set, set.trueDerivatives);
  for (const std::vector<int>& chain : set.chain) {
    for (int v : chain) {
      result_.dynamicVariables.push_back(v);
      result_.dynamicStates.push_back(std::find(states.begin(), states.end(), v) != states.end());
    }
  }
  for (int v : algebraic) {
    result_.dynamicVariables.push_back(v);
    result_.dynamicStates.push_back(false);
  }
}

}  // namespace pneumo::structure::index_detail
