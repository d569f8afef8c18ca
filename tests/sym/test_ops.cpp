// The op table (engine/sym/ops.h): each row is consistent with itself, and the helpers read it.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "engine/sym/expr.h"

namespace pneumo::sym {
namespace {

TEST(OpTable, EveryRowIsConsistent) {
  for (std::size_t i = 0; i < kNumOps; ++i) {
    const Op op = static_cast<Op>(i);
    const OpInfo& info = opInfo(op);
    SCOPED_TRACE(info.name);
    ASSERT_NE(info.name, nullptr);
    EXPECT_GT(std::strlen(info.name), 0u);
    // The derivative reads only operands the op has.
    EXPECT_EQ(info.diffOperands >> info.arity, 0u);
    EXPECT_GE(info.precedence, 0);
    EXPECT_LE(info.precedence, 8);
    switch (info.family) {
      case OpFamily::Leaf:
        EXPECT_EQ(info.arity, 0);
        EXPECT_EQ(info.print, PrintForm::Leaf);
        break;
      case OpFamily::Table:
        // A lookup names the runtime kernel's op: value and slope in 1-D, up to d2/dxdy in 2-D;
        // 4..7 the Modelica Standard Tables' value, derivatives and next event.
        EXPECT_GE(info.tableKernel, 0);
        if (info.tableKernel < 4) {
          EXPECT_LE(info.tableKernel, info.arity == 1 ? 1 : 3);
        }
        EXPECT_LE(info.tableKernel, 7);
        EXPECT_STREQ(info.cpp, "");
        break;
      case OpFamily::Call:
        // A call runs a program (function.h), not a C++ expression.
        EXPECT_EQ(info.arity, 1);
        EXPECT_STREQ(info.cpp, "");
        break;
      default:
        // A value op has a C++ spelling that reads its operands a, b, c.
        EXPECT_GE(info.arity, 1);
        EXPECT_EQ(info.tableKernel, -1);
        EXPECT_NE(std::string(info.cpp).find('a'), std::string::npos);
        break;
    }
    if (info.print == PrintForm::Infix) {
      EXPECT_EQ(info.arity, 2);
    }
    if (info.print == PrintForm::Prefix) {
      EXPECT_EQ(info.arity, 1);
    }
    if (info.print == PrintForm::Infix || info.print == PrintForm::Prefix) {
      EXPECT_GT(std::strlen(info.printText), 0u);
    }
    if (info.commutative) {
      EXPECT_EQ(info.arity, 2);
    }
  }
}

TEST(OpTable, HelpersReadTheTable) {
  EXPECT_EQ(arity(Op::Const), 0);
  EXPECT_EQ(arity(Op::Sin), 1);
  EXPECT_EQ(arity(Op::Atan2), 2);
  EXPECT_EQ(arity(Op::IfElse), 3);
  EXPECT_EQ(arity(Op::Table1D), 1);
  EXPECT_EQ(arity(Op::Table2DdXY), 2);
  EXPECT_TRUE(isTableOp(Op::Table1D));
  EXPECT_TRUE(isTableOp(Op::Table2DdXY));
  EXPECT_FALSE(isTableOp(Op::Homotopy));
  EXPECT_FALSE(isRelation(Op::Not));
  EXPECT_STREQ(opInfo(Op::Pow).cpp, "pneumo::rt::tpow(a, b)");
  EXPECT_STREQ(opInfo(Op::IfElse).cpp, "(a != 0.0 ? b : c)");
  EXPECT_EQ(opInfo(Op::Sqrt).unit, UnitRule::SquareRoot);
  EXPECT_TRUE(isCallOp(Op::Call));
  EXPECT_FALSE(isCallOp(Op::Arg));
  EXPECT_EQ(static_cast<std::size_t>(Op::Call) + 1, kNumOps);
}

// The printed text follows the table's precedences: parentheses exactly where Modelica needs
// them.
TEST(OpTable, PrintingUsesPrecedences) {
  Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1), z = g.symbol(2);
  const auto name = [](SymbolId id) { return std::string(1, "xyz"[id]); };
  EXPECT_EQ(g.toString(g.mul(g.add(x, y), z), name), "z*(x + y)");
  EXPECT_EQ(g.toString(g.add(x, g.mul(y, z)), name), "x + y*z");
  EXPECT_EQ(g.toString(g.sub(x, g.sub(y, z)), name), "x - (y - z)");
  EXPECT_EQ(g.toString(g.pow(g.neg(x), y), name), "(-x)^y");
  EXPECT_EQ(g.toString(g.make(Op::Not, g.make(Op::Lt, x, y)), name), "not x < y");
  EXPECT_EQ(g.toString(g.make(Op::And, g.make(Op::Or, x, y), z), name), "z and (x or y)");
  EXPECT_EQ(g.toString(g.ifElse(x, g.make(Op::Atan2, y, z), x), name),
            "if x then atan2(y, z) else x");
}

}  // namespace
}  // namespace pneumo::sym
