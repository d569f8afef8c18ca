// The structure stage: a flat model becomes an index-1 DAE with its tapes. The passes
// in order (Compiler::run); the classification of variables, the residuals, the
// balance check and alias elimination; the input slot of each symbol.
#include <algorithm>
#include <sstream>

#include "engine/structure/compiler.h"

namespace pneumo::structure {

namespace detail {

CompiledModel Compiler::run() {
  classifyVariables();
  buildResiduals();
  checkBalance();
  eliminateAliases();
  matchAndSort();
  assembleDae();
  return std::move(cm_);
}

std::string Compiler::equationText(int eq) {
  const flat::Equation& e = fm().equations[eq];
  auto name = [this](SymbolId s) { return fm().symbolName(s); };
  std::string text = g().toString(e.lhs, name) + " = " + g().toString(e.rhs, name);
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return text;
}

std::string Compiler::equationWhere(int eq) {
  const flat::Equation& e = fm().equations[eq];
  std::string where = e.origin.empty() ? "" : " in " + e.origin;
  if (!e.kind.empty()) where += " (" + e.kind + ")";
  return where;
}

Note Compiler::variableNote(int var) {
  const flat::Variable& v = fm().variables[var];
  return {v.loc, "variable '" + v.name + "' declared here"};
}

// Parameters, constants and top-level inputs go to the parameter bank; Real variables are unknowns.
void Compiler::classifyVariables() {
  cm_.varInfo.resize(fm().variables.size());
  // Variables assigned in when-clauses are discrete: held between events.
  std::vector<int> assignedBy(fm().variables.size(), -1);
  for (std::size_t c = 0; c < fm().whenClauses.size(); ++c) {
    for (const flat::WhenAction& a : fm().whenClauses[c].branches.front().actions) {
      if (a.kind != flat::WhenAction::Kind::Assign) continue;
      if (assignedBy[a.var] >= 0) {
        throw ModelError(a.loc,
                         "'" + fm().variables[a.var].name +
                             "' is assigned in two when-equations; merge them with elsewhen",
                         {{fm().whenClauses[assignedBy[a.var]].loc, "the other when-equation"}});
      }
      assignedBy[a.var] = static_cast<int>(c);
    }
  }
  for (std::size_t i = 0; i < fm().variables.size(); ++i) {
    const flat::Variable& v = fm().variables[i];
    VarInfo& info = cm_.varInfo[i];
    bool isValue = v.variability == flat::Variability::Parameter ||
                   v.variability == flat::Variability::Constant;
    if (isValue || v.topLevelInput || assignedBy[i] >= 0) {
      info.role = isValue              ? VarRole::Parameter
                  : assignedBy[i] >= 0 ? VarRole::Discrete
                                       : VarRole::Input;
      info.parameter = static_cast<int>(cm_.parameterVar.size());
      cm_.parameterVar.push_back(static_cast<int>(i));
      continue;
    }
    // Integer, Boolean and discrete Real variables outside when-clauses must be explicit.
    if (v.type != flat::BaseType::Real || v.variability == flat::Variability::Discrete)
      mustEliminate_.push_back(static_cast<int>(i));
    info.role = VarRole::Unknown;
    unknowns_.push_back(static_cast<int>(i));
  }
}

bool Compiler::isUnknownSymbol(SymbolId s) const {
  return isVarSymbol(s) && cm_.varInfo[varOfSymbol(s)].role == VarRole::Unknown;
}

void Compiler::buildResiduals() {
  for (std::size_t i = 0; i < fm().equations.size(); ++i) {
    const flat::Equation& e = fm().equations[i];
    Ex r = g().sub(e.lhs, e.rhs);
    residual_.push_back(r);
    bool any = false;
    for (SymbolId s : g().symbols(r)) any = any || isUnknownSymbol(s);
    if (!any) {
      throw ModelError(e.loc, "equation '" + equationText(static_cast<int>(i)) + "'" +
                                  equationWhere(static_cast<int>(i)) +
                                  " involves no unknown variable (only parameters, constants or "
                                  "time): it cannot determine anything; "
                                  "remove it, or make one side a variable");
    }
  }
}

// Incidence of equations on unknown variables (x or der(x) both count).
Incidence Compiler::fullIncidence() {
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
      if (std::find(inc.adj[i].begin(), inc.adj[i].end(), c) == inc.adj[i].end())
        inc.adj[i].push_back(c);
    }
  }
  return inc;
}

// Equal counts and a structurally non-singular system, or a message naming the culprits.
void Compiler::checkBalance() {
  Incidence inc = fullIncidence();
  Matching m = maximumMatching(inc);
  int neq = inc.numEquations, nvar = inc.numVariables;
  cm_.report.variables = nvar;
  cm_.report.equations = neq;
  if (m.size == neq && m.size == nvar) return;
  DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
  std::vector<Note> notes;
  std::ostringstream msg;
  auto count = [](int n, const char* word) {
    return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
  };
  msg << "model '" << fm().name << "' ";
  if (neq > nvar) {
    msg << "is over-determined: " << count(neq, "equation") << " for " << count(nvar, "unknown");
  } else if (neq < nvar) {
    msg << "is under-determined: " << count(neq, "equation") << " for " << count(nvar, "unknown");
  } else {
    msg << "is structurally singular: " << count(neq, "equation") << " for "
        << count(nvar, "unknown") << ", but they cannot all be solved";
  }
  if (!dm.overEquations.empty()) {
    msg << "; " << dm.overEquations.size() << " equation(s) compete for " << dm.overVariables.size()
        << " variable(s) (remove one of them, or a connect() that duplicates an equation)";
    listInto(notes, dm.overEquations, [this](int e) { return equationNote(e); });
  }
  if (!dm.underVariables.empty()) {
    std::vector<int> vars;
    for (int c : dm.underVariables) vars.push_back(unknowns_[c]);
    msg << "; no equation determines "
        << (vars.size() == 1 ? "'" + fm().variables[vars[0]].name + "'"
                             : std::to_string(vars.size()) + " variables")
        << " (add an equation, a binding, or connect the component)";
    listInto(notes, vars, [this](int v) { return variableNote(v); });
  }
  throw ModelError(fm().loc, msg.str(), notes);
}

// Alias representative of var with sign: var = sign * root.
std::pair<int, double> Compiler::findAlias(int var) {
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
void Compiler::eliminateAliases() {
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
    if (syms.size() != 2 || isDerSymbol(syms[0]) || isDerSymbol(syms[1]) ||
        !isUnknownSymbol(syms[0]) || !isUnknownSymbol(syms[1])) {
      continue;
    }
    double ca = 0, cb = 0, r0 = 1;
    if (!g().isConst(g().diff(r, syms[0]), &ca) || !g().isConst(g().diff(r, syms[1]), &cb))
      continue;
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

}  // namespace detail

sym::InputSlot slotOf(const CompiledModel& model, SymbolId s) {
  if (s == kTimeSymbol) return {kBankScalars, 0};
  if (s == kCjSymbol) return {kBankScalars, 1};
  if (s == flat::kInitialSymbol) return {kBankScalars, 2};
  if (flat::isPreSymbol(s)) return {kBankPre, s - flat::kPreBase};
  if (flat::isRelationSymbol(s)) return {kBankRelations, s - flat::kRelationBase};
  if (flat::isSampleSymbol(s)) return {kBankSamples, s - flat::kSampleBase};
  const VarInfo& info = model.varInfo[varOfSymbol(s)];
  if (info.role == VarRole::Unknown)
    return {isDerSymbol(s) ? kBankYp : kBankY, static_cast<std::uint32_t>(info.unknown)};
  if ((info.role == VarRole::Parameter || info.role == VarRole::Input ||
       info.role == VarRole::Discrete) &&
      !isDerSymbol(s)) {
    return {kBankDiscreteState, static_cast<std::uint32_t>(info.parameter)};
  }
  throw std::logic_error("pneumo internal error: symbol " + model.flat.symbolName(s) +
                         " has no slot");
}

CompiledModel compileStructure(flat::Model model) {
  return compileStructure(std::move(model), nullptr);
}

CompiledModel compileStructure(flat::Model model,
                               std::shared_ptr<const flat::Model>* beforeIndexReduction) {
  if (beforeIndexReduction) beforeIndexReduction->reset();
  CompiledModel cm = detail::Compiler(std::move(model), beforeIndexReduction).run();
  // The initialisation problem over the finished DAE (initial_problem.h).
  buildInitialProblem(cm);
  return cm;
}

}  // namespace pneumo::structure
