// Tearing of algebraic loops (BLT blocks of size > 1): a few iteration
// (tearing) variables are chosen so that the other unknowns of the block
// follow from explicitly solved equations in sequence, and the remaining
// equations are residuals in the tearing variables only.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/sym/expr.h"

namespace pneumo::structure {

// The tearing of one block, in indices local to the block.
struct Tearing {
  // Iteration variables (indices into the block's unknowns).
  std::vector<int> tearVariables;
  // Equations left as residuals (indices into the block's residuals), as many as tearVariables.
  std::vector<int> residualEquations;
  // Explicitly solved (inner) equations in evaluation order: equation first solved for variable
  // second.
  std::vector<std::pair<int, int>> inner;
};

// True when residual r = 0 can be solved explicitly for the symbol x: r is
// linear in x (x appears under no relation, sign, floor or ceil) with a
// non-zero coefficient that involves none of the unknowns.
bool solvableFor(sym::Graph& g, sym::Ex r, sym::SymbolId x,
                 std::span<const sym::SymbolId> unknowns);

// Cellier-style tearing of the block residuals[i] = 0 in unknowns[j] (the
// symbols the block determines: values, or derivatives of states). Equations
// with a single remaining unknown that they can be solved for are made
// explicit; when none is left, the unknown appearing in the most remaining
// equations (ties: the one that makes the most equations explicit next, then
// the lowest index) becomes a tearing variable. Deterministic, O(E log E) for
// E incidences (plus the symbolic derivatives). The torn system is regular
// whenever the block is: det J = det A det S with A the triangular inner part.
// With maxFill > 0, an unknown that would be made explicit from equations depending on more
// than maxFill tearing variables (through the inner equations before it) is torn instead, its
// equation a residual: more tearing variables, but each inner variable and residual in few of
// them, so a long chain of mixings gives a banded torn system instead of a dense one.
// zeroAtStart, when given, says whether a coefficient (of an unknown in an equation, over
// values known before the block) is zero or not finite at the start values: such an equation is
// not solved for that unknown (that would divide by zero at the start, e.g. by a capacitor
// voltage that starts at 0), as if the coefficient were not constant. Blocks without such a
// coefficient are torn exactly as without it.
using CoefficientTest = std::function<bool(sym::Ex)>;
Tearing tearBlock(sym::Graph& g, std::span<const sym::Ex> residuals,
                  std::span<const sym::SymbolId> unknowns, int maxFill = 0,
                  const CoefficientTest& zeroAtStart = {});

// "" when t is a valid tearing of the block: every equation is inner or a
// residual and every unknown inner or torn, exactly once; each inner equation
// is solvable for its variable and uses only tearing variables and variables
// solved before it; the residuals are as many as the tearing variables; and the
// block is structurally regular (so the torn system is). Otherwise the first
// problem found.
std::string checkTearing(sym::Graph& g, std::span<const sym::Ex> residuals,
                         std::span<const sym::SymbolId> unknowns, const Tearing& t);

// A torn BLT block of the structure stage, in flat equation and variable indices.
struct TornBlock {
  int size = 0;
  std::vector<int> tearVariables;
  std::vector<int> residualEquations;
  // (flat equation, flat variable) solved explicitly, in evaluation order.
  std::vector<std::pair<int, int>> inner;
  // False when the block went to the DAE whole because its torn residuals would reference more
  // unknowns than the block's equations do, with and without a fill limit (compile_blt.cpp).
  bool torn = true;
  // The fill limit of the tearing kept (tearBlock's maxFill; 0 for none).
  int maxFill = 0;
  // True when the loop was linear in its one tearing variable and solved in closed form
  // (compile_blt.cpp): that variable is not an IDA unknown either.
  bool closedForm = false;
};

// tearBlock over one BLT block, mapped to flat indices (flatEquations[i] is
// the flat equation of residuals[i], flatVariables[j] the variable of unknowns[j]).
TornBlock tearBltBlock(sym::Graph& g, std::span<const sym::Ex> residuals,
                       std::span<const sym::SymbolId> unknowns, std::span<const int> flatEquations,
                       std::span<const int> flatVariables, int maxFill = 0,
                       const CoefficientTest& zeroAtStart = {});

}  // namespace pneumo::structure
