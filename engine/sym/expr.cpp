#include "engine/sym/expr.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "engine/sym/function.h"
#include "engine/sym/table.h"

namespace pneumo::sym {

namespace {

// Derivative of e = n.op(n.a, n.b, n.c) from the operand derivatives da, db, dc: the
// DERIVATIVE column of the op table (ops.h).
Ex chainRule(Graph& g, Ex e, const Node& n, Ex da, Ex db, Ex dc) {
  const Ex a = n.a, b = n.b;
  const std::uint32_t t = n.symbol;
  switch (n.op) {
#define PNEUMO_SYM_DIFF_CASE(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, RMIN, \
                             PTEXT, UNIT, EVAL, DIFF)                                         \
  case Op::NAME:                                                                              \
    return (DIFF);
    PNEUMO_SYM_OPS(PNEUMO_SYM_DIFF_CASE)
#undef PNEUMO_SYM_DIFF_CASE
  }
  return g.zero();
}

// Binding strength of a node's text (ops.h); a negative constant prints as a unary minus.
int precedence(const Node& n) {
  if (n.op == Op::Const) return std::signbit(n.value) ? 5 : 8;
  return opInfo(n.op).precedence;
}

// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

}  // namespace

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
  if (opInfo(op).commutative && std::pair(!isConst(b), b) < std::pair(!isConst(a), a))
    std::swap(a, b);
  return fold(op, a, b, 0);
}

Ex Graph::ifElse(Ex cond, Ex then, Ex otherwise) { return fold(Op::IfElse, cond, then, otherwise); }

std::uint32_t Graph::addTable(Table t) {
  tables_.push_back(std::make_shared<const Table>(std::move(t)));
  return static_cast<std::uint32_t>(tables_.size() - 1);
}

const Table& Graph::table(std::uint32_t index) const { return *tables_.at(index); }

std::shared_ptr<const Table> Graph::tablePtr(std::uint32_t index) const {
  return tables_.at(index);
}

Ex Graph::lookup(Op op, std::uint32_t index, Ex a, Ex b) {
  if (!isTableOp(op))
    throw std::invalid_argument(std::string("sym: not a table lookup: ") + opName(op));
  const bool twoD = arity(op) == 2;
  double va = 0.0, vb = 0.0;
  // Constant arguments: look the value up now.
  if (isConst(a, &va) && (!twoD || isConst(b, &vb)))
    return constant(tableOp(table(index), op, va, vb));
  return intern(Node{.op = op, .a = a, .b = twoD ? b : 0, .symbol = index});
}

Ex Graph::call(std::shared_ptr<const FunctionProgram> fn, std::uint32_t output,
               std::span<const Ex> args) {
  if (args.size() != fn->numInputs() || output >= fn->numOutputs())
    throw std::invalid_argument("sym: call of '" + fn->name + "' with the wrong arguments");
  return callOnList(std::move(fn), output, args.size(), argumentList(args));
}

Ex Graph::argumentList(std::span<const Ex> args) {
  Ex list = zero_;
  for (std::size_t i = args.size(); i-- > 0;) list = make(Op::Arg, args[i], list);
  return list;
}

Ex Graph::callOnList(std::shared_ptr<const FunctionProgram> fn, std::uint32_t output,
                     std::size_t numArgs, Ex list) {
  if (numArgs != fn->numInputs() || output >= fn->numOutputs())
    throw std::invalid_argument("sym: call of '" + fn->name + "' with the wrong arguments");
  const auto [it, added] = callIndex_.try_emplace(std::pair(fn.get(), output),
                                                  static_cast<std::uint32_t>(callTargets_.size()));
  if (added) callTargets_.push_back({std::move(fn), output});
  return intern(Node{.op = Op::Call, .a = list, .symbol = it->second});
}

void Graph::disownCallsOf(const FunctionProgram* self) {
  for (CallTarget& t : callTargets_) {
    if (t.fn.get() == self)
      t.fn = std::shared_ptr<const FunctionProgram>(std::shared_ptr<const FunctionProgram>(), self);
  }
}

std::vector<Ex> Graph::callArgumentNodes(Ex call) const {
  const Node& n = nodes_[call];
  std::vector<Ex> out;
  const std::size_t count = callTargets_.at(n.symbol).fn->numInputs();
  Ex list = n.a;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(list);
    list = nodes_[list].b;
  }
  return out;
}

Ex Graph::callDerivative(Ex e, Ex da) {
  const CallTarget target = callTargets_.at(nodes_[e].symbol);
  std::vector<Ex> args;
  for (Ex node : callArgumentNodes(e)) args.push_back(nodes_[node].a);
  // The arguments' derivatives: the list da, which ends early (a zero) where the rest have none.
  std::vector<Ex> both = args;
  Ex list = da;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (nodes_[list].op == Op::Arg) {
      both.push_back(nodes_[list].a);
      list = nodes_[list].b;
    } else {
      both.push_back(zero_);
    }
  }
  // One argument with a derivative: the tangent along that argument's unit direction, times the
  // argument's derivative, so that the derivatives with respect to every symbol of that
  // argument share one call (a Jacobian's columns then cost one tangent call, not one each).
  std::size_t varying = 0, which = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!isZero(both[args.size() + i])) ++varying, which = i;
  }
  const Ex seed = both[args.size() + which];
  if (varying == 1) {
    both[args.size() + which] = one_;
    return mul(call(target.fn->tangent(), target.output, both), seed);
  }
  return call(target.fn->tangent(), target.output, both);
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
  // An argument list keeps its elements (its value is only its first).
  if (op == Op::Arg) return intern(Node{.op = op, .a = a, .b = b});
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
    const unsigned mask = opInfo(n.op).diffOperands;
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
        r = isTableOp(n.op)  ? lookup(n.op, n.symbol, a, b)
            : isCallOp(n.op) ? intern(Node{.op = n.op, .a = a, .symbol = n.symbol})
            : k == 1         ? make(n.op, a)
            : k == 2         ? make(n.op, a, b)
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
    } else if (isCallOp(n.op)) {
      std::vector<double> args;
      for (Ex node : callArgumentNodes(x)) args.push_back(value.at(node));
      const CallTarget& target = callTargets_.at(n.symbol);
      v = target.fn->evaluate(args.data(), target.output);
    } else if (n.op != Op::Const) {
      const int k = arity(n.op);
      const double va = value.at(n.a), vb = k >= 2 ? value.at(n.b) : 0.0;
      v = isTableOp(n.op) ? tableOp(table(n.symbol), n.op, va, vb)
                          : applyOp(n.op, va, vb, k >= 3 ? value.at(n.c) : 0.0);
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
    if (isCallOp(n.op)) {
      // name(arguments); a function of several outputs shows which one (name.2(...)).
      const CallTarget& target = callTargets_.at(n.symbol);
      text(target.fn->name.c_str());
      static const char* const kDigits[] = {".1", ".2", ".3", ".4", ".5", ".6", ".7", ".8", ".9"};
      if (target.fn->numOutputs() > 1) text(target.output < 9 ? kDigits[target.output] : ".n");
      text("(");
      bool first = true;
      for (Ex node : callArgumentNodes(item.e)) {
        if (!first) text(", ");
        first = false;
        operand(nodes_[node].a, 0);
      }
      text(")");
      stack.insert(stack.end(), seq.rbegin(), seq.rend());
      continue;
    }
    if (item.parens) text("(");
    const OpInfo& info = opInfo(n.op);
    switch (info.print) {
      case PrintForm::Infix:
        operand(n.a, info.leftMin);
        text(info.printText);
        operand(n.b, info.rightMin);
        break;
      case PrintForm::Prefix:
        text(info.printText);
        operand(n.a, info.leftMin);
        break;
      case PrintForm::Conditional:
        text("if ");
        operand(n.a, 0);
        text(" then ");
        operand(n.b, 0);
        text(" else ");
        operand(n.c, 0);
        break;
      case PrintForm::Call:
      case PrintForm::Leaf:
        text(info.name);
        // A lookup shows which table it reads.
        if (isTableOp(n.op)) {
          text("[");
          text(table(n.symbol).label.c_str());
          text("]");
        }
        text("(");
        operand(n.a, 0);
        if (info.arity == 2) {
          text(", ");
          operand(n.b, 0);
        }
        text(")");
        break;
    }
    if (item.parens) text(")");
    stack.insert(stack.end(), seq.rbegin(), seq.rend());
  }
  return out;
}

}  // namespace pneumo::sym
