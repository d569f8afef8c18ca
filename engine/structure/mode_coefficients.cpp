// Coefficients that vanish in some mode (mode_coefficients.h).
#include "engine/structure/mode_coefficients.h"

#include <unordered_map>
#include <vector>

namespace pneumo::structure {

using sym::Ex;
using sym::Graph;
using sym::Op;

namespace {

// More distinct conditions than this are not enumerated (2^6 foldings at most).
constexpr std::size_t kMaxModeConditions = 6;

// c with each if-expression whose condition is in choice replaced by the branch chosen, folded
// again by the graph's construction rules (0 * x = 0, if true then a else b = a, ...).
Ex choose(Graph& g, Ex c, const std::vector<Ex>& order,
          const std::unordered_map<Ex, bool>& choice) {
  std::unordered_map<Ex, Ex> now;
  auto mapped = [&](Ex e) {
    auto it = now.find(e);
    return it == now.end() ? e : it->second;
  };
  for (Ex e : order) {
    const sym::Node n = g.node(e);
    const int arity = sym::arity(n.op);
    if (arity == 0) continue;
    if (n.op == Op::IfElse) {
      auto it = choice.find(n.a);
      if (it != choice.end()) {
        now[e] = mapped(it->second ? n.b : n.c);
        continue;
      }
    }
    const Ex a = mapped(n.a), b = arity > 1 ? mapped(n.b) : 0, k = arity > 2 ? mapped(n.c) : 0;
    if (a == n.a && b == n.b && k == n.c) continue;
    if (sym::isTableOp(n.op)) {
      now[e] = g.lookup(n.op, n.symbol, a, b);
    } else if (n.op == Op::IfElse) {
      now[e] = g.ifElse(a, b, k);
    } else {
      now[e] = arity == 1 ? g.make(n.op, a) : g.make(n.op, a, b);
    }
  }
  return mapped(c);
}

}  // namespace

bool vanishesInSomeMode(Graph& g, Ex c) {
  if (g.isZero(c)) return true;
  const Ex roots[] = {c};
  const std::vector<Ex> order = g.topoOrder(roots);
  std::vector<Ex> conditions;
  bool zeroBranch = false;
  for (Ex e : order) {
    const sym::Node& n = g.node(e);
    if (n.op != Op::IfElse) continue;
    zeroBranch = zeroBranch || g.isZero(n.b) || g.isZero(n.c);
    bool known = false;
    for (Ex k : conditions) known = known || k == n.a;
    if (!known) conditions.push_back(n.a);
  }
  if (conditions.empty()) return false;
  if (conditions.size() > kMaxModeConditions) return zeroBranch;
  std::unordered_map<Ex, bool> choice;
  for (unsigned mask = 0; mask < (1u << conditions.size()); ++mask) {
    for (std::size_t k = 0; k < conditions.size(); ++k) choice[conditions[k]] = (mask >> k) & 1u;
    if (g.isZero(choose(g, c, order, choice))) return true;
  }
  return false;
}

}  // namespace pneumo::structure
