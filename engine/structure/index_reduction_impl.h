// Private to engine/structure: the state of one index reduction (reduceIndex in
// index_reduction.h), shared by its parts: pantelides.cpp (which equations to differentiate),
// index_differentiation.cpp (the derivative variables and differentiated equations) and
// dummy_derivatives.cpp (the choice of states).
#pragma once

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "engine/lang/diagnostics.h"
#include "engine/structure/index_reduction.h"
#include "engine/structure/pass_names.h"

namespace pneumo::structure::index_detail {

// A node of Pantelides' graph: derivative `order` of flat variable `var`, and the node of
// its next derivative once it exists.
struct VarNode {
  int var = -1;
  int order = 0;
  int der = -1;
};

// Derivative `order` of flat equation `eq`, with the variable nodes it involves.
struct EqNode {
  int eq = -1;
  int order = 0;
  std::vector<int> vars;
  int der = -1;
};

// One block of the highest-derivative system that holds a differentiated equation.
struct ReducedBlock {
  std::vector<int> equations;  // flat equations (undifferentiated)
  std::vector<int> variables;  // flat variables (undifferentiated)
};

// Index reduction of one model: the passes in run() order.
class Reducer {
 public:
  explicit Reducer(IndexReductionInput& in) : in_(in), fm_(in.model), g_(in.model.graph) {}

  IndexReductionResult run();

 private:
  bool isUnknown(SymbolId s) const;

  std::string equationText(int eq) const;
  Note equationNote(int eq) const;
  std::string names(const std::vector<int>& vars) const;

  int addVarNode(int var, int order);
  int addEqNode(EqNode n);

  // Variable nodes x (and der(x) for states), equation nodes with their incidence, and the
  // compiler's matching as the starting assignment.
  void buildGraph();

  // An augmenting path from equation node root over variables without a derivative node;
  // colours what it visits. Iterative, so long paths are safe.
  bool augment(int root);

  // Pantelides (1988): while an equation cannot be matched to a highest-derivative
  // variable, differentiate every equation of the failed search and give every variable
  // met a derivative, moving the assignments to the derivatives.
  void pantelides();

  [[noreturn]] void reportSingular();

  // The highest-derivative system, its BLT blocks, and the orders c_e and d_v.
  void sortHighest();

  int eqOrder(int eq) const { return order_.at(eq); }
  int varOrder(int var) const { return order_.at(-1 - var); }

  // A new continuous Real unknown: the j-th derivative of variable base.
  int newDerivative(int base, int j);

  // Derivative variables of every differentiated variable of a reduced block; der(x) in
  // every equation becomes the variable der(x).
  void createChains();

  // d/dt of an expression by the chain rule: each variable's next derivative, 1 for time,
  // 0 for parameters and piecewise-constant (discrete, event) symbols.
  Ex timeDerivative(Ex f, int eq);

  int addEquation(Ex lhs, Ex rhs, const flat::Equation& like, const std::string& kind);

  // The differentiated equations, each derivative from the one before.
  void differentiate();

  // Start values of the derivative variables, as guesses for the initialisation: each is
  // solved from an equation linear in it once the equation's other unknowns have start
  // values (a worklist over the reduced blocks' equations, all derivatives included).
  void guessDerivatives();

  // Values at the start: parameters from their bindings, unknowns from their start values.
  double startValue(SymbolId s);

  // A generic point near the start (deterministic), for when the start values are degenerate.
  double genericValue(SymbolId s);

  // Dummy derivatives for one block: the selection matrix, the choice at the start, and
  // the link equations (fixed, or switchable for a dynamic choice).
  void selectStates(const ReducedBlock& block);

  // der(chain[j-1]) = chain[j] for the true derivatives; the others are dummies.
  void addStaticLinks(const StateSet& set);

  // A parameter holding one selection coefficient.
  int newCoefficient(const std::string& name, double value, lang::SourceLoc loc);

  // links rows sum_c P[l][c] (der(a_c) - b_c): row l can pick pool entries l .. l + pool - links,
  // since the picked entries are ascending. The block goes to IDA whole.
  void addDynamicLinks(StateSet& set, const ReducedBlock& block, const std::vector<int>& algebraic);

  IndexReductionInput& in_;
  flat::Model& fm_;
  sym::Graph& g_;
  IndexReductionResult result_;
  std::vector<VarNode> vars_;
  std::vector<EqNode> eqs_;
  std::vector<int> assign_, varMark_, eqMark_;
  std::vector<int> coloredVars_, coloredEqs_;
  int stamp_ = 0;
  // Highest orders: c_e at key e, d_v at key -1 - v.
  std::unordered_map<int, int> order_;
  std::vector<ReducedBlock> blocks_;
  std::unordered_map<int, std::vector<int>> chains_;
  std::vector<std::pair<int, int>> chainPos_;
  std::unordered_map<int, std::vector<int>> derivatives_;
  std::vector<int> valueState_;
  std::vector<double> values_;
};

}  // namespace pneumo::structure::index_detail
