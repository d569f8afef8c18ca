// Connections: connect() statements grouped into connection sets, giving equal
// potentials, zero-sum flows and the stream sets.
#include <algorithm>
#include <functional>
#include <numeric>

#include "engine/flatten/arrays.h"
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

// The scalar leaves of a connector, with their names relative to it.
void Flattener::connectorLeaves(Instance& c, const std::string& prefix,
                                std::vector<std::pair<std::string, Instance*>>& out) {
  if (c.isBuiltin) {
    out.push_back({prefix, &c});
    return;
  }
  for (auto& child : c.children) {
    connectorLeaves(*child, prefix.empty() ? child->name : prefix + "." + child->name, out);
  }
}

// The connectors a connect() argument names: one, or the elements of an array of connectors.
InstanceArray Flattener::connectorOf(const ComponentRef& ref, Scope scope, bool* outside) {
  InstanceArray found = resolveArrayRef(ref, scope);
  if (found.elems.empty() && found.dims.empty()) {
    throw ModelError(ref.loc,
                     "unknown connector '" + ref.str() +
                         "' in connect(); components here are: " + scope.inst->childNames());
  }
  for (Instance* inst : found.elems) {
    if (!inst->isConnector) {
      throw ModelError(
          ref.loc, "'" + ref.str() + "' is not a connector (" +
                       (inst->isBuiltin ? std::string(typeWord(inst->builtin)) : inst->typeName) +
                       "); connect() joins connectors such as port_a or flange");
    }
  }
  Instance* first = scope.inst->find(ref.parts[0].name);
  *outside = first->isConnector;
  return found;
}

std::size_t Flattener::findSet(std::size_t k) {
  while (parentSet_[k] != k) {
    parentSet_[k] = parentSet_[parentSet_[k]];
    k = parentSet_[k];
  }
  return k;
}

void Flattener::walkStructuralEquations(
    const std::function<bool(const lang::Equation&)>& relevant,
    const std::function<std::optional<bool>(const Expr& condition, Scope)>& holds,
    const std::function<void(const lang::Equation&, Scope)>& leaf) {
  std::function<void(const lang::Equation&, Scope)> visit = [&](const lang::Equation& eq,
                                                                Scope scope) {
    if (!relevant(eq)) return;
    if (eq.kind == EquationKind::For) {
      for (const Value& v : rangeValues(
               *eq.range, scope, "the range of the for-equation over '" + eq.iterator + "'")) {
        bindings_.push_back({eq.iterator, v});
        for (const EquationPtr& inner : eq.branches[0]) visit(*inner, scope);
        bindings_.pop_back();
      }
    } else if (eq.kind == EquationKind::If) {
      for (std::size_t i = 0; i < eq.branches.size(); ++i) {
        if (i < eq.conditions.size()) {
          std::optional<bool> taken = holds(*eq.conditions[i], scope);
          if (!taken) return;
          if (!*taken) continue;
        }
        for (const EquationPtr& inner : eq.branches[i]) visit(*inner, scope);
        return;
      }
    } else {
      leaf(eq, scope);
    }
  };
  std::function<void(Instance&)> walk = [&](Instance& inst) {
    for (const auto& [eq, cls] : inst.equations) visit(*eq, Scope{&inst, cls});
    for (auto& child : inst.children) {
      if (!child->isBuiltin) walk(*child);
    }
  };
  std::vector<Binding> saved;
  saved.swap(bindings_);
  walk(root_);
  bindings_.swap(saved);
}

void Flattener::generateConnections() {
  std::size_t n = model_.variables.size() * 2;
  parentSet_.resize(n);
  std::iota(parentSet_.begin(), parentSet_.end(), 0);
  std::vector<bool> inSet(n, false);
  std::vector<SourceLoc> setLoc(n);
  std::vector<std::string> setOrigin(n);
  // Each connect() joins one pair of connectors, or arrays of them element by element.
  struct Joined {
    Instance *a, *b;
    bool outA, outB;
    const PendingConnect* pc;
  };
  std::vector<Joined> joined;
  for (const PendingConnect& pc : connects_) {
    // A connect() to a removed conditional component vanishes with it.
    if (refersToRemoved(pc.a, pc.scope) || refersToRemoved(pc.b, pc.scope)) continue;
    bool outA = false, outB = false;
    // The for-iterators around the connect() give its subscripts.
    bindings_ = pc.bindings;
    InstanceArray arrayA = connectorOf(pc.a, pc.scope, &outA);
    InstanceArray arrayB = connectorOf(pc.b, pc.scope, &outB);
    bindings_.clear();
    if (arrayA.dims != arrayB.dims) {
      throw ModelError(pc.loc, "dimension mismatch in connect(" + pc.a.str() + ", " + pc.b.str() +
                                   "): '" + pc.a.str() + "' is " + sizeText(arrayA.dims) +
                                   " and '" + pc.b.str() + "' " + sizeText(arrayB.dims));
    }
    for (std::size_t k = 0; k < arrayA.elems.size(); ++k)
      joined.push_back({arrayA.elems[k], arrayB.elems[k], outA, outB, &pc});
  }
  // Connectors with overdetermined records need the connection graph (overconstrained.cpp).
  for (const Joined& join : joined) requireGraphFor(*join.a);
  for (const Joined& join : joined) {
    const PendingConnect& pc = *join.pc;
    bool outA = join.outA, outB = join.outB;
    Instance* a = join.a;
    Instance* b = join.b;
    // Connection sets are sets: a connector joined to itself adds no member and no equation
    // (the MSL has such zero-length lines); a warning, as it is most likely a slip.
    if (a == b) {
      model_.warnings.push_back({pc.loc, "connect(" + pc.a.str() + ", " + pc.b.str() + ") joins '" +
                                             pc.a.str() +
                                             "' to itself; it adds no equation and is ignored"});
      continue;
    }
    std::vector<std::pair<std::string, Instance*>> la, lb;
    connectorLeaves(*a, "", la);
    connectorLeaves(*b, "", lb);
    auto describe = [](Instance* c) {
      return c->isBuiltin ? std::string(typeWord(c->builtin)) : c->typeName;
    };
    bool compatible = la.size() == lb.size();
    for (std::size_t i = 0; compatible && i < la.size(); ++i) {
      const Variable& va = model_.variables[la[i].second->var];
      const Variable& vb = model_.variables[lb[i].second->var];
      compatible = la[i].first == lb[i].first && va.isFlow == vb.isFlow &&
                   va.isStream == vb.isStream && (isNumeric(va.type) == isNumeric(vb.type));
    }
    if (!compatible) {
      throw ModelError(
          pc.loc, "connect(" + pc.a.str() + ", " + pc.b.str() + "): incompatible connectors: '" +
                      pc.a.str() + "' is " + describe(a) + " and '" + pc.b.str() + "' is " +
                      describe(b) +
                      "; both sides need the same variables with the same flow prefixes");
    }
    if (a->isBuiltin && b->isBuiltin && !outA && !outB && a->causality == lang::Causality::Output &&
        b->causality == lang::Causality::Output) {
      throw ModelError(pc.loc, "connect(" + pc.a.str() + ", " + pc.b.str() +
                                   ") joins two outputs; connect an output to an input");
    }
    const std::set<const Instance*> broken = brokenLeaves(*a, *b);
    for (std::size_t i = 0; i < la.size(); ++i) {
      if (broken.count(la[i].second)) continue;
      std::size_t ka = static_cast<std::size_t>(la[i].second->var) * 2 + (outA ? 1 : 0);
      std::size_t kb = static_cast<std::size_t>(lb[i].second->var) * 2 + (outB ? 1 : 0);
      inSet[ka] = inSet[kb] = true;
      std::size_t ra = findSet(ka), rb = findSet(kb);
      if (ra != rb) parentSet_[std::max(ra, rb)] = std::min(ra, rb);
      if (!setLoc[ka].valid()) setLoc[ka] = pc.loc, setOrigin[ka] = pc.scope.inst->path;
      if (!setLoc[kb].valid()) setLoc[kb] = pc.loc, setOrigin[kb] = pc.scope.inst->path;
    }
  }
  // Group the elements of each set, in variable order for determinism.
  std::map<std::size_t, std::vector<std::size_t>> sets;
  for (std::size_t k = 0; k < n; ++k) {
    if (inSet[k]) sets[findSet(k)].push_back(k);
  }
  sym::Graph& g = model_.graph;
  streamSets_.clear();
  for (const auto& [root, elems] : sets) {
    for (std::size_t k : elems) streamSetOf_[k] = root;
  }
  streamSets_ = sets;
  for (const auto& [root, elems] : sets) {
    std::size_t first = elems.front() / 2;
    const Variable& v0 = model_.variables[first];
    SourceLoc loc = setLoc[elems.front()];
    std::string origin = setOrigin[elems.front()];
    if (v0.isStream) {
      // Stream variables are related through inStream(); only the stream variable of an
      // outside connector gets an equation: the mix of what the rest of the set sends out
      // (Modelica spec 15.2).
      for (std::size_t k : elems) {
        if (k % 2 == 1) outsideStreams_.push_back({k, loc, origin});
      }
      continue;
    }
    if (v0.isFlow) {
      // Flows sum to zero: + for inside connectors, - for outside ones.
      Ex sum = g.zero();
      for (std::size_t k : elems) {
        Ex term = g.symbol(valueSymbol(k / 2));
        sum = (k % 2 == 0) ? g.add(sum, term) : g.sub(sum, term);
      }
      model_.equations.push_back(Equation{sum, g.zero(), loc, origin, "connect"});
    } else {
      // Potentials are equal.
      std::vector<std::size_t> vars;
      for (std::size_t k : elems) {
        if (std::find(vars.begin(), vars.end(), k / 2) == vars.end()) vars.push_back(k / 2);
      }
      for (std::size_t i = 1; i < vars.size(); ++i) {
        const Variable& vi = model_.variables[vars[i]];
        const auto fixedBeforeRun = [](const Variable& v) {
          return v.variability == lang::Variability::Parameter ||
                 v.variability == lang::Variability::Constant;
        };
        if (fixedBeforeRun(v0) && fixedBeforeRun(vi)) {
          // Connected parameters (a plug's number of phases m) must agree: an assertion, as
          // Modelica 3.6, 9.3 has it, not an equation.
          model_.assertions.push_back(
              {g.make(Op::Eq, g.symbol(valueSymbol(vars[0])), g.symbol(valueSymbol(vars[i]))),
               "connected parameters '" + v0.name + "' and '" + vi.name + "' differ",
               setLoc[elems[i < elems.size() ? i : 0]], origin});
          continue;
        }
        model_.equations.push_back(
            Equation{g.symbol(valueSymbol(vars[0])), g.symbol(valueSymbol(vars[i])),
                     setLoc[elems[i < elems.size() ? i : 0]], origin, "connect"});
      }
    }
  }
  // A flow variable of an inside connector that is connected nowhere is zero.
  for (Instance* leaf : leaves_) {
    const Variable& v = model_.variables[leaf->var];
    if (!v.isFlow) continue;
    std::size_t k = static_cast<std::size_t>(leaf->var) * 2;
    if (inSet[k]) continue;
    model_.equations.push_back(Equation{g.symbol(valueSymbol(leaf->var)), g.zero(), leaf->loc,
                                        leaf->parent->parent ? leaf->parent->parent->path : "",
                                        "unconnected flow"});
  }
  addEqualityConstraints();
}

}  // namespace pneumo::flat::detail
