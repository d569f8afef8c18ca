// Integer and Boolean parameters with fixed = false (Modelica 3.6, 8.6: computed by the
// initialisation). The initialisation solves only Real unknowns by Newton's method; a discrete
// parameter is instead computed from its one explicit initial equation `p = e` whose e holds
// only parameters and constants (the MSL's GlobalSeed.seed, PartialNoise.localSeed): e becomes
// its value, evaluated before the run in dependency order with the other parameters, and the
// initial equation is taken out of the initial system it would otherwise over-determine.
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

// True when side is the plain name of the component `name` (no subscripts, no dots).
bool namesComponent(const Expr& side, const std::string& name) {
  return side.kind == ExprKind::Ref && !side.ref.global && side.ref.parts.size() == 1 &&
         side.ref.parts[0].name == name && side.ref.parts[0].subscripts.empty();
}

}  // namespace

// The fixed attribute of leaf as written, also before translateAttributes reached it.
bool Flattener::declaredNotFixed(Instance& leaf) {
  const Variable& v = model_.variables[leaf.var];
  if (v.fixed) return !*v.fixed;
  auto it = leaf.mod.sub.find("fixed");
  if (it == leaf.mod.sub.end() || !it->second.value) return false;
  Value val = modValue(it->second, "attribute 'fixed' of '" + v.name + "'");
  if (val.type != BaseType::Boolean)
    throw ModelError(it->second.value->loc, "attribute 'fixed' must be true or false");
  return evaluateStructural(val.ex, it->second.value->loc, "the 'fixed' attribute") == 0.0;
}

// Gives the discrete parameter var (fixed = false, no binding) its explicit initial equation's
// right-hand side as value; false when it has none of parameters only (it stays unbound).
bool Flattener::bindFromInitialEquation(std::size_t var) {
  Variable& v = model_.variables[var];
  Instance* leaf = leaves_[var];
  if (v.binding || v.variability != lang::Variability::Parameter || v.type == BaseType::Real ||
      v.type == BaseType::String || !leaf->parent || !declaredNotFixed(*leaf))
    return false;
  Instance& owner = *leaf->parent;
  for (auto it = owner.initialEquations.begin(); it != owner.initialEquations.end(); ++it) {
    const lang::Equation& eq = *it->first;
    if (eq.kind != lang::EquationKind::Simple) continue;
    const Expr* value = nullptr;
    if (namesComponent(*eq.lhs, leaf->name)) value = eq.rhs.get();
    if (!value && namesComponent(*eq.rhs, leaf->name)) value = eq.lhs.get();
    if (!value) continue;
    const Scope scope{&owner, it->second};
    // Taken out first: the value's translation may ask for this parameter again (a cycle is
    // then the error of evaluateStructural).
    const auto taken = *it;
    const auto at = it - owner.initialEquations.begin();
    owner.initialEquations.erase(it);
    // Translated in the model, not in the function being run that asked for the value.
    struct FrameRestore {
      FunctionFrame*& frame;
      FunctionFrame* saved;
      ~FrameRestore() { frame = saved; }
    } restoreFrame{frame_, frame_};
    frame_ = nullptr;
    Value val = translate(*value, scope);
    if (isTimeVarying(val.ex)) {
      owner.initialEquations.insert(owner.initialEquations.begin() + at, taken);
      return false;
    }
    checkAssignable(*leaf, val, value->loc);
    v.binding = val.ex;
    v.bindingLoc = value->loc;
    // A bound parameter from now on: the initialisation has nothing left to solve for it.
    v.fixed.reset();
    return true;
  }
  return false;
}

// Every discrete parameter with fixed = false that has such an equation, before the
// equations are collected.
void Flattener::bindDiscreteInitialParameters() {
  for (std::size_t var = 0; var < leaves_.size(); ++var) {
    if (leaves_[var]) bindFromInitialEquation(var);
  }
}

}  // namespace pneumo::flat::detail
