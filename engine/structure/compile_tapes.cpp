// The structure stage's tapes: the residual F, its Jacobian dF/dy + cj dF/dy', every
// variable's value, and the tapes of relations, samples and when-clauses.
#include <algorithm>
#include <functional>
#include <map>
#include <unordered_set>

#include "engine/structure/compiler.h"

namespace pneumo::structure::detail {

// Tapes for F, dF/dy + cj dF/dy', and every variable's value.
void Compiler::assembleDae() {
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
  cm_.residualTape = sym::Tape::lower(g(), residuals, slotOf, kInvariantBanks);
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
  cm_.jacobianTape = sym::Tape::lower(g(), entries, slotOf, kInvariantBanks);
  cm_.report.daeSize = cm_.pattern.n;
  cm_.report.jacobianNonZeros = cm_.pattern.nonZeros();
  // Every variable's value, then the assertion conditions.
  std::unordered_map<SymbolId, Ex> finalMap = solved_;
  for (const auto& [s, e] : aliasMap_) finalMap[s] = g().substitute(e, solved_);
  for (std::size_t v = 0; v < fm().variables.size(); ++v) {
    Ex value = g().symbol(valueSymbol(v));
    cm_.outputExpr.push_back(
        cm_.varInfo[v].role == VarRole::Unknown || cm_.varInfo[v].role == VarRole::Parameter ||
                cm_.varInfo[v].role == VarRole::Input || cm_.varInfo[v].role == VarRole::Discrete
            ? value
            : g().substitute(value, finalMap));
  }
  for (const flat::Assertion& a : fm().assertions)
    cm_.outputExpr.push_back(g().substitute(a.condition, finalMap));
  cm_.outputTape = sym::Tape::lower(g(), cm_.outputExpr, slotOf, kInvariantBanks);
  // The selection matrices of index reduction's state sets (state_sets.h).
  std::vector<Ex> setEntries;
  for (Ex e : ir_.entries) setEntries.push_back(g().substitute(e, finalMap));
  cm_.stateSetTape = sym::Tape::lower(g(), setEntries, slotOf);
  cm_.stateSets = std::move(ir_.sets);
  assembleEvents(finalMap, slotOf);
  assemblePreTape(slotOf);
}

// The variables whose pre() the simulation reads, once every tape that may read one exists.
template <typename SlotOf>
void Compiler::assemblePreTape(const SlotOf& slotOf) {
  for (const sym::Tape* tape : cm_.simulationTapes()) {
    for (std::uint32_t v : tape->indicesRead(kBankPre)) cm_.preRead.push_back(v);
  }
  std::sort(cm_.preRead.begin(), cm_.preRead.end());
  cm_.preRead.erase(std::unique(cm_.preRead.begin(), cm_.preRead.end()), cm_.preRead.end());
  std::vector<Ex> roots;
  for (std::uint32_t v : cm_.preRead) roots.push_back(cm_.outputExpr[v]);
  cm_.preTape = sym::Tape::lower(g(), roots, slotOf, kInvariantBanks);
}

// A loop's equation whose unknowns cancel once the others are solved into it depends
// linearly on them; IDA would only find its Jacobian row empty.
void Compiler::rejectCancelledRows(const std::vector<std::map<int, Ex>>& columns) {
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
                         " no longer involves any unknown once the other equations of its "
                         "algebraic loop are solved into it: it "
                         "depends linearly on them, so '" +
                         v.name +
                         "' is not determined; remove or change one of the dependent equations",
                     {variableNote(daeVariables_[row])});
  }
}

// Assignments in dependency order (a when-branch is a small sorted system), then the rest.
std::vector<std::size_t> Compiler::actionOrder(const flat::WhenBranch& branch,
                                               const std::function<Ex(Ex)>& closed) {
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
      throw ModelError(branch.actions[i].loc,
                       "the assignments of this when-branch depend on each other in a loop; use "
                       "pre() for the previous value");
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
void Compiler::assembleEvents(const std::unordered_map<SymbolId, Ex>& finalMap,
                              const SlotOf& slotOf) {
  CompiledModel::Events& ev = cm_.events;
  // Each expression closed once: a when-branch's action values are closed by actionOrder and
  // again for their tapes (a sampled buffer has thousands of actions).
  std::unordered_map<Ex, Ex> closedOf;
  auto closed = [&](Ex e) {
    const auto [it, added] = closedOf.try_emplace(e, e);
    if (added) it->second = g().substitute(e, finalMap);
    return it->second;
  };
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
      const std::vector<std::size_t> order = actionOrder(branch, closed);
      // Assignments that read no variable the branch assigns share one tape.
      std::unordered_set<SymbolId> assigned;
      std::size_t numAssigns = 0;
      for (const flat::WhenAction& a : branch.actions) {
        if (a.kind != flat::WhenAction::Kind::Assign) continue;
        assigned.insert(valueSymbol(a.var));
        ++numAssigns;
      }
      std::vector<Ex> values(branch.actions.size(), 0);
      bool independent = numAssigns > 1;
      for (std::size_t i = 0; i < branch.actions.size(); ++i) {
        const flat::WhenAction& a = branch.actions[i];
        if (a.kind != flat::WhenAction::Kind::Assign) continue;
        values[i] = closed(a.value);
        for (SymbolId s : g().symbols(values[i])) independent = independent && !assigned.count(s);
      }
      std::vector<Ex> shared;
      for (std::size_t i : order) {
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
            throw ModelError(
                a.loc, "reinit(" + fm().variables[a.var].name +
                           ", ...) needs a state (a variable that appears differentiated, der(" +
                           fm().variables[a.var].name + "))");
          }
          act.slot = info.unknown;
        }
        if (independent && a.kind == flat::WhenAction::Kind::Assign) {
          act.output = static_cast<int>(shared.size());
          shared.push_back(values[i]);
        } else if (a.kind != flat::WhenAction::Kind::Terminate) {
          Ex value = sign > 0 ? closed(a.value) : g().neg(closed(a.value));
          act.value = sym::Tape::lower(g(), std::vector<Ex>{value}, slotOf);
        }
        b.actions.push_back(std::move(act));
      }
      if (!shared.empty()) b.assignValues = sym::Tape::lower(g(), shared, slotOf);
      branches.push_back(std::move(b));
    }
    ev.clauses.push_back(std::move(branches));
  }
  ev.relationTape = sym::Tape::lower(g(), literal, slotOf);
  ev.crossingTape = sym::Tape::lower(g(), crossing, slotOf, kInvariantBanks);
  ev.timeRelationTape = sym::Tape::lower(g(), timeParts, slotOf);
  ev.sampleTape = sym::Tape::lower(g(), samples, slotOf);
  ev.whenTape = sym::Tape::lower(g(), when, slotOf);
}

}  // namespace pneumo::structure::detail

namespace pneumo::structure {

std::vector<const sym::Tape*> CompiledModel::simulationTapes() const {
  std::vector<const sym::Tape*> tapes = {&residualTape,
                                         &jacobianTape,
                                         &outputTape,
                                         &stateSetTape,
                                         &events.relationTape,
                                         &events.crossingTape,
                                         &events.timeRelationTape,
                                         &events.sampleTape,
                                         &events.whenTape};
  for (const auto& branches : events.clauses) {
    for (const auto& branch : branches) {
      tapes.push_back(&branch.assignValues);
      for (const auto& action : branch.actions) tapes.push_back(&action.value);
    }
  }
  return tapes;
}

}  // namespace pneumo::structure
