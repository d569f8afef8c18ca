// The actions of a when-equation: assignments, reinit, assert and terminate, for-loops over
// them (their iterator a constant), and output lists (a, b) = f(x) with one assignment per
// output element.
#include <cctype>
#include <cmath>
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

void Flattener::whenActions(const lang::Equation& eq, Scope scope, std::vector<WhenAction>& out) {
  if (eq.kind == EquationKind::For) {
    for (const Value& v :
         rangeValues(*eq.range, scope, "the range of the for-loop over '" + eq.iterator + "'")) {
      bindings_.push_back({eq.iterator, v});
      for (const EquationPtr& inner : eq.branches[0]) whenActions(*inner, scope, out);
      bindings_.pop_back();
    }
    return;
  }
  if (eq.kind == EquationKind::Simple && eq.lhs && eq.rhs && eq.lhs->kind == ExprKind::Ref &&
      mayBeArray(*eq.lhs, scope)) {
    InstanceArray target = resolveArrayRef(eq.lhs->ref, scope);
    ++noEventDepth_;
    ArrayValue value = translateArray(*eq.rhs, scope);
    --noEventDepth_;
    if (target.dims != value.dims) {
      throw ModelError(eq.loc, "dimension mismatch in the when-equation: '" + eq.lhs->ref.str() +
                                   "' is " + sizeText(target.dims) + " and the value " +
                                   sizeText(value.dims));
    }
    for (std::size_t k = 0; k < target.elems.size(); ++k) {
      Instance* inst = target.elems[k];
      if (!inst->isBuiltin)
        throw ModelError(eq.loc, "inside a when-equation the left side must be variables");
      const Variable& v = model_.variables[inst->var];
      if (v.variability == lang::Variability::Parameter ||
          v.variability == lang::Variability::Constant) {
        throw ModelError(eq.loc,
                         "the parameter '" + v.name + "' cannot be assigned in a when-equation");
      }
      checkAssignable(*inst, value.elems[k], eq.rhs->loc);
      WhenAction a;
      a.kind = WhenAction::Kind::Assign;
      a.var = inst->var;
      a.value = value.elems[k].ex;
      a.loc = eq.loc;
      out.push_back(a);
    }
    return;
  }
  if (eq.kind == EquationKind::Call && eq.lhs->ref.str() == "reinit" && eq.lhs->args.size() == 2 &&
      eq.lhs->args[0]->kind == ExprKind::Ref && mayBeArray(*eq.lhs->args[0], scope)) {
    // reinit(x, {..}) of an array: one reinit() per element.
    const Expr& call = *eq.lhs;
    InstanceArray target = resolveArrayRef(call.args[0]->ref, scope);
    ++noEventDepth_;
    ArrayValue value = translateArray(*call.args[1], scope);
    --noEventDepth_;
    if (target.dims != value.dims) {
      throw ModelError(call.loc, "dimension mismatch in reinit(): '" + call.args[0]->ref.str() +
                                     "' is " + sizeText(target.dims) + " and the value " +
                                     sizeText(value.dims));
    }
    for (std::size_t k = 0; k < target.elems.size(); ++k) {
      Instance* inst = target.elems[k];
      if (!inst->isBuiltin || inst->builtin != BaseType::Real)
        throw ModelError(call.args[0]->loc, "reinit() needs Real states as its first argument");
      requireNumeric(value.elems[k], call.args[1]->loc, "reinit()");
      WhenAction a;
      a.kind = WhenAction::Kind::Reinit;
      a.var = inst->var;
      a.value = value.elems[k].ex;
      a.loc = eq.loc;
      out.push_back(a);
    }
    return;
  }
  if (eq.kind == EquationKind::Simple && eq.lhs && eq.rhs && eq.lhs->kind == ExprKind::Tuple) {
    whenTupleActions(eq, scope, out);
    return;
  }
  out.push_back(whenAction(eq, scope));
}

// (a, b) = f(x) inside a when-equation: one assignment per output element.
void Flattener::whenTupleActions(const lang::Equation& eq, Scope scope,
                                 std::vector<WhenAction>& out) {
  ClassDef* fn = eq.rhs->kind == ExprKind::Call ? calledFunction(eq.rhs->ref, scope) : nullptr;
  if (!fn || fn->restriction != lang::Restriction::Function) {
    throw ModelError(eq.rhs->loc,
                     "an output list (a, b) needs a call of a user function on the right side");
  }
  ++noEventDepth_;
  std::vector<LocalValue> outs = callFunction(*eq.rhs, scope, fn);
  --noEventDepth_;
  if (eq.lhs->args.size() > outs.size()) {
    throw ModelError(eq.lhs->loc, "'" + Library::fullName(fn) + "' has " +
                                      std::to_string(outs.size()) + " outputs, the list names " +
                                      std::to_string(eq.lhs->args.size()));
  }
  auto assign = [&](Instance* inst, const Value& value, const SourceLoc& loc) {
    if (!inst || !inst->isBuiltin)
      throw ModelError(loc, "inside a when-equation the output list must name variables");
    const Variable& v = model_.variables[inst->var];
    if (v.variability == lang::Variability::Parameter ||
        v.variability == lang::Variability::Constant) {
      throw ModelError(loc, "the parameter '" + v.name + "' cannot be assigned in a when-equation");
    }
    checkAssignable(*inst, value, loc);
    WhenAction a;
    a.kind = WhenAction::Kind::Assign;
    a.var = inst->var;
    a.value = value.ex;
    a.loc = eq.loc;
    out.push_back(a);
  };
  for (std::size_t i = 0; i < eq.lhs->args.size(); ++i) {
    const ExprPtr& part = eq.lhs->args[i];
    if (!part) continue;
    if (part->kind != ExprKind::Ref)
      throw ModelError(part->loc, "inside a when-equation the output list must name variables");
    if (outs[i].isArray) {
      InstanceArray target = resolveArrayRef(part->ref, scope);
      if (target.dims != outs[i].array.dims) {
        throw ModelError(part->loc, "dimension mismatch: '" + Library::fullName(fn) +
                                        "' gives output " + std::to_string(i + 1) + " as " +
                                        sizeText(outs[i].array.dims) + ", the left side is " +
                                        sizeText(target.dims));
      }
      for (std::size_t k = 0; k < target.elems.size(); ++k)
        assign(target.elems[k], outs[i].array.elems[k], part->loc);
    } else if (outs[i].fields.count("")) {
      std::size_t consumed = 0;
      assign(resolveInstance(part->ref, scope, &consumed), outs[i].fields.at(""), part->loc);
    } else {
      throw ModelError(part->loc, "record outputs in a when-equation are not supported yet");
    }
  }
}

}  // namespace pneumo::flat::detail
