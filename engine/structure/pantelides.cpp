// Pantelides' algorithm: the graph of equations and variable derivatives, augmenting paths,
// the equations to differentiate, and the BLT blocks of the highest-derivative system.
#include <algorithm>
#include <numeric>

#include "engine/structure/blt.h"
#include "engine/structure/index_reduction_impl.h"

namespace pneumo::structure::index_detail {

int Reducer::addVarNode(int var, int order) {
  vars_.push_back({var, order, -1});
  assign_.push_back(-1);
  varMark_.push_back(0);
  return static_cast<int>(vars_.size()) - 1;
}

int Reducer::addEqNode(EqNode n) {
  eqs_.push_back(std::move(n));
  eqMark_.push_back(0);
  return static_cast<int>(eqs_.size()) - 1;
}

void Reducer::buildGraph() {
  std::size_t nv = fm_.variables.size();
  std::vector<int> node0(nv, -1), node1(nv, -1);
  for (int v : in_.variables) {
    node0[v] = addVarNode(v, 0);
    if (in_.isState[v]) {
      node1[v] = addVarNode(v, 1);
      vars_[node0[v]].der = node1[v];
    }
  }
  for (int e : in_.equations) {
    EqNode n;
    n.eq = e;
    for (SymbolId s : g_.symbols(in_.residual[e])) {
      if (!isUnknown(s)) continue;
      int v = static_cast<int>(varOfSymbol(s));
      int node = isDerSymbol(s) ? node1[v] : node0[v];
      if (node < 0)
        throw std::logic_error(
            "pneumo internal error: index reduction met an unknown outside the matching");
      if (std::find(n.vars.begin(), n.vars.end(), node) == n.vars.end()) n.vars.push_back(node);
    }
    addEqNode(std::move(n));
  }
  for (std::size_t i = 0; i < in_.equations.size(); ++i) {
    int c = in_.matching.varOfEq[i];
    if (c < 0) continue;
    int v = in_.variables[c];
    assign_[in_.isState[v] ? node1[v] : node0[v]] = static_cast<int>(i);
  }
}

bool Reducer::augment(int root) {
  ++stamp_;
  coloredVars_.clear();
  coloredEqs_.clear();
  struct Frame {
    int eq;
    std::size_t next;
    int via;  // variable that led here (assigned to eq before a flip)
    bool scanned;
  };
  std::vector<Frame> stack{{root, 0, -1, false}};
  eqMark_[root] = stamp_;
  coloredEqs_.push_back(root);
  while (!stack.empty()) {
    Frame& f = stack.back();
    const std::vector<int>& adj = eqs_[f.eq].vars;
    // A free variable of this equation ends the path: flip the assignments along it.
    if (!f.scanned) {
      f.scanned = true;
      for (int j : adj) {
        if (vars_[j].der >= 0 || assign_[j] >= 0) continue;
        assign_[j] = f.eq;
        for (std::size_t s = stack.size() - 1; s > 0; --s) assign_[stack[s].via] = stack[s - 1].eq;
        return true;
      }
    }
    if (f.next == adj.size()) {
      stack.pop_back();
      continue;
    }
    int j = adj[f.next++];
    if (vars_[j].der >= 0 || varMark_[j] == stamp_) continue;
    varMark_[j] = stamp_;
    coloredVars_.push_back(j);
    int next = assign_[j];
    if (next < 0 || eqMark_[next] == stamp_) continue;
    eqMark_[next] = stamp_;
    coloredEqs_.push_back(next);
    stack.push_back({next, 0, j, false});
  }
  return false;
}

void Reducer::pantelides() {
  int initial = static_cast<int>(eqs_.size());
  for (int i = 0; i < initial; ++i) {
    if (in_.matching.varOfEq[i] >= 0) continue;
    int k = i;
    while (!augment(k)) {
      // A structurally regular system needs fewer differentiations than it has equations.
      if (eqs_[k].order > initial) reportSingular();
      for (int j : coloredVars_) {
        int d = addVarNode(vars_[j].var, vars_[j].order + 1);
        vars_[j].der = d;
      }
      for (int l : coloredEqs_) {
        EqNode n;
        n.eq = eqs_[l].eq;
        n.order = eqs_[l].order + 1;
        for (int v : eqs_[l].vars) {
          for (int x : {v, vars_[v].der}) {
            if (x >= 0 && std::find(n.vars.begin(), n.vars.end(), x) == n.vars.end())
              n.vars.push_back(x);
          }
        }
        int d = addEqNode(std::move(n));
        eqs_[l].der = d;
      }
      for (int j : coloredVars_) {
        if (assign_[j] >= 0) assign_[vars_[j].der] = eqs_[assign_[j]].der;
      }
      k = eqs_[k].der;
    }
  }
}

void Reducer::reportSingular() {
  std::vector<Note> notes;
  std::vector<int> listed;
  for (int l : coloredEqs_) {
    if (std::find(listed.begin(), listed.end(), eqs_[l].eq) == listed.end())
      listed.push_back(eqs_[l].eq);
  }
  for (std::size_t k = 0; k < listed.size() && k < kMaxListed; ++k)
    notes.push_back(equationNote(listed[k]));
  throw ModelError(fm_.loc,
                   "model '" + fm_.name +
                       "' is structurally singular: index reduction (Pantelides' algorithm) "
                       "differentiated these equations without finding a regular system; they "
                       "constrain the same variables more than once",
                   notes);
}

void Reducer::sortHighest() {
  std::vector<int> eqAt(eqs_.size(), -1), varAt(vars_.size(), -1);
  std::vector<int> highEq, highVar;
  for (std::size_t i = 0; i < eqs_.size(); ++i) {
    if (eqs_[i].der >= 0) continue;
    eqAt[i] = static_cast<int>(highEq.size());
    highEq.push_back(static_cast<int>(i));
  }
  for (std::size_t j = 0; j < vars_.size(); ++j) {
    if (vars_[j].der >= 0) continue;
    varAt[j] = static_cast<int>(highVar.size());
    highVar.push_back(static_cast<int>(j));
  }
  Incidence inc;
  inc.numEquations = static_cast<int>(highEq.size());
  inc.numVariables = static_cast<int>(highVar.size());
  inc.adj.resize(highEq.size());
  for (std::size_t i = 0; i < highEq.size(); ++i) {
    for (int j : eqs_[highEq[i]].vars) {
      if (varAt[j] >= 0) inc.adj[i].push_back(varAt[j]);
    }
  }
  Matching m;
  m.varOfEq.assign(highEq.size(), -1);
  m.eqOfVar.assign(highVar.size(), -1);
  for (std::size_t j = 0; j < highVar.size(); ++j) {
    int e = assign_[highVar[j]];
    if (e < 0 || eqAt[e] < 0) continue;
    m.eqOfVar[j] = eqAt[e];
    m.varOfEq[eqAt[e]] = static_cast<int>(j);
    ++m.size;
  }
  if (m.size != inc.numEquations || m.size != inc.numVariables) {
    throw std::logic_error(
        "pneumo internal error: Pantelides' algorithm ended without a perfect matching");
  }
  for (const EqNode& n : eqs_) {
    if (n.der < 0) order_[n.eq] = n.order;
  }
  for (const VarNode& n : vars_) {
    if (n.der < 0) order_[-1 - n.var] = n.order;
  }
  // Pryce's structural index: max c_e, plus one when some variable never appears differentiated.
  int maxOrder = 0;
  bool algebraic = false;
  for (int j : highVar) algebraic = algebraic || vars_[j].order == 0;
  const std::vector<BltBlock> blt = bltDecomposition(inc, m);
  // The BLT block that solves each highest-derivative variable, and the blocks that hold a
  // differentiated equation (whose variables are put up for demotion).
  std::vector<int> blockOf(highVar.size(), -1);
  std::vector<char> reduced(blt.size(), 0);
  for (std::size_t b = 0; b < blt.size(); ++b) {
    for (int i : blt[b].equations) {
      reduced[b] = reduced[b] || eqs_[highEq[i]].order > 0;
      maxOrder = std::max(maxOrder, eqs_[highEq[i]].order);
    }
    for (int j : blt[b].variables) blockOf[j] = static_cast<int>(b);
  }
  // The matching decides which variables a block demotes, which can be the ones stateSelect
  // prefers (phi_rel(stateSelect = prefer) = phi - phi0 with phi solved by w = der(phi), or a
  // chain of such blocks). Reduced blocks linked by their differentiated equations are chosen
  // together when their variables' stateSelect differ, and a differentiated variable of a
  // block without differentiated equations is a candidate when it has a lower stateSelect, so
  // that the choice keeps the preferred states (Modelica 3.6, 4.9.8 stateSelect). Blocks
  // whose variables all have the same stateSelect keep the matching's choice.
  std::vector<int> group(blt.size());
  std::iota(group.begin(), group.end(), 0);
  auto root = [&](int b) {
    while (group[b] != b) b = group[b] = group[group[b]];
    return b;
  };
  auto differentiatedVars = [&](std::size_t b, auto&& visit) {
    for (int i : blt[b].equations) {
      if (eqs_[highEq[i]].order < 1) continue;
      for (int j : eqs_[highEq[i]].vars) {
        if (varAt[j] >= 0 && vars_[j].order >= 1) visit(j, varAt[j]);
      }
    }
  };
  for (std::size_t b = 0; b < blt.size(); ++b) {
    if (!reduced[b]) continue;
    differentiatedVars(b, [&](int, int at) {
      if (reduced[blockOf[at]]) group[root(static_cast<int>(b))] = root(blockOf[at]);
    });
  }
  const auto selectOf = [&](int highVarIndex) {
    return fm_.variables[vars_[highVar[highVarIndex]].var].stateSelect;
  };
  std::vector<flat::StateSelect> lowest(blt.size(), flat::StateSelect::Always);
  std::vector<flat::StateSelect> highest(blt.size(), flat::StateSelect::Never);
  for (std::size_t b = 0; b < blt.size(); ++b) {
    if (!reduced[b]) continue;
    const int r = root(static_cast<int>(b));
    for (int j : blt[b].variables) {
      lowest[r] = std::min(lowest[r], selectOf(j));
      highest[r] = std::max(highest[r], selectOf(j));
    }
  }
  std::vector<int> reducedBlockOf(blt.size(), -1);
  std::vector<flat::StateSelect> blockHighest;
  for (std::size_t b = 0; b < blt.size(); ++b) {
    if (!reduced[b]) continue;
    const int r = root(static_cast<int>(b));
    const int key = lowest[r] < highest[r] ? r : static_cast<int>(b);
    if (reducedBlockOf[key] < 0) {
      reducedBlockOf[key] = static_cast<int>(blocks_.size());
      blocks_.emplace_back();
      blockHighest.push_back(flat::StateSelect::Never);
    }
    reducedBlockOf[b] = reducedBlockOf[key];
    ReducedBlock& block = blocks_[reducedBlockOf[b]];
    for (int i : blt[b].equations) block.equations.push_back(eqs_[highEq[i]].eq);
    for (int j : blt[b].variables) {
      block.variables.push_back(vars_[highVar[j]].var);
      blockHighest[reducedBlockOf[b]] = std::max(blockHighest[reducedBlockOf[b]], selectOf(j));
    }
  }
  std::vector<char> offered(highVar.size(), 0);
  for (std::size_t b = 0; b < blt.size(); ++b) {
    if (!reduced[b]) continue;
    const int k = reducedBlockOf[b];
    differentiatedVars(b, [&](int j, int at) {
      if (reduced[blockOf[at]] || offered[at] || selectOf(at) >= blockHighest[k]) return;
      offered[at] = 1;
      blocks_[k].variables.push_back(vars_[j].var);
    });
  }
  // Declaration order, for readable reports and new variables.
  for (ReducedBlock& block : blocks_) {
    std::sort(block.equations.begin(), block.equations.end());
    std::sort(block.variables.begin(), block.variables.end());
  }
  result_.index = maxOrder + (algebraic ? 1 : 0);
}

}  // namespace pneumo::structure::index_detail
