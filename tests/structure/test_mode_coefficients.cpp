// vanishesInSomeMode: coefficients that are zero in some branch choice of their if-expressions.
#include <gtest/gtest.h>

#include "engine/structure/mode_coefficients.h"

namespace pneumo::structure {
namespace {

using sym::Ex;
using sym::Graph;

TEST(ModeCoefficients, AZeroBranchVanishes) {
  Graph g;
  const Ex locked = g.symbol(1), m = g.symbol(2);
  // d/dsa of (if locked then 0 else sa - F): zero while locked.
  EXPECT_TRUE(vanishesInSomeMode(g, g.ifElse(locked, g.zero(), g.one())));
  // A product with such a factor, and nested conditions.
  EXPECT_TRUE(vanishesInSomeMode(g, g.mul(m, g.ifElse(locked, g.zero(), g.one()))));
  EXPECT_TRUE(vanishesInSomeMode(
      g, g.ifElse(locked, g.one(), g.ifElse(g.symbol(3), g.zero(), g.constant(2.0)))));
}

TEST(ModeCoefficients, ModesThatCoverEachOtherDoNotVanish) {
  Graph g;
  const Ex locked = g.symbol(1), m = g.symbol(2);
  // (if locked then 0 else m) + (if locked then 1 else 0): 1 locked, m sliding.
  const Ex slope = g.add(g.ifElse(locked, g.zero(), m), g.ifElse(locked, g.one(), g.zero()));
  EXPECT_FALSE(vanishesInSomeMode(g, slope));
  EXPECT_FALSE(vanishesInSomeMode(g, g.ifElse(locked, g.one(), g.constant(2.0))));
  // Without if-expressions a coefficient is taken as non-zero (a parameter, a state).
  EXPECT_FALSE(vanishesInSomeMode(g, m));
  EXPECT_FALSE(vanishesInSomeMode(g, g.mul(m, g.symbol(4))));
  EXPECT_TRUE(vanishesInSomeMode(g, g.zero()));
}

TEST(ModeCoefficients, BranchesThatCancelVanish) {
  Graph g;
  const Ex c = g.symbol(1), d = g.symbol(2);
  // (if c then 1 else 0) - (if d then 1 else 0): zero when c and d agree.
  EXPECT_TRUE(
      vanishesInSomeMode(g, g.sub(g.ifElse(c, g.one(), g.zero()), g.ifElse(d, g.one(), g.zero()))));
}

}  // namespace
}  // namespace pneumo::structure
