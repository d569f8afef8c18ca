#include "engine/structure/tearing.h"

#include <algorithm>
#include <optional>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "engine/structure/incidence.h"
#include "engine/structure/matching.h"
#include "engine/structure/mode_coefficients.h"

namespace pneumo::structure {

using sym::Ex;
using sym::Op;
using sym::SymbolId;

namespace {

// Symbols under an op whose derivative the graph takes as zero (relations,
// sign, floor, ceil): r may be non-linear in them although dr/dx is constant.
std::unordered_set<SymbolId> flatSymbols(const sym::Graph& g, Ex r) {
  Ex roots[] = {r};
  std::unordered_set<SymbolId> out;
  for (Ex e : g.topoOrder(roots)) {
    Op op = g.node(e).op;
    if (op == Op::Sign || op == Op::Floor || op == Op::Ceil || sym::isRelation(op)) {
      for (SymbolId s : g.symbols(e)) out.insert(s);
    }
  }
  return out;
}

// solvableFor with the unknowns as a set and the residual's flatSymbols.
bool solvable(sym::Graph& g, Ex r, SymbolId x, const std::unordered_set<SymbolId>& unknowns,
              const std::unordered_set<SymbolId>& flat, const CoefficientTest& zeroAtStart = {}) {
  if (flat.count(x)) return false;
  Ex c = g.diff(r, x);
  if (g.isZero(c)) return false;
  for (SymbolId s : g.symbols(c)) {
    if (unknowns.count(s)) return false;
  }
  // A coefficient that is zero in some mode would divide by zero there.
  if (vanishesInSomeMode(g, c)) return false;
  // One that is zero at the start divides by zero there.
  return !(zeroAtStart && zeroAtStart(c));
}

// The block as a bipartite graph with the solvability of each edge.
struct BlockGraph {
  std::vector<std::vector<int>> eqVars;     // unknowns of each equation, ascending
  std::vector<std::vector<char>> solvable;  // parallel to eqVars
  std::vector<std::vector<int>> varEqs;     // equations of each unknown, ascending
};

BlockGraph blockGraph(sym::Graph& g, std::span<const Ex> residuals,
                      std::span<const SymbolId> unknowns, const CoefficientTest& zeroAtStart = {}) {
  std::unordered_map<SymbolId, int> local;
  for (std::size_t j = 0; j < unknowns.size(); ++j) local.emplace(unknowns[j], static_cast<int>(j));
  std::unordered_set<SymbolId> unknownSet(unknowns.begin(), unknowns.end());
  BlockGraph bg;
  bg.eqVars.resize(residuals.size());
  bg.solvable.resize(residuals.size());
  bg.varEqs.resize(unknowns.size());
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    for (SymbolId s : g.symbols(residuals[i])) {
      auto it = local.find(s);
      if (it == local.end()) continue;
      bg.eqVars[i].push_back(it->second);
    }
    std::sort(bg.eqVars[i].begin(), bg.eqVars[i].end());
    std::unordered_set<SymbolId> flat = flatSymbols(g, residuals[i]);
    for (int v : bg.eqVars[i]) {
      bg.varEqs[v].push_back(static_cast<int>(i));
      bg.solvable[i].push_back(
          solvable(g, residuals[i], unknowns[v], unknownSet, flat, zeroAtStart) ? 1 : 0);
    }
  }
  return bg;
}

bool edgeSolvable(const BlockGraph& bg, int e, int v) {
  const std::vector<int>& vars = bg.eqVars[e];
  auto it = std::lower_bound(vars.begin(), vars.end(), v);
  return it != vars.end() && *it == v && bg.solvable[e][it - vars.begin()];
}

// "" when the block has a perfect matching. Then every valid tearing is regular too: with
// the inner equations ordered, the block Jacobian J = [A B; C D] has A triangular with
// non-zero (solvable) diagonal, so det J = det A det(D - C A^-1 B) and the torn system
// D - C A^-1 B is generically regular exactly when J is.
std::string blockRegular(const BlockGraph& bg, int numVars) {
  Incidence inc;
  inc.numEquations = static_cast<int>(bg.eqVars.size());
  inc.numVariables = numVars;
  inc.adj = bg.eqVars;
  Matching m = maximumMatching(inc);
  if (m.size != inc.numEquations || m.size != inc.numVariables) {
    return "the residual equations are structurally singular in the tearing variables (the "
           "block itself is structurally singular)";
  }
  return "";
}

// The tearing variables each known unknown depends on, through the inner equations solved so
// far, kept up to a limit (0: no limit, nothing tracked). An inner variable that would depend on
// more is torn instead.
class FillLimit {
 public:
  FillLimit(int limit, int nv) : limit_(limit), deps_(limit > 0 ? nv : 0) {}

  void tear(int v) {
    if (limit_ > 0) deps_[v] = {v};
  }

  // Whether solving equation e for v keeps v within the limit; records v's dependencies if so.
  bool solve(const BlockGraph& bg, int e, int v) {
    if (limit_ <= 0) return true;
    std::vector<int> merged;
    for (int u : bg.eqVars[e]) {
      if (u != v) merged.insert(merged.end(), deps_[u].begin(), deps_[u].end());
    }
    std::sort(merged.begin(), merged.end());
    merged.erase(std::unique(merged.begin(), merged.end()), merged.end());
    if (static_cast<int>(merged.size()) > limit_) return false;
    deps_[v] = std::move(merged);
    return true;
  }

 private:
  int limit_;
  std::vector<std::vector<int>> deps_;
};

// The inner sequence with the tearing variables tears known: every equation with one unknown
// left that is solvable for it is made explicit, first come first served; empty when some
// unknown is left over or an inner variable would depend on more than maxFill tearing variables.
std::optional<std::vector<std::pair<int, int>>> propagate(const BlockGraph& bg, int nv,
                                                          const std::vector<int>& tears,
                                                          int maxFill) {
  FillLimit fill(maxFill, nv);
  const int n = static_cast<int>(bg.eqVars.size());
  std::vector<char> known(nv, 0), assigned(n, 0);
  std::vector<int> remaining(n);
  for (int i = 0; i < n; ++i) remaining[i] = static_cast<int>(bg.eqVars[i].size());
  std::vector<int> queue;
  int numKnown = 0;
  auto markKnown = [&](int v) {
    known[v] = 1;
    ++numKnown;
    for (int e : bg.varEqs[v]) {
      if (!assigned[e] && --remaining[e] == 1) queue.push_back(e);
    }
  };
  for (int i = 0; i < n; ++i) {
    if (remaining[i] == 1) queue.push_back(i);
  }
  for (int v : tears) {
    fill.tear(v);
    markKnown(v);
  }
  std::vector<std::pair<int, int>> inner;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    int e = queue[head];
    if (assigned[e] || remaining[e] != 1) continue;
    int v = -1;
    for (int u : bg.eqVars[e]) {
      if (!known[u]) v = u;
    }
    if (v < 0 || !edgeSolvable(bg, e, v)) continue;
    if (!fill.solve(bg, e, v)) return std::nullopt;
    assigned[e] = 1;
    inner.push_back({e, v});
    markKnown(v);
  }
  if (numKnown < nv) return std::nullopt;
  return inner;
}

// Greedy tearing can pick a variable that the others would determine anyway: each tearing
// variable, last first, is dropped when the rest still make every other unknown explicit.
// Blocks with many tearing variables are left as they are (the pass costs tears x incidences).
void dropRedundantTears(const BlockGraph& bg, int nv, int maxFill, Tearing& t) {
  constexpr std::size_t kMaxTears = 64;
  if (t.tearVariables.size() < 2 || t.tearVariables.size() > kMaxTears) return;
  bool dropped = false;
  for (std::size_t k = t.tearVariables.size(); k-- > 0;) {
    std::vector<int> fewer = t.tearVariables;
    fewer.erase(fewer.begin() + static_cast<long>(k));
    if (std::optional<std::vector<std::pair<int, int>>> inner = propagate(bg, nv, fewer, maxFill)) {
      t.tearVariables = std::move(fewer);
      t.inner = std::move(*inner);
      dropped = true;
    }
  }
  if (!dropped) return;
  std::vector<char> assigned(bg.eqVars.size(), 0);
  for (const auto& [e, v] : t.inner) assigned[e] = 1;
  t.residualEquations.clear();
  for (std::size_t i = 0; i < assigned.size(); ++i) {
    if (!assigned[i]) t.residualEquations.push_back(static_cast<int>(i));
  }
}

}  // namespace

bool solvableFor(sym::Graph& g, Ex r, SymbolId x, std::span<const SymbolId> unknowns) {
  return solvable(g, r, x, std::unordered_set<SymbolId>(unknowns.begin(), unknowns.end()),
                  flatSymbols(g, r));
}

Tearing tearBlock(sym::Graph& g, std::span<const Ex> residuals, std::span<const SymbolId> unknowns,
                  int maxFill, const CoefficientTest& zeroAtStart) {
  const int n = static_cast<int>(residuals.size());
  const int nv = static_cast<int>(unknowns.size());
  BlockGraph bg = blockGraph(g, residuals, unknowns, zeroAtStart);
  Tearing t;
  FillLimit fill(maxFill, nv);
  std::vector<int> remaining(n);
  std::vector<char> known(nv, 0), assigned(n, 0);
  for (int i = 0; i < n; ++i) remaining[i] = static_cast<int>(bg.eqVars[i].size());
  // Equations with one unknown left, first come first served.
  std::vector<int> queue;
  std::size_t head = 0;
  for (int i = 0; i < n; ++i) {
    if (remaining[i] == 1) queue.push_back(i);
  }
  // Candidates for tearing in a lazy max-heap of (occurrences, causal, -unknown): an entry
  // counts only while it matches the current occurrences and causal counts.
  std::vector<int> occurrences(nv), causal(nv, 0);
  for (int v = 0; v < nv; ++v) occurrences[v] = static_cast<int>(bg.varEqs[v].size());
  std::vector<char> dirty(nv, 1);
  std::vector<int> dirtyList(nv);
  for (int v = 0; v < nv; ++v) dirtyList[v] = v;
  auto touch = [&](int e) {
    for (int u : bg.eqVars[e]) {
      if (!known[u] && !dirty[u]) {
        dirty[u] = 1;
        dirtyList.push_back(u);
      }
    }
  };
  int numKnown = 0;
  auto markKnown = [&](int v) {
    known[v] = 1;
    ++numKnown;
    for (int e : bg.varEqs[v]) {
      if (assigned[e]) continue;
      if (--remaining[e] == 1) queue.push_back(e);
      touch(e);
    }
  };
  auto lastUnknown = [&](int e) {
    for (int v : bg.eqVars[e]) {
      if (!known[v]) return v;
    }
    return -1;
  };
  // Equations with two unknowns left that become explicit once v is known.
  auto causalCount = [&](int v) {
    int count = 0;
    for (int e : bg.varEqs[v]) {
      if (assigned[e] || remaining[e] != 2) continue;
      for (int u : bg.eqVars[e]) {
        if (u != v && !known[u] && edgeSolvable(bg, e, u)) ++count;
      }
    }
    return count;
  };
  std::priority_queue<std::tuple<int, int, int>> candidates;
  while (numKnown < nv) {
    // Make explicit every equation that has one unknown left and is solvable for it.
    while (head < queue.size()) {
      int e = queue[head++];
      if (assigned[e] || remaining[e] != 1) continue;
      int v = lastUnknown(e);
      if (v < 0 || !edgeSolvable(bg, e, v)) continue;
      // Over the fill limit: v is torn and e, with every unknown known, becomes a residual.
      if (!fill.solve(bg, e, v)) {
        t.tearVariables.push_back(v);
        fill.tear(v);
        markKnown(v);
        continue;
      }
      assigned[e] = 1;
      t.inner.push_back({e, v});
      for (int u : bg.eqVars[e]) --occurrences[u];
      touch(e);
      markKnown(v);
    }
    if (numKnown == nv) break;
    // Tear the unknown in the most remaining equations; ties: the most equations made explicit
    // next, then the lowest index.
    for (int v : dirtyList) {
      dirty[v] = 0;
      if (known[v]) continue;
      causal[v] = causalCount(v);
      candidates.push({occurrences[v], causal[v], -v});
    }
    dirtyList.clear();
    int best = -1;
    while (best < 0) {
      auto [occ, cau, negV] = candidates.top();
      candidates.pop();
      int v = -negV;
      if (!known[v] && occ == occurrences[v] && cau == causal[v]) best = v;
    }
    t.tearVariables.push_back(best);
    fill.tear(best);
    markKnown(best);
  }
  for (int i = 0; i < n; ++i) {
    if (!assigned[i]) t.residualEquations.push_back(i);
  }
  dropRedundantTears(bg, nv, maxFill, t);
  return t;
}

std::string checkTearing(sym::Graph& g, std::span<const Ex> residuals,
                         std::span<const SymbolId> unknowns, const Tearing& t) {
  const int n = static_cast<int>(residuals.size());
  const int nv = static_cast<int>(unknowns.size());
  BlockGraph bg = blockGraph(g, residuals, unknowns);
  std::vector<int> eqUses(n, 0), varUses(nv, 0);
  std::vector<char> known(nv, 0);
  auto inRange = [](int k, int size) { return k >= 0 && k < size; };
  for (int v : t.tearVariables) {
    if (!inRange(v, nv)) return "tearing variable " + std::to_string(v) + " out of range";
    ++varUses[v];
    known[v] = 1;
  }
  for (int e : t.residualEquations) {
    if (!inRange(e, n)) return "residual equation " + std::to_string(e) + " out of range";
    ++eqUses[e];
  }
  for (const auto& [e, v] : t.inner) {
    if (!inRange(e, n) || !inRange(v, nv)) return "inner pair out of range";
    ++eqUses[e];
    ++varUses[v];
    if (!edgeSolvable(bg, e, v)) {
      return "inner equation " + std::to_string(e) + " cannot be solved explicitly for unknown " +
             std::to_string(v);
    }
    for (int u : bg.eqVars[e]) {
      if (u != v && !known[u]) {
        return "inner equation " + std::to_string(e) + " uses unknown " + std::to_string(u) +
               " before it is computed";
      }
    }
    known[v] = 1;
  }
  for (int i = 0; i < n; ++i) {
    if (eqUses[i] != 1) {
      return "equation " + std::to_string(i) + " is used " + std::to_string(eqUses[i]) + " times";
    }
  }
  for (int j = 0; j < nv; ++j) {
    if (varUses[j] != 1) {
      return "unknown " + std::to_string(j) + " is determined " + std::to_string(varUses[j]) +
             " times";
    }
  }
  if (t.residualEquations.size() != t.tearVariables.size()) {
    return "residual and tearing variable counts differ";
  }
  return blockRegular(bg, nv);
}

TornBlock tearBltBlock(sym::Graph& g, std::span<const Ex> residuals,
                       std::span<const SymbolId> unknowns, std::span<const int> flatEquations,
                       std::span<const int> flatVariables, int maxFill,
                       const CoefficientTest& zeroAtStart) {
  Tearing t = tearBlock(g, residuals, unknowns, maxFill, zeroAtStart);
  TornBlock block;
  block.size = static_cast<int>(residuals.size());
  block.maxFill = maxFill;
  for (int v : t.tearVariables) block.tearVariables.push_back(flatVariables[v]);
  for (int e : t.residualEquations) block.residualEquations.push_back(flatEquations[e]);
  for (const auto& [e, v] : t.inner) block.inner.push_back({flatEquations[e], flatVariables[v]});
  return block;
}

}  // namespace pneumo::structure
