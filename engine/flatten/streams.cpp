// Stream variables: inStream() of a connection set as the flow-weighted mix of
// what the other members send out, and the outside stream equations.
#include <algorithm>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

// What member k of a stream connection set sends out: (its outflow rate into the node, the
// stream value).
std::pair<Ex, Ex> Flattener::streamOutflow(std::size_t k, int depth) {
  sym::Graph& g = model_.graph;
  std::size_t v = k / 2;
  Ex flow = g.symbol(valueSymbol(flowOfStream(v)));
  // An inside connector sends out its h_outflow when its flow is negative; an outside
  // connector passes on what enters the enclosing model from further out.
  if (k % 2 == 0) return {g.neg(flow), g.symbol(valueSymbol(v))};
  return {flow, inStreamValue(v, depth + 1)};
}

// The regularised outflows w_k and w_k h_k of a set's members, summed from the front and from
// the back: the others of member i are prefix[i] + suffix[i + 1], so an N-member set costs
// O(N) terms (and its Jacobian O(N) per flow) instead of N sums of N - 1 terms, and no sum of
// others is formed by subtracting a member from the total (which cancels when that member
// carries nearly all the flow).
const Flattener::StreamSums& Flattener::streamSums(std::size_t set, int depth) {
  auto known = streamSums_.find(set);
  if (known != streamSums_.end()) return known->second;
  sym::Graph& g = model_.graph;
  const std::vector<std::size_t>& members = streamSets_.at(set);
  const std::size_t n = members.size();
  std::vector<Ex> weighted(n), weight(n);
  Ex eps = g.constant(1e-7);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [rate, value] = streamOutflow(members[i], depth);
    // w = (rate + sqrt(rate^2 + eps^2))/2, a smooth max(rate, 0), one op (engine/sym/expr.h):
    // where the member draws from the node (rate < 0) it is computed without the sum's
    // cancellation, whose finite differences would drown in rounding.
    weight[i] = g.make(Op::PositiveMax, rate, eps);
    weighted[i] = g.mul(weight[i], value);
  }
  StreamSums sums;
  sums.weightedPrefix.assign(n + 1, g.zero());
  sums.weightPrefix.assign(n + 1, g.zero());
  sums.weightedSuffix.assign(n + 1, g.zero());
  sums.weightSuffix.assign(n + 1, g.zero());
  for (std::size_t i = 0; i < n; ++i) {
    sums.weightedPrefix[i + 1] = g.add(sums.weightedPrefix[i], weighted[i]);
    sums.weightPrefix[i + 1] = g.add(sums.weightPrefix[i], weight[i]);
    sums.weightedSuffix[n - 1 - i] = g.add(weighted[n - 1 - i], sums.weightedSuffix[n - i]);
    sums.weightSuffix[n - 1 - i] = g.add(weight[n - 1 - i], sums.weightSuffix[n - i]);
  }
  return streamSums_.emplace(set, std::move(sums)).first->second;
}

// What the members of element key's connection set other than key send out, mixed by
// Modelica's rule with the flows regularised so that it stays defined at zero flow:
// the single value itself for a two-member set, nullopt when key is alone.
std::optional<Ex> Flattener::mixOfOthers(std::size_t key, int depth) {
  sym::Graph& g = model_.graph;
  const std::size_t set = streamSetOf_.at(key);
  const std::vector<std::size_t>& members = streamSets_.at(set);
  if (members.size() < 2) return std::nullopt;
  const std::size_t i =
      static_cast<std::size_t>(std::find(members.begin(), members.end(), key) - members.begin());
  if (members.size() == 2) return streamOutflow(members[1 - i], depth).second;
  const StreamSums& sums = streamSums(set, depth);
  return g.div(g.add(sums.weightedPrefix[i], sums.weightedSuffix[i + 1]),
               g.add(sums.weightPrefix[i], sums.weightSuffix[i + 1]));
}

// inStream(v) for the stream variable v of a connector: the mix over its connection set
// (the connector as an inside element, seen from above), or its own value when unconnected.
Ex Flattener::inStreamValue(std::size_t var, int depth) {
  if (depth > 100)
    throw ModelError(model_.variables[var].loc,
                     "inStream() of '" + model_.variables[var].name + "' recurses without end");
  auto memo = inStreamMemo_.find(var);
  if (memo != inStreamMemo_.end()) return memo->second;
  std::size_t key = var * 2;
  std::optional<Ex> mix = streamSetOf_.count(key) ? mixOfOthers(key, depth) : std::nullopt;
  return inStreamMemo_[var] = mix ? *mix : model_.graph.symbol(valueSymbol(var));
}

// The stream value that an outside connector (element key) passes into its enclosing
// model's connection set.
Ex Flattener::outsideStreamValue(std::size_t key) {
  std::optional<Ex> mix = mixOfOthers(key, 0);
  return mix ? *mix : model_.graph.symbol(inStreamSymbol(key / 2));
}

void Flattener::addOutsideStreamEquations() {
  sym::Graph& g = model_.graph;
  for (const auto& o : outsideStreams_) {
    std::size_t v = o.key / 2;
    model_.equations.push_back(Equation{g.symbol(valueSymbol(v)), outsideStreamValue(o.key), o.loc,
                                        o.origin, "connect (stream)"});
  }
}

// The flow variable in the same connector as stream variable v.
std::size_t Flattener::flowOfStream(std::size_t v) {
  Instance* leaf = leaves_[v];
  for (auto& sibling : leaf->parent->children) {
    if (sibling->isBuiltin && sibling->connector == ConnectorKind::Flow)
      return static_cast<std::size_t>(sibling->var);
  }
  throw ModelError(leaf->loc, "the connector of stream variable '" + model_.variables[v].name +
                                  "' has no flow variable");
}

void Flattener::resolveInStreams() {
  sym::Graph& g = model_.graph;
  std::unordered_map<sym::SymbolId, Ex> map;
  for (std::size_t v = 0; v < model_.variables.size(); ++v) {
    if (model_.variables[v].isStream) map[inStreamSymbol(v)] = g.symbol(inStreamSymbol(v));
  }
  if (map.empty()) return;
  // Only the placeholders that occur need values.
  bool any = false;
  auto uses = [&](Ex e) {
    for (sym::SymbolId s : g.symbols(e)) {
      if (isInStreamSymbol(s)) return true;
    }
    return false;
  };
  for (const Equation& eq : model_.equations) any = any || uses(eq.lhs) || uses(eq.rhs);
  for (const Equation& eq : model_.initialEquations) any = any || uses(eq.lhs) || uses(eq.rhs);
  if (!any) return;
  for (auto& [s, e] : map) e = inStreamValue(s - kInStreamBase, 0);
  auto apply = [&](Ex& e) { e = g.substitute(e, map); };
  for (Equation& eq : model_.equations) apply(eq.lhs), apply(eq.rhs);
  for (Equation& eq : model_.initialEquations) apply(eq.lhs), apply(eq.rhs);
  for (Relation& r : model_.relations) apply(r.a), apply(r.b);
  for (Assertion& a : model_.assertions) apply(a.condition);
  for (WhenClause& w : model_.whenClauses) {
    for (WhenBranch& b : w.branches) {
      for (Ex& c : b.conditions) apply(c);
      for (WhenAction& a : b.actions) apply(a.value);
    }
  }
}

}  // namespace pneumo::flat::detail
