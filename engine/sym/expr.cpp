#include "engine/sym/expr.h"

#include "engine/sym/table.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <unordered_set>
#include <utility>

namespace pneumo::sym {

namespace {

constexpr const char* kOpNames[] = {
    "const", "symbol", "-",    "+",     "-",    "*",     "/",    "^",    "sqrt", "exp",
    "log",   "log10",  "sin",  "cos",   "tan",  "asin",  "acos", "atan", "sinh", "cosh",
    "tanh",  "abs",    "sign", "floor", "ceil", "atan2", "min",  "max",  "positiveMax",
    "<",     "<=",     ">",    ">=",    "==",   "<>",    "and",  "or",   "not",  "if",   "homotopy",
    "table1D", "table1DSlope", "table2D", "table2DdX", "table2DdY", "table2DdXY",
};
static_assert(std::size(kOpNames) == static_cast<std::size_t>(Op::Table2DdXY) + 1);

bool isCommutative(Op op) {
  switch (op) {
    case Op::Add:
    case Op::Mul:
    case Op::Eq:
    case Op::Ne:
    case Op::And:
    case Op::Or:
      return true;
    default:
      return false;
  }
}

// Bit i is set when the derivative of the op needs the derivative of operand i.
unsigned diffOperandMask(Op op) {
  switch (op) {
    case Op::Const:
    case Op::Symbol:
    case Op::Sign:
    case Op::Floor:
    case Op::Ceil:
    case Op::Lt:
    case Op::Le:
    case Op::Gt:
    case Op::Ge:
    case Op::Eq:
    case Op::Ne:
    case Op::And:
    case Op::Or:
    case Op::Not:
    case Op::Table1DSlope:
    case Op::Table2DdXY:
      return 0u;
    case Op::Table2DdX:
      return 2u;
    case Op::Table2DdY:
      return 1u;
    case Op::IfElse:
      return 6u;
    default:
      return arity(op) == 1 ? 1u : 3u;
  }
}

// Derivative of e = n.op(n.a, n.b, n.c) from the operand derivatives da, db, dc.
Ex chainRule(Graph& g, Ex e, const Node& n, Ex da, Ex db, Ex dc) {
  const Ex a = n.a, b = n.b;
  switch (n.op) {
    case Op::Neg:
      return g.neg(da);
    case Op::Add:
      return g.add(da, db);
    case Op::Sub:
      return g.sub(da, db);
    case Op::Mul:
      return g.add(g.mul(da, b), g.mul(a, db));
    case Op::Div:
      return g.div(g.sub(da, g.mul(e, db)), b);
    case Op::Pow:
      // Power rule when the exponent is locally constant (also valid for a < 0).
      if (g.isZero(db)) return g.mul(g.mul(b, g.pow(a, g.sub(b, g.one()))), da);
      if (g.isZero(da)) return g.mul(g.mul(e, g.make(Op::Log, a)), db);
      return g.mul(e, g.add(g.mul(db, g.make(Op::Log, a)), g.div(g.mul(b, da), a)));
    case Op::Sqrt:
      return g.div(da, g.mul(g.constant(2.0), e));
    case Op::Exp:
      return g.mul(e, da);
    case Op::Log:
      return g.div(da, a);
    case Op::Log10:
      return g.div(da, g.mul(a, g.constant(std::numbers::ln10)));
    case Op::Sin:
      return g.mul(g.make(Op::Cos, a), da);
    case Op::Cos:
      return g.neg(g.mul(g.make(Op::Sin, a), da));
    case Op::Tan:
      return g.mul(g.add(g.one(), g.mul(e, e)), da);
    case Op::Asin:
      return g.div(da, g.make(Op::Sqrt, g.sub(g.one(), g.mul(a, a))));
    case Op::Acos:
      return g.neg(g.div(da, g.make(Op::Sqrt, g.sub(g.one(), g.mul(a, a)))));
    case Op::Atan:
      return g.div(da, g.add(g.one(), g.mul(a, a)));
    case Op::Sinh:
      return g.mul(g.make(Op::Cosh, a), da);
    case Op::Cosh:
      return g.mul(g.make(Op::Sinh, a), da);
    case Op::Tanh:
      return g.mul(g.sub(g.one(), g.mul(e, e)), da);
    case Op::Abs:
      return g.mul(g.make(Op::Sign, a), da);
    case Op::Atan2:
      // atan2(y, x): (x dy - y dx) / (x^2 + y^2).
      return g.div(g.sub(g.mul(b, da), g.mul(a, db)), g.add(g.mul(a, a), g.mul(b, b)));
    case Op::Min:
      return g.ifElse(g.make(Op::Lt, a, b), da, db);
    // At a tie max follows its first operand and min its second, so that
    // max(a, b) - min(a, b) differentiates like a - b (as in an orifice's p_up - p_dn).
    case Op::Max:
      return g.ifElse(g.make(Op::Ge, a, b), da, db);
    // d/dx = w/r and d/deps = eps/(2 r) with r = sqrt(x^2 + eps^2): exact on both branches,
    // without the cancellation of (1 + x/r)/2 for x < 0.
    case Op::PositiveMax: {
      Ex r = g.make(Op::Sqrt, g.add(g.mul(a, a), g.mul(b, b)));
      return g.div(g.add(g.mul(e, da), g.mul(g.mul(g.constant(0.5), b), db)), r);
    }
    case Op::IfElse:
      return g.ifElse(a, db, dc);
    case Op::Homotopy:
      return g.make(Op::Homotopy, da, db);
    // Piecewise-linear (bilinear) tables: their slopes are tables too.
    case Op::Table1D:
      return g.mul(g.lookup(Op::Table1DSlope, n.symbol, a), da);
    case Op::Table2D:
      return g.add(g.mul(g.lookup(Op::Table2DdX, n.symbol, a, b), da),
                   g.mul(g.lookup(Op::Table2DdY, n.symbol, a, b), db));
    case Op::Table2DdX:
      return g.mul(g.lookup(Op::Table2DdXY, n.symbol, a, b), db);
    case Op::Table2DdY:
      return g.mul(g.lookup(Op::Table2DdXY, n.symbol, a, b), da);
    case Op::Table1DSlope:
    case Op::Table2DdXY:
      return g.zero();
    case Op::Const:
    case Op::Symbol:
    case Op::Sign:
    case Op::Floor:
    case Op::Ceil:
    case Op::Lt:
    case Op::Le:
    case Op::Gt:
    case Op::Ge:
    case Op::Eq:
    case Op::Ne:
    case Op::And:
    case Op::Or:
    case Op::Not:
      break;
  }
  // Leaves, piecewise-constant ops, relations and logic.
  return g.zero();
}

// Binding strength of a node's text: 8 primary, 7 ^, 6 * and /, 5 + - and
// unary minus, 4 relations, 3 not, 2 and, 1 or, 0 if-expression.
int precedence(const Node& n) {
  switch (n.op) {
    case Op::Const:
      return std::signbit(n.value) ? 5 : 8;
    case Op::Neg:
    case Op::Add:
    case Op::Sub:
      return 5;
    case Op::Mul:
    case Op::Div:
      return 6;
    case Op::Pow:
      return 7;
    case Op::Not:
      return 3;
    case Op::And:
      return 2;
    case Op::Or:
      return 1;
    case Op::IfElse:
      return 0;
    default:
      return isRelation(n.op) ? 4 : 8;
  }
}

// Text of an infix operator (null for other ops) and the least precedence its
// operands may have without parentheses (Modelica: ^ takes primaries, and
// relations do not chain).
struct Infix {
  const char* text;
  int leftMin, rightMin;
};

Infix infix(Op op) {
  switch (op) {
    case Op::Add:
      return {" + ", 5, 6};
    case Op::Sub:
      return {" - ", 5, 6};
    case Op::Mul:
      return {"*", 6, 7};
    case Op::Div:
      return {"/", 6, 7};
    case Op::Pow:
      return {"^", 8, 8};
    case Op::Lt:
      return {" < ", 5, 5};
    case Op::Le:
      return {" <= ", 5, 5};
    case Op::Gt:
      return {" > ", 5, 5};
    case Op::Ge:
      return {" >= ", 5, 5};
    case Op::Eq:
      return {" == ", 5, 5};
    case Op::Ne:
      return {" <> ", 5, 5};
    case Op::And:
      return {" and ", 2, 3};
    case Op::Or:
      return {" or ", 1, 2};
    default:
      return {nullptr, 0, 0};
  }
}

// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

}  // namespace

int arity(Op op) {
  switch (op) {
    case Op::Const:
    case Op::Symbol:
      return 0;
    case Op::Atan2:
    case Op::Homotopy:
    case Op::Table2D:
    case Op::Table2DdX:
    case Op::Table2DdY:
    case Op::Table2DdXY:
    case Op::Min:
    case Op::Max:
    case Op::PositiveMax:
    case Op::Add:
    case Op::Sub:
    case Op::Mul:
    case Op::Div:
    case Op::Pow:
    case Op::Lt:
    case Op::Le:
    case Op::Gt:
    case Op::Ge:
    case Op::Eq:
    case Op::Ne:
    case Op::And:
    case Op::Or:
      return 2;
    case Op::IfElse:
      return 3;
    default:
      return 1;
  }
}

const char* opName(Op op) { return kOpNames[static_cast<std::size_t>(op)]; }

bool isRelation(Op op) { return op >= Op::Lt && op <= Op::Ne; }

bool isTableOp(Op op) { return op >= Op::Table1D && op <= Op::Table2DdXY; }

std::size_t Graph::NodeHash::operator()(const Node& n) const {
  std::uint64_t h = static_cast<std::uint64_t>(n.op);
  for (std::uint64_t v : {std::uint64_t{n.a}, std::uint64_t{n.b}, std::uint64_t{n.c},
                          std::bit_cast<std::uint64_t>(n.value), std::uint64_t{n.symbol}}) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  }
  return static_cast<std::size_t>(h);
}

// Constants compare by bit pattern, so 0.0 and -0.0 (and NaNs) stay distinct.
bool Graph::NodeEq::operator()(const Node& x, const Node& y) const {
  return x.op == y.op && x.a == y.a && x.b == y.b && x.c == y.c &&
         std::bit_cast<std::uint64_t>(x.value) == std::bit_cast<std::uint64_t>(y.value) &&
         x.symbol == y.symbol;
}

Graph::Graph() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

Ex Graph::intern(const Node& n) {
  const auto [it, inserted] = index_.try_emplace(n, static_cast<Ex>(nodes_.size()));
  if (inserted) nodes_.push_back(n);
  return it->second;
}

Ex Graph::constant(double v) { return intern(Node{.op = Op::Const, .value = v}); }

Ex Graph::symbol(SymbolId id) { return intern(Node{.op = Op::Symbol, .symbol = id}); }

Ex Graph::make(Op op, Ex a) {
  if (arity(op) != 1) throw std::invalid_argument(std::string("sym: not unary: ") + opName(op));
  return fold(op, a, 0, 0);
}

Ex Graph::make(Op op, Ex a, Ex b) {
  if (arity(op) != 2) throw std::invalid_argument(std::string("sym: not binary: ") + opName(op));
  // Commutative operands in canonical order: constants first, then by id.
  if (isCommutative(op) && std::pair(!isConst(b), b) < std::pair(!isConst(a), a)) std::swap(a, b);
  return fold(op, a, b, 0);
}

Ex Graph::ifElse(Ex cond, Ex then, Ex otherwise) { return fold(Op::IfElse, cond, then, otherwise); }

std::uint32_t Graph::addTable(Table t) {
  tables_.push_back(std::make_shared<const Table>(std::move(t)));
  return static_cast<std::uint32_t>(tables_.size() - 1);
}

const Table& Graph::table(std::uint32_t index) const { return *tables_.at(index); }

std::shared_ptr<const Table> Graph::tablePtr(std::uint32_t index) const { return tables_.at(index); }

Ex Graph::lookup(Op op, std::uint32_t index, Ex a, Ex b) {
  if (!isTableOp(op)) throw std::invalid_argument(std::string("sym: not a table lookup: ") + opName(op));
  const bool twoD = op >= Op::Table2D;
  double va = 0.0, vb = 0.0;
  // Constant arguments: look the value up now.
  if (isConst(a, &va) && (!twoD || isConst(b, &vb))) return constant(tableOp(table(index), op, va, vb));
  return intern(Node{.op = op, .a = a, .b = twoD ? b : 0, .symbol = index});
}

bool Graph::isConst(Ex e, double* v) const {
  const Node& n = nodes_[e];
  if (n.op != Op::Const) return false;
  if (v) *v = n.value;
  return true;
}

bool Graph::isZero(Ex e) const {
  double v;
  return isConst(e, &v) && v == 0.0;
}

// Folds constants and applies identities; interns the node when neither applies.
Ex Graph::fold(Op op, Ex a, Ex b, Ex c) {
  const int n = arity(op);
  // All operands constant: evaluate now, unless that turns finite numbers into a
  // NaN or infinity, which stays in the graph so evaluation reports it.
  double va = 0.0, vb = 0.0, vc = 0.0;
  if (isConst(a, &va) && (n < 2 || isConst(b, &vb)) && (n < 3 || isConst(c, &vc))) {
    const double r = applyOp(op, va, vb, vc);
    const bool finiteIn = std::isfinite(va) && std::isfinite(vb) && std::isfinite(vc);
    if (std::isfinite(r) || !finiteIn) return constant(r);
  }
  // Copies: the constructors below may grow nodes_.
  const Node na = nodes_[a], nb = nodes_[b];
  auto isValue = [&](Ex e, double want) {
    double v;
    return isConst(e, &v) && v == want;
  };
  switch (op) {
    case Op::Neg:
      if (na.op == Op::Neg) return na.a;
      if (na.op == Op::Sub) return sub(na.b, na.a);
      break;
    case Op::Add:
      if (isZero(a)) return b;
      if (isZero(b)) return a;
      if (nb.op == Op::Neg) return sub(a, nb.a);
      if (na.op == Op::Neg) return sub(b, na.a);
      break;
    case Op::Sub:
      if (isZero(b)) return a;
      if (isZero(a)) return neg(b);
      if (a == b) return zero_;
      if (nb.op == Op::Neg) return add(a, nb.a);
      break;
    case Op::Mul:
      if (isZero(a) || isZero(b)) return zero_;
      if (isValue(a, 1.0)) return b;
      if (isValue(b, 1.0)) return a;
      if (isValue(a, -1.0)) return neg(b);
      break;
    case Op::Div:
      if (isValue(b, 1.0)) return a;
      if (isZero(a) && !isConst(b)) return zero_;
      break;
    case Op::Pow:
      if (isValue(b, 1.0)) return a;
      if (isZero(b)) return one_;
      break;
    case Op::IfElse:
      if (isConst(a, &va)) return va != 0.0 ? b : c;
      if (b == c) return b;
      break;
    default:
      break;
  }
  return intern(Node{.op = op, .a = a, .b = b, .c = c});
}

Ex Graph::diff(Ex e, SymbolId wrt) {
  // Operands are always older than their users, so nodes below the symbol's own node cannot
  // contain it: their derivative is zero without a walk or a memo entry.
  const auto found = index_.find(Node{.op = Op::Symbol, .symbol = wrt});
  if (found == index_.end()) return zero_;
  const Ex first = found->second;
  if (e < first) return zero_;
  auto& memo = diffCache_[wrt];
  const auto known = [&](Ex x) { return x < first || memo.contains(x); };
  // Post-order walk; a frame is expanded once its operands have been pushed.
  std::vector<std::pair<Ex, bool>> stack{{e, false}};
  while (!stack.empty()) {
    const auto [x, expanded] = stack.back();
    if (!expanded && known(x)) {
      stack.pop_back();
      continue;
    }
    const Node n = nodes_[x];
    const Ex operands[3] = {n.a, n.b, n.c};
    const unsigned mask = diffOperandMask(n.op);
    if (!expanded) {
      stack.back().second = true;
      for (int i = 2; i >= 0; --i) {
        if ((mask >> i & 1u) && !known(operands[i])) stack.emplace_back(operands[i], false);
      }
      continue;
    }
    stack.pop_back();
    Ex d[3] = {zero_, zero_, zero_};
    bool allZero = true;
    for (int i = 0; i < 3; ++i) {
      if ((mask >> i & 1u) && operands[i] >= first) {
        d[i] = memo.at(operands[i]);
        allZero = allZero && isZero(d[i]);
      }
    }
    Ex r = zero_;
    if (n.op == Op::Symbol) {
      r = n.symbol == wrt ? one_ : zero_;
    } else if (!allZero) {
      r = chainRule(*this, x, n, d[0], d[1], d[2]);
    }
    memo.emplace(x, r);
  }
  return memo.at(e);
}

namespace {

// Visited marks of the graph walks (topoOrder, symbols): one stamp per node, and a walk's
// nodes are those stamped with the value it gets here, so no set is hashed or allocated per
// walk (structure compilation walks small expressions many thousand times). Per thread, so
// graphs in different threads never share them; stamps of earlier walks, on this graph or
// another, never equal a new one.
std::vector<std::uint32_t>& visitMarks(std::size_t nodes, std::uint32_t& now) {
  thread_local std::vector<std::uint32_t> stamp;
  thread_local std::uint32_t current = 0;
  if (++current == 0) {
    std::fill(stamp.begin(), stamp.end(), 0u);
    current = 1;
  }
  if (stamp.size() < nodes) stamp.resize(nodes, 0u);
  now = current;
  return stamp;
}

}  // namespace

Ex Graph::substitute(Ex e, const std::unordered_map<SymbolId, Ex>& bySymbol) {
  // Image of each node of e, indexed by node: every operand precedes its users in the
  // topological order, so each entry read was written by this call (no clearing needed).
  thread_local std::vector<Ex> image;
  const std::vector<Ex> order = topoOrder({&e, 1});
  if (image.size() < nodes_.size()) image.resize(nodes_.size());
  for (Ex x : order) {
    const Node n = nodes_[x];
    Ex r = x;
    if (n.op == Op::Symbol) {
      if (const auto it = bySymbol.find(n.symbol); it != bySymbol.end()) r = it->second;
    } else if (n.op != Op::Const) {
      // Rebuild only when an operand changed, so simplifications can fire.
      const int k = arity(n.op);
      const Ex a = image[n.a];
      const Ex b = k >= 2 ? image[n.b] : 0;
      const Ex c = k >= 3 ? image[n.c] : 0;
      if (a != n.a || b != n.b || c != n.c) {
        r = isTableOp(n.op) ? lookup(n.op, n.symbol, a, b)
            : k == 1        ? make(n.op, a)
            : k == 2        ? make(n.op, a, b)
                            : ifElse(a, b, c);
      }
    }
    image[x] = r;
  }
  return image[e];
}

std::vector<SymbolId> Graph::symbols(Ex e) const {
  // Hash-consing makes each symbol a single node, so no duplicates arise. A plain depth-first
  // walk with the visit marks of topoOrder; the order of the nodes is not needed here.
  std::uint32_t now = 0;
  std::vector<std::uint32_t>& stamp = visitMarks(nodes_.size(), now);
  thread_local std::vector<Ex> stack;
  std::vector<SymbolId> out;
  stamp[e] = now;
  stack.push_back(e);
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    stack.pop_back();
    if (n.op == Op::Symbol) out.push_back(n.symbol);
    const Ex operands[3] = {n.a, n.b, n.c};
    for (int i = 0; i < arity(n.op); ++i) {
      if (stamp[operands[i]] != now) {
        stamp[operands[i]] = now;
        stack.push_back(operands[i]);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool Graph::dependsOn(Ex e, SymbolId id) const {
  const auto found = index_.find(Node{.op = Op::Symbol, .symbol = id});
  if (found == index_.end()) return false;
  // Operands are always older than their users, so nodes below the symbol's id
  // cannot contain it.
  const Ex s = found->second;
  std::unordered_set<Ex> seen{e};
  std::vector<Ex> stack{e};
  while (!stack.empty()) {
    const Ex x = stack.back();
    stack.pop_back();
    if (x == s) return true;
    const Node& n = nodes_[x];
    const Ex operands[3] = {n.a, n.b, n.c};
    for (int i = 0; i < arity(n.op); ++i) {
      if (operands[i] >= s && seen.insert(operands[i]).second) stack.push_back(operands[i]);
    }
  }
  return false;
}

std::vector<Ex> Graph::topoOrder(std::span<const Ex> roots) const {
  std::uint32_t now = 0;
  std::vector<std::uint32_t>& stamp = visitMarks(nodes_.size(), now);
  std::vector<Ex> order;
  // A frame is expanded once its operands have been pushed above it (the stack's storage is
  // kept from call to call; it is empty between calls).
  thread_local std::vector<std::pair<Ex, bool>> stack;
  for (Ex root : roots) {
    stack.emplace_back(root, false);
    while (!stack.empty()) {
      const auto [x, expanded] = stack.back();
      if (expanded) {
        stack.pop_back();
        order.push_back(x);
        continue;
      }
      if (stamp[x] == now) {
        stack.pop_back();
        continue;
      }
      stamp[x] = now;
      stack.back().second = true;
      const Node& n = nodes_[x];
      const Ex operands[3] = {n.a, n.b, n.c};
      for (int i = arity(n.op) - 1; i >= 0; --i) {
        if (stamp[operands[i]] != now) stack.emplace_back(operands[i], false);
      }
    }
  }
  return order;
}

double Graph::evaluate(Ex e, const std::function<double(SymbolId)>& symbolValue) const {
  std::unordered_map<Ex, double> value;
  for (Ex x : topoOrder({&e, 1})) {
    const Node& n = nodes_[x];
    double v = n.value;
    if (n.op == Op::Symbol) {
      v = symbolValue(n.symbol);
    } else if (n.op != Op::Const) {
      const int k = arity(n.op);
      const double va = value.at(n.a), vb = k >= 2 ? value.at(n.b) : 0.0;
      v = isTableOp(n.op) ? tableOp(table(n.symbol), n.op, va, vb) : applyOp(n.op, va, vb, k >= 3 ? value.at(n.c) : 0.0);
    }
    value.emplace(x, v);
  }
  return value.at(e);
}

std::string Graph::toString(Ex e, const std::function<std::string(SymbolId)>& symbolName) const {
  // Work items: literal text, or a node to print (in parentheses when asked).
  struct Item {
    const char* text;
    Ex e;
    bool parens;
  };
  std::string out;
  std::vector<Item> stack{{nullptr, e, false}};
  std::vector<Item> seq;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    if (item.text) {
      out += item.text;
      continue;
    }
    const Node& n = nodes_[item.e];
    if (n.op == Op::Const) {
      if (item.parens) out += '(';
      appendNumber(out, n.value);
      if (item.parens) out += ')';
      continue;
    }
    if (n.op == Op::Symbol) {
      out += symbolName(n.symbol);
      continue;
    }
    // Lay out this node's pieces in reading order, then push them reversed.
    seq.clear();
    auto text = [&](const char* t) { seq.push_back({t, 0, false}); };
    auto operand = [&](Ex x, int minPrec) {
      seq.push_back({nullptr, x, precedence(nodes_[x]) < minPrec});
    };
    if (item.parens) text("(");
    if (const Infix in = infix(n.op); in.text) {
      operand(n.a, in.leftMin);
      text(in.text);
      operand(n.b, in.rightMin);
    } else if (n.op == Op::Neg) {
      text("-");
      operand(n.a, 6);
    } else if (n.op == Op::Not) {
      text("not ");
      operand(n.a, 4);
    } else if (n.op == Op::IfElse) {
      text("if ");
      operand(n.a, 0);
      text(" then ");
      operand(n.b, 0);
      text(" else ");
      operand(n.c, 0);
    } else {
      text(opName(n.op));
      // A lookup shows which table it reads.
      if (isTableOp(n.op)) {
        text("[");
        text(table(n.symbol).label.c_str());
        text("]");
      }
      text("(");
      operand(n.a, 0);
      if (arity(n.op) == 2) {
        text(", ");
        operand(n.b, 0);
      }
      text(")");
    }
    if (item.parens) text(")");
    stack.insert(stack.end(), seq.rbegin(), seq.rend());
  }
  return out;
}

}  // namespace pneumo::sym
