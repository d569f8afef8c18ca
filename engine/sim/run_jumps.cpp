// Jumps of the algebraic unknowns: when IDA's step size collapses because the solution branch
// of the algebraic equations ends (a fold: the positive feedback of a Schmitt trigger whose
// output leaves one rail), the states are held and another solution of the algebraic equations
// is looked for a moment later, as an event with no relation behind it. Only a solution that
// lies a finite distance away counts: one next to the old values means the branch went on and
// IDA failed for another reason (stiffness, a step it could not take), which is reported.
#include <algorithm>
#include <cmath>

#include "engine/sim/run.h"
#include "engine/sim/run_messages.h"

namespace pneumo::sim {

namespace {

// Start values tried per unknown: moved by these multiples of its scale, either way.
constexpr double kJumpMoves[] = {1.0, 10.0, 100.0};
// The unknowns (largest local error first) whose values are moved; more are not tried.
constexpr std::size_t kJumpUnknowns = 8;
// The solution is looked for this far (times the time scale) beyond the last step.
constexpr double kJumpDelay = 1e-9;
// More jumps than this within kJumpSpan * (stop - start) is a solution that does not go on.
constexpr std::size_t kJumpBurst = 50;
constexpr double kJumpSpan = 1e-6;
// A jump moves some algebraic unknown by at least this fraction of its scale
// (max(|value|, nominal)); a consistent point closer than that is the branch IDA was on.
constexpr double kJumpLeast = 1e-3;

}  // namespace

bool Run::jumpAlgebraic(const SolverError& failure, double target) {
  const std::vector<int>& stalled = failure.stalledUnknowns();
  if (!solver_ || stalled.empty() || fixed_) return false;
  const double t0 = solver_->time();
  const double span = result_.stop - result_.start;
  recentJumps_.push_back(t0);
  if (recentJumps_.size() > kJumpBurst) recentJumps_.pop_front();
  if (recentJumps_.size() == kJumpBurst && t0 - recentJumps_.front() <= kJumpSpan * span)
    return false;
  const double tj =
      std::min(t0 + kJumpDelay * std::max(timeScale_, std::abs(t0)), t0 + 0.5 * (target - t0));
  if (!(tj > t0)) return false;
  const std::vector<double> y0(solver_->y().begin(), solver_->y().end());
  const std::vector<double> yp0(y0.size(), 0.0);
  // The rows so far end with the values before the jump.
  emit(t0);
  const double next = std::min(result_.stop, tj + result_.interval);
  std::vector<double> start = y0;
  // How far the solver's algebraic unknowns lie from y0, relative to their scales.
  auto farthestMove = [&](int& moved) {
    const std::span<const double> y1 = solver_->y();
    double most = 0.0;
    moved = -1;
    for (std::size_t i = 0; i < y0.size(); ++i) {
      if (dae_.isDifferential(static_cast<int>(i))) continue;
      const double d = std::abs(y1[i] - y0[i]) / std::max(std::abs(y0[i]), dae_.nominal(i));
      if (d > most) most = d, moved = static_cast<int>(i);
    }
    return most;
  };
  auto consistentFrom = [&](const std::vector<double>& guess) {
    solver_->reinit(tj, guess, yp0);
    try {
      solver_->calcConsistentInitialConditions(next);
    } catch (const SolverError&) {
      return false;
    }
    int moved = -1;
    return farthestMove(moved) >= kJumpLeast;
  };
  // First the values as they stand (Newton from there may reach the other branch), then moved
  // ones (the branch that ended is left behind).
  bool found = consistentFrom(start);
  std::size_t tried = 0;
  for (std::size_t m = 0; !found && m < std::size(kJumpMoves); ++m) {
    tried = 0;
    for (int i : stalled) {
      if (found || tried == kJumpUnknowns) break;
      if (dae_.isDifferential(i)) continue;
      ++tried;
      const double scale = std::max(std::abs(y0[i]), dae_.nominal(i));
      for (double sign : {1.0, -1.0}) {
        start = y0;
        start[i] = y0[i] + sign * kJumpMoves[m] * scale;
        if (consistentFrom(start)) {
          found = true;
          break;
        }
      }
    }
  }
  if (!found) {
    // Leave the solver where it failed; the caller reports the original failure.
    solver_->reinit(t0, y0, yp0);
    return false;
  }
  ++result_.algebraicJumps;
  if (result_.algebraicJumps == 1) {
    // The unknown that moved most, relative to its scale, names the jump.
    const std::span<const double> y1 = solver_->y();
    int moved = -1;
    farthestMove(moved);
    std::string what = moved < 0 ? std::string("the algebraic unknowns")
                                 : dae_.variableName(moved) + " from " + shortNumber(y0[moved]) +
                                       " to " + shortNumber(y1[moved]);
    result_.warnings.push_back(
        {{},
         "at t = " + shortNumber(t0) +
             " IDA could not continue the solution of the algebraic equations (its step size "
             "collapsed); with the states held, another solution was found at t = " +
             shortNumber(tj) + " (" + what +
             ") and the integration went on from there; a jump like this is expected where an "
             "algebraic loop has positive feedback (a Schmitt trigger), otherwise check the "
             "model near that time"});
  }
  // Relations the new values moved to the other side are an event there.
  if (!ev_.crossingRelations.empty() && missedCrossing(tj)) {
    ++result_.stateEvents;
    handleEvent(tj, literalOverrides_, std::vector<bool>(model_.flat.samples.size(), false), false);
    settleAtSurfaces(tj);
  }
  emit(tj);
  return true;
}

}  // namespace pneumo::sim
