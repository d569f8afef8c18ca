// Arrays, scalarised at flattening: array dimensions known at instantiation, arrays of
// components (one instance per element), subscripts with slices and 'end', array expressions
// (constructors, ranges, operators with their matrix meaning), array equations and
// for-equations. The array built-in functions live in array_builtins.cpp.
#include "engine/flatten/arrays.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

std::string sizeText(const std::vector<int>& dims) {
  if (dims.empty()) return "a scalar";
  std::string s = "size {";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(dims[i]);
  }
  s += "}";
  return s;
}

std::string indexText(const std::vector<int>& idx) {
  std::string s = "[";
  for (std::size_t i = 0; i < idx.size(); ++i) {
    if (i) s += ",";
    s += std::to_string(idx[i]);
  }
  s += "]";
  return s;
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::size_t elementCount(const std::vector<int>& dims) {
  std::size_t n = 1;
  for (int d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

void checkArraySize(const std::vector<int>& dims, const lang::SourceLoc& loc) {
  double n = 1;
  for (int d : dims) n *= d;
  if (n > kMaxArrayElements) {
    throw lang::ModelError(loc, "the array of " + sizeText(dims) + " has more than " +
                                    std::to_string(kMaxArrayElements) +
                                    " elements, more than pneumo scalarises");
  }
}

std::vector<std::vector<int>> allIndices(const std::vector<int>& dims) {
  std::vector<std::vector<int>> out;
  std::size_t n = elementCount(dims);
  out.reserve(n);
  std::vector<int> idx(dims.size(), 1);
  for (std::size_t k = 0; k < n; ++k) {
    out.push_back(idx);
    for (std::size_t d = dims.size(); d-- > 0;) {
      if (++idx[d] <= dims[d]) break;
      idx[d] = 1;
    }
  }
  return out;
}

namespace {

void clearEach(Mod& m) {
  m.each = false;
  for (auto& [name, s] : m.sub) clearEach(s);
}

// The modification of element idx of an array component: a value not written with 'each'
// gives its element idx (checked against the array's size when it is translated).
Mod pickMod(const Mod& m, const std::vector<int>& idx, const std::vector<int>& dims) {
  Mod r = m;
  if (m.each) {
    clearEach(r);
    return r;
  }
  if (r.value) {
    r.pick.insert(r.pick.end(), idx.begin(), idx.end());
    r.pickDims.insert(r.pickDims.end(), dims.begin(), dims.end());
  }
  for (auto& [name, s] : r.sub) s = pickMod(s, idx, dims);
  return r;
}

}  // namespace

std::string Flattener::arrayWhere(Scope scope) const {
  if (!scope.inst) return scope.lexical ? Library::fullName(scope.lexical) : model_.name;
  return scope.inst->path.empty() ? model_.name : scope.inst->path;
}

// A value known while the instance tree is built (array dimensions): literals, parameters
// and constants with their bindings, class constants, arithmetic, size().
double Flattener::instantiationValue(const Expr& e, Scope scope, const std::string& what,
                                     int depth) {
  if (depth > 100) throw ModelError(e.loc, what + " depends on itself");
  auto find = [&](const ComponentRef& ref) -> Instance* {
    if (!scope.inst || ref.global) return nullptr;
    Instance* cur = scope.inst->find(ref.parts[0].name);
    for (std::size_t i = 0; cur && i < ref.parts.size(); ++i) {
      if (i > 0) cur = cur->find(ref.parts[i].name);
      if (!cur) {
        throw ModelError(ref.loc, "'" + ref.str() + "' is not known in '" + arrayWhere(scope) +
                                      "' when " + what + " is needed");
      }
      const auto& subs = ref.parts[i].subscripts;
      if (cur->isArray) {
        if (subs.size() != cur->dims.size()) {
          if (i + 1 == ref.parts.size() && subs.empty()) return cur;
          throw ModelError(ref.loc, "'" + ref.str() + "' needs one subscript per dimension (" +
                                        sizeText(cur->dims) + ") in " + what);
        }
        std::size_t flat = 0;
        for (std::size_t d = 0; d < subs.size(); ++d) {
          double k = instantiationValue(*subs[d], scope, what, depth + 1);
          if (k != std::floor(k) || k < 1 || k > cur->dims[d]) {
            throw ModelError(subs[d]->loc, "index " + formatNumber(k) + " is out of range for '" +
                                               cur->path + "' of " + sizeText(cur->dims));
          }
          flat = flat * static_cast<std::size_t>(cur->dims[d]) + static_cast<std::size_t>(k) - 1;
        }
        cur = cur->children[flat].get();
      } else if (!subs.empty()) {
        throw ModelError(ref.loc, "'" + cur->path + "' is not an array and takes no subscripts");
      }
    }
    return cur;
  };
  switch (e.kind) {
    case ExprKind::Number:
      return e.number;
    case ExprKind::Bool:
      return e.boolean ? 1.0 : 0.0;
    case ExprKind::Ref: {
      if (const Value* b = boundName(e.ref)) {
        double v = 0;
        if (model_.graph.isConst(b->ex, &v)) return v;
      }
      if (Instance* inst = find(e.ref)) {
        if (inst->isArray || !inst->isBuiltin) {
          throw ModelError(e.loc, what + " must be a scalar parameter expression; '" + e.ref.str() +
                                      "' is " + (inst->isArray ? "an array" : "a component"));
        }
        if (inst->variability != lang::Variability::Parameter &&
            inst->variability != lang::Variability::Constant) {
          throw ModelError(e.loc, what + " must be a parameter expression, but '" + inst->path +
                                      "' is a variable");
        }
        if (!inst->mod.value) {
          throw ModelError(e.loc,
                           what + " depends on parameter '" + inst->path + "', which has no value");
        }
        if (!inst->mod.pick.empty()) {
          throw ModelError(e.loc, what + " depends on the array element '" + inst->path +
                                      "': give the dimension by a scalar parameter");
        }
        dimensionParams_.push_back(inst);
        return instantiationValue(*inst->mod.value, inst->mod.scope, what, depth + 1);
      }
      if (std::optional<double> later = laterElementValue(e.ref, scope, what, depth)) return *later;
      if (std::optional<Value> v = classConstant(e.ref, scope)) {
        double x = 0;
        if (model_.graph.isConst(v->ex, &x)) return x;
      }
      throw ModelError(e.loc, "unknown name '" + e.ref.str() + "' in " + what + " (in '" +
                                  arrayWhere(scope) + "')");
    }
    case ExprKind::Unary: {
      double a = instantiationValue(*e.args[0], scope, what, depth + 1);
      if (e.unaryOp == lang::UnaryOp::Not) return a == 0.0 ? 1.0 : 0.0;
      return e.unaryOp == lang::UnaryOp::Neg ? -a : a;
    }
    case ExprKind::Binary: {
      double a = instantiationValue(*e.args[0], scope, what, depth + 1);
      double b = instantiationValue(*e.args[1], scope, what, depth + 1);
      using lang::BinaryOp;
      switch (e.binaryOp) {
        case BinaryOp::Add:
        case BinaryOp::ElemAdd:
          return a + b;
        case BinaryOp::Sub:
        case BinaryOp::ElemSub:
          return a - b;
        case BinaryOp::Mul:
        case BinaryOp::ElemMul:
          return a * b;
        case BinaryOp::Div:
        case BinaryOp::ElemDiv:
          return a / b;
        case BinaryOp::Pow:
        case BinaryOp::ElemPow:
          return std::pow(a, b);
        case BinaryOp::Lt:
          return a < b;
        case BinaryOp::Le:
          return a <= b;
        case BinaryOp::Gt:
          return a > b;
        case BinaryOp::Ge:
          return a >= b;
        case BinaryOp::Eq:
          return a == b;
        case BinaryOp::Ne:
          return a != b;
        case BinaryOp::And:
          return a != 0.0 && b != 0.0;
        case BinaryOp::Or:
          return a != 0.0 || b != 0.0;
      }
      break;
    }
    case ExprKind::If:
      for (std::size_t i = 0; i < e.conditions.size(); ++i) {
        if (instantiationValue(*e.conditions[i], scope, what, depth + 1) != 0.0)
          return instantiationValue(*e.values[i], scope, what, depth + 1);
      }
      return instantiationValue(*e.values.back(), scope, what, depth + 1);
    case ExprKind::Call: {
      std::string fn = e.ref.str();
      if (fn == "size" && (e.args.size() == 2 || e.args.size() == 1) &&
          e.args[0]->kind == ExprKind::Ref) {
        Instance* inst = find(e.args[0]->ref);
        std::vector<int> dims;
        if (inst && inst->isArray) {
          dims = inst->dims;
        } else if (std::optional<std::vector<int>> later =
                       inst ? std::nullopt : instantiationShape(*e.args[0], scope, what, depth + 1);
                   later && !later->empty()) {
          dims = *later;  // an array declared later in the class
        } else {
          throw ModelError(e.args[0]->loc, "size() in " + what + " needs an array");
        }
        double k = e.args.size() == 2 ? instantiationValue(*e.args[1], scope, what, depth + 1) : 1;
        if (e.args.size() == 1 && dims.size() != 1)
          throw ModelError(e.loc, "size(a) is a vector here; write size(a, k) in " + what);
        if (k < 1 || k > static_cast<double>(dims.size()) || k != std::floor(k)) {
          throw ModelError(e.loc, "size(" + e.args[0]->ref.str() + ", " + formatNumber(k) +
                                      "): the array has " + std::to_string(dims.size()) +
                                      " dimension(s)");
        }
        return dims[static_cast<std::size_t>(k) - 1];
      }
      if ((fn == "max" || fn == "min" || fn == "sum" || fn == "product") && e.args.size() == 1) {
        // A reduction over an array of sizes, e.g. max([size(a, 1); size(b, 1)]).
        std::vector<double> xs = instantiationElements(*e.args[0], scope, what, depth + 1);
        if (xs.empty() && (fn == "max" || fn == "min"))
          throw ModelError(e.loc, fn + "() of an empty array in " + what);
        double r = fn == "sum" ? 0 : fn == "product" ? 1 : xs[0];
        for (double x : xs) {
          if (fn == "sum") r += x;
          if (fn == "product") r *= x;
          if (fn == "max") r = std::max(r, x);
          if (fn == "min") r = std::min(r, x);
        }
        return r;
      }
      if ((fn == "integer" || fn == "floor") && e.args.size() == 1)
        return std::floor(instantiationValue(*e.args[0], scope, what, depth + 1));
      if (fn == "ceil" && e.args.size() == 1)
        return std::ceil(instantiationValue(*e.args[0], scope, what, depth + 1));
      if (fn == "abs" && e.args.size() == 1)
        return std::abs(instantiationValue(*e.args[0], scope, what, depth + 1));
      if ((fn == "div" || fn == "mod" || fn == "min" || fn == "max") && e.args.size() == 2) {
        double a = instantiationValue(*e.args[0], scope, what, depth + 1);
        double b = instantiationValue(*e.args[1], scope, what, depth + 1);
        if (fn == "div") return std::trunc(a / b);
        if (fn == "mod") return a - std::floor(a / b) * b;
        return fn == "min" ? std::min(a, b) : std::max(a, b);
      }
      if (userFunctionOf(e, scope)) {
        // A user function of scalar parameter arguments (a size computed by a while loop):
        // run with the arguments' values, as Modelica evaluates it at translation.
        Expr folded = e;
        auto fold = [&](ExprPtr& arg) {
          auto lit = std::make_shared<Expr>();
          lit->loc = arg->loc;
          lit->number = instantiationValue(*arg, scope, what, depth + 1);
          lit->isInteger = lit->number == std::floor(lit->number);
          arg = lit;
        };
        for (ExprPtr& arg : folded.args) fold(arg);
        for (lang::NamedArg& arg : folded.namedArgs) fold(arg.value);
        double v = 0;
        if (model_.graph.isConst(translate(folded, scope).ex, &v)) return v;
      }
      break;
    }
    default:
      break;
  }
  throw ModelError(e.loc, what +
                              " must be a parameter expression known when the model is "
                              "translated (literals, parameters, constants, arithmetic, size())");
}

std::vector<int> Flattener::declaredDims(const lang::ComponentClause& clause,
                                         const lang::ComponentDecl& decl, Scope scope) {
  std::vector<int> dims;
  std::vector<ExprPtr> exprs = decl.dims;
  exprs.insert(exprs.end(), clause.dims.begin(), clause.dims.end());
  for (const ExprPtr& d : exprs) {
    if (d->kind == ExprKind::Colon) {
      dims.push_back(-1);
      continue;
    }
    std::string what = "the array dimension of '" + decl.name + "'";
    double n = instantiationValue(*d, scope, what);
    if (n != std::floor(n) || n < 0 || n > 1e7) {
      throw ModelError(d->loc, what + " must be a non-negative Integer, found " + formatNumber(n));
    }
    dims.push_back(static_cast<int>(n));
  }
  return dims;
}

void Flattener::addArrayComponent(Instance& inst, ClassDef* cls,
                                  const lang::ComponentClause& clause,
                                  const lang::ComponentDecl& decl, const Mod& effective,
                                  std::vector<int> dims) {
  // x[:] = value: the size comes from the value (an array constructor, fill(), a range,
  // another array, ...).
  const Expr* value = effective.value.get();
  if (value && std::count(dims.begin(), dims.end(), -1) > 0) {
    std::optional<std::vector<int>> shape = instantiationShape(
        *value, effective.scope, "the size of '" + decl.name + "' from its value", 0);
    // A function's result (a table generated by a function of parameters): its sizes from
    // the call itself, evaluated once here; the value is translated again where it is bound.
    if (!shape && value->kind == ExprKind::Call) {
      ArrayValue result = translateArray(*value, effective.scope);
      shape = result.dims;
    }
    if (shape && shape->size() == dims.size()) {
      for (std::size_t d = 0; d < dims.size(); ++d) {
        if (dims[d] < 0) dims[d] = (*shape)[d];
      }
    }
  }
  for (std::size_t d = 0; d < dims.size(); ++d) {
    if (dims[d] >= 0) continue;
    if (value && value->kind == ExprKind::Array && value->iterators.empty()) {
      dims[d] = static_cast<int>(value->args.size());
      value = value->args.empty() ? nullptr : value->args[0].get();
      continue;
    }
    if (value && value->kind == ExprKind::Matrix && d + 1 < dims.size() + 1) {
      dims[d] = static_cast<int>(d == 0 ? value->rows.size() : value->rows[0].size());
      continue;
    }
    throw ModelError(decl.loc, "the size of '" + decl.name +
                                   "' is given as ':', which needs an array constructor {...} as "
                                   "its value; give the size, e.g. " +
                                   decl.name + "[3]");
  }
  checkArraySize(dims, decl.loc);
  auto node = std::make_unique<Instance>();
  node->name = decl.name;
  node->path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
  node->parent = &inst;
  node->declaredIn = cls;
  node->loc = decl.loc;
  node->description = decl.description;
  node->variability = clause.variability;
  node->causality = clause.causality;
  node->connector = clause.connector;
  node->typeName = clause.typeName.str();
  node->isArray = true;
  node->dims = dims;
  bool builtin = false;
  BaseType type = BaseType::Real;
  ClassDef* typeClass = resolveClass(clause.typeName, cls, &builtin, &type, &inst);
  Instance* raw = node.get();
  inst.byName[decl.name] = raw;
  inst.children.push_back(std::move(node));
  for (const std::vector<int>& idx : allIndices(dims)) {
    auto el = std::make_unique<Instance>();
    el->name = decl.name + indexText(idx);
    el->path = raw->path + indexText(idx);
    el->parent = raw;
    el->declaredIn = cls;
    el->loc = decl.loc;
    el->description = decl.description;
    el->variability = clause.variability;
    el->causality = clause.causality;
    el->connector = clause.connector;
    el->typeName = raw->typeName;
    Instance* e = el.get();
    raw->children.push_back(std::move(el));
    Mod em = pickMod(effective, idx, dims);
    if (builtin) {
      makeLeaf(*e, type, nullptr, em);
    } else {
      elaborateClass(*e, typeClass, em);
    }
  }
  raw->isConnector = !raw->children.empty() && raw->children[0]->isConnector;
}

void Flattener::markDimensionParameters() {
  for (Instance* p : dimensionParams_) {
    if (p->var >= 0) model_.variables[p->var].structural = true;
  }
  for (const auto& [inst, name] : laterDimensionParams_) {
    Instance* p = inst->find(name);
    if (p && p->var >= 0) model_.variables[p->var].structural = true;
  }
}

const Value* Flattener::boundName(const ComponentRef& ref) const {
  if (bindings_.empty() || ref.global || ref.parts.size() != 1 || !ref.parts[0].subscripts.empty())
    return nullptr;
  for (std::size_t i = bindings_.size(); i-- > 0;) {
    if (bindings_[i].name == ref.parts[0].name) return &bindings_[i].value;
  }
  return nullptr;
}

// The value of a modification, the element of its array value when it was split over an
// array component.
Value Flattener::modValue(const Mod& m, const std::string& what) {
  if (m.pick.empty()) return translate(*m.value, m.scope);
  ArrayValue av = translateArray(*m.value, m.scope);
  bool fits = av.dims.size() == m.pickDims.size();
  for (std::size_t d = 0; fits && d < av.dims.size(); ++d) fits = av.dims[d] == m.pickDims[d];
  if (!fits) {
    throw ModelError(m.value->loc,
                     "dimension mismatch: " + what + " is given a value of " + sizeText(av.dims) +
                         " for an array of " + sizeText(m.pickDims) +
                         (av.scalar() ? "; write 'each' before the modifier to give every "
                                        "element the same value"
                                      : ""));
  }
  std::size_t flat = 0;
  for (std::size_t d = 0; d < m.pick.size(); ++d)
    flat = flat * static_cast<std::size_t>(m.pickDims[d]) + static_cast<std::size_t>(m.pick[d]) - 1;
  return av.elems[flat];
}

}  // namespace pneumo::flat::detail
