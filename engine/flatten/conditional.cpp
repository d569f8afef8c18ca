// Conditional components (Modelica 3.6, 4.4.5): 'Type c(...) if condition;'. The condition is a
// parameter expression decided when the model is translated, once the whole instance tree
// stands (so it may use parameters declared after the component, or modified from above). A
// false condition removes the component, and every connect() to it or to its sub-connectors;
// a true one makes it an ordinary component, in its place among its siblings. The parameters
// that decide a condition are structural: --set refuses them (sim/parameters.cpp).
#include <algorithm>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

// Whether an expression can be Boolean (a literal, not, and/or, a relation, a Boolean
// parameter, an if-expression or a call); a number or arithmetic is not.
bool mayBeBoolean(const Expr& e, Scope scope) {
  switch (e.kind) {
    case ExprKind::Bool:
      return true;
    case ExprKind::Number:
    case ExprKind::String:
      return false;
    case ExprKind::Unary:
      return e.unaryOp == lang::UnaryOp::Not;
    case ExprKind::Binary: {
      using lang::BinaryOp;
      switch (e.binaryOp) {
        case BinaryOp::Add:
        case BinaryOp::ElemAdd:
        case BinaryOp::Sub:
        case BinaryOp::ElemSub:
        case BinaryOp::Mul:
        case BinaryOp::ElemMul:
        case BinaryOp::Div:
        case BinaryOp::ElemDiv:
        case BinaryOp::Pow:
        case BinaryOp::ElemPow:
          return false;
        default:
          return true;
      }
    }
    case ExprKind::Ref: {
      if (!scope.inst || e.ref.global) return true;
      const Instance* cur = scope.inst;
      for (const auto& part : e.ref.parts) {
        cur = cur->find(part.name);
        if (!cur) return true;  // a class constant, or unknown: instantiationValue says which
      }
      return !cur->isBuiltin || cur->builtin == BaseType::Boolean;
    }
    default:
      return true;
  }
}

}  // namespace

// Holds back a conditional component until its condition can be decided; false when the
// declaration is being admitted now (its condition was true).
bool Flattener::deferConditional(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                                 const lang::ComponentDecl& decl, const Mod& mod) {
  if (admittingConditional_ == &decl) {
    admittingConditional_ = nullptr;
    return false;
  }
  if (inst.undecided.count(decl.name)) {
    throw ModelError(decl.loc, "'" + decl.name + "' is declared twice in '" +
                                   (inst.path.empty() ? model_.name : inst.path) + "'");
  }
  PendingConditional p;
  p.inst = &inst;
  p.cls = cls;
  p.clause = &clause;
  p.decl = &decl;
  // Only the modification of this element travels with it.
  if (auto it = mod.sub.find(decl.name); it != mod.sub.end()) {
    p.mod.sub[decl.name] = it->second;
    p.mod.subLoc[decl.name] = mod.subLoc.at(decl.name);
  }
  p.position = inst.children.size();
  inst.undecided.insert(decl.name);
  conditionals_.push_back(std::move(p));
  return true;
}

// Conditional components decided, outer elements resolved, and default inner elements added,
// until nothing waits: an admitted component or a default inner may hold more of either.
void Flattener::completeInstanceTree() {
  std::size_t next = 0;
  do {
    while (next < conditionals_.size()) {
      // A condition may read an outer parameter (world.enableAnimation).
      resolveOuters(false);
      decideConditional(next++);
    }
  } while (resolveOuters(true) || next < conditionals_.size());
}

void Flattener::decideConditional(std::size_t k) {
  // Copied: admitting the component may add more pending ones (and move the vector).
  PendingConditional p = conditionals_[k];
  Instance& inst = *p.inst;
  const lang::ComponentDecl& decl = *p.decl;
  const std::string path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
  const std::string what = "the condition of the conditional component '" + path + "'";
  Scope scope{&inst, p.cls};
  if (!mayBeBoolean(*decl.condition, scope)) {
    throw ModelError(decl.condition->loc,
                     what + " must be a Boolean parameter expression, e.g. 'if useHeatPort'");
  }
  std::size_t firstParam = dimensionParams_.size();
  bool keep = instantiationCondition(*decl.condition, scope, what);
  // The parameters read by the condition (and by their bindings) become structural.
  for (std::size_t i = firstParam; i < dimensionParams_.size(); ++i)
    conditionParams_.push_back({dimensionParams_[i], path});
  inst.undecided.erase(decl.name);
  if (!keep) {
    inst.removed[decl.name] = decl.condition->loc;
    return;
  }
  admittingConditional_ = &decl;
  addComponent(inst, p.cls, *p.clause, decl, p.mod);
  admittingConditional_ = nullptr;
  // In its declared place: after the siblings declared before it, and the conditional
  // components before it that were kept.
  std::size_t& before = admittedConditionals_[&inst];
  std::size_t at = std::min(p.position + before, inst.children.size() - 1);
  ++before;
  std::rotate(inst.children.begin() + static_cast<std::ptrdiff_t>(at), inst.children.end() - 1,
              inst.children.end());
}

// Once variables exist: the parameters that decide a condition say so when --set is tried.
void Flattener::markConditionParameters() {
  for (const auto& [param, component] : conditionParams_) {
    if (param->var < 0) continue;
    Variable& v = model_.variables[param->var];
    v.structural = true;
    if (v.structuralUse.empty())
      v.structuralUse = "decides whether the conditional component '" + component + "' exists";
  }
}

// Whether a connect() argument names a removed conditional component or something inside one
// (the connect() then vanishes, Modelica 3.6 4.4.5).
bool Flattener::refersToRemoved(const ComponentRef& ref, Scope scope) const {
  if (!scope.inst || ref.global) return false;
  const Instance* cur = scope.inst;
  if (const Instance* outer = cur->find(ref.parts[0].name);
      outer && outer->isConnector && cur->outers.count(ref.parts[0].name)) {
    throw ModelError(ref.loc, "connect() of the outer connector '" + ref.parts[0].name +
                                  "' is not supported yet; connect the inner one in the model "
                                  "that declares it");
  }
  for (const auto& part : ref.parts) {
    if (cur->removed.count(part.name)) return true;
    const Instance* next = cur->find(part.name);
    if (!next) return false;  // connectorOf reports it
    // The elements of an array of components share their declarations: the first speaks for
    // all.
    while (next->isArray && !next->children.empty()) next = next->children.front().get();
    cur = next;
  }
  return false;
}

// Why a name is unknown when it is a removed conditional component ("" otherwise).
std::string Flattener::removedNote(const Instance* holder, const std::string& name) const {
  if (!holder) return "";
  auto it = holder->removed.find(name);
  if (it == holder->removed.end()) return "";
  const std::string path = holder->path.empty() ? name : holder->path + "." + name;
  return "'" + path +
         "' is a conditional component whose condition is false, so it does not exist (only "
         "connect() may refer to a removed component)";
}

}  // namespace pneumo::flat::detail
