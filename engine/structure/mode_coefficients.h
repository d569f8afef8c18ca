// Coefficients that depend on the mode of a model: an equation such as a friction element's
// `a = if locked then 0 else sa - tau0` is linear in sa, but its coefficient
// (if locked then 0 else 1) vanishes while locked. Solving it for sa would divide by zero in that
// mode, so such an equation is kept implicit (a residual of the loop, or of the DAE).
#pragma once

#include "engine/sym/expr.h"

namespace pneumo::structure {

// True when c is zero for some choice of the branches of the if-expressions in it: each distinct
// condition is set true and false (all combinations, up to 2^kMaxModeConditions of them; beyond
// that, whenever some branch is the constant zero) and c is folded again. Conditions that cannot
// hold together count too, so the answer errs on the side of "may vanish". A coefficient without
// if-expressions never vanishes here (parameters are taken as non-zero, as for any coefficient).
bool vanishesInSomeMode(sym::Graph& g, sym::Ex c);

}  // namespace pneumo::structure
