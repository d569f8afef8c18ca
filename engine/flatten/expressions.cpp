// Expressions: translation of the AST into the symbolic graph (operators, names,
// class constants) and evaluation of structural parameters.
#include <functional>
#include <map>
#include <utility>

#include "engine/flatten/arrays.h"
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

struct RelationParts {
  Op op;
  Ex a, b;
};

// A relation with floor(u), integer(u) or ceil(u) as an operand, as the equivalent relation on u
// itself (floor(u) > c is u >= floor(c) + 1, ceil(u) <= c is u <= floor(c), ...). The step
// function's a - b jumps over zero at a step without crossing it, so IDA's root finding would
// never see the event (when integer((time - t0)/T) > pre(count) would never fire); u - c
// crosses zero at the step, and is linear in time when u is (an exactly scheduled event).
RelationParts withoutStepOperand(sym::Graph& g, RelationParts r, bool aInteger, bool bInteger) {
  auto isStep = [&](Ex e) {
    Op op = g.node(e).op;
    return op == Op::Floor || op == Op::Ceil;
  };
  if (!isStep(r.a) && isStep(r.b)) {
    static const std::map<Op, Op> mirrored = {
        {Op::Lt, Op::Gt}, {Op::Le, Op::Ge}, {Op::Gt, Op::Lt}, {Op::Ge, Op::Le}};
    r = {mirrored.at(r.op), r.b, r.a};
    std::swap(aInteger, bInteger);
  }
  if (!isStep(r.a)) return r;
  bool floorStep = g.node(r.a).op == Op::Floor;
  Ex u = g.node(r.a).a, c = r.b;
  Ex down = bInteger ? c : g.make(Op::Floor, c);
  Ex up = bInteger ? c : g.make(Op::Ceil, c);
  switch (r.op) {
    case Op::Gt:
      return floorStep ? RelationParts{Op::Ge, u, g.add(down, g.one())}
                       : RelationParts{Op::Gt, u, down};
    case Op::Ge:
      return floorStep ? RelationParts{Op::Ge, u, up}
                       : RelationParts{Op::Gt, u, g.sub(up, g.one())};
    case Op::Lt:
      return floorStep ? RelationParts{Op::Lt, u, up}
                       : RelationParts{Op::Le, u, g.sub(up, g.one())};
    default:  // Op::Le
      return floorStep ? RelationParts{Op::Lt, u, g.add(down, g.one())}
                       : RelationParts{Op::Le, u, down};
  }
}

}  // namespace

// True for the value of a parameter (not time, der(), pre(), relations or samples).
bool Flattener::isParameterSymbol(sym::SymbolId s) const {
  return isVarSymbol(s) && !isDerSymbol(s) &&
         model_.variables[varOfSymbol(s)].variability == lang::Variability::Parameter;
}

// True when e changes during simulation (it involves more than parameters and constants).
bool Flattener::isTimeVarying(Ex e) const {
  for (sym::SymbolId s : model_.graph.symbols(e)) {
    if (!isParameterSymbol(s)) return true;
  }
  return false;
}

// True when e involves parameters, all of them Boolean ones (option switches such as
// useStreamTemperature), and nothing else that varies.
bool Flattener::isBooleanParameterCondition(Ex e) const {
  bool any = false;
  for (sym::SymbolId s : model_.graph.symbols(e)) {
    if (!isParameterSymbol(s) || model_.variables[varOfSymbol(s)].type != BaseType::Boolean)
      return false;
    any = true;
  }
  return any;
}

// Value of a parameter expression at flattening time (marks the parameters structural).
double Flattener::evaluateStructural(Ex e, const SourceLoc& loc, const std::string& what) {
  std::function<double(sym::SymbolId)> value = [&](sym::SymbolId s) -> double {
    if (!isVarSymbol(s) || isDerSymbol(s)) {
      throw ModelError(
          loc, what +
                   " must be known before simulation (a parameter expression), but it depends on " +
                   model_.symbolName(s));
    }
    std::size_t var = varOfSymbol(s);
    Variable& v = model_.variables[var];
    if (v.variability != lang::Variability::Parameter &&
        v.variability != lang::Variability::Constant) {
      throw ModelError(
          loc, what + " must be a parameter expression, but it depends on the variable '" + v.name +
                   "'");
    }
    if (!v.binding && leaves_[var]->mod.value) v.binding = bindingValue(*leaves_[var]).ex;
    if (!v.binding) bindFromInitialEquation(var);
    if (!v.binding)
      throw ModelError(loc, what + " depends on parameter '" + v.name + "', which has no value");
    v.structural = true;
    if (evalGuard_.count(var))
      throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
    evalGuard_.insert(var);
    double r = model_.graph.evaluate(*v.binding, value);
    evalGuard_.erase(var);
    return r;
  };
  return model_.graph.evaluate(e, value);
}

Value Flattener::translate(const Expr& e, Scope scope) {
  sym::Graph& g = model_.graph;
  // A string comparison (C1 == "D") is decided on the strings when the model is translated.
  if (e.kind == ExprKind::Binary &&
      (e.binaryOp == lang::BinaryOp::Eq || e.binaryOp == lang::BinaryOp::Ne) &&
      (isStringExpression(*e.args[0], scope) || isStringExpression(*e.args[1], scope)))
    return {g.constant(structuralCondition(e, scope) ? 1.0 : 0.0), BaseType::Boolean, ""};
  // Operators and calls over arrays (x*y, sum(x), x[2:3]*k) go through the array rules.
  if ((e.kind == ExprKind::Call || e.kind == ExprKind::Binary || e.kind == ExprKind::Unary ||
       e.kind == ExprKind::If) &&
      mayBeArray(e, scope))
    return translateScalar(e, scope, "this expression");
  switch (e.kind) {
    case ExprKind::Number:
      return {g.constant(e.number), e.isInteger ? BaseType::Integer : BaseType::Real, ""};
    case ExprKind::Bool:
      return {g.constant(e.boolean ? 1.0 : 0.0), BaseType::Boolean, ""};
    case ExprKind::String:
      throw ModelError(e.loc, "a string cannot be used in an equation or as a number here");
    case ExprKind::Ref:
      return translateRef(e.ref, scope);
    case ExprKind::Call:
      return translateCall(e, scope);
    case ExprKind::Unary: {
      Value a = translate(*e.args[0], scope);
      if (e.unaryOp == lang::UnaryOp::Not) {
        requireType(a, BaseType::Boolean, e.args[0]->loc, "'not'");
        return {g.make(Op::Not, a.ex), BaseType::Boolean, ""};
      }
      requireNumeric(a, e.args[0]->loc, "unary minus");
      if (e.unaryOp == lang::UnaryOp::Plus) return a;
      return {g.neg(a.ex), a.type, ""};
    }
    case ExprKind::Binary:
      return translateBinary(e, scope);
    case ExprKind::If: {
      // The run-time subscript assertions of a branch hold only where the branch is taken.
      auto guardFrom = [&](std::size_t first, std::size_t end, Ex taken) {
        for (std::size_t k : subscriptAssertions_) {
          if (k < first || k >= end) continue;
          Assertion& a = model_.assertions[k];
          a.condition = g.make(Op::Or, g.make(Op::Not, taken), a.condition);
        }
      };
      const std::size_t before = model_.assertions.size();
      Value result = translate(*e.values.back(), scope);
      for (std::size_t i = e.conditions.size(); i-- > 0;) {
        Value c = translate(*e.conditions[i], scope);
        requireType(c, BaseType::Boolean, e.conditions[i]->loc, "an if-condition");
        const std::size_t branchStart = model_.assertions.size();
        Value v = translate(*e.values[i], scope);
        guardFrom(branchStart, model_.assertions.size(), c.ex);
        guardFrom(before, branchStart, g.make(Op::Not, c.ex));
        if (isNumeric(v.type) != isNumeric(result.type) ||
            (!isNumeric(v.type) && v.type != result.type)) {
          throw ModelError(e.values[i]->loc,
                           std::string("type mismatch: the branches of the if-expression are ") +
                               typeWord(v.type) + " and " + typeWord(result.type));
        }
        BaseType t =
            (v.type == BaseType::Real || result.type == BaseType::Real) ? BaseType::Real : v.type;
        // A condition on Boolean parameters alone picks its branch now, as an if-equation's
        // does (the parameters become structural): the other branch's variables, such as the
        // inStream() mix behind an option switched off, then add no incidence and no
        // algebraic loop. Conditions on other parameters stay in the expression (--set-able).
        if (isBooleanParameterCondition(c.ex)) {
          if (evaluateStructural(c.ex, e.conditions[i]->loc, "the if-expression condition") != 0.0)
            result = {v.ex, t, v.enumName};
          else
            result.type = t;
          continue;
        }
        result = {g.ifElse(c.ex, v.ex, result.ex), t, v.enumName};
      }
      return result;
    }
    case ExprKind::Array:
    case ExprKind::Range:
    case ExprKind::Matrix:
    case ExprKind::Colon:
      return translateScalar(e, scope, "this expression");
    case ExprKind::End:
      if (!endSizes_.empty())
        return {g.constant(static_cast<double>(endSizes_.back())), BaseType::Integer, ""};
      throw ModelError(e.loc, "'end' is only meaningful inside array subscripts");
    case ExprKind::Tuple:
      throw ModelError(e.loc,
                       "an output list '(a, b)' may only stand on the left of '=' or ':=' with a "
                       "function call on the right");
  }
  throw ModelError(e.loc, "unsupported expression");
}

void Flattener::requireNumeric(const Value& v, const SourceLoc& loc, const std::string& what) {
  if (!isNumeric(v.type)) {
    throw ModelError(loc, std::string("type mismatch: ") + what +
                              " needs a Real or Integer operand, found " + typeWord(v.type));
  }
}

void Flattener::requireType(const Value& v, BaseType t, const SourceLoc& loc,
                            const std::string& what) {
  if (v.type != t) {
    throw ModelError(loc, std::string("type mismatch: ") + what + " needs a " + typeWord(t) +
                              ", found " + typeWord(v.type));
  }
}

Value Flattener::translateBinary(const Expr& e, Scope scope) {
  sym::Graph& g = model_.graph;
  Value a = translate(*e.args[0], scope);
  Value b = translate(*e.args[1], scope);
  using lang::BinaryOp;
  auto arith = [&](Op op) -> Value {
    requireNumeric(a, e.args[0]->loc, "arithmetic");
    requireNumeric(b, e.args[1]->loc, "arithmetic");
    BaseType t = (a.type == BaseType::Integer && b.type == BaseType::Integer && op != Op::Div &&
                  op != Op::Pow)
                     ? BaseType::Integer
                     : BaseType::Real;
    return {g.make(op, a.ex, b.ex), t, ""};
  };
  auto relation = [&](Op op) -> Value {
    bool comparable = (isNumeric(a.type) && isNumeric(b.type)) ||
                      (a.type == b.type && a.type != BaseType::String && a.enumName == b.enumName);
    if (!comparable) {
      throw ModelError(e.loc, std::string("type mismatch: cannot compare ") + typeWord(a.type) +
                                  " with " + typeWord(b.type));
    }
    Ex rel = g.make(op, a.ex, b.ex);
    // Outside noEvent() a time-varying relation changes only at events.
    bool crossing = op == Op::Lt || op == Op::Le || op == Op::Gt || op == Op::Ge;
    if (noEventDepth_ == 0 && crossing && isNumeric(a.type) && isTimeVarying(rel)) {
      auto [it, inserted] = relationIndex_.emplace(rel, model_.relations.size());
      if (inserted) {
        RelationParts r = withoutStepOperand(g, {op, a.ex, b.ex}, a.type == BaseType::Integer,
                                             b.type == BaseType::Integer);
        model_.relations.push_back({r.op, r.a, r.b, e.loc});
      }
      return {g.symbol(relationSymbol(it->second)), BaseType::Boolean, ""};
    }
    return {rel, BaseType::Boolean, ""};
  };
  switch (e.binaryOp) {
    case BinaryOp::Add:
      return arith(Op::Add);
    case BinaryOp::Sub:
      return arith(Op::Sub);
    case BinaryOp::Mul:
      return arith(Op::Mul);
    case BinaryOp::Div:
      return arith(Op::Div);
    case BinaryOp::Pow:
      return arith(Op::Pow);
    case BinaryOp::Lt:
      return relation(Op::Lt);
    case BinaryOp::Le:
      return relation(Op::Le);
    case BinaryOp::Gt:
      return relation(Op::Gt);
    case BinaryOp::Ge:
      return relation(Op::Ge);
    case BinaryOp::Eq:
      return relation(Op::Eq);
    case BinaryOp::Ne:
      return relation(Op::Ne);
    case BinaryOp::ElemAdd:
      return arith(Op::Add);
    case BinaryOp::ElemSub:
      return arith(Op::Sub);
    case BinaryOp::ElemMul:
      return arith(Op::Mul);
    case BinaryOp::ElemDiv:
      return arith(Op::Div);
    case BinaryOp::ElemPow:
      return arith(Op::Pow);
    case BinaryOp::And:
    case BinaryOp::Or:
      requireType(a, BaseType::Boolean, e.args[0]->loc,
                  e.binaryOp == BinaryOp::And ? "'and'" : "'or'");
      requireType(b, BaseType::Boolean, e.args[1]->loc,
                  e.binaryOp == BinaryOp::And ? "'and'" : "'or'");
      return {g.make(e.binaryOp == BinaryOp::And ? Op::And : Op::Or, a.ex, b.ex), BaseType::Boolean,
              ""};
  }
  throw ModelError(e.loc, "unsupported operator");
}

// Variable value of a leaf, folding constants into their values.
Value Flattener::leafValue(Instance& leaf, const SourceLoc& loc) {
  const Variable& v = model_.variables[leaf.var];
  if (v.type == BaseType::String)
    throw ModelError(loc, "String '" + v.name + "' cannot be used in an expression");
  if (v.variability == lang::Variability::Constant) {
    if (!leaf.mod.value) throw ModelError(loc, "constant '" + v.name + "' has no value");
    return bindingValue(leaf);
  }
  return {model_.graph.symbol(valueSymbol(leaf.var)), v.type, v.enumName};
}

// Resolve an instance path; returns null when the first part is not a component.
Instance* Flattener::resolveInstance(const ComponentRef& ref, Scope scope, std::size_t* consumed) {
  *consumed = 0;
  if (!scope.inst || ref.global) return nullptr;
  Instance* cur = scope.inst->find(ref.parts[0].name);
  if (!cur) return nullptr;
  auto element = [&]() -> Instance* {
    // Through arrays: one element, chosen by constant subscripts.
    InstanceArray ia = resolveArrayRef(ref, scope);
    if (!ia.dims.empty() || ia.elems.size() != 1) {
      throw ModelError(ref.loc, "'" + ref.str() + "' is an array of " + sizeText(ia.dims) +
                                    " where one scalar is expected; choose an element, e.g. " +
                                    ref.parts.back().name + "[1]");
    }
    *consumed = ref.parts.size();
    return ia.elems[0];
  };
  for (std::size_t i = 0; i < ref.parts.size(); ++i) {
    if (!ref.parts[i].subscripts.empty() || cur->isArray) return element();
    if (i > 0) {
      Instance* next = cur->find(ref.parts[i].name);
      if (!next) {
        if (cur->isBuiltin) {
          throw ModelError(ref.loc, "'" + cur->path + "' is a " + typeWord(cur->builtin) +
                                        " variable and has no element '" + ref.parts[i].name + "'");
        }
        std::string removed = removedNote(cur, ref.parts[i].name);
        throw ModelError(ref.loc, "'" + cur->path + "' has no element '" + ref.parts[i].name +
                                      "'; its elements are: " + cur->childNames() +
                                      (removed.empty() ? "" : "; " + removed));
      }
      cur = next;
      if (cur->isArray) return element();
    }
    *consumed = i + 1;
  }
  return cur;
}

Value Flattener::translateRef(const ComponentRef& ref, Scope scope) {
  try {
    return translateFixedRef(ref, scope);
  } catch (const RuntimeSubscript& rs) {
    return selectElement(rs, ref, scope,
                         [&](const ComponentRef& r) { return translateRef(r, scope); });
  }
}

Value Flattener::translateFixedRef(const ComponentRef& ref, Scope scope) {
  if (const Value* bound = boundName(ref)) return *bound;
  if (ref.parts.size() == 1 && ref.parts[0].name == "time" && !ref.global) {
    return {model_.graph.symbol(kTimeSymbol), BaseType::Real, ""};
  }
  if (optimizationContext_ && ref.parts.size() == 1 && !ref.global &&
      ref.parts[0].subscripts.empty() &&
      (ref.parts[0].name == "startTime" || ref.parts[0].name == "finalTime") &&
      !root_.find(ref.parts[0].name)) {
    return {
        model_.graph.symbol(ref.parts[0].name == "startTime" ? kStartTimeSymbol : kFinalTimeSymbol),
        BaseType::Real, ""};
  }
  if (frame_) {
    if (std::optional<Value> local = frameValue(ref, scope)) return *local;
  }
  std::size_t consumed = 0;
  if (Instance* inst = resolveInstance(ref, scope, &consumed)) {
    if (!inst->isBuiltin) {
      throw ModelError(
          ref.loc, "'" + ref.str() + "' is a component (" + inst->typeName +
                       "), not a variable; refer to one of its variables: " + inst->childNames());
    }
    return leafValue(*inst, ref.loc);
  }
  if (std::string note = removedNote(scope.inst, ref.parts[0].name); !note.empty() && !ref.global)
    throw ModelError(ref.loc, "unknown variable '" + ref.str() + "': " + note);
  // Package constants and enumeration literals, found through class lookup.
  if (std::optional<Value> v = classConstant(ref, scope)) return *v;
  std::string where = scope.inst ? (scope.inst->path.empty() ? model_.name : scope.inst->path)
                                 : (scope.lexical ? Library::fullName(scope.lexical) : "");
  throw ModelError(ref.loc,
                   "unknown variable '" + ref.str() + "' in '" + where + "'" +
                       (scope.inst ? "; visible components are: " + scope.inst->childNames() : ""));
}

std::optional<Value> Flattener::classConstant(const ComponentRef& ref, Scope scope) {
  std::vector<std::string> parts;
  for (const auto& p : ref.parts) parts.push_back(p.name);
  // A constant of an enclosing class written by its simple name.
  if (parts.size() == 1) {
    // A constant named by an import clause: import A.B.pi, import p = A.B.pi or import A.B.*.
    auto imported = [&](ClassDef* c) -> std::optional<Value> {
      for (const lang::ImportClause& imp : c->imports) {
        bool unqualified = imp.kind == lang::ImportKind::Unqualified;
        if (!unqualified && (imp.alias != parts[0] || imp.path.size() < 2)) continue;
        std::vector<std::string> package = imp.path;
        if (!unqualified) package.pop_back();
        ClassDef* holder = lib_.lookupGlobal(package);
        if (!holder) continue;
        if (std::optional<Value> v =
                constantOf(holder, unqualified ? parts[0] : imp.path.back(), ref.loc))
          return v;
      }
      return std::nullopt;
    };
    // The enclosing classes, an inherited class's seen through the class inheriting it.
    for (ClassDef* c : scopeChain(scope.lexical)) {
      if (std::optional<Value> v = constantOf(c, parts[0], ref.loc)) return v;
      if (std::optional<Value> v = imported(c)) return v;
    }
    return std::nullopt;
  }
  for (std::size_t n = parts.size() - 1; n >= 1; --n) {
    std::vector<std::string> prefix(parts.begin(), parts.begin() + static_cast<long>(n));
    // A package redeclared in the instance (Medium.R) counts (redeclare.cpp).
    ClassDef* cls = lookupClass(prefix, scope, ref.global);
    if (!cls) continue;
    if (n != parts.size() - 1) {
      throw ModelError(ref.loc, "'" + ref.str() + "': '" + parts[n] + "' is not a class in '" +
                                    Library::fullName(cls) + "'");
    }
    while (cls->isShort) {
      bool builtin = false;
      BaseType t;
      Scope ignored;
      ClassDef* next = shortBaseOf(cls, &builtin, &t, &ignored);
      if (builtin) break;
      cls = next;
    }
    if (cls->isEnumeration) {
      for (std::size_t i = 0; i < cls->literals.size(); ++i) {
        if (cls->literals[i].name == parts.back()) {
          return Value{model_.graph.constant(static_cast<double>(i + 1)), BaseType::Enumeration,
                       Library::fullName(cls)};
        }
      }
      std::string names;
      for (const auto& l : cls->literals) names += (names.empty() ? "" : ", ") + l.name;
      throw ModelError(ref.loc, "enumeration '" + Library::fullName(cls) + "' has no literal '" +
                                    parts.back() + "'; its literals are: " + names);
    }
    if (std::optional<Value> v = constantOf(cls, parts.back(), ref.loc)) return v;
    throw ModelError(
        ref.loc, "class '" + Library::fullName(cls) + "' has no constant '" + parts.back() + "'");
  }
  return std::nullopt;
}

// The value of `constant T name = value` declared in cls (or inherited, then with the
// modifiers of the extends clauses; partOf is the class that inherits cls).
std::optional<Value> Flattener::constantOf(ClassDef* cls, const std::string& name,
                                           const SourceLoc& loc, ClassDef* partOf) {
  // Names in an inherited declaration are seen through the class that inherits it.
  ClassDef* where = partOf ? partOfView(partOf, cls) : cls;
  const std::string owner = Library::fullName(partOf ? partOf : cls);
  for (const lang::ComponentClause& clause : cls->components) {
    for (const lang::ComponentDecl& decl : clause.decls) {
      if (decl.name != name) continue;
      if (clause.variability != lang::Variability::Constant) {
        throw ModelError(loc, "'" + name + "' in '" + Library::fullName(cls) +
                                  "' is not a constant; only constants can be used from a class");
      }
      if (!decl.mod.value) throw ModelError(decl.loc, "constant '" + name + "' has no value");
      std::string key = owner + "." + name;
      auto it = constantCache_.find(key);
      if (it != constantCache_.end()) return it->second;
      if (!constantGuard_.insert(key).second)
        throw ModelError(decl.loc, "constant '" + key + "' depends on itself");
      Value v = translate(*decl.mod.value, Scope{nullptr, where});
      constantGuard_.erase(key);
      if (!model_.graph.symbols(v.ex).empty())
        throw ModelError(decl.loc, "constant '" + key + "' must have a constant value");
      constantCache_[key] = v;
      return v;
    }
  }
  for (const lang::ExtendsClause& ext : cls->extends) {
    // extends Base(R = 287): the value an inherited constant takes here.
    for (const lang::ElementModifier& m : ext.mod.args) {
      if (m.path.size() != 1 || m.path[0] != name || !m.mod || !m.mod->value) continue;
      std::string key = owner + "." + name;
      auto it = constantCache_.find(key);
      if (it != constantCache_.end()) return it->second;
      if (!constantGuard_.insert(key).second)
        throw ModelError(m.loc, "constant '" + key + "' depends on itself");
      Value v = translate(*m.mod->value, Scope{nullptr, where});
      constantGuard_.erase(key);
      if (!model_.graph.symbols(v.ex).empty())
        throw ModelError(m.loc, "constant '" + key + "' must have a constant value");
      constantCache_[key] = v;
      return v;
    }
    bool builtin = false;
    BaseType t;
    ClassDef* base = resolveClass(ext.base, cls->parent ? cls->parent : cls, &builtin, &t);
    if (!builtin) {
      if (std::optional<Value> v = constantOf(base, name, loc, partOf ? partOf : cls)) return v;
    }
  }
  return std::nullopt;
}

}  // namespace pneumo::flat::detail
