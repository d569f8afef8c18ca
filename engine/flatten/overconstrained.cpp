// Overconstrained connections (Modelica 3.6, section 9.4). A record (or type) that declares a
// function equalityConstraint is overdetermined: it holds more variables than it has degrees of
// freedom (an orientation as {cos, sin}). Its instances in connectors are the nodes of the
// virtual connection graph; connect() gives optional edges, Connections.branch(a, b) required
// ones (a component's own kinematic relation), Connections.root(a) definite roots and
// Connections.potentialRoot(a, priority) candidates. Each subgraph becomes spanning trees, one
// per definite root (or rooted at its potential root of the lowest priority when it has no
// definite one); a connect() edge the trees leave out (it closes a loop) does not equate the
// record's variables but adds 0 = equalityConstraint(a, b), its residues. Connections.isRoot(a)
// and Connections.rooted(a) are Booleans known when the model is translated. The graph is built
// once, when the first of them is asked for or when a connection joins an overdetermined
// record; models without one are untouched.
#include <algorithm>
#include <functional>
#include <numeric>

#include "engine/flatten/flattener.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

struct ConnectionGraph {
  struct Edge {
    std::size_t a, b;
    bool required;
    SourceLoc loc;
  };
  std::map<const Instance*, std::size_t> index;
  std::vector<Instance*> nodes;
  std::vector<Edge> edges;
  std::vector<bool> definite;
  std::vector<std::optional<double>> potential;
  std::vector<SourceLoc> rootLoc;
  std::vector<bool> selected;  // a root of a spanning tree
  std::vector<int> depth;      // edges from the root along the trees (-1: no root reached)
  // Pairs of records whose connect() edges the trees keep or leave out.
  std::set<std::pair<const Instance*, const Instance*>> kept, broken;
  // Each broken pair once, in the order of the connections, with where it was written.
  std::vector<std::pair<std::pair<const Instance*, const Instance*>, Edge>> brokenList;

  std::size_t node(Instance* inst) {
    auto [it, added] = index.emplace(inst, nodes.size());
    if (added) {
      nodes.push_back(inst);
      definite.push_back(false);
      potential.emplace_back();
      rootLoc.emplace_back();
    }
    return it->second;
  }
};

namespace {

bool isConnectionsStatement(const std::string& fn) {
  return fn == "Connections.branch" || fn == "Connections.root" ||
         fn == "Connections.potentialRoot" || fn == "Connections.uniqueRoot" ||
         fn == "Connections.uniqueRootIndices";
}

bool buildsGraph(const lang::Equation& eq) {
  if (eq.kind == EquationKind::Connect) return true;
  if (eq.kind == EquationKind::Call) return isConnectionsStatement(eq.lhs->ref.str());
  if (eq.kind != EquationKind::If && eq.kind != EquationKind::For) return false;
  for (const auto& branch : eq.branches)
    for (const EquationPtr& inner : branch)
      if (buildsGraph(*inner)) return true;
  return false;
}

std::pair<const Instance*, const Instance*> pairOf(const Instance* a, const Instance* b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

}  // namespace

bool Flattener::isOverdetermined(Instance& inst) {
  if (inst.isBuiltin || !inst.cls) return false;
  if (inst.cls->restriction != lang::Restriction::Record &&
      inst.cls->restriction != lang::Restriction::Type)
    return false;
  ClassDef* fn = memberClass(inst.cls, "equalityConstraint");
  return fn && fn->restriction == lang::Restriction::Function;
}

// The overdetermined records of a connector (itself, or components at any depth), by their
// names relative to it.
void Flattener::overdeterminedParts(Instance& c, const std::string& prefix,
                                    std::vector<std::pair<std::string, Instance*>>& out) {
  if (isOverdetermined(c)) {
    out.push_back({prefix, &c});
    return;
  }
  for (auto& child : c.children) {
    if (!child->isBuiltin)
      overdeterminedParts(*child, prefix.empty() ? child->name : prefix + "." + child->name, out);
  }
}

// The record a Connections operator names: one overdetermined record in a connector.
Instance* Flattener::connectionsArgument(const Expr& call, std::size_t k, Scope scope) {
  const std::string fn = call.ref.str();
  if (call.args.size() <= k || call.args[k]->kind != ExprKind::Ref) {
    throw ModelError(call.loc, fn + "() takes the overdetermined record of a connector, e.g. " +
                                   fn + "(frame_a.R)");
  }
  const ComponentRef& ref = call.args[k]->ref;
  InstanceArray found = resolveArrayRef(ref, scope);
  if (found.elems.size() != 1 || !found.dims.empty()) {
    throw ModelError(
        ref.loc,
        fn + "(): '" + ref.str() + "' " +
            (found.elems.empty() ? "is unknown here" : "is an array; name one element") +
            (scope.inst ? "; components here are: " + scope.inst->childNames() : std::string()));
  }
  Instance* inst = found.elems[0];
  if (!isOverdetermined(*inst)) {
    throw ModelError(ref.loc,
                     fn + "(): '" + ref.str() +
                         "' is not an overdetermined record (a record or type that declares a "
                         "function equalityConstraint, in a connector); the Connections operators "
                         "apply to such records only (Modelica 3.6, 9.4)");
  }
  return inst;
}

void Flattener::connectionsStatement(const lang::Equation& eq, Scope scope) {
  const Expr& call = *eq.lhs;
  const std::string fn = call.ref.str();
  if (fn == "Connections.uniqueRoot" || fn == "Connections.uniqueRootIndices") {
    throw ModelError(eq.loc, fn + "() is not supported by pneumo (it is a trial feature of the "
                                  "Modelica specification); use Connections.root or "
                                  "Connections.potentialRoot");
  }
  std::size_t n = fn == "Connections.branch" ? 2 : 1;
  if (call.args.size() + call.namedArgs.size() < n ||
      call.args.size() + call.namedArgs.size() > (fn == "Connections.potentialRoot" ? 2 : n)) {
    throw ModelError(eq.loc, fn + "() takes " +
                                 (fn == "Connections.branch"          ? "two records, (a.R, b.R)"
                                  : fn == "Connections.potentialRoot" ? "a record and an optional "
                                                                        "priority, (a.R, priority)"
                                                                      : "one record, (a.R)"));
  }
  for (std::size_t k = 0; k < n; ++k) connectionsArgument(call, k, scope);
  if (!graph_) overconstrainedSeen_ = true;
}

// The virtual connection graph of the whole instance tree, its spanning trees and the edges
// they leave out.
void Flattener::buildConnectionGraph() {
  graph_ = std::make_shared<ConnectionGraph>();
  ConnectionGraph& graph = *graph_;
  ++buildingGraph_;
  // Connections operators and connects under an if-equation need a parameter condition.
  const auto holds = [&](const Expr& condition, Scope scope) -> std::optional<bool> {
    Value c = inCardinalityContext([&] { return translate(condition, scope); });
    requireType(c, BaseType::Boolean, condition.loc, "an if-equation condition");
    if (isTimeVarying(c.ex)) {
      throw ModelError(condition.loc,
                       "an if-equation that holds connect() or a Connections operator "
                       "needs a parameter condition");
    }
    return evaluateStructural(c.ex, condition.loc, "the if-equation condition") != 0.0;
  };
  walkStructuralEquations(buildsGraph, holds, [&](const lang::Equation& eq, Scope scope) {
    if (eq.kind == EquationKind::Connect) {
      if (refersToRemoved(eq.a, scope) || refersToRemoved(eq.b, scope)) return;
      InstanceArray a = resolveArrayRef(eq.a, scope), b = resolveArrayRef(eq.b, scope);
      if (a.elems.size() != b.elems.size()) return;  // reported with the connection equations
      for (std::size_t k = 0; k < a.elems.size(); ++k) {
        std::vector<std::pair<std::string, Instance*>> pa, pb;
        overdeterminedParts(*a.elems[k], "", pa);
        overdeterminedParts(*b.elems[k], "", pb);
        for (const auto& [name, x] : pa) {
          for (const auto& [other, y] : pb) {
            if (other == name && x != y)
              graph.edges.push_back({graph.node(x), graph.node(y), false, eq.loc});
          }
        }
      }
    } else if (eq.kind == EquationKind::Call) {
      connectionsStatement(eq, scope);
      const Expr& call = *eq.lhs;
      const std::string fn = call.ref.str();
      std::size_t x = graph.node(connectionsArgument(call, 0, scope));
      if (fn == "Connections.branch") {
        graph.edges.push_back({x, graph.node(connectionsArgument(call, 1, scope)), true, eq.loc});
      } else if (fn == "Connections.root") {
        graph.definite[x] = true;
        graph.rootLoc[x] = eq.loc;
      } else {
        const Expr* priority = call.args.size() > 1 ? call.args[1].get() : nullptr;
        for (const lang::NamedArg& na : call.namedArgs) {
          if (na.name != "priority")
            throw ModelError(na.value->loc, "Connections.potentialRoot() has no input '" + na.name +
                                                "'; its inputs are the record and "
                                                "priority");
          priority = na.value.get();
        }
        double p = 0.0;
        if (priority) {
          Value v = translate(*priority, scope);
          requireNumeric(v, priority->loc, "the priority of Connections.potentialRoot()");
          p = evaluateStructural(v.ex, priority->loc,
                                 "the priority of Connections.potentialRoot()");
        }
        if (!graph.potential[x] || p < *graph.potential[x]) graph.potential[x] = p;
        if (!graph.rootLoc[x].valid()) graph.rootLoc[x] = eq.loc;
      }
    }
  });
  --buildingGraph_;

  const std::size_t n = graph.nodes.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<std::size_t(std::size_t)> find = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  // The subgraphs (all edges) and their roots: the definite ones, or the potential root of the
  // lowest priority (the first declared among equals).
  for (const auto& e : graph.edges) parent[find(e.a)] = find(e.b);
  graph.selected.assign(n, false);
  std::map<std::size_t, std::vector<std::size_t>> subgraphs;
  for (std::size_t k = 0; k < n; ++k) subgraphs[find(k)].push_back(k);
  for (const auto& [key, members] : subgraphs) {
    bool anyDefinite = false;
    std::optional<std::size_t> best;
    for (std::size_t k : members) {
      if (graph.definite[k]) graph.selected[k] = anyDefinite = true;
      if (graph.potential[k] && (!best || *graph.potential[k] < *graph.potential[*best])) best = k;
    }
    if (anyDefinite) continue;
    if (!best) {
      const Instance* some = graph.nodes[members.front()];
      throw ModelError(some->loc,
                       "the overdetermined record '" + some->path +
                           "' is connected to others of which none is a root: one of them needs "
                           "Connections.root or Connections.potentialRoot (Modelica 3.6, 9.4), "
                           "e.g. in the component that fixes the frame");
    }
    graph.selected[*best] = true;
  }
  // Spanning trees: the required edges first (they may not close a loop or join two roots),
  // then each connect() edge that joins two trees of which at most one has a root.
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> hasRoot = graph.selected;
  std::vector<std::vector<std::size_t>> treeEdges(n);
  auto join = [&](const ConnectionGraph::Edge& e) {
    std::size_t ra = find(e.a), rb = find(e.b);
    if (ra == rb || (hasRoot[ra] && hasRoot[rb])) return false;
    parent[ra] = rb;
    hasRoot[rb] = hasRoot[rb] || hasRoot[ra];
    treeEdges[e.a].push_back(e.b);
    treeEdges[e.b].push_back(e.a);
    return true;
  };
  for (const auto& e : graph.edges) {
    if (e.required && !join(e)) {
      throw ModelError(e.loc, "Connections.branch(" + graph.nodes[e.a]->path + ", " +
                                  graph.nodes[e.b]->path +
                                  ") closes a loop of branches or joins two roots: the required "
                                  "edges of the connection graph must form trees with one root "
                                  "each (Modelica 3.6, 9.4.2)");
    }
  }
  for (const auto& e : graph.edges) {
    if (e.required) continue;
    auto key = pairOf(graph.nodes[e.a], graph.nodes[e.b]);
    if (join(e)) {
      graph.kept.insert(key);
    } else if (graph.broken.insert(key).second) {
      graph.brokenList.push_back({key, e});
    }
  }
  // Distances from the roots along the trees, for Connections.rooted().
  graph.depth.assign(n, -1);
  std::vector<std::size_t> queue;
  for (std::size_t k = 0; k < n; ++k) {
    if (graph.selected[k]) {
      graph.depth[k] = 0;
      queue.push_back(k);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    for (std::size_t next : treeEdges[queue[q]]) {
      if (graph.depth[next] >= 0) continue;
      graph.depth[next] = graph.depth[queue[q]] + 1;
      queue.push_back(next);
    }
  }
}

Value Flattener::connectionsCall(const Expr& e, Scope scope) {
  const std::string fn = e.ref.str();
  if (fn != "Connections.isRoot" && fn != "Connections.rooted") {
    throw ModelError(e.loc, "'" + fn +
                                "' is not a Connections operator in an expression; "
                                "Connections.isRoot(a.R) and Connections.rooted(a.R) are");
  }
  if (e.args.size() != 1 || !e.namedArgs.empty())
    throw ModelError(e.loc, fn + "() takes one record, e.g. " + fn + "(frame_a.R)");
  if (buildingGraph_ > 0) {
    throw ModelError(e.loc, fn + "() in the condition of an if-equation that holds connect() or a "
                                 "Connections operator: the graph it asks about would depend on "
                                 "it; use a Boolean parameter there");
  }
  Instance* x = connectionsArgument(e, 0, scope);
  if (!graph_) buildConnectionGraph();
  const ConnectionGraph& graph = *graph_;
  auto it = graph.index.find(x);
  bool result = false;
  if (fn == "Connections.isRoot") {
    result = it != graph.index.end() && graph.selected[it->second];
  } else {
    // rooted(a): a is nearer the root than b, for the branch(a, b) or branch(b, a) it has.
    std::optional<std::size_t> partner;
    if (it != graph.index.end()) {
      for (const auto& edge : graph.edges) {
        if (!edge.required) continue;
        if (edge.a == it->second) partner = edge.b;
        if (edge.b == it->second) partner = edge.a;
        if (partner) break;
      }
    }
    if (!partner) {
      throw ModelError(e.loc, fn + "(" + e.args[0]->ref.str() + "): '" + x->path +
                                  "' is in no Connections.branch(); rooted() compares the two "
                                  "ends of a branch");
    }
    int mine = graph.depth[it->second], theirs = graph.depth[*partner];
    result = mine >= 0 && (theirs < 0 || mine < theirs);
  }
  return {model_.graph.constant(result ? 1.0 : 0.0), BaseType::Boolean, ""};
}

// Whether connect(a, b) of two connectors needs the connection graph (they hold an
// overdetermined record): built then, if not yet.
void Flattener::requireGraphFor(Instance& a) {
  if (graph_) return;
  std::vector<std::pair<std::string, Instance*>> parts;
  overdeterminedParts(a, "", parts);
  if (!parts.empty() || overconstrainedSeen_) buildConnectionGraph();
}

// The leaves of a's overdetermined records whose connection to b the trees leave out: they
// are not equated (their equalityConstraint is, by addEqualityConstraints).
std::set<const Instance*> Flattener::brokenLeaves(Instance& a, Instance& b) {
  std::set<const Instance*> out;
  if (!graph_ || graph_->broken.empty()) return out;
  std::vector<std::pair<std::string, Instance*>> pa, pb;
  overdeterminedParts(a, "", pa);
  overdeterminedParts(b, "", pb);
  for (const auto& [name, x] : pa) {
    for (const auto& [other, y] : pb) {
      auto key = pairOf(x, y);
      if (other != name || !graph_->broken.count(key) || graph_->kept.count(key)) continue;
      std::vector<std::pair<std::string, Instance*>> leaves;
      connectorLeaves(*x, "", leaves);
      connectorLeaves(*y, "", leaves);
      for (const auto& leaf : leaves) out.insert(leaf.second);
    }
  }
  return out;
}

// 0 = equalityConstraint(a, b) for each connection the spanning trees leave out, unless other
// connections already equate the two records.
void Flattener::addEqualityConstraints() {
  if (!graph_) return;
  sym::Graph& g = model_.graph;
  for (const auto& [key, edge] : graph_->brokenList) {
    if (graph_->kept.count(key)) continue;
    Instance* x = graph_->nodes[edge.a];
    Instance* y = graph_->nodes[edge.b];
    std::vector<std::pair<std::string, Instance*>> lx, ly;
    connectorLeaves(*x, "", lx);
    connectorLeaves(*y, "", ly);
    auto setOf = [&](Instance* leaf) { return findSet(static_cast<std::size_t>(leaf->var) * 2); };
    bool equated = !lx.empty() && lx.size() == ly.size();
    for (std::size_t i = 0; equated && i < lx.size(); ++i)
      equated = setOf(lx[i].second) == setOf(ly[i].second);
    if (equated) continue;
    ClassDef* fn = memberClass(x->cls, "equalityConstraint");
    const FunctionInfo& info = functionInfo(fn, edge.loc);
    if (info.inputs.size() != 2 || info.outputs.size() != 1) {
      throw ModelError(fn->loc, "the function equalityConstraint of '" + Library::fullName(x->cls) +
                                    "' must take two inputs (the two records) and give one "
                                    "output (the residues), as Modelica 3.6, 9.4.1 says");
    }
    std::vector<std::optional<LocalValue>> args;
    for (Instance* r : {x, y}) {
      LocalValue v;
      std::vector<std::pair<std::string, Instance*>> fields;
      instanceFields(*r, "", fields);
      for (const auto& [name, leaf] : fields) v.fields[name] = leafValue(*leaf, edge.loc);
      args.push_back(std::move(v));
    }
    lang::Expr call;
    call.kind = ExprKind::Call;
    call.loc = edge.loc;
    std::vector<LocalValue> out = runFunction(call, fn, args);
    std::vector<Value> residues;
    if (out[0].isArray) {
      residues = out[0].array.elems;
    } else {
      for (const auto& [field, v] : out[0].fields) residues.push_back(v);
    }
    for (const Value& r : residues) {
      model_.equations.push_back(
          Equation{r.ex, g.zero(), edge.loc, x->parent ? x->parent->path : "", "connect"});
    }
  }
}

}  // namespace pneumo::flat::detail
