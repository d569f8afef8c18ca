#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "engine/sym/expr.h"
#include "tests/sym/sym_test_util.h"

namespace pneumo::sym {
namespace {

using test::matchesFiniteDifference;

struct Range {
  double lo, hi;
};

class DiffTest : public ::testing::Test {
 protected:
  // Checks all first and second partials of f in x and y at random points of
  // the box, skipping points where `valid` (when given) says no.
  void checkDerivatives(Ex f, Range xr, Range yr,
                        const std::function<bool(double, double)>& valid = nullptr) {
    std::uniform_real_distribution<double> ux(xr.lo, xr.hi), uy(yr.lo, yr.hi);
    int checked = 0;
    while (checked < 10) {
      const std::vector<double> at = {ux(rng), uy(rng)};
      if (valid && !valid(at[0], at[1])) continue;
      ++checked;
      for (SymbolId i : {0u, 1u}) {
        EXPECT_TRUE(matchesFiniteDifference(g, f, i, at))
            << str(f) << " at (" << at[0] << ", " << at[1] << ")";
        const Ex df = g.diff(f, i);
        for (SymbolId j : {0u, 1u}) {
          EXPECT_TRUE(matchesFiniteDifference(g, df, j, at))
              << "second derivative of " << str(f) << " at (" << at[0] << ", " << at[1] << ")";
        }
      }
    }
  }

  std::string str(Ex e) const { return g.toString(e, test::symbolName); }
  Ex c(double v) { return g.constant(v); }

  Graph g;
  Ex x = g.symbol(0), y = g.symbol(1);
  // Mildly coupled operands, p close to x and q close to y.
  Ex p = g.mul(x, g.add(g.one(), g.mul(c(0.1), y)));
  Ex q = g.mul(y, g.add(g.one(), g.mul(c(0.1), x)));
  std::mt19937 rng{20240601};
};

TEST_F(DiffTest, ExactForms) {
  EXPECT_EQ(g.diff(x, 0), g.one());
  EXPECT_EQ(g.diff(y, 0), g.zero());
  EXPECT_EQ(g.diff(c(4.0), 0), g.zero());
  EXPECT_EQ(str(g.diff(g.pow(x, c(3.0)), 0)), "3*x^2");
  EXPECT_EQ(str(g.diff(g.pow(x, c(2.0)), 0)), "2*x");
  EXPECT_EQ(str(g.diff(g.make(Op::Sin, x), 0)), "cos(x)");
  EXPECT_EQ(str(g.diff(g.make(Op::Cos, x), 0)), "-sin(x)");
  EXPECT_EQ(str(g.diff(g.mul(x, y), 0)), "y");
  EXPECT_EQ(str(g.diff(g.div(g.one(), x), 0)), "(-1/x)/x");
  EXPECT_EQ(str(g.diff(g.make(Op::Abs, x), 0)), "sign(x)");
  EXPECT_EQ(str(g.diff(g.make(Op::Sqrt, x), 0)), "1/(2*sqrt(x))");
  EXPECT_EQ(str(g.diff(g.make(Op::Min, x, y), 0)), "if x < y then 1 else 0");
  EXPECT_EQ(str(g.diff(g.make(Op::Max, x, y), 1)), "if x >= y then 0 else 1");
  EXPECT_EQ(str(g.diff(g.ifElse(g.make(Op::Lt, x, y), g.mul(x, x), y), 0)),
            "if x < y then x + x else 0");
}

TEST_F(DiffTest, PiecewiseConstantAndLogicHaveZeroDerivative) {
  for (Op op : {Op::Sign, Op::Floor, Op::Ceil, Op::Not}) {
    EXPECT_EQ(g.diff(g.make(op, g.mul(x, y)), 0), g.zero()) << opName(op);
  }
  for (Op op : {Op::Lt, Op::Le, Op::Gt, Op::Ge, Op::Eq, Op::Ne, Op::And, Op::Or}) {
    EXPECT_EQ(g.diff(g.make(op, p, q), 0), g.zero()) << opName(op);
  }
}

TEST_F(DiffTest, MemoisedPerSymbol) {
  const Ex f = g.make(Op::Exp, g.mul(p, q));
  const Ex dx = g.diff(f, 0);
  const std::size_t size = g.size();
  EXPECT_EQ(g.diff(f, 0), dx);
  EXPECT_EQ(g.size(), size);
  EXPECT_NE(g.diff(f, 1), dx);
}

TEST_F(DiffTest, UnaryOpsMatchFiniteDifferences) {
  const struct {
    Op op;
    Range x;
  } cases[] = {
      {Op::Neg, {-2, 2}},      {Op::Sqrt, {0.3, 3}},    {Op::Exp, {-2, 2}},  {Op::Log, {0.3, 3}},
      {Op::Log10, {0.3, 3}},   {Op::Sin, {-3, 3}},      {Op::Cos, {-3, 3}},  {Op::Tan, {-1.2, 1.2}},
      {Op::Asin, {-0.8, 0.8}}, {Op::Acos, {-0.8, 0.8}}, {Op::Atan, {-3, 3}}, {Op::Sinh, {-2, 2}},
      {Op::Cosh, {-2, 2}},     {Op::Tanh, {-2, 2}},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(opName(k.op));
    checkDerivatives(g.make(k.op, p), k.x, {-1, 1});
  }
  SCOPED_TRACE("abs");
  checkDerivatives(g.make(Op::Abs, p), {-2, 2}, {-1, 1},
                   [](double xv, double) { return std::abs(xv) > 0.1; });
}

TEST_F(DiffTest, StepFunctionsAwayFromJumps) {
  // The product keeps second derivatives non-trivial; u stays 0.05 from integers.
  for (Op op : {Op::Sign, Op::Floor, Op::Ceil}) {
    SCOPED_TRACE(opName(op));
    checkDerivatives(g.mul(g.make(op, p), q), {-3, 3}, {-1, 1}, [](double xv, double yv) {
      const double u = xv * (1 + 0.1 * yv);
      return std::abs(u - std::round(u)) > 0.05;
    });
  }
}

// The stream-mixing weight positiveMax(x, eps) with the flattener's eps = 1e-7 kg/s: where a
// member draws from its node (x << -eps) the weight is eps^2/(4 |x|) and its slope
// eps^2/(4 x^2), both far below the rounding of x + sqrt(x^2 + eps^2). The derivative must keep
// them to a few ulps, against the closed forms in long double.
TEST_F(DiffTest, PositiveMaxSlopeKeepsItsDigitsFarFromZero) {
  const Ex w = g.make(Op::PositiveMax, x, c(1e-7));
  const Ex dw = g.diff(w, 0);
  for (double xv : {-1e3, -1.0, -1e-5, -1e-7, 0.0, 1e-7, 1e-5, 1.0, 1e3}) {
    SCOPED_TRACE(xv);
    const long double e = 1e-7L, xl = xv, r = std::sqrt(xl * xl + e * e);
    const long double weight = xl >= 0 ? (xl + r) / 2 : e * e / (2 * (r - xl));
    const long double slope = weight / r;
    const double at[] = {xv, 0.0};
    auto valueOf = [&](SymbolId id) { return at[id]; };
    EXPECT_NEAR(g.evaluate(w, valueOf), static_cast<double>(weight),
                4e-16 * static_cast<double>(weight));
    EXPECT_NEAR(g.evaluate(dw, valueOf), static_cast<double>(slope),
                4e-16 * static_cast<double>(slope));
  }
}

TEST_F(DiffTest, BinaryOpsMatchFiniteDifferences) {
  for (Op op : {Op::Add, Op::Sub, Op::Mul}) {
    SCOPED_TRACE(opName(op));
    checkDerivatives(g.make(op, p, q), {-2, 2}, {-2, 2});
  }
  SCOPED_TRACE("div");
  checkDerivatives(g.div(p, q), {-2, 2}, {0.5, 2});
  SCOPED_TRACE("general pow");
  checkDerivatives(g.pow(p, q), {0.5, 2}, {-2, 2});
  SCOPED_TRACE("atan2");
  checkDerivatives(g.make(Op::Atan2, p, q), {-2, 2}, {-2, 2},
                   [](double xv, double) { return std::abs(xv) > 0.1; });
  SCOPED_TRACE("positiveMax");
  checkDerivatives(g.make(Op::PositiveMax, p, q), {-2, 2}, {0.2, 2});
  for (Op op : {Op::Min, Op::Max}) {
    SCOPED_TRACE(opName(op));
    checkDerivatives(g.make(op, p, q), {-2, 2}, {-2, 2}, [](double xv, double yv) {
      return std::abs(xv * (1 + 0.1 * yv) - yv * (1 + 0.1 * xv)) > 0.05;
    });
  }
}

TEST_F(DiffTest, PowerSpecialCases) {
  SCOPED_TRACE("integer power of a negative base");
  checkDerivatives(g.pow(p, c(3.0)), {-2, 2}, {-1, 1});
  SCOPED_TRACE("square root as power");
  checkDerivatives(g.pow(p, c(0.5)), {0.5, 2}, {-1, 1});
  SCOPED_TRACE("negative power");
  checkDerivatives(g.pow(p, c(-2.0)), {0.5, 2}, {-1, 1});
  SCOPED_TRACE("constant base");
  checkDerivatives(g.pow(c(2.0), q), {-1, 1}, {-2, 2});
  SCOPED_TRACE("symbolic exponent, negative base");
  checkDerivatives(g.pow(g.sub(c(-3.0), g.mul(x, x)), g.make(Op::Floor, y)), {-1, 1}, {0.2, 2.8},
                   [](double, double yv) { return std::abs(yv - std::round(yv)) > 0.05; });
}

TEST_F(DiffTest, IfElseDifferentiatesBranches) {
  const Ex f = g.ifElse(g.make(Op::Gt, x, y), g.make(Op::Sin, g.mul(x, y)), g.add(g.mul(x, x), y));
  checkDerivatives(f, {-2, 2}, {-2, 2},
                   [](double xv, double yv) { return std::abs(xv - yv) > 0.05; });
}

TEST_F(DiffTest, CompositeExpression) {
  const Ex num = g.make(Op::Exp, g.make(Op::Sin, g.mul(x, y)));
  const Ex den = g.add(g.one(), g.pow(x, c(2.0)));
  const Ex tail =
      g.mul(g.make(Op::Atan2, y, x), g.make(Op::Log, g.add(c(2.0), g.make(Op::Cos, x))));
  checkDerivatives(g.add(g.div(num, den), tail), {0.2, 2}, {-2, 2});
}

TEST_F(DiffTest, DeepLeftToRightSum) {
  // sum_i sin(c_i x) * y with 20000 terms: derivative chains are just as deep.
  Ex s = g.zero();
  double want = 0.0;
  const double xv = 0.7, yv = 1.3;
  for (int i = 0; i < 20000; ++i) {
    const double ci = 1.0 + 1e-4 * i;
    s = g.add(s, g.mul(g.make(Op::Sin, g.mul(c(ci), x)), y));
    want += ci * std::cos(ci * xv) * yv;
  }
  const Ex ds = g.diff(s, 0);
  EXPECT_NEAR(test::tapeValue(g, ds, {xv, yv}), want, 1e-9 * std::abs(want));
  const Ex dsy = g.diff(ds, 1);
  EXPECT_NEAR(test::tapeValue(g, dsy, {xv, yv}), want / yv, 1e-9 * std::abs(want));
}

}  // namespace
}  // namespace pneumo::sym
