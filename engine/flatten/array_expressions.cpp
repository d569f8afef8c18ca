// Array expressions, scalarised: references with subscripts, slices and 'end', array and
// matrix constructors, comprehensions, ranges, operators with their matrix meaning, and the
// array and for-equations they give.
#include <cctype>
#include <cmath>
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

namespace {

// Functions whose value is an array or that take an array (routed through translateArray).
const std::set<std::string> kArrayFunctions = {
    "size",     "ndims", "fill",      "zeros",        "ones",      "identity", "diagonal",
    "linspace", "cat",   "transpose", "sum",          "product",   "scalar",   "vector",
    "matrix",   "cross", "skew",      "outerProduct", "symmetric", "array"};

bool isBinaryArith(lang::BinaryOp op) {
  using lang::BinaryOp;
  return op == BinaryOp::Add || op == BinaryOp::Sub || op == BinaryOp::Mul || op == BinaryOp::Div ||
         op == BinaryOp::Pow;
}

}  // namespace

// True when e may have an array value: constructors, ranges, array references, array
// functions, and operators or calls over any of those. Scalar expressions keep the scalar
// translation.
bool Flattener::mayBeArray(const Expr& e, Scope scope) {
  switch (e.kind) {
    case ExprKind::Array:
    case ExprKind::Range:
    case ExprKind::Matrix:
    case ExprKind::Colon:
      return true;
    case ExprKind::Ref: {
      if (const FunctionVar* v = frameArrayVar(e.ref, scope)) {
        const auto& subs = e.ref.parts[0].subscripts;
        if (subs.size() < v->dims.size()) return true;
        for (const ExprPtr& s : subs) {
          if (s->kind == ExprKind::Colon || mayBeArray(*s, scope)) return true;
        }
        return false;
      }
      if (boundName(e.ref) || !scope.inst || e.ref.global) return false;
      Instance* cur = scope.inst->find(e.ref.parts[0].name);
      for (std::size_t i = 0; cur && i < e.ref.parts.size(); ++i) {
        if (i > 0) cur = cur->find(e.ref.parts[i].name);
        if (!cur) return false;
        const auto& subs = e.ref.parts[i].subscripts;
        if (!cur->isArray) continue;
        if (subs.size() < cur->dims.size() || cur->children.empty()) return true;
        for (const ExprPtr& s : subs) {
          if (s->kind == ExprKind::Colon || mayBeArray(*s, scope)) return true;
        }
        cur = cur->children[0].get();
      }
      return false;
    }
    case ExprKind::Call: {
      if (!e.iterators.empty()) return true;
      std::string fn = e.ref.str();
      if (kArrayFunctions.count(fn)) return true;
      if ((fn == "min" || fn == "max") && e.args.size() == 1) return true;
      // The constructor of a table object (standard_tables.cpp) gives a scalar handle.
      if (e.ref.parts.size() > 1 || std::isupper(static_cast<unsigned char>(fn[0]))) {
        std::vector<std::string> parts;
        for (const auto& p : e.ref.parts) parts.push_back(p.name);
        ClassDef* cls = lib_.lookup(scope.lexical, parts);
        if (cls && (Library::nativeExternalObject(*cls) || Library::compiledExternalObject(*cls)))
          return false;
      }
      for (const ExprPtr& a : e.args) {
        if (mayBeArray(*a, scope)) return true;
      }
      // A user function whose (first) output is an array.
      if (ClassDef* cls = userFunctionOf(e, scope)) return returnsArray(cls, e.loc);
      return false;
    }
    case ExprKind::Unary:
      return mayBeArray(*e.args[0], scope);
    case ExprKind::Binary:
      return mayBeArray(*e.args[0], scope) || mayBeArray(*e.args[1], scope);
    case ExprKind::If:
      for (const ExprPtr& v : e.values) {
        if (mayBeArray(*v, scope)) return true;
      }
      return false;
    default:
      return false;
  }
}

// True when e is a scalar by the array rules though mayBeArray cannot exclude an array:
// size(a, k), ndims(a), scalar(a), and operators over those and scalars (size(c, 1) - 1).
bool Flattener::knownScalar(const Expr& e, Scope scope) {
  switch (e.kind) {
    case ExprKind::Call: {
      const std::string fn = e.ref.str();
      return e.iterators.empty() &&
             ((fn == "size" && e.args.size() == 2) || fn == "ndims" || fn == "scalar");
    }
    case ExprKind::Unary:
      return knownScalar(*e.args[0], scope);
    case ExprKind::Binary:
      for (const ExprPtr& a : e.args) {
        if (!knownScalar(*a, scope) && mayBeArray(*a, scope)) return false;
      }
      return true;
    default:
      return !mayBeArray(e, scope);
  }
}

// The indices one subscript selects in a dimension of the given size; sliced when it is a
// range, an array or ':' (the dimension stays).
std::vector<int> Flattener::subscriptIndices(const Expr& s, int size, Scope scope, bool* sliced,
                                             const std::string& what) {
  std::vector<int> out;
  if (s.kind == ExprKind::Colon) {
    *sliced = true;
    for (int k = 1; k <= size; ++k) out.push_back(k);
    return out;
  }
  endSizes_.push_back(size);
  std::vector<Value> values;
  if (mayBeArray(s, scope) && !knownScalar(s, scope)) {
    ArrayValue av = translateArray(s, scope);
    if (av.dims.size() != 1)
      throw ModelError(s.loc, "a subscript of '" + what + "' must be a scalar or a vector, found " +
                                  sizeText(av.dims));
    values = av.elems;
    *sliced = true;
  } else {
    values.push_back(translate(s, scope));
    *sliced = false;
  }
  endSizes_.pop_back();
  for (const Value& v : values) {
    if (!isNumeric(v.type)) {
      throw ModelError(s.loc, std::string("a subscript of '") + what +
                                  "' must be an Integer, found " + typeWord(v.type));
    }
    if (isTimeVarying(v.ex)) {
      const std::string message =
          "the subscript of '" + what +
          "' changes during the simulation; subscripts are resolved when the model is "
          "translated: use a parameter expression or a for-iterator (or an if-expression over "
          "the elements)";
      if (*sliced || v.type == BaseType::Real || size < 1) throw ModelError(s.loc, message);
      throw RuntimeSubscript(s.loc, message, &s, v.ex, size);
    }
    double k = evaluateStructural(v.ex, s.loc, "an array subscript");
    if (k != std::floor(k)) {
      throw ModelError(
          s.loc, "the subscript of '" + what + "' must be an Integer, found " + formatNumber(k));
    }
    if (k < 1 || k > size) {
      throw ModelError(s.loc, "index " + formatNumber(k) + " is out of range for '" + what +
                                  "', whose dimension has size " + std::to_string(size) + " (in '" +
                                  arrayWhere(scope) + "')");
    }
    out.push_back(static_cast<int>(k));
  }
  return out;
}

ComponentRef withSubscript(const ComponentRef& ref, const Expr* s, int k) {
  ComponentRef out = ref;
  for (auto& part : out.parts) {
    for (ExprPtr& sub : part.subscripts) {
      if (sub.get() != s) continue;
      auto literal = std::make_shared<Expr>();
      literal->kind = ExprKind::Number;
      literal->loc = s->loc;
      literal->number = k;
      literal->isInteger = true;
      sub = literal;
    }
  }
  return out;
}

// x[i] with i changing during the simulation: if i == 1 then x[1] elseif i == 2 ... (each
// element read by `at`), with an assertion that i is in range (outside functions run at
// simulation time, which cannot report one); out of range it reads x[1].
Value Flattener::selectElement(const RuntimeSubscript& rs, const ComponentRef& ref, Scope scope,
                               const std::function<Value(const ComponentRef&)>& at) {
  sym::Graph& g = model_.graph;
  std::vector<Value> elems;
  for (int k = 1; k <= rs.size; ++k) elems.push_back(at(withSubscript(ref, rs.subscript, k)));
  Value out = elems[0];
  for (int k = rs.size; k >= 2; --k) {
    const Ex pick = g.make(Op::Eq, rs.index, g.constant(k));
    out.ex = g.ifElse(pick, elems[static_cast<std::size_t>(k) - 1].ex, out.ex);
  }
  if (!program_) {
    const Ex inRange = g.make(Op::And, g.make(Op::Ge, rs.index, g.one()),
                              g.make(Op::Le, rs.index, g.constant(rs.size)));
    subscriptAssertions_.push_back(model_.assertions.size());
    model_.assertions.push_back(
        {inRange,
         "the subscript of '" + ref.str() + "' is out of range 1.." + std::to_string(rs.size),
         rs.subscript->loc, arrayWhere(scope)});
  }
  return out;
}

// The instances a reference names, with the dimensions its arrays and slices leave; no
// elements (and no dimensions) when its first part is not a component.
InstanceArray Flattener::resolveArrayRef(const ComponentRef& ref, Scope scope) {
  InstanceArray out;
  if (!scope.inst || ref.global) return out;
  Instance* first = scope.inst->find(ref.parts[0].name);
  if (!first) return out;
  std::vector<Instance*> cur = {first};
  for (std::size_t i = 0; i < ref.parts.size(); ++i) {
    if (i > 0) {
      for (Instance*& c : cur) {
        Instance* next = c->find(ref.parts[i].name);
        if (!next) {
          if (c->isBuiltin) {
            throw ModelError(ref.loc, "'" + c->path + "' is a " + typeWord(c->builtin) +
                                          " variable and has no element '" + ref.parts[i].name +
                                          "'");
          }
          throw ModelError(ref.loc, "'" + c->path + "' has no element '" + ref.parts[i].name +
                                        "'; its elements are: " + c->childNames());
        }
        c = next;
      }
    }
    const auto& subs = ref.parts[i].subscripts;
    if (cur.empty()) continue;
    Instance* proto = cur[0];
    if (!proto->isArray) {
      if (!subs.empty()) {
        throw ModelError(ref.loc, "'" + proto->path + "' is not an array; it takes no subscripts");
      }
      continue;
    }
    if (subs.size() > proto->dims.size()) {
      throw ModelError(ref.loc, "'" + proto->path + "' has " + std::to_string(proto->dims.size()) +
                                    " dimension(s) (" + sizeText(proto->dims) + ") but " +
                                    std::to_string(subs.size()) + " subscripts");
    }
    std::vector<std::vector<int>> chosen;
    std::vector<int> kept;
    for (std::size_t d = 0; d < proto->dims.size(); ++d) {
      bool sliced = true;
      if (d < subs.size()) {
        chosen.push_back(subscriptIndices(*subs[d], proto->dims[d], scope, &sliced, proto->path));
      } else {
        chosen.emplace_back();
        for (int k = 1; k <= proto->dims[d]; ++k) chosen.back().push_back(k);
      }
      if (sliced) kept.push_back(static_cast<int>(chosen.back().size()));
    }
    std::vector<int> counts;
    for (const auto& c : chosen) counts.push_back(static_cast<int>(c.size()));
    std::vector<Instance*> next;
    for (Instance* c : cur) {
      for (const std::vector<int>& pos : allIndices(counts)) {
        std::size_t flat = 0;
        for (std::size_t d = 0; d < pos.size(); ++d)
          flat = flat * static_cast<std::size_t>(c->dims[d]) +
                 static_cast<std::size_t>(chosen[d][static_cast<std::size_t>(pos[d]) - 1]) - 1;
        next.push_back(c->children[flat].get());
      }
    }
    cur = std::move(next);
    out.dims.insert(out.dims.end(), kept.begin(), kept.end());
  }
  out.elems = std::move(cur);
  return out;
}

// A scalar value from an expression that goes through the array rules (sum(x), x*y, x[2]).
Value Flattener::translateScalar(const Expr& e, Scope scope, const std::string& what) {
  ArrayValue av = translateArray(e, scope);
  if (!av.scalar()) {
    throw ModelError(e.loc, "dimension mismatch: " + what +
                                " needs a scalar, but this is an array of " + sizeText(av.dims));
  }
  return av.elems[0];
}

std::vector<Value> Flattener::rangeValues(const Expr& range, Scope scope, const std::string& what) {
  ArrayValue av = translateArray(range, scope);
  if (av.dims.size() != 1)
    throw ModelError(range.loc,
                     what + " must be a vector (such as 1:n), found " + sizeText(av.dims));
  std::vector<Value> out;
  for (const Value& v : av.elems) {
    if (!isNumeric(v.type))
      throw ModelError(range.loc,
                       what + " must be numbers, found " + std::string(typeWord(v.type)));
    double x = evaluateStructural(v.ex, range.loc, what);
    out.push_back({model_.graph.constant(x), v.type, ""});
  }
  return out;
}

ArrayValue Flattener::translateConstructor(const Expr& e, Scope scope) {
  ArrayValue out;
  std::vector<ArrayValue> parts;
  if (!e.iterators.empty()) {
    // {expr for i in u, j in v} is {{expr for i in u} for j in v}: the last iterator is the
    // first dimension.
    std::vector<lang::ForIterator> reversed(e.iterators.rbegin(), e.iterators.rend());
    std::size_t count = 0;
    forEachIteration(reversed, 0, scope, [&] {
      if (parts.size() == kMaxArrayElements) checkArraySize({kMaxArrayElements + 1}, e.loc);
      parts.push_back(translateArray(*e.args[0], scope));
      ++count;
    });
    // Sizes of the ranges, evaluated again with the outer iterators bound.
    out.dims.clear();
    std::vector<int> rangeDims;
    std::function<void(std::size_t)> measure = [&](std::size_t k) {
      if (k == reversed.size()) return;
      std::vector<Value> vals =
          rangeValues(*reversed[k].range, scope, "the range of '" + reversed[k].name + "'");
      rangeDims.push_back(static_cast<int>(vals.size()));
      if (!vals.empty()) {
        bindings_.push_back({reversed[k].name, vals[0]});
        measure(k + 1);
        bindings_.pop_back();
      }
    };
    measure(0);
    if (elementCount(rangeDims) != count || rangeDims.size() != reversed.size()) {
      throw ModelError(e.loc,
                       "the ranges of this comprehension depend on its other iterators; "
                       "their sizes must not change");
    }
    out.dims = rangeDims;
  } else {
    for (const ExprPtr& a : e.args) parts.push_back(translateArray(*a, scope));
    out.dims.push_back(static_cast<int>(parts.size()));
  }
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].dims != parts[0].dims) {
      throw ModelError(e.loc, "dimension mismatch in the array constructor: its elements have " +
                                  sizeText(parts[0].dims) + " and " + sizeText(parts[i].dims));
    }
  }
  if (!parts.empty()) out.dims.insert(out.dims.end(), parts[0].dims.begin(), parts[0].dims.end());
  for (ArrayValue& p : parts) out.elems.insert(out.elems.end(), p.elems.begin(), p.elems.end());
  return out;
}

// cat(k, a, b, ...): a, b joined along dimension k (0-based here).
ArrayValue concatenate(std::size_t k, const std::vector<ArrayValue>& parts, const SourceLoc& loc) {
  ArrayValue out;
  if (parts.empty()) throw ModelError(loc, "cat() needs at least one array");
  out.dims = parts[0].dims;
  if (k >= out.dims.size())
    throw ModelError(loc, "cat(): dimension " + std::to_string(k + 1) +
                              " does not exist in an array of " + sizeText(out.dims));
  out.dims[k] = 0;
  for (const ArrayValue& p : parts) {
    bool ok = p.dims.size() == parts[0].dims.size();
    for (std::size_t d = 0; ok && d < p.dims.size(); ++d)
      ok = d == k || p.dims[d] == parts[0].dims[d];
    if (!ok) {
      throw ModelError(loc, "dimension mismatch in concatenation along dimension " +
                                std::to_string(k + 1) + ": " + sizeText(parts[0].dims) + " and " +
                                sizeText(p.dims));
    }
    out.dims[k] += p.dims[k];
  }
  std::size_t outer = 1, inner = 1;
  for (std::size_t d = 0; d < k; ++d) outer *= static_cast<std::size_t>(out.dims[d]);
  for (std::size_t d = k + 1; d < out.dims.size(); ++d)
    inner *= static_cast<std::size_t>(out.dims[d]);
  for (std::size_t o = 0; o < outer; ++o) {
    for (const ArrayValue& p : parts) {
      std::size_t block = static_cast<std::size_t>(p.dims[k]) * inner;
      out.elems.insert(out.elems.end(), p.elems.begin() + static_cast<long>(o * block),
                       p.elems.begin() + static_cast<long>((o + 1) * block));
    }
  }
  return out;
}

// [a, b; c, d]: each element made at least a matrix, rows joined along dimension 2, then the
// rows along dimension 1.
ArrayValue Flattener::translateMatrix(const Expr& e, Scope scope) {
  std::vector<ArrayValue> rows;
  for (const auto& row : e.rows) {
    std::vector<ArrayValue> parts;
    for (const ExprPtr& x : row) {
      ArrayValue a = translateArray(*x, scope);
      while (a.dims.size() < 2) a.dims.push_back(1);
      parts.push_back(std::move(a));
    }
    rows.push_back(concatenate(1, parts, e.loc));
  }
  return concatenate(0, rows, e.loc);
}

ArrayValue Flattener::translateArray(const Expr& e, Scope scope) {
  if (!mayBeArray(e, scope)) return {{}, {translate(e, scope)}};
  sym::Graph& g = model_.graph;
  switch (e.kind) {
    case ExprKind::Array:
      return translateConstructor(e, scope);
    case ExprKind::Matrix:
      return translateMatrix(e, scope);
    case ExprKind::Range: {
      std::vector<double> parts;
      bool integer = true;
      for (const ExprPtr& a : e.args) {
        Value v = translate(*a, scope);
        requireNumeric(v, a->loc, "a range");
        if (v.type != BaseType::Integer) integer = false;
        parts.push_back(evaluateStructural(v.ex, a->loc, "the bounds of a range"));
      }
      double start = parts[0], stop = parts.back(), step = parts.size() == 3 ? parts[1] : 1.0;
      if (step == 0.0) throw ModelError(e.loc, "the step of a range cannot be zero");
      double span = (stop - start) / step;
      long n = span < 0 ? 0 : static_cast<long>(std::floor(span + 1e-9)) + 1;
      if (n > kMaxArrayElements) checkArraySize({kMaxArrayElements + 1}, e.loc);
      ArrayValue out;
      out.dims = {static_cast<int>(n)};
      for (long k = 0; k < n; ++k) {
        out.elems.push_back({g.constant(start + static_cast<double>(k) * step),
                             integer ? BaseType::Integer : BaseType::Real, ""});
      }
      return out;
    }
    case ExprKind::Colon:
      throw ModelError(e.loc, "':' is only meaningful as an array subscript");
    case ExprKind::Ref: {
      if (const FunctionVar* v = frameArrayVar(e.ref, scope)) {
        try {
          return frameArray(e.ref, *v, scope);
        } catch (const RuntimeSubscript& rs) {
          // One element chosen at run time (a slice is not).
          return {{}, {translateRef(e.ref, scope)}};
        }
      }
      std::optional<InstanceArray> found;
      try {
        found = resolveArrayRef(e.ref, scope);
      } catch (const RuntimeSubscript&) {
        return {{}, {translateRef(e.ref, scope)}};
      }
      InstanceArray ia = std::move(*found);
      ArrayValue out;
      out.dims = ia.dims;
      for (Instance* inst : ia.elems) {
        if (!inst->isBuiltin) {
          throw ModelError(e.ref.loc, "'" + e.ref.str() + "' names components (" + inst->typeName +
                                          "), not variables; refer to one of their variables: " +
                                          inst->childNames());
        }
        out.elems.push_back(algorithmLeafValue(*inst, e.ref.loc));
      }
      return out;
    }
    case ExprKind::Unary: {
      ArrayValue a = translateArray(*e.args[0], scope);
      for (Value& v : a.elems) {
        if (e.unaryOp == lang::UnaryOp::Not) {
          requireType(v, BaseType::Boolean, e.args[0]->loc, "'not'");
          v = {g.make(Op::Not, v.ex), BaseType::Boolean, ""};
        } else {
          requireNumeric(v, e.args[0]->loc, "unary minus");
          if (e.unaryOp == lang::UnaryOp::Neg) v = {g.neg(v.ex), v.type, ""};
        }
      }
      return a;
    }
    case ExprKind::Binary:
      return translateArrayBinary(e, scope);
    case ExprKind::If:
    case ExprKind::Call:
      if (e.kind == ExprKind::Call) return translateArrayCall(e, scope);
      return applyElementwise(e, scope);
    default:
      return {{}, {translate(e, scope)}};
  }
}

ArrayValue Flattener::translateArrayBinary(const Expr& e, Scope scope) {
  sym::Graph& g = model_.graph;
  using lang::BinaryOp;
  ArrayValue a = translateArray(*e.args[0], scope);
  ArrayValue b = translateArray(*e.args[1], scope);
  auto arith = [&](Op op, const Value& x, const Value& y) -> Value {
    requireNumeric(x, e.args[0]->loc, "arithmetic");
    requireNumeric(y, e.args[1]->loc, "arithmetic");
    BaseType t = (x.type == BaseType::Integer && y.type == BaseType::Integer && op != Op::Div &&
                  op != Op::Pow)
                     ? BaseType::Integer
                     : BaseType::Real;
    return {g.make(op, x.ex, y.ex), t, ""};
  };
  const char* opText = "";
  Op op = Op::Add;
  switch (e.binaryOp) {
    case BinaryOp::Add:
      opText = "+";
      op = Op::Add;
      break;
    case BinaryOp::Sub:
      opText = "-";
      op = Op::Sub;
      break;
    case BinaryOp::Mul:
      opText = "*";
      op = Op::Mul;
      break;
    case BinaryOp::Div:
      opText = "/";
      op = Op::Div;
      break;
    case BinaryOp::Pow:
      opText = "^";
      op = Op::Pow;
      break;
    case BinaryOp::ElemAdd:
      opText = ".+";
      op = Op::Add;
      break;
    case BinaryOp::ElemSub:
      opText = ".-";
      op = Op::Sub;
      break;
    case BinaryOp::ElemMul:
      opText = ".*";
      op = Op::Mul;
      break;
    case BinaryOp::ElemDiv:
      opText = "./";
      op = Op::Div;
      break;
    case BinaryOp::ElemPow:
      opText = ".^";
      op = Op::Pow;
      break;
    default:
      opText = "";
      break;
  }
  auto mismatch = [&](const std::string& hint) {
    return ModelError(e.loc, std::string("dimension mismatch in '") + opText +
                                 "': the left operand is " + sizeText(a.dims) +
                                 " and the right operand " + sizeText(b.dims) + hint);
  };
  // Element by element, a scalar operand applying to every element.
  auto elementwise = [&](auto scalarRule) -> ArrayValue {
    ArrayValue out;
    if (a.scalar() || b.scalar()) {
      out.dims = a.scalar() ? b.dims : a.dims;
      std::size_t n = a.scalar() ? b.elems.size() : a.elems.size();
      for (std::size_t k = 0; k < n; ++k)
        out.elems.push_back(
            scalarRule(a.scalar() ? a.elems[0] : a.elems[k], b.scalar() ? b.elems[0] : b.elems[k]));
      return out;
    }
    if (a.dims != b.dims) throw mismatch("");
    out.dims = a.dims;
    for (std::size_t k = 0; k < a.elems.size(); ++k)
      out.elems.push_back(scalarRule(a.elems[k], b.elems[k]));
    return out;
  };
  auto arithRule = [&](const Value& x, const Value& y) { return arith(op, x, y); };
  if (!isBinaryArith(e.binaryOp) && *opText == '\0') {
    // Relations, 'and', 'or': element by element through the scalar rules.
    return applyElementwise(e, scope);
  }
  switch (e.binaryOp) {
    case BinaryOp::ElemAdd:
    case BinaryOp::ElemSub:
    case BinaryOp::ElemMul:
    case BinaryOp::ElemDiv:
    case BinaryOp::ElemPow:
      return elementwise(arithRule);
    case BinaryOp::Add:
    case BinaryOp::Sub:
      if (a.scalar() != b.scalar())
        throw mismatch(std::string("; use '.") + opText + "' to apply a scalar to every element");
      return elementwise(arithRule);
    case BinaryOp::Div:
      if (!b.scalar()) throw mismatch("; '/' divides by a scalar, './' element by element");
      return elementwise(arithRule);
    case BinaryOp::Mul: {
      if (a.scalar() || b.scalar()) return elementwise(arithRule);
      auto dot = [&](auto left, auto right, int n) {
        Value sum{g.zero(), BaseType::Integer, ""};
        for (int k = 0; k < n; ++k) {
          Value p = arith(Op::Mul, left(k), right(k));
          sum = k == 0 ? p : arith(Op::Add, sum, p);
        }
        return sum;
      };
      ArrayValue out;
      std::size_t na = a.dims.size(), nb = b.dims.size();
      if (na == 1 && nb == 1) {
        if (a.dims[0] != b.dims[0]) throw mismatch("");
        out.elems.push_back(
            dot([&](int k) { return a.elems[k]; }, [&](int k) { return b.elems[k]; }, a.dims[0]));
        return out;
      }
      if (na == 2 && nb == 1) {
        if (a.dims[1] != b.dims[0]) throw mismatch("");
        int n = a.dims[0], m = a.dims[1];
        out.dims = {n};
        for (int i = 0; i < n; ++i)
          out.elems.push_back(
              dot([&](int k) { return a.elems[i * m + k]; }, [&](int k) { return b.elems[k]; }, m));
        return out;
      }
      if (na == 1 && nb == 2) {
        if (a.dims[0] != b.dims[0]) throw mismatch("");
        int n = b.dims[0], m = b.dims[1];
        out.dims = {m};
        for (int j = 0; j < m; ++j)
          out.elems.push_back(
              dot([&](int k) { return a.elems[k]; }, [&](int k) { return b.elems[k * m + j]; }, n));
        return out;
      }
      if (na == 2 && nb == 2) {
        if (a.dims[1] != b.dims[0]) throw mismatch("");
        int n = a.dims[0], m = a.dims[1], p = b.dims[1];
        out.dims = {n, p};
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < p; ++j)
            out.elems.push_back(dot([&](int k) { return a.elems[i * m + k]; },
                                    [&](int k) { return b.elems[k * p + j]; }, m));
        return out;
      }
      throw mismatch("; '*' multiplies vectors and matrices");
    }
    case BinaryOp::Pow: {
      if (a.scalar() && b.scalar()) return elementwise(arithRule);
      if (a.dims.size() != 2 || a.dims[0] != a.dims[1] || !b.scalar())
        throw mismatch(
            "; '^' on an array needs a square matrix and an Integer power (or use '.^')");
      double k = evaluateStructural(b.elems[0].ex, e.args[1]->loc, "the power of a matrix");
      if (k < 0 || k != std::floor(k))
        throw ModelError(e.args[1]->loc, "the power of a matrix must be a non-negative Integer");
      int n = a.dims[0];
      ArrayValue result;
      result.dims = a.dims;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          result.elems.push_back({i == j ? g.one() : g.zero(), BaseType::Integer, ""});
      for (int step = 0; step < static_cast<int>(k); ++step) {
        ArrayValue next;
        next.dims = a.dims;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Value sum = arith(Op::Mul, result.elems[i * n], a.elems[j]);
            for (int q = 1; q < n; ++q)
              sum =
                  arith(Op::Add, sum, arith(Op::Mul, result.elems[i * n + q], a.elems[q * n + j]));
            next.elems.push_back(sum);
          }
        result = std::move(next);
      }
      return result;
    }
    default:
      break;
  }
  return applyElementwise(e, scope);
}

// lhs = rhs between arrays: one scalar equation per element.
void Flattener::addArrayEquation(const lang::Equation& eq, Scope scope,
                                 std::vector<Equation>& out) {
  if (!eq.rhs) throw ModelError(eq.loc, "expected '=' in the equation");
  // (a, b) = f(x) with array outputs: one equation per element of each output.
  if (eq.lhs->kind == ExprKind::Tuple && addRecordEquation(eq, scope, out)) return;
  ArrayValue l = translateArray(*eq.lhs, scope);
  ArrayValue r = translateArray(*eq.rhs, scope);
  if (l.dims != r.dims) {
    throw ModelError(eq.loc, "dimension mismatch in the equation: the left side is " +
                                 sizeText(l.dims) + " and the right side " + sizeText(r.dims) +
                                 " (in '" + arrayWhere(scope) + "')");
  }
  for (std::size_t k = 0; k < l.elems.size(); ++k) {
    const Value& lv = l.elems[k];
    const Value& rv = r.elems[k];
    bool ok = (isNumeric(lv.type) && isNumeric(rv.type)) ||
              (lv.type == rv.type && lv.enumName == rv.enumName);
    if (!ok) {
      throw ModelError(eq.loc, std::string("type mismatch: the left side is ") + typeWord(lv.type) +
                                   " and the right side is " + typeWord(rv.type));
    }
    out.push_back(Equation{lv.ex, rv.ex, eq.loc, scope.inst->path, ""});
  }
}

// for i in range loop ... end for: the body once per value of i, with i a constant.
void Flattener::addForEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out,
                               bool initial) {
  std::vector<Value> values =
      rangeValues(*eq.range, scope, "the range of the for-equation over '" + eq.iterator + "'");
  for (const Value& v : values) {
    bindings_.push_back({eq.iterator, v});
    for (const EquationPtr& inner : eq.branches[0]) addEquation(*inner, scope, out, initial);
    bindings_.pop_back();
  }
}

}  // namespace pneumo::flat::detail
