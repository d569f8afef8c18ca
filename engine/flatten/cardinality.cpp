// cardinality(c) (Modelica 3.6, section 3.7.2.3, deprecated): the number of inside and outside
// occurrences of the connector c in connect() equations, an Integer known when the model is
// translated. The specification allows it only in the condition of an if-clause and in an
// assert(); an if-equation that contains connect() may not ask it (its own connects would
// change the count). The counts are made once, on the first cardinality() of a model, from the
// connect() equations of the whole instance tree (for-equations unrolled, if-equations with
// connects decided by their parameter conditions, connects to removed conditional components
// left out).
#include <functional>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

bool containsConnect(const lang::Equation& eq) {
  if (eq.kind == EquationKind::Connect) return true;
  if (eq.kind != EquationKind::If && eq.kind != EquationKind::For) return false;
  for (const auto& branch : eq.branches)
    for (const EquationPtr& inner : branch)
      if (containsConnect(*inner)) return true;
  return false;
}

}  // namespace

void Flattener::countConnections() {
  connectionsCounted_ = true;
  ++countingConnections_;
  // An if-equation with connects has parameter conditions (addIfEquation checks it): the branch
  // they select is the one whose connects count.
  walkStructuralEquations(
      containsConnect,
      [&](const Expr& condition, Scope scope) -> std::optional<bool> {
        Value c = translate(condition, scope);
        requireType(c, BaseType::Boolean, condition.loc, "an if-equation condition");
        if (isTimeVarying(c.ex)) return std::nullopt;
        return evaluateStructural(c.ex, condition.loc, "the if-equation condition") != 0.0;
      },
      [&](const lang::Equation& eq, Scope scope) {
        if (eq.kind != EquationKind::Connect) return;
        if (refersToRemoved(eq.a, scope) || refersToRemoved(eq.b, scope)) return;
        for (const ComponentRef* side : {&eq.a, &eq.b}) {
          for (Instance* c : resolveArrayRef(*side, scope).elems) ++connectionCount_[c];
        }
      });
  --countingConnections_;
}

Value Flattener::translateCardinality(const Expr& e, Scope scope) {
  if (e.args.size() != 1 || !e.namedArgs.empty() || e.args[0]->kind != ExprKind::Ref) {
    throw ModelError(e.loc, "cardinality() takes one connector, e.g. cardinality(flange_a)");
  }
  const ComponentRef& ref = e.args[0]->ref;
  if (countingConnections_ > 0) {
    throw ModelError(e.loc, "cardinality(" + ref.str() +
                                ") in the condition of an if-equation that contains connect(): "
                                "the connections it counts would depend on it (Modelica 3.6, "
                                "3.7.2.3); move the connect() out of the if-equation or use a "
                                "Boolean parameter instead");
  }
  if (cardinalityContext_ == 0) {
    throw ModelError(e.loc, "cardinality(" + ref.str() +
                                ") is only allowed in the condition of an if-clause and in "
                                "assert() (Modelica 3.6, 3.7.2.3); for an optional connector "
                                "use a conditional connector with a Boolean parameter");
  }
  InstanceArray found = resolveArrayRef(ref, scope);
  if (found.elems.empty() && found.dims.empty()) {
    throw ModelError(ref.loc, "cardinality(" + ref.str() + "): unknown connector '" + ref.str() +
                                  "'; components here are: " +
                                  (scope.inst ? scope.inst->childNames() : std::string("none")));
  }
  if (!found.dims.empty()) {
    throw ModelError(ref.loc, "cardinality(" + ref.str() + "): '" + ref.str() +
                                  "' is an array of connectors; ask for one element, e.g. "
                                  "cardinality(" +
                                  ref.str() + "[1])");
  }
  Instance* c = found.elems[0];
  if (!c->isConnector) {
    throw ModelError(ref.loc, "cardinality(" + ref.str() + "): '" + ref.str() +
                                  "' is not a connector; cardinality() counts the connect() "
                                  "equations of a connector");
  }
  if (!connectionsCounted_) countConnections();
  auto it = connectionCount_.find(c);
  int n = it == connectionCount_.end() ? 0 : it->second;
  return {model_.graph.constant(n), BaseType::Integer, ""};
}

}  // namespace pneumo::flat::detail
