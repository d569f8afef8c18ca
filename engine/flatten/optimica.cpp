// Optimization problems (Optimica): the objective, constraints, free parameters
// and horizon of an optimization class.
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

// x(finalTime) or x(startTime): the value of variable x at the end or start of the horizon.
std::optional<Value> Flattener::pointValue(const Expr& e, Scope scope) {
  const Expr& arg = *e.args[0];
  bool at = arg.kind == ExprKind::Ref && arg.ref.parts.size() == 1 &&
            arg.ref.parts[0].subscripts.empty() &&
            (arg.ref.parts[0].name == "finalTime" || arg.ref.parts[0].name == "startTime");
  std::size_t consumed = 0;
  Instance* inst = resolveInstance(e.ref, scope, &consumed);
  if (!inst) return std::nullopt;
  if (!at) {
    throw ModelError(arg.loc, "'" + e.ref.str() +
                                  "(...)' is a variable at a point in time: write " + e.ref.str() +
                                  "(finalTime) or " + e.ref.str() + "(startTime)");
  }
  if (!inst->isBuiltin) {
    throw ModelError(e.loc,
                     "'" + e.ref.str() + "' is a component (" + inst->typeName +
                         "), not a variable; refer to one of its variables: " + inst->childNames());
  }
  Value v = leafValue(*inst, e.loc);
  if (model_.graph.node(v.ex).op != Op::Symbol) return v;  // a constant is the same at every time
  std::size_t var = static_cast<std::size_t>(inst->var);
  if (model_.variables[var].variability == lang::Variability::Parameter) return v;
  bool final = arg.ref.parts[0].name == "finalTime";
  return Value{model_.graph.symbol(final ? atFinalSymbol(var) : atStartSymbol(var)), v.type,
               v.enumName};
}

// A numeric expression of the optimization's class modification or constraint section.
Ex Flattener::optimizationExpr(const Expr& e, Scope scope, const std::string& what) {
  optimizationContext_ = true;
  Value v = withoutEvents([&] { return translate(e, scope); });
  optimizationContext_ = false;
  requireNumeric(v, e.loc, what);
  return v.ex;
}

// A parameter expression (startTime, finalTime and its attributes).
Ex Flattener::optimizationParameter(const Expr& e, const std::string& what) {
  Ex ex = optimizationExpr(e, Scope{&root_, topClass_}, what);
  for (sym::SymbolId s : model_.graph.symbols(ex)) {
    if (!isParameterSymbol(s)) {
      throw ModelError(e.loc, what + " must be a parameter expression, but it depends on " +
                                  model_.symbolName(s));
    }
  }
  return ex;
}

void Flattener::readOptimization() {
  if (topClass_->restriction != lang::Restriction::Optimization) return;
  Optimization& opt = model_.optimization;
  opt.present = true;
  Scope top{&root_, topClass_};
  for (const lang::ElementModifier& arg : topClass_->classModification.args) {
    const std::string key = arg.path.size() == 1 ? arg.path[0] : "";
    const lang::Modification& m = *arg.mod;
    if (key == "objective" || key == "objectiveIntegrand") {
      if (!m.value || !m.args.empty())
        throw ModelError(arg.loc, key + " takes an expression: " + key + " = ...");
      Ex ex = optimizationExpr(*m.value, top, key);
      (key == "objective" ? opt.objective : opt.objectiveIntegrand) = ex;
      (key == "objective" ? opt.objectiveLoc : opt.integrandLoc) = m.value->loc;
    } else if (key == "startTime") {
      if (!m.value || !m.args.empty())
        throw ModelError(
            arg.loc, "startTime takes a value: startTime = 0 (a free start time is not supported)");
      opt.startTime = optimizationParameter(*m.value, "startTime");
      opt.startTimeLoc = m.value->loc;
    } else if (key == "finalTime") {
      opt.finalTimeLoc = arg.loc;
      if (m.value) opt.finalTime = optimizationParameter(*m.value, "finalTime");
      for (const lang::ElementModifier& a : m.args) {
        const std::string attr = a.path.size() == 1 ? a.path[0] : "";
        if (!a.mod->value || !a.mod->args.empty())
          throw ModelError(a.loc, "finalTime(" + attr + " = ...) takes a value");
        if (attr == "free") {
          Value v = translate(*a.mod->value, top);
          if (v.type != BaseType::Boolean)
            throw ModelError(a.mod->value->loc, "finalTime(free = ...) must be true or false");
          opt.finalTimeFree =
              evaluateStructural(v.ex, a.mod->value->loc, "finalTime(free = ...)") != 0.0;
        } else if (attr == "initialGuess") {
          opt.finalTimeGuess =
              optimizationParameter(*a.mod->value, "finalTime(initialGuess = ...)");
        } else if (attr == "min") {
          opt.finalTimeMin = optimizationParameter(*a.mod->value, "finalTime(min = ...)");
        } else if (attr == "max") {
          opt.finalTimeMax = optimizationParameter(*a.mod->value, "finalTime(max = ...)");
        } else if (attr != "start" && attr != "nominal") {
          throw ModelError(a.loc, "finalTime has no attribute '" + attr +
                                      "'; its attributes are free, initialGuess, min, max");
        }
      }
    } else {
      throw ModelError(arg.loc, "'" + key +
                                    "' is not an attribute of an optimization; they are objective, "
                                    "objectiveIntegrand, startTime, finalTime");
    }
  }
  for (const auto& [eq, cls] : constraints_) {
    Scope scope{&root_, cls};
    if (eq->kind != EquationKind::Simple) {
      throw ModelError(eq->loc,
                       "a constraint is 'a = b', 'a <= b' or 'a >= b' (no if, for, when or connect "
                       "in a constraint section)");
    }
    OptimizationConstraint c;
    c.loc = eq->loc;
    c.origin = Library::fullName(cls);
    const Expr* lhs = eq->lhs.get();
    const Expr* rhs = eq->rhs.get();
    if (!rhs) {
      bool inequality =
          lhs->kind == ExprKind::Binary &&
          (lhs->binaryOp == lang::BinaryOp::Le || lhs->binaryOp == lang::BinaryOp::Ge ||
           lhs->binaryOp == lang::BinaryOp::Lt || lhs->binaryOp == lang::BinaryOp::Gt);
      if (!inequality) throw ModelError(eq->loc, "a constraint is 'a = b', 'a <= b' or 'a >= b'");
      c.op = lhs->binaryOp == lang::BinaryOp::Le || lhs->binaryOp == lang::BinaryOp::Lt ? Op::Le
                                                                                        : Op::Ge;
      rhs = lhs->args[1].get();
      lhs = lhs->args[0].get();
    }
    c.lhs = optimizationExpr(*lhs, scope, "a constraint");
    c.rhs = optimizationExpr(*rhs, scope, "a constraint");
    opt.constraints.push_back(c);
  }
  // The optimiser's settings, annotation(__pneumo(...)), are checked where they are used.
  for (const lang::ElementModifier& arg : topClass_->annotation.args) {
    if (arg.path.size() == 1 && arg.path[0] == "__pneumo") opt.settings = arg.mod->args;
  }
}

}  // namespace pneumo::flat::detail
