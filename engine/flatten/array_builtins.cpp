// The array built-in functions (size, ndims, fill, zeros, ones, identity, diagonal, linspace,
// cat, transpose, sum, product, min, max, scalar, vector, matrix, cross, skew, outerProduct,
// symmetric), reductions over iterators, and scalar functions applied element by element.
#include <cmath>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

// Scalar rules applied to each element: e with its array operands (call arguments, the
// branches of an if-expression, the operands of a relation) replaced by one element each.
ArrayValue Flattener::applyElementwise(const Expr& e, Scope scope) {
  std::vector<const ExprPtr*> slots;
  if (e.kind == ExprKind::If) {
    for (const ExprPtr& v : e.values) slots.push_back(&v);
    for (const ExprPtr& c : e.conditions) {
      // size(a, 1) == 1 is a scalar even though it names an array: look at the value.
      if (mayBeArray(*c, scope) && !translateArray(*c, scope).scalar())
        throw ModelError(c->loc, "the condition of an if-expression must be a scalar Boolean");
    }
  } else {
    for (const ExprPtr& a : e.args) slots.push_back(&a);
  }
  std::vector<ArrayValue> operands;
  std::vector<int> dims;
  bool any = false;
  for (const ExprPtr* s : slots) {
    operands.push_back(translateArray(**s, scope));
    const ArrayValue& a = operands.back();
    if (a.scalar()) continue;
    if (any && a.dims != dims && e.kind == ExprKind::If) {
      // Branches of different sizes: the conditions, parameter expressions, pick one now.
      for (std::size_t i = 0; i < e.conditions.size(); ++i) {
        Value c = translate(*e.conditions[i], scope);
        if (evaluateStructural(c.ex, e.conditions[i]->loc,
                               "the condition choosing between arrays of different sizes") != 0.0)
          return translateArray(*e.values[i], scope);
      }
      return translateArray(*e.values.back(), scope);
    }
    if (any && a.dims != dims) {
      throw ModelError(
          e.loc,
          "dimension mismatch in '" +
              (e.kind == ExprKind::Call ? e.ref.str() + "()" : std::string("the expression")) +
              "': its operands are " + sizeText(dims) + " and " + sizeText(a.dims));
    }
    dims = a.dims;
    any = true;
  }
  ArrayValue out;
  out.dims = dims;
  std::size_t n = elementCount(dims);
  for (std::size_t k = 0; k < n; ++k) {
    auto copy = std::make_shared<Expr>(e);
    std::size_t mark = bindings_.size();
    for (std::size_t i = 0; i < slots.size(); ++i) {
      auto ph = std::make_shared<Expr>();
      ph->kind = ExprKind::Ref;
      ph->loc = (*slots[i])->loc;
      ph->ref.loc = ph->loc;
      std::string name = std::to_string(placeholderCount_++);
      name.insert(name.begin(), '$');
      ph->ref.parts.push_back({name, {}});
      const ArrayValue& a = operands[i];
      bindings_.push_back({name, a.scalar() ? a.elems[0] : a.elems[k]});
      if (e.kind == ExprKind::If)
        copy->values[i] = ph;
      else
        copy->args[i] = ph;
    }
    out.elems.push_back(translate(*copy, scope));
    bindings_.resize(mark);
  }
  return out;
}

ArrayValue Flattener::translateArrayCall(const Expr& e, Scope scope) {
  sym::Graph& g = model_.graph;
  std::string fn = e.ref.str();
  auto argCount = [&](std::size_t lo, std::size_t hi) {
    if (e.args.size() < lo || e.args.size() > hi || !e.namedArgs.empty()) {
      throw ModelError(
          e.loc, fn + "() takes " + std::to_string(lo) +
                     (hi != lo ? (hi > 100 ? " or more" : " to " + std::to_string(hi)) : "") +
                     " argument(s), found " + std::to_string(e.args.size() + e.namedArgs.size()));
    }
  };
  auto intArg = [&](std::size_t i) {
    Value v = translateScalar(*e.args[i], scope, fn + "()");
    requireNumeric(v, e.args[i]->loc, fn + "()");
    double x = evaluateStructural(v.ex, e.args[i]->loc, "the size given to " + fn + "()");
    if (x != std::floor(x) || x < 0 || x > kMaxArrayElements)
      throw ModelError(e.args[i]->loc,
                       fn + "() needs a non-negative Integer here, found " + formatNumber(x));
    return static_cast<int>(x);
  };
  auto integer = [&](double v) { return Value{g.constant(v), BaseType::Integer, ""}; };
  auto typed = [&](Op op, const Value& x, const Value& y) -> Value {
    requireNumeric(x, e.loc, fn + "()");
    requireNumeric(y, e.loc, fn + "()");
    BaseType t = x.type == BaseType::Integer && y.type == BaseType::Integer ? BaseType::Integer
                                                                            : BaseType::Real;
    return {g.make(op, x.ex, y.ex), t, ""};
  };
  auto fold = [&](Op op, const std::vector<Value>& vals) -> Value {
    if (vals.empty()) {
      if (op == Op::Add) return integer(0);
      if (op == Op::Mul) return integer(1);
      throw ModelError(e.loc, fn + "() of an empty array has no value");
    }
    Value acc = vals[0];
    requireNumeric(acc, e.loc, fn + "()");
    for (std::size_t k = 1; k < vals.size(); ++k) acc = typed(op, acc, vals[k]);
    return acc;
  };
  auto reduceOp = [&]() {
    return fn == "sum" ? Op::Add : fn == "product" ? Op::Mul : fn == "min" ? Op::Min : Op::Max;
  };
  if (!e.iterators.empty()) {
    if (fn != "sum" && fn != "product" && fn != "min" && fn != "max") {
      throw ModelError(e.loc,
                       "'" + fn + "(... for ...)': the reductions are sum, product, min and max");
    }
    std::vector<ArrayValue> vals;
    forEachIteration(e.iterators, 0, scope, [&] {
      if (vals.size() == kMaxArrayElements) checkArraySize({kMaxArrayElements + 1}, e.loc);
      vals.push_back(translateArray(*e.args[0], scope));
    });
    ArrayValue out;
    if (!vals.empty()) out.dims = vals[0].dims;
    if (!out.scalar() && fn != "sum")
      throw ModelError(e.loc, fn +
                                  "(... for ...) reduces scalars; this expression is an array of " +
                                  sizeText(out.dims));
    for (std::size_t k = 0; k < elementCount(out.dims); ++k) {
      std::vector<Value> column;
      for (const ArrayValue& v : vals) {
        if (v.dims != out.dims)
          throw ModelError(e.loc, "dimension mismatch in " + fn + "(... for ...): " +
                                      sizeText(out.dims) + " and " + sizeText(v.dims));
        column.push_back(v.elems[k]);
      }
      out.elems.push_back(fold(reduceOp(), column));
    }
    return out;
  }
  if (fn == "size") {
    argCount(1, 2);
    ArrayValue a;
    // size() of a whole function array needs its size only, not its (maybe unassigned) values.
    const FunctionVar* local =
        e.args[0]->kind == ExprKind::Ref ? frameArrayVar(e.args[0]->ref, scope) : nullptr;
    if (local && e.args[0]->ref.parts.size() == 1 && e.args[0]->ref.parts[0].subscripts.empty()) {
      auto it = frame_->dims.find(local->name);
      if (it == frame_->dims.end()) {
        throw UnsizedArray(e.args[0]->loc, "the size of '" + local->name + "' of '" +
                                               frame_->function->name +
                                               "' is used before it is known");
      }
      a.dims = it->second;
    } else {
      a = translateArray(*e.args[0], scope);
    }
    if (e.args.size() == 1) {
      ArrayValue out;
      out.dims = {static_cast<int>(a.dims.size())};
      for (int d : a.dims) out.elems.push_back(integer(d));
      return out;
    }
    int k = intArg(1);
    if (k < 1 || k > static_cast<int>(a.dims.size()))
      throw ModelError(e.args[1]->loc,
                       "size(a, " + std::to_string(k) + "): a is an array of " + sizeText(a.dims));
    return {{}, {integer(a.dims[static_cast<std::size_t>(k) - 1])}};
  }
  if (fn == "ndims") {
    argCount(1, 1);
    return {{}, {integer(static_cast<double>(translateArray(*e.args[0], scope).dims.size()))}};
  }
  if (fn == "scalar" || fn == "vector" || fn == "matrix") {
    argCount(1, 1);
    ArrayValue a = translateArray(*e.args[0], scope);
    int big = 0;
    for (int d : a.dims) big += d > 1 ? 1 : 0;
    if (fn == "scalar") {
      if (a.elems.size() != 1)
        throw ModelError(e.loc,
                         "scalar() needs an array with one element, found " + sizeText(a.dims));
      return {{}, {a.elems[0]}};
    }
    if (fn == "vector") {
      if (big > 1)
        throw ModelError(
            e.loc, "vector() needs at most one dimension larger than 1, found " + sizeText(a.dims));
      a.dims = {static_cast<int>(a.elems.size())};
      return a;
    }
    for (std::size_t d = 2; d < a.dims.size(); ++d) {
      if (a.dims[d] != 1)
        throw ModelError(e.loc, "matrix() needs the dimensions after the second to be 1, found " +
                                    sizeText(a.dims));
    }
    while (a.dims.size() < 2) a.dims.push_back(1);
    a.dims.resize(2);
    return a;
  }
  if (fn == "fill" || fn == "zeros" || fn == "ones") {
    std::size_t first = fn == "fill" ? 1 : 0;
    argCount(first + 1, 1000);
    ArrayValue value = fn == "fill" ? translateArray(*e.args[0], scope)
                                    : ArrayValue{{}, {integer(fn == "ones" ? 1 : 0)}};
    ArrayValue out;
    for (std::size_t i = first; i < e.args.size(); ++i) out.dims.push_back(intArg(i));
    checkArraySize(out.dims, e.loc);
    std::size_t n = elementCount(out.dims);
    for (std::size_t k = 0; k < n; ++k)
      out.elems.insert(out.elems.end(), value.elems.begin(), value.elems.end());
    out.dims.insert(out.dims.end(), value.dims.begin(), value.dims.end());
    return out;
  }
  if (fn == "identity") {
    argCount(1, 1);
    int n = intArg(0);
    checkArraySize({n, n}, e.loc);
    ArrayValue out;
    out.dims = {n, n};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) out.elems.push_back(integer(i == j ? 1 : 0));
    return out;
  }
  if (fn == "diagonal") {
    argCount(1, 1);
    ArrayValue v = translateArray(*e.args[0], scope);
    if (v.dims.size() != 1)
      throw ModelError(e.loc, "diagonal() needs a vector, found " + sizeText(v.dims));
    int n = v.dims[0];
    ArrayValue out;
    out.dims = {n, n};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        out.elems.push_back(i == j ? v.elems[static_cast<std::size_t>(i)] : integer(0));
    return out;
  }
  if (fn == "linspace") {
    argCount(3, 3);
    Value x1 = translateScalar(*e.args[0], scope, "linspace()");
    Value x2 = translateScalar(*e.args[1], scope, "linspace()");
    requireNumeric(x1, e.args[0]->loc, "linspace()");
    requireNumeric(x2, e.args[1]->loc, "linspace()");
    int n = intArg(2);
    checkArraySize({n}, e.loc);
    if (n < 2)
      throw ModelError(e.args[2]->loc, "linspace() needs n >= 2, found " + std::to_string(n));
    ArrayValue out;
    out.dims = {n};
    for (int i = 0; i < n; ++i) {
      Ex frac = g.constant(static_cast<double>(i) / static_cast<double>(n - 1));
      out.elems.push_back({g.add(x1.ex, g.mul(g.sub(x2.ex, x1.ex), frac)), BaseType::Real, ""});
    }
    return out;
  }
  if (fn == "cat") {
    argCount(2, 1000);
    int k = intArg(0);
    std::vector<ArrayValue> parts;
    for (std::size_t i = 1; i < e.args.size(); ++i)
      parts.push_back(translateArray(*e.args[i], scope));
    if (k < 1) throw ModelError(e.args[0]->loc, "cat(k, ...) needs k >= 1");
    return concatenate(static_cast<std::size_t>(k) - 1, parts, e.loc);
  }
  if (fn == "array") {
    auto copy = std::make_shared<Expr>(e);
    copy->kind = ExprKind::Array;
    return translateConstructor(*copy, scope);
  }
  if (fn == "transpose" || fn == "symmetric") {
    argCount(1, 1);
    ArrayValue a = translateArray(*e.args[0], scope);
    if (a.dims.size() != 2 || (fn == "symmetric" && a.dims[0] != a.dims[1]))
      throw ModelError(e.loc, fn + "() needs " +
                                  (fn == "symmetric" ? "a square matrix" : "a matrix") +
                                  ", found " + sizeText(a.dims));
    int n = a.dims[0], m = a.dims[1];
    ArrayValue out;
    out.dims = {m, n};
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        // symmetric(A): the upper triangle mirrored below the diagonal.
        bool upper = fn == "symmetric" && i <= j;
        out.elems.push_back(upper ? a.elems[static_cast<std::size_t>(i * m + j)]
                                  : a.elems[static_cast<std::size_t>(j * m + i)]);
      }
    return out;
  }
  if (fn == "sum" || fn == "product" || ((fn == "min" || fn == "max") && e.args.size() == 1)) {
    argCount(1, 1);
    ArrayValue a = translateArray(*e.args[0], scope);
    if (a.scalar() && fn != "min" && fn != "max")
      throw ModelError(e.loc,
                       fn + "() takes an array; write " + fn + "({...}) or " + fn + "(x for ...)");
    return {{}, {fold(reduceOp(), a.elems)}};
  }
  if (fn == "cross" || fn == "outerProduct") {
    argCount(2, 2);
    ArrayValue x = translateArray(*e.args[0], scope);
    ArrayValue y = translateArray(*e.args[1], scope);
    if (x.dims.size() != 1 || y.dims.size() != 1 ||
        (fn == "cross" && (x.dims[0] != 3 || y.dims[0] != 3))) {
      throw ModelError(e.loc, fn + "() needs two " + (fn == "cross" ? "3-vectors" : "vectors") +
                                  ", found " + sizeText(x.dims) + " and " + sizeText(y.dims));
    }
    ArrayValue out;
    if (fn == "cross") {
      out.dims = {3};
      for (int i = 0; i < 3; ++i) {
        int j = (i + 1) % 3, k = (i + 2) % 3;
        out.elems.push_back(typed(Op::Sub, typed(Op::Mul, x.elems[j], y.elems[k]),
                                  typed(Op::Mul, x.elems[k], y.elems[j])));
      }
      return out;
    }
    out.dims = {x.dims[0], y.dims[0]};
    for (const Value& xi : x.elems)
      for (const Value& yj : y.elems) out.elems.push_back(typed(Op::Mul, xi, yj));
    return out;
  }
  if (fn == "skew") {
    argCount(1, 1);
    ArrayValue x = translateArray(*e.args[0], scope);
    if (x.dims != std::vector<int>{3})
      throw ModelError(e.loc, "skew() needs a 3-vector, found " + sizeText(x.dims));
    auto neg = [&](const Value& v) { return Value{g.neg(v.ex), v.type, ""}; };
    Value z = integer(0);
    ArrayValue out;
    out.dims = {3, 3};
    out.elems = {z, neg(x.elems[2]), x.elems[1],      x.elems[2],
                 z, neg(x.elems[0]), neg(x.elems[1]), x.elems[0],
                 z};
    return out;
  }
  if (ClassDef* cls = userFunctionOf(e, scope)) return arrayCall(e, scope, cls);
  return applyElementwise(e, scope);
}

}  // namespace pneumo::flat::detail
