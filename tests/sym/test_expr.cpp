#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/sym/expr.h"
#include "tests/sym/sym_test_util.h"

namespace pneumo::sym {
namespace {

using test::symbolName;

// All non-leaf ops, in enum order.
std::vector<Op> nonLeafOps() {
  std::vector<Op> ops;
  for (int i = static_cast<int>(Op::Neg); i <= static_cast<int>(Op::IfElse); ++i) {
    ops.push_back(static_cast<Op>(i));
  }
  return ops;
}

class ExprTest : public ::testing::Test {
 protected:
  std::string str(Ex e) const { return g.toString(e, symbolName); }
  double value(Ex e, double xv = 0.0, double yv = 0.0) const {
    return g.evaluate(e, [&](SymbolId id) { return id == 0 ? xv : yv; });
  }

  Graph g;
  Ex x = g.symbol(0), y = g.symbol(1), z = g.symbol(2);
};

TEST_F(ExprTest, ZeroAndOneComeFirst) {
  EXPECT_EQ(g.zero(), 0u);
  EXPECT_EQ(g.one(), 1u);
  double v = -1.0;
  EXPECT_TRUE(g.isConst(g.zero(), &v));
  EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(g.isConst(g.one(), &v));
  EXPECT_EQ(v, 1.0);
  EXPECT_TRUE(g.isZero(g.zero()));
  EXPECT_FALSE(g.isZero(g.one()));
  EXPECT_FALSE(g.isConst(x));
  EXPECT_EQ(g.constant(0.0), g.zero());
  EXPECT_EQ(g.constant(1.0), g.one());
}

TEST_F(ExprTest, HashConsingSharesIdenticalNodes) {
  EXPECT_EQ(g.symbol(0), x);
  EXPECT_NE(x, y);
  EXPECT_EQ(g.constant(2.5), g.constant(2.5));
  EXPECT_NE(g.constant(0.0), g.constant(-0.0));
  const Ex s = g.make(Op::Sin, g.add(x, y));
  const std::size_t before = g.size();
  EXPECT_EQ(g.make(Op::Sin, g.add(x, y)), s);
  EXPECT_EQ(g.size(), before);
  EXPECT_EQ(g.ifElse(g.make(Op::Lt, x, y), x, z), g.ifElse(g.make(Op::Lt, x, y), x, z));
}

TEST_F(ExprTest, CommutativeOperandsAreOrdered) {
  for (Op op : {Op::Add, Op::Mul, Op::Eq, Op::Ne, Op::And, Op::Or}) {
    EXPECT_EQ(g.make(op, x, y), g.make(op, y, x)) << opName(op);
  }
  for (Op op : {Op::Sub, Op::Div, Op::Pow, Op::Atan2, Op::Lt, Op::Le, Op::Gt, Op::Ge}) {
    EXPECT_NE(g.make(op, x, y), g.make(op, y, x)) << opName(op);
  }
  // Constants go first.
  EXPECT_EQ(g.node(g.mul(x, g.constant(3.0))).a, g.constant(3.0));
}

TEST_F(ExprTest, EveryOpFoldsConstants) {
  const double a = 0.3, b = 0.7, c = 0.2;
  for (Op op : nonLeafOps()) {
    Ex e = 0;
    switch (arity(op)) {
      case 1:
        e = g.make(op, g.constant(a));
        break;
      case 2:
        e = g.make(op, g.constant(a), g.constant(b));
        break;
      default:
        e = g.ifElse(g.constant(a), g.constant(b), g.constant(c));
    }
    double v = 0.0;
    ASSERT_TRUE(g.isConst(e, &v)) << opName(op);
    EXPECT_EQ(v, applyOp(op, a, b, c)) << opName(op);
  }
}

TEST_F(ExprTest, NaNAndInfinityAreNotFolded) {
  const Ex zero = g.zero(), one = g.one(), minusOne = g.constant(-1.0);
  const Ex nanMakers[] = {g.div(zero, zero), g.make(Op::Sqrt, minusOne), g.make(Op::Log, minusOne),
                          g.make(Op::Asin, g.constant(2.0)),
                          g.pow(g.constant(-8.0), g.constant(1.0 / 3.0))};
  for (Ex e : nanMakers) {
    EXPECT_FALSE(g.isConst(e)) << str(e);
    EXPECT_TRUE(std::isnan(value(e))) << str(e);
  }
  const Ex infinite[] = {g.div(one, zero), g.make(Op::Log, zero), g.make(Op::Exp, g.constant(1e3))};
  for (Ex e : infinite) {
    EXPECT_FALSE(g.isConst(e)) << str(e);
    EXPECT_TRUE(std::isinf(value(e))) << str(e);
  }
  EXPECT_EQ(str(g.div(zero, zero)), "0/0");
  // A NaN that is already a constant just propagates.
  double v = 0.0;
  EXPECT_TRUE(g.isConst(g.add(g.constant(std::numeric_limits<double>::quiet_NaN()), one), &v));
  EXPECT_TRUE(std::isnan(v));
}

TEST_F(ExprTest, ArithmeticIdentities) {
  const Ex zero = g.zero(), one = g.one();
  EXPECT_EQ(g.add(x, zero), x);
  EXPECT_EQ(g.add(zero, x), x);
  EXPECT_EQ(g.sub(x, zero), x);
  EXPECT_EQ(g.sub(zero, x), g.neg(x));
  EXPECT_EQ(g.sub(x, x), zero);
  EXPECT_EQ(g.mul(x, one), x);
  EXPECT_EQ(g.mul(one, x), x);
  EXPECT_EQ(g.mul(x, zero), zero);
  EXPECT_EQ(g.mul(zero, x), zero);
  EXPECT_EQ(g.mul(g.constant(-1.0), x), g.neg(x));
  EXPECT_EQ(g.div(x, one), x);
  EXPECT_EQ(g.div(zero, x), zero);
  EXPECT_EQ(g.neg(g.neg(x)), x);
  EXPECT_EQ(g.pow(x, one), x);
  EXPECT_EQ(g.pow(x, zero), one);
  EXPECT_EQ(g.neg(g.sub(x, y)), g.sub(y, x));
  EXPECT_EQ(g.add(x, g.neg(y)), g.sub(x, y));
  EXPECT_EQ(g.add(g.neg(x), y), g.sub(y, x));
  EXPECT_EQ(g.sub(x, g.neg(y)), g.add(x, y));
  EXPECT_EQ(g.neg(g.constant(2.0)), g.constant(-2.0));
}

TEST_F(ExprTest, IfElseSimplification) {
  EXPECT_EQ(g.ifElse(g.one(), x, y), x);
  EXPECT_EQ(g.ifElse(g.constant(-3.0), x, y), x);
  EXPECT_EQ(g.ifElse(g.zero(), x, y), y);
  EXPECT_EQ(g.ifElse(g.make(Op::Lt, x, y), z, z), z);
  const Ex e = g.ifElse(g.make(Op::Lt, x, y), x, y);
  EXPECT_EQ(g.node(e).op, Op::IfElse);
  EXPECT_EQ(value(e, 1.0, 2.0), 1.0);
  EXPECT_EQ(value(e, 3.0, 2.0), 2.0);
}

TEST_F(ExprTest, WrongArityThrows) {
  EXPECT_THROW(g.make(Op::Add, x), std::invalid_argument);
  EXPECT_THROW(g.make(Op::Sin, x, y), std::invalid_argument);
  EXPECT_THROW(g.make(Op::IfElse, x, y), std::invalid_argument);
  EXPECT_THROW(g.make(Op::Const, x), std::invalid_argument);
}

TEST_F(ExprTest, OpTables) {
  EXPECT_EQ(arity(Op::Const), 0);
  EXPECT_EQ(arity(Op::Symbol), 0);
  EXPECT_EQ(arity(Op::Neg), 1);
  EXPECT_EQ(arity(Op::Ceil), 1);
  EXPECT_EQ(arity(Op::Not), 1);
  EXPECT_EQ(arity(Op::Atan2), 2);
  EXPECT_EQ(arity(Op::PositiveMax), 2);
  EXPECT_STREQ(opName(Op::PositiveMax), "positiveMax");
  EXPECT_EQ(arity(Op::Or), 2);
  EXPECT_EQ(arity(Op::IfElse), 3);
  EXPECT_STREQ(opName(Op::Sin), "sin");
  EXPECT_STREQ(opName(Op::Add), "+");
  EXPECT_STREQ(opName(Op::Ne), "<>");
  EXPECT_STREQ(opName(Op::IfElse), "if");
  EXPECT_TRUE(isRelation(Op::Lt));
  EXPECT_TRUE(isRelation(Op::Ne));
  EXPECT_FALSE(isRelation(Op::And));
  EXPECT_FALSE(isRelation(Op::Max));
}

TEST(ApplyOpTest, Semantics) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(applyOp(Op::Lt, 1, 2, 0), 1.0);
  EXPECT_EQ(applyOp(Op::Ge, 1, 2, 0), 0.0);
  EXPECT_EQ(applyOp(Op::And, 2, -1, 0), 1.0);
  EXPECT_EQ(applyOp(Op::And, 2, 0, 0), 0.0);
  EXPECT_EQ(applyOp(Op::Or, 0, 0, 0), 0.0);
  EXPECT_EQ(applyOp(Op::Not, 0, 0, 0), 1.0);
  EXPECT_EQ(applyOp(Op::Not, 5, 0, 0), 0.0);
  EXPECT_EQ(applyOp(Op::IfElse, 0.5, 7, 8), 7.0);
  EXPECT_EQ(applyOp(Op::IfElse, 0.0, 7, 8), 8.0);
  EXPECT_EQ(applyOp(Op::Sign, -3, 0, 0), -1.0);
  EXPECT_EQ(applyOp(Op::Sign, 0, 0, 0), 0.0);
  EXPECT_EQ(applyOp(Op::Sign, 4, 0, 0), 1.0);
  EXPECT_EQ(applyOp(Op::Pow, 2, 10, 0), 1024.0);
  EXPECT_EQ(applyOp(Op::Atan2, 1, -1, 0), std::atan2(1.0, -1.0));
  EXPECT_EQ(applyOp(Op::Min, 2, 3, 0), 2.0);
  EXPECT_EQ(applyOp(Op::Max, 2, 3, 0), 3.0);
  EXPECT_TRUE(std::isnan(applyOp(Op::Min, nan, 3, 0)));
  EXPECT_TRUE(std::isnan(applyOp(Op::Max, 3, nan, 0)));
  EXPECT_TRUE(std::isnan(applyOp(Op::Sign, nan, 0, 0)));
  EXPECT_EQ(applyOp(Op::PositiveMax, 0, 2, 0), 1.0);
  EXPECT_EQ(applyOp(Op::PositiveMax, 3, 4, 0), 4.0);
  EXPECT_EQ(applyOp(Op::PositiveMax, -3, 4, 0), 1.0);
  EXPECT_TRUE(std::isnan(applyOp(Op::PositiveMax, nan, 1, 0)));
  EXPECT_THROW(applyOp(Op::Const, 0, 0, 0), std::invalid_argument);
}

// positiveMax is one op for what the flattener wrote as an expression before: the same
// operations, so the same values bit for bit (and the same simulations).
TEST_F(ExprTest, PositiveMaxIsTheExpandedFormBitForBit) {
  const Ex eps = g.constant(1e-7);
  const Ex root = g.make(Op::Sqrt, g.add(g.mul(x, x), g.mul(eps, eps)));
  const Ex expanded = g.ifElse(g.make(Op::Ge, x, g.zero()), g.mul(g.constant(0.5), g.add(x, root)),
                               g.div(g.mul(g.constant(0.5), g.mul(eps, eps)), g.sub(root, x)));
  const Ex op = g.make(Op::PositiveMax, x, eps);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-12.0, 4.0);
  std::vector<double> at = {0.0, -0.0, 1e-7, -1e-7, 1e300, -1e300, 5e-324};
  for (int i = 0; i < 2000; ++i) at.push_back((i % 2 ? -1.0 : 1.0) * std::pow(10.0, exponent(rng)));
  for (double v : at) {
    auto valueOf = [&](SymbolId) { return v; };
    const double a = g.evaluate(op, valueOf), b = g.evaluate(expanded, valueOf);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << v;
  }
}

TEST_F(ExprTest, ToStringArithmetic) {
  const Ex two = g.constant(2.0);
  EXPECT_EQ(str(g.add(x, y)), "x + y");
  EXPECT_EQ(str(g.sub(x, g.mul(y, two))), "x - 2*y");
  const Ex sum = g.add(x, y);
  const Ex difference = g.sub(x, y);
  EXPECT_EQ(str(g.mul(sum, difference)), "(x + y)*(x - y)");
  EXPECT_EQ(str(g.sub(x, g.add(y, z))), "x - (y + z)");
  EXPECT_EQ(str(g.sub(g.add(x, y), z)), "x + y - z");
  EXPECT_EQ(str(g.div(x, g.mul(y, z))), "x/(y*z)");
  EXPECT_EQ(str(g.div(g.mul(x, y), z)), "x*y/z");
  EXPECT_EQ(str(g.pow(x, two)), "x^2");
  EXPECT_EQ(str(g.pow(g.add(x, g.one()), g.constant(0.5))), "(1 + x)^0.5");
  EXPECT_EQ(str(g.pow(g.pow(x, y), z)), "(x^y)^z");
  EXPECT_EQ(str(g.pow(x, g.pow(y, z))), "x^(y^z)");
  EXPECT_EQ(str(g.pow(x, g.constant(-1.5))), "x^(-1.5)");
  EXPECT_EQ(str(g.neg(x)), "-x");
  EXPECT_EQ(str(g.neg(g.add(x, y))), "-(x + y)");
  EXPECT_EQ(str(g.neg(g.mul(x, y))), "-x*y");
  EXPECT_EQ(str(g.neg(g.pow(x, two))), "-x^2");
  EXPECT_EQ(str(g.pow(g.neg(x), two)), "(-x)^2");
  EXPECT_EQ(str(g.mul(y, g.neg(x))), "y*(-x)");
  EXPECT_EQ(str(g.add(g.neg(g.mul(x, y)), g.make(Op::Sin, z))), "sin(z) - x*y");
  EXPECT_EQ(str(g.mul(g.constant(-2.0), x)), "(-2)*x");
  EXPECT_EQ(str(g.add(g.constant(-2.0), x)), "-2 + x");
}

TEST_F(ExprTest, ToStringFunctionsAndLogic) {
  const Ex lt = g.make(Op::Lt, x, y);
  EXPECT_EQ(str(g.make(Op::Sin, x)), "sin(x)");
  EXPECT_EQ(str(g.make(Op::Log10, g.add(x, y))), "log10(x + y)");
  EXPECT_EQ(str(g.make(Op::Atan2, y, x)), "atan2(y, x)");
  EXPECT_EQ(str(g.make(Op::Max, x, g.mul(y, z))), "max(x, y*z)");
  EXPECT_EQ(str(lt), "x < y");
  EXPECT_EQ(str(g.make(Op::Le, g.add(x, y), z)), "x + y <= z");
  EXPECT_EQ(str(g.make(Op::Ne, x, y)), "x <> y");
  EXPECT_EQ(str(g.make(Op::Eq, x, y)), "x == y");
  EXPECT_EQ(str(g.make(Op::Not, x)), "not x");
  EXPECT_EQ(str(g.make(Op::Not, lt)), "not x < y");
  const Ex both = g.make(Op::And, lt, g.make(Op::Gt, y, z));
  EXPECT_EQ(str(both), "x < y and y > z");
  EXPECT_EQ(str(g.make(Op::Not, both)), "not (x < y and y > z)");
  EXPECT_EQ(str(g.make(Op::Or, both, g.make(Op::Ge, z, x))), "x < y and y > z or z >= x");
  EXPECT_EQ(str(g.make(Op::And, g.make(Op::Or, x, y), z)), "z and (x or y)");
  EXPECT_EQ(str(g.make(Op::Lt, lt, z)), "(x < y) < z");
  const Ex choice = g.ifElse(lt, x, g.add(y, g.one()));
  EXPECT_EQ(str(choice), "if x < y then x else 1 + y");
  EXPECT_EQ(str(g.mul(choice, z)), "z*(if x < y then x else 1 + y)");
}

TEST_F(ExprTest, ToStringConstants) {
  EXPECT_EQ(str(g.constant(0.5)), "0.5");
  EXPECT_EQ(str(g.constant(0.1)), "0.1");
  EXPECT_EQ(str(g.constant(3.0)), "3");
  EXPECT_EQ(str(g.constant(-2.25)), "-2.25");
  EXPECT_EQ(str(g.constant(1e20)), "1e+20");
  EXPECT_EQ(str(g.constant(1.5e-7)), "1.5e-07");
  EXPECT_EQ(str(g.constant(1.0 / 3.0)), "0.3333333333333333");
  EXPECT_EQ(str(g.constant(101325.0)), "101325");
}

TEST_F(ExprTest, SubstituteSimplifies) {
  const Ex product = g.mul(x, y);
  const Ex f = g.add(product, g.make(Op::Sin, x));
  EXPECT_EQ(str(g.substitute(f, {{0, z}})), "y*z + sin(z)");
  EXPECT_EQ(str(g.substitute(f, {{0, g.zero()}})), "0");
  const Ex partial = g.substitute(f, {{1, g.constant(2.0)}});
  EXPECT_EQ(str(partial), "sin(x) + 2*x");
  EXPECT_EQ(g.substitute(f, {{2, y}}), f);
  // Simultaneous replacement: x -> y and y -> x swap.
  EXPECT_EQ(g.substitute(g.sub(x, y), {{0, y}, {1, x}}), g.sub(y, x));
  double v = 0.0;
  EXPECT_TRUE(g.isConst(g.substitute(f, {{0, g.constant(0.5)}, {1, g.constant(2.0)}}), &v));
  EXPECT_DOUBLE_EQ(v, 1.0 + std::sin(0.5));
}

TEST_F(ExprTest, SymbolsAndDependsOn) {
  const Ex w = g.symbol(7);
  const Ex f = g.add(g.mul(w, z), g.make(Op::Cos, g.add(x, w)));
  EXPECT_EQ(g.symbols(f), (std::vector<SymbolId>{0, 2, 7}));
  EXPECT_TRUE(g.symbols(g.constant(4.0)).empty());
  EXPECT_TRUE(g.dependsOn(f, 0));
  EXPECT_TRUE(g.dependsOn(f, 7));
  EXPECT_FALSE(g.dependsOn(f, 1));
  EXPECT_FALSE(g.dependsOn(f, 99));
  EXPECT_TRUE(g.dependsOn(x, 0));
  EXPECT_FALSE(g.dependsOn(g.one(), 0));
}

TEST_F(ExprTest, TopoOrderPutsOperandsFirst) {
  const Ex s = g.add(x, y);
  const Ex f = g.mul(s, g.make(Op::Exp, s));
  const Ex roots[] = {f, s};
  const std::vector<Ex> order = g.topoOrder(roots);
  EXPECT_EQ(order.size(), 5u);
  std::vector<std::size_t> at(g.size(), order.size());
  for (std::size_t i = 0; i < order.size(); ++i) at[order[i]] = i;
  for (Ex e : order) {
    const Node& n = g.node(e);
    const Ex operands[3] = {n.a, n.b, n.c};
    for (int k = 0; k < arity(n.op); ++k) EXPECT_LT(at[operands[k]], at[e]);
  }
}

TEST_F(ExprTest, EvaluateUsesSymbolValues) {
  const Ex f = g.add(g.mul(x, y), g.div(g.make(Op::Sqrt, x), y));
  EXPECT_DOUBLE_EQ(value(f, 4.0, 0.5), 2.0 + 4.0);
}

}  // namespace
}  // namespace pneumo::sym
