// Relations that depend on the mode they select (a mixed discrete/continuous system), settled
// within one event iteration: with pre() fixed, y and y' are made consistent with the
// relations as they stand and the relations evaluated again there, until they agree; a cycle
// between modes is resolved by trying the combinations of the relations that cycle.
//
// The case is the MSL's friction elements: `startForward = pre(mode) == Stuck and sa >
// tau0_max`, where sa is the locking torque while stuck but follows the acceleration while
// sliding. Evaluated at the y' of the mode before the event, sa reads as in the old mode, and
// the run would slide where the element must stick (and switch back at the next step, forever).
#include <algorithm>

#include "engine/sim/run.h"

namespace pneumo::sim {

namespace {

// Rounds of "consistent values, relations again" before the search; relations searched at most.
constexpr int kMaxMixedRounds = 20;
constexpr std::size_t kMaxSearchedRelations = 8;

}  // namespace

bool Run::consistentAt(double t, const std::vector<double>& yv, const std::vector<double>& ypv) {
  const double next = std::min(result_.stop, t + result_.interval);
  if (!(next > t)) return false;
  solver_->reinit(t, yv, ypv, IdaSolver::RestartStep::Estimate);
  try {
    solver_->calcConsistentInitialConditions(next);
  } catch (const SolverError&) {
    // A mode whose equations have no consistent solution here is not the one.
    return false;
  }
  yProbe_.assign(solver_->y().begin(), solver_->y().end());
  ypProbe_.assign(solver_->yp().begin(), solver_->yp().end());
  return true;
}

bool Run::settleMixedRelations(double t, std::vector<double>& yv, std::vector<double>& ypv,
                               const std::vector<int>& overrides) {
  std::vector<double>& rel = dae_.relationBank();
  if (rel.empty()) return false;
  std::vector<std::vector<double>> seen = {rel};
  bool moved = false;
  for (int round = 0; round < kMaxMixedRounds; ++round) {
    if (!consistentAt(t, yv, ypv)) return moved;
    if (!evaluateRelations(t, yProbe_.data(), ypProbe_.data(), overrides, false)) {
      // Consistent. When nothing moved, y and y' stay as they were (the restart recomputes
      // them as before).
      if (moved) {
        yv = yProbe_;
        ypv = ypProbe_;
      }
      return moved;
    }
    moved = true;
    yv = yProbe_;
    ypv = ypProbe_;
    if (std::find(seen.begin(), seen.end(), rel) != seen.end()) break;
    seen.push_back(rel);
  }
  // A cycle: the relations that took both values, all their combinations from "all false"
  // (for friction: stuck first) until one is consistent with the values it implies.
  std::vector<std::size_t> cycling;
  for (std::size_t k = 0; k < rel.size(); ++k) {
    for (const std::vector<double>& s : seen) {
      if (s[k] != seen.front()[k]) {
        cycling.push_back(k);
        break;
      }
    }
  }
  if (cycling.empty() || cycling.size() > kMaxSearchedRelations) return moved;
  const std::vector<double> last = rel;
  const std::vector<double> yLast = yv, ypLast = ypv;
  for (unsigned mask = 0; mask < (1u << cycling.size()); ++mask) {
    rel = last;
    for (std::size_t j = 0; j < cycling.size(); ++j) rel[cycling[j]] = (mask >> j) & 1u;
    if (!consistentAt(t, yLast, ypLast)) continue;
    if (!evaluateRelations(t, yProbe_.data(), ypProbe_.data(), overrides, false)) {
      yv = yProbe_;
      ypv = ypProbe_;
      return true;
    }
  }
  // None is consistent: the run goes on from the last round, as without the search.
  rel = last;
  yv = yLast;
  ypv = ypLast;
  return true;
}

}  // namespace pneumo::sim
