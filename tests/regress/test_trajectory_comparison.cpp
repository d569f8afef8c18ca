// The regression criterion (engine/regress/trajectory_comparison.h) on trajectories made by
// hand, with the numbers of matched points counted from the criterion's definition: a window
// of +-0.1 % of the reference's span, a tolerance of 0.2 % of max(range, |largest| / 10), 99 %.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "engine/regress/trajectory_comparison.h"

namespace {

using pneumo::regress::compareTrajectories;
using pneumo::regress::Comparison;
using pneumo::regress::Trajectory;

// f sampled at k / n for k = 0..n, one signal named y.
Trajectory sampled(const std::function<double(double)>& f, int n, double stop = 1.0) {
  Trajectory t;
  t.names = {"y"};
  t.columns.resize(1);
  for (int k = 0; k <= n; ++k) {
    const double time = stop * k / n;
    t.time.push_back(time);
    t.columns[0].push_back(f(time));
  }
  return t;
}

// A unit step at ts, with its two rows (0 then 1) at ts, on a grid of n intervals over [0, 1].
Trajectory step(double ts, int n) {
  Trajectory t;
  t.names = {"y"};
  t.columns.resize(1);
  for (int k = 0; k <= n; ++k) {
    const double time = static_cast<double>(k) / n;
    if (time > ts && (t.time.empty() || t.time.back() < ts)) {
      t.time.insert(t.time.end(), {ts, ts});
      t.columns[0].insert(t.columns[0].end(), {0.0, 1.0});
    }
    if (time == ts) {
      t.time.insert(t.time.end(), {ts, ts});
      t.columns[0].insert(t.columns[0].end(), {0.0, 1.0});
      continue;
    }
    t.time.push_back(time);
    t.columns[0].push_back(time < ts ? 0.0 : 1.0);
  }
  return t;
}

TEST(RegressCriterion, IdenticalTrajectoriesMatchAtEveryPoint) {
  const Trajectory ref = sampled([](double t) { return std::sin(6 * t); }, 500);
  const Comparison c = compareTrajectories(ref, ref);
  ASSERT_EQ(c.signals.size(), 1u);
  EXPECT_TRUE(c.matches());
  EXPECT_EQ(c.signals[0].matched, 501u);
  EXPECT_DOUBLE_EQ(c.window, 1e-3);
  // Range 2 (from -1 to 1): tolerance 0.2 % of it.
  EXPECT_NEAR(c.signals[0].tolerance, 0.004, 1e-5);
}

TEST(RegressCriterion, AnOffsetJustInsideTheToleranceMatchesAndJustOutsideDoesNot) {
  // y = t on [0, 1]: range 1, tolerance 0.002.
  const Trajectory ref = sampled([](double t) { return t; }, 100);
  // Offsets bigger than the slope can make up within +-1 ms (0.001): 0.0029 inside, 0.0031 not.
  const Comparison inside =
      compareTrajectories(sampled([](double t) { return t + 0.0029; }, 100), ref);
  EXPECT_TRUE(inside.matches());
  const Comparison outside =
      compareTrajectories(sampled([](double t) { return t + 0.0031; }, 100), ref);
  EXPECT_FALSE(outside.matches());
  ASSERT_EQ(outside.differing.size(), 1u);
  // Every point misses, by 0.0031 - 0.001 (slope times window) - 0.002; the first by more, its
  // window clipped at the run's start (no value below 0.0031 there): 0.0011, the worst.
  EXPECT_EQ(outside.signals[0].matched, 0u);
  EXPECT_EQ(outside.signals[0].worstTime, 0.0);
  EXPECT_NEAR(outside.signals[0].worstExcess, 0.0011, 1e-9);
}

TEST(RegressCriterion, TheToleranceOfAConstantSignalIsATenthOfItsMagnitude) {
  const Trajectory ref = sampled([](double) { return 100.0; }, 50);
  // 0.2 % of 100 / 10 = 0.02.
  EXPECT_TRUE(compareTrajectories(sampled([](double) { return 100.019; }, 50), ref).matches());
  EXPECT_FALSE(compareTrajectories(sampled([](double) { return 100.021; }, 50), ref).matches());
}

TEST(RegressCriterion, AJumpWithinTheTimeWindowMatchesAtEveryPoint) {
  // The reference jumps at 0.5, pneumo 0.8 ms later (the window is 1 ms): every reference
  // point, the two rows at the jump included, finds its value in the window.
  const Trajectory ref = step(0.5, 1000);
  const Comparison c = compareTrajectories(step(0.5008, 1000), ref);
  EXPECT_TRUE(c.matches());
  EXPECT_EQ(c.signals[0].matched, c.signals[0].points);
}

TEST(RegressCriterion, AJumpOutsideTheWindowMissesThePointsBetween) {
  // Reference rows every 1 ms with the jump at 0.5 (rows 0 and 1 there: 1002 points); pneumo
  // jumps at 0.5035. Reference points at 0.5 (the right limit, 1), 0.501 and 0.502 see only 0
  // within 1 ms in pneumo's run; 0.503 sees pneumo's jump at 0.5035. So 3 of 1002 points
  // miss: 99.7 %, the signal still matches.
  const Trajectory ref = step(0.5, 1000);
  const Comparison c = compareTrajectories(step(0.5035, 1000), ref);
  EXPECT_EQ(c.signals[0].points, 1002u);
  EXPECT_EQ(c.signals[0].matched, 999u);
  EXPECT_EQ(c.signals[0].worstTime, 0.5);
  EXPECT_TRUE(c.matches());
  EXPECT_EQ(c.signals[0].worstReference, 1.0);
  EXPECT_EQ(c.signals[0].worstValue, 0.0);
}

TEST(RegressCriterion, ValuesBetweenTheRunsRowsAreInterpolated) {
  // pneumo's rows every 10 ms on y = t; the reference every 1 ms: between pneumo's rows the
  // straight line is exact, so every point matches. Without interpolation (nearest row only)
  // points 3 to 7 ms from a row would miss by up to 5 ms of slope, more than 0.002 + 0.001.
  const Trajectory ref = sampled([](double t) { return t; }, 1000);
  const Comparison c = compareTrajectories(sampled([](double t) { return t; }, 100), ref);
  EXPECT_EQ(c.signals[0].matched, 1001u);
}

TEST(RegressCriterion, NinetyNinePercentOfThePointsAreNeeded) {
  // y = t at 1001 points (every 1 ms): tolerance 0.002. pneumo's rows are 0.01 too high on m
  // consecutive rows; a reference point misses when its row and both neighbours (all within
  // its +-1 ms window) are off: m - 2 points. 99 % of 1001 allows 10 misses.
  const Trajectory ref = sampled([](double t) { return t; }, 1000);
  auto off = [](int m) {
    Trajectory run = sampled([](double t) { return t; }, 1000);
    for (int k = 400; k < 400 + m; ++k) run.columns[0][static_cast<std::size_t>(k)] += 0.01;
    return run;
  };
  const Comparison twelve = compareTrajectories(off(12), ref);
  const Comparison thirteen = compareTrajectories(off(13), ref);
  EXPECT_EQ(twelve.signals[0].points - twelve.signals[0].matched, 10u);
  EXPECT_TRUE(twelve.matches());
  EXPECT_EQ(thirteen.signals[0].points - thirteen.signals[0].matched, 11u);
  EXPECT_FALSE(thirteen.matches());
}

TEST(RegressCriterion, ANaNInTheRunMissesThePointsAroundIt) {
  const Trajectory ref = sampled([](double t) { return t; }, 100);
  Trajectory run = ref;
  run.columns[0][50] = std::nan("");
  const Comparison c = compareTrajectories(run, ref);
  // The points whose +-1 ms window reaches the NaN row or the lines to it (0.49, 0.5, 0.51).
  EXPECT_EQ(c.signals[0].matched, 98u);
  EXPECT_TRUE(std::isnan(c.signals[0].worstValue));
}

TEST(RegressCriterion, TheWorstSignalIsTheOneWithTheLowestShare) {
  Trajectory ref = sampled([](double t) { return t; }, 100);
  ref.names = {"a", "b"};
  ref.columns.push_back(ref.columns[0]);
  Trajectory run = ref;
  for (double& v : run.columns[1]) v += 0.1;  // b is off everywhere
  const Comparison c = compareTrajectories(run, ref);
  ASSERT_EQ(c.differing.size(), 1u);
  EXPECT_EQ(c.differing[0], 1u);
  EXPECT_EQ(c.worst, 1);
  EXPECT_TRUE(c.signals[0].share() == 1.0);
}

}  // namespace
