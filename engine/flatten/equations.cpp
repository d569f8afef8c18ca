// Equations: the equation sections of the instance tree, when-equations and their
// actions, if-equations over parameters, and assertions.
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

void Flattener::collectEquations(Instance& inst) {
  // Declaration equations of continuous and discrete variables.
  for (auto& child : inst.children) {
    if (!child->isBuiltin) continue;
    Variable& v = model_.variables[child->var];
    if (v.binding && v.variability != lang::Variability::Parameter &&
        v.variability != lang::Variability::Constant) {
      Equation eq;
      eq.lhs = model_.graph.symbol(valueSymbol(child->var));
      eq.rhs = *v.binding;
      eq.loc = child->mod.loc;
      eq.origin = inst.path;
      eq.kind = "declaration";
      model_.equations.push_back(eq);
      v.topLevelInput = false;
    }
  }
  for (const auto& [eq, cls] : inst.equations)
    addEquation(*eq, Scope{&inst, cls}, model_.equations, false);
  for (const auto& [eq, cls] : inst.initialEquations)
    addEquation(*eq, Scope{&inst, cls}, model_.initialEquations, true);
  for (const auto& [body, cls] : inst.algorithms)
    addAlgorithm(*body, Scope{&inst, cls}, model_.equations);
  for (const auto& [body, cls] : inst.initialAlgorithms)
    addAlgorithm(*body, Scope{&inst, cls}, model_.initialEquations);
  for (auto& child : inst.children) {
    if (!child->isBuiltin) collectEquations(*child);
  }
}

void Flattener::addEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out,
                            bool initial) {
  switch (eq.kind) {
    case EquationKind::Simple: {
      if (mayBeArray(*eq.lhs, scope) || (eq.rhs && mayBeArray(*eq.rhs, scope))) {
        addArrayEquation(eq, scope, out);
        return;
      }
      if (addRecordEquation(eq, scope, out)) return;
      Value l = translate(*eq.lhs, scope);
      if (!eq.rhs) throw ModelError(eq.loc, "expected '=' in the equation");
      Value r = translate(*eq.rhs, scope);
      bool ok = (isNumeric(l.type) && isNumeric(r.type)) ||
                (l.type == r.type && l.enumName == r.enumName);
      if (!ok) {
        throw ModelError(eq.loc, std::string("type mismatch: the left side is ") +
                                     typeWord(l.type) + " and the right side is " +
                                     typeWord(r.type));
      }
      out.push_back(Equation{l.ex, r.ex, eq.loc, scope.inst->path, ""});
      return;
    }
    case EquationKind::Connect:
      if (initial)
        throw ModelError(eq.loc, "connect() is not allowed in an initial equation section");
      connects_.push_back({eq.a, eq.b, scope, eq.loc, bindings_});
      return;
    case EquationKind::If:
      addIfEquation(eq, scope, out, initial);
      return;
    case EquationKind::For:
      addForEquation(eq, scope, out, initial);
      return;
    case EquationKind::When:
      if (initial) throw ModelError(eq.loc, "a when-equation cannot be an initial equation");
      if (&out != &model_.equations)
        throw ModelError(
            eq.loc, "a when-equation cannot be nested in an if-equation or another when-equation");
      addWhen(eq, scope);
      return;
    case EquationKind::Call: {
      std::string fn = eq.lhs->ref.str();
      if (fn == "assert") {
        addAssertion(*eq.lhs, scope);
        return;
      }
      if (fn == "terminate" || fn == "reinit") {
        throw ModelError(eq.loc, fn + "() is only allowed inside a when-equation");
      }
      // Connections.branch/root/potentialRoot shape the connection graph, no equation.
      if (fn.rfind("Connections.", 0) == 0) {
        connectionsStatement(eq, scope);
        return;
      }
      throw ModelError(eq.loc,
                       "'" + fn + "(...)' cannot stand alone as an equation; write 'lhs = rhs'");
    }
  }
}

void Flattener::addWhen(const lang::Equation& eq, Scope scope) {
  sym::Graph& g = model_.graph;
  WhenClause clause;
  clause.loc = eq.loc;
  clause.origin = scope.inst->path;
  std::set<int> firstAssigned;
  for (std::size_t i = 0; i < eq.conditions.size(); ++i) {
    WhenBranch branch;
    branch.loc = eq.conditions[i]->loc;
    // A condition {a, b} fires when any of its components becomes true.
    std::vector<const Expr*> parts;
    if (eq.conditions[i]->kind == ExprKind::Array) {
      for (const ExprPtr& p : eq.conditions[i]->args) parts.push_back(p.get());
    } else {
      parts.push_back(eq.conditions[i].get());
    }
    for (const Expr* p : parts) {
      // A condition that is an array (sample(0, {0.1, 0.2}), x > {1, 2}) fires by any element.
      for (const Value& c : translateArray(*p, scope).elems) {
        requireType(c, BaseType::Boolean, p->loc, "a when-condition");
        branch.conditions.push_back(c.ex);
      }
    }
    std::set<int> assigned;
    std::vector<WhenAction> actions;
    for (const EquationPtr& inner : eq.branches[i]) whenActions(*inner, scope, actions);
    for (std::size_t k = 0; k < actions.size(); ++k) {
      branch.actions.push_back(actions[k]);
      const WhenAction& a = branch.actions.back();
      if (a.kind == WhenAction::Kind::Assign && !assigned.insert(a.var).second) {
        throw ModelError(
            a.loc, "'" + model_.variables[a.var].name + "' is assigned twice in this when-branch");
      }
    }
    // Every branch must assign the same variables (Modelica's rule for elsewhen).
    if (i == 0) {
      firstAssigned = assigned;
    } else if (assigned != firstAssigned) {
      throw ModelError(branch.loc, "each branch of a when-equation must assign the same variables");
    }
    clause.branches.push_back(std::move(branch));
  }
  (void)g;
  model_.whenClauses.push_back(std::move(clause));
}

WhenAction Flattener::whenAction(const lang::Equation& eq, Scope scope) {
  WhenAction action;
  action.loc = eq.loc;
  if (eq.kind == EquationKind::Simple) {
    std::size_t consumed = 0;
    Instance* inst =
        eq.lhs->kind == ExprKind::Ref ? resolveInstance(eq.lhs->ref, scope, &consumed) : nullptr;
    if (!inst || !inst->isBuiltin) {
      throw ModelError(
          eq.loc,
          "inside a when-equation the left side must be a variable: write 'v = expression;'");
    }
    Variable& v = model_.variables[inst->var];
    if (v.variability == lang::Variability::Parameter ||
        v.variability == lang::Variability::Constant) {
      throw ModelError(eq.loc,
                       "the parameter '" + v.name + "' cannot be assigned in a when-equation");
    }
    // Inside a when-branch relations are plain values computed at the event instant.
    Value value = withoutEvents([&] { return translate(*eq.rhs, scope); });
    checkAssignable(*inst, value, eq.rhs->loc);
    action.kind = WhenAction::Kind::Assign;
    action.var = inst->var;
    action.value = value.ex;
    return action;
  }
  if (eq.kind == EquationKind::Call) {
    const Expr& call = *eq.lhs;
    std::string fn = call.ref.str();
    if (fn == "reinit") {
      if (call.args.size() != 2)
        throw ModelError(call.loc, "reinit() takes a state and its new value");
      std::size_t consumed = 0;
      Instance* inst = call.args[0]->kind == ExprKind::Ref
                           ? resolveInstance(call.args[0]->ref, scope, &consumed)
                           : nullptr;
      if (!inst || !inst->isBuiltin || inst->builtin != BaseType::Real) {
        throw ModelError(call.args[0]->loc, "reinit() needs a Real state as its first argument");
      }
      Value value = withoutEvents([&] { return translate(*call.args[1], scope); });
      requireNumeric(value, call.args[1]->loc, "reinit()");
      action.kind = WhenAction::Kind::Reinit;
      action.var = inst->var;
      action.value = value.ex;
      return action;
    }
    if (fn == "assert") {
      const Expr* msg = call.args.size() >= 2 ? call.args[1].get() : nullptr;
      for (const auto& na : call.namedArgs) {
        if (na.name == "message") msg = na.value.get();
      }
      if (call.args.empty() || !msg)
        throw ModelError(call.loc, "assert() needs a condition and a message string");
      Value c = withoutEvents([&] { return translate(*call.args[0], scope); });
      requireType(c, BaseType::Boolean, call.args[0]->loc, "assert()");
      action.kind = WhenAction::Kind::Assert;
      action.value = c.ex;
      action.message = assertMessage(*msg, scope);
      return action;
    }
    if (fn == "terminate") {
      if (call.args.size() != 1 || call.args[0]->kind != ExprKind::String)
        throw ModelError(call.loc, "terminate() takes a message string");
      action.kind = WhenAction::Kind::Terminate;
      action.message = call.args[0]->text;
      return action;
    }
    throw ModelError(eq.loc, "'" + fn +
                                 "(...)' is not allowed inside a when-equation; use v = "
                                 "expression, reinit(), assert() or terminate()");
  }
  throw ModelError(eq.loc,
                   "only assignments 'v = expression', reinit(), assert() and terminate() are "
                   "supported inside a when-equation");
}

// The message of an assert(): string literals, String parameters and String(x) joined with '+'
// (stringValue; String(x) of a value not known when the model is translated shows its formula in
// braces, since the message is fixed then and parameters may still change with --set).
std::string Flattener::assertMessage(const Expr& msg, Scope scope) {
  return stringValue(msg, scope).first;
}

void Flattener::addAssertion(const Expr& call, Scope scope) {
  if (call.args.empty() || call.args.size() > 3)
    throw ModelError(call.loc, "assert() takes a condition and a message");
  Value c = withoutEvents(
      [&] { return inCardinalityContext([&] { return translate(*call.args[0], scope); }); });
  requireType(c, BaseType::Boolean, call.args[0]->loc, "assert()");
  const Expr* msg = call.args.size() >= 2 ? call.args[1].get() : nullptr;
  const Expr* level = call.args.size() >= 3 ? call.args[2].get() : nullptr;
  for (const auto& na : call.namedArgs) {
    if (na.name == "message") msg = na.value.get();
    if (na.name == "level") level = na.value.get();
  }
  if (!msg) throw ModelError(call.loc, "assert() needs a message string as its second argument");
  std::string message = assertMessage(*msg, scope);
  const bool warning = assertionLevelIsWarning(level);
  model_.assertions.push_back({c.ex, message, call.loc, scope.inst->path, warning});
}

// level = AssertionLevel.warning reports and goes on; AssertionLevel.error (the default) stops.
bool Flattener::assertionLevelIsWarning(const Expr* level) {
  if (!level) return false;
  bool known = level->kind == ExprKind::Ref && level->ref.parts.size() == 2 &&
               level->ref.parts[0].name == "AssertionLevel" &&
               (level->ref.parts[1].name == "warning" || level->ref.parts[1].name == "error");
  if (!known) {
    throw ModelError(level->loc,
                     "the level of assert() is AssertionLevel.warning or AssertionLevel.error");
  }
  return level->ref.parts[1].name == "warning";
}

void Flattener::addIfEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out,
                              bool initial) {
  sym::Graph& g = model_.graph;
  std::vector<Value> conds;
  bool structural = true;
  for (const ExprPtr& c : eq.conditions) {
    Value v = inCardinalityContext([&] { return translate(*c, scope); });
    requireType(v, BaseType::Boolean, c->loc, "an if-equation condition");
    conds.push_back(v);
    for (sym::SymbolId s : g.symbols(v.ex)) {
      if (!isParameterSymbol(s)) {
        structural = false;
      }
    }
  }
  bool hasElse = eq.branches.size() > eq.conditions.size();
  if (structural) {
    // Parameter conditions select one branch now.
    for (std::size_t i = 0; i < conds.size(); ++i) {
      if (evaluateStructural(conds[i].ex, eq.conditions[i]->loc, "the if-equation condition") !=
          0.0) {
        for (const EquationPtr& inner : eq.branches[i]) addEquation(*inner, scope, out, initial);
        return;
      }
    }
    if (hasElse) {
      for (const EquationPtr& inner : eq.branches.back()) addEquation(*inner, scope, out, initial);
    }
    return;
  }
  // Variable conditions: each branch gives the same number of equations, selected pointwise.
  std::vector<std::vector<Equation>> branches(eq.branches.size());
  for (std::size_t i = 0; i < eq.branches.size(); ++i) {
    for (const EquationPtr& inner : eq.branches[i]) {
      if (inner->kind == EquationKind::Connect) {
        throw ModelError(inner->loc, "connect() inside an if-equation needs a parameter condition");
      }
      addEquation(*inner, scope, branches[i], initial);
    }
  }
  if (!hasElse)
    throw ModelError(eq.loc,
                     "an if-equation with a non-parameter condition needs an 'else' branch");
  std::size_t n = branches[0].size();
  for (std::size_t i = 1; i < branches.size(); ++i) {
    if (branches[i].size() != n) {
      throw ModelError(eq.loc,
                       "the branches of this if-equation have different numbers of equations (" +
                           std::to_string(n) + " and " + std::to_string(branches[i].size()) +
                           "); with a non-parameter condition they must match");
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    Ex residual = g.sub(branches.back()[k].lhs, branches.back()[k].rhs);
    for (std::size_t i = conds.size(); i-- > 0;) {
      residual = g.ifElse(conds[i].ex, g.sub(branches[i][k].lhs, branches[i][k].rhs), residual);
    }
    out.push_back(Equation{residual, g.zero(), eq.loc, scope.inst->path, ""});
  }
}

}  // namespace pneumo::flat::detail
