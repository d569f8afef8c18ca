// Root search of the IDA driver: the root functions on y(tn) after each single step, then an
// Illinois iteration on the step's interpolant to the first root.
#include <cmath>
#include <limits>
#include <utility>

#include "engine/sim/ida_impl.h"

namespace pneumo::sim {

void IdaSolver::Impl::rootsOnInterpolant(double tt, std::vector<double>& g) {
  checkSetup(IDAGetDky(mem.get(), tt, 0, rootY.get()), "IDAGetDky");
  checkSetup(IDAGetDky(mem.get(), tt, 1, rootYp.get()), "IDAGetDky");
  system.roots(tt, N_VGetArrayPointer(rootY.get()), N_VGetArrayPointer(rootYp.get()), g.data());
}

void IdaSolver::Impl::startRootSearch() {
  ensureYp();
  system.roots(checkedTo, N_VGetArrayPointer(yy.get()), N_VGetArrayPointer(yp.get()), gLo.data());
  for (std::size_t i = 0; i < gLo.size(); ++i) rootActive[i] = gLo[i] != 0.0;
  stepEnd = checkedTo;
  gLoStale = false;
}

void IdaSolver::Impl::searchRoots() {
  const std::size_t m = gLo.size();
  // A sign change, or reaching zero, of an active root function between lo and hi.
  const auto crossed = [&](std::size_t i, const std::vector<double>& lo,
                           const std::vector<double>& hi) {
    return rootActive[i] && hi[i] != lo[i] && (hi[i] == 0.0 || (lo[i] < 0.0) != (hi[i] < 0.0));
  };
  bool any = false;
  for (std::size_t i = 0; i < m && !any; ++i) any = crossed(i, gLo, gEnd);
  if (!any) {
    // No root: a function that was zero at the start takes part again once it is not.
    std::swap(gLo, gEnd);
    for (std::size_t i = 0; i < m; ++i) rootActive[i] = rootActive[i] || gLo[i] != 0.0;
    checkedTo = stepEnd;
    return;
  }
  // Illinois iteration on the step's interpolant, as IDA's IDARootfind: the bracket (lo, hi]
  // shrinks to the time tolerance around the first root of the functions that change sign.
  double lo = checkedTo, hi = stepEnd, h = 0.0;
  if (IDAGetLastStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
  const double ttol =
      (std::abs(stepEnd) + std::abs(h)) * std::numeric_limits<double>::epsilon() * 100.0;
  std::vector<double> gAtLo = gLo, gHi = gEnd, gMid(m);
  // The function whose linear estimate puts its root first.
  const auto leading = [&]() {
    std::size_t best = m;
    double bestFraction = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      if (!crossed(i, gAtLo, gHi)) continue;
      const double fraction = std::abs(gHi[i] / (gHi[i] - gAtLo[i]));
      if (best == m || fraction > bestFraction) {
        best = i;
        bestFraction = fraction;
      }
    }
    return best;
  };
  std::size_t lead = leading();
  int side = 0, previousSide = 0;
  double alpha = 1.0;
  while (std::abs(hi - lo) > ttol && gHi[lead] != 0.0) {
    alpha = side == previousSide && side != 0 ? (side == 2 ? alpha * 2.0 : alpha * 0.5) : 1.0;
    double mid = hi - (hi - lo) * gHi[lead] / (gHi[lead] - alpha * gAtLo[lead]);
    // Keep the trial point off the ends of the bracket.
    const double span = std::abs(hi - lo);
    const double fraction = span / ttol > 5.0 ? 0.1 : 0.5 / (span / ttol);
    if (std::abs(mid - lo) < 0.5 * ttol) mid = lo + fraction * (hi - lo);
    if (std::abs(hi - mid) < 0.5 * ttol) mid = hi - fraction * (hi - lo);
    rootsOnInterpolant(mid, gMid);
    previousSide = side;
    bool left = false;
    for (std::size_t i = 0; i < m && !left; ++i) left = crossed(i, gAtLo, gMid);
    if (left) {
      // A root in (lo, mid].
      hi = mid;
      gHi = gMid;
      side = 1;
      lead = leading();
    } else {
      lo = mid;
      gAtLo = gMid;
      side = 2;
    }
  }
  // The root is reported at hi, where the functions have crossed (or reached zero).
  for (std::size_t i = 0; i < m; ++i) {
    rootsFound[i] = crossed(i, gAtLo, gHi) ? (gHi[i] > gAtLo[i] ? 1 : -1) : 0;
  }
  rootPending = true;
  rootTime = hi;
  checkedTo = hi;
  gLo = gHi;
  // A function exactly at zero at the root takes part again once it moves off zero.
  for (std::size_t i = 0; i < m; ++i) rootActive[i] = rootActive[i] && gLo[i] != 0.0;
}

}  // namespace pneumo::sim
