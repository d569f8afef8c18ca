// Function programs built by hand and run by their compiled code (engine/sym/function_code.h):
// simultaneous assignments, loops, recursion, and the bounds on loop passes and call depth,
// against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "engine/sym/function.h"

namespace pneumo::sym {
namespace {

using Step = FunctionProgram::Step;

Ex slot(FunctionProgram& p, std::uint32_t s) { return p.graph.symbol(s); }

TEST(FunctionCode, AMultipleAssignmentReadsEveryValueBeforeWritingAny) {
  // (a, b) := (b, a); then (a, b) := (a + b, a): from (2, 3), (3, 2) then (5, 3).
  auto p = std::make_shared<FunctionProgram>();
  p->numSlots = 4;
  p->inputSlots = {0, 1};
  p->outputSlots = {2, 3};
  Graph& g = p->graph;
  p->steps.push_back(Step{Step::Kind::Assign, {0, 1}, {slot(*p, 1), slot(*p, 0)}, 0});
  p->steps.push_back(
      Step{Step::Kind::Assign, {0, 1}, {g.add(slot(*p, 0), slot(*p, 1)), slot(*p, 0)}, 0});
  p->steps.push_back(Step{Step::Kind::Assign, {2, 3}, {slot(*p, 0), slot(*p, 1)}, 0});
  p->finish();
  const double args[2] = {2.0, 3.0};
  EXPECT_EQ(p->evaluate(args, 0), 5.0);
  EXPECT_EQ(p->evaluate(args, 1), 3.0);
}

// s = 1 + 2 + ... + n by a while-loop: i := 1, s := 0; while i <= n: (s, i) := (s + i, i + 1).
std::shared_ptr<FunctionProgram> sumTo() {
  auto p = std::make_shared<FunctionProgram>();
  p->numSlots = 3;
  p->inputSlots = {0};
  p->outputSlots = {2};
  Graph& g = p->graph;
  const Ex n = slot(*p, 0), i = slot(*p, 1), s = slot(*p, 2);
  p->steps.push_back(Step{Step::Kind::Assign, {1, 2}, {g.one(), g.zero()}, 0});
  p->steps.push_back(Step{Step::Kind::JumpUnless, {}, {g.make(Op::Le, i, n)}, 4});
  p->steps.push_back(Step{Step::Kind::Assign, {2, 1}, {g.add(s, i), g.add(i, g.one())}, 0});
  p->steps.push_back(Step{Step::Kind::Jump, {}, {}, 1});
  p->finish();
  return p;
}

TEST(FunctionCode, AWhileLoopSumsToTheClosedForm) {
  const auto p = sumTo();
  for (double n : {0.0, 1.0, 7.0, 100.0, 12345.0}) {
    EXPECT_EQ(p->evaluate(&n, 0), n * (n + 1) / 2) << "n = " << n;
  }
}

TEST(FunctionCode, ALoopThatDoesNotEndGivesNaN) {
  // More passes than FunctionProgram::kMaxSteps allows: the sum stops with NaN.
  const auto p = sumTo();
  const double n = 2.0 * static_cast<double>(FunctionProgram::kMaxSteps);
  EXPECT_TRUE(std::isnan(p->evaluate(&n, 0)));
  // The next call runs normally.
  const double small = 10.0;
  EXPECT_EQ(p->evaluate(&small, 0), 55.0);
}

// depth(n) = if n > 0 then 1 + depth(n - 1) else 0, branching by jumps.
std::shared_ptr<FunctionProgram> depth() {
  auto p = std::make_shared<FunctionProgram>();
  p->numSlots = 2;
  p->inputSlots = {0};
  p->outputSlots = {1};
  Graph& g = p->graph;
  const Ex n = slot(*p, 0);
  const Ex inner = g.call(p, 0, std::vector<Ex>{g.sub(n, g.one())});
  p->steps.push_back(Step{Step::Kind::JumpUnless, {}, {g.make(Op::Gt, n, g.zero())}, 3});
  p->steps.push_back(Step{Step::Kind::Assign, {1}, {g.add(g.one(), inner)}, 0});
  p->steps.push_back(Step{Step::Kind::Jump, {}, {}, 4});
  p->steps.push_back(Step{Step::Kind::Assign, {1}, {g.zero()}, 0});
  g.disownCallsOf(p.get());
  p->finish();
  return p;
}

TEST(FunctionCode, RecursionRunsToItsDepthBoundThenGivesNaN) {
  const auto p = depth();
  const double shallow = 1500.0;
  EXPECT_EQ(p->evaluate(&shallow, 0), 1500.0);
  // The outermost call is depth 0: kMaxDepth calls nest, one more does not.
  const double limit = static_cast<double>(FunctionProgram::kMaxDepth) - 1.0;
  EXPECT_EQ(p->evaluate(&limit, 0), limit);
  const double deep = static_cast<double>(FunctionProgram::kMaxDepth);
  EXPECT_TRUE(std::isnan(p->evaluate(&deep, 0)));
  EXPECT_EQ(p->evaluate(&shallow, 0), 1500.0);
}

TEST(FunctionCode, TheTangentProgramGivesTheDerivativeOfTheLoop) {
  // f(x) = x^k by k multiplications (k = 3 here, a loop over a counter): f'(x) = 3 x^2.
  auto p = std::make_shared<FunctionProgram>();
  p->numSlots = 3;
  p->inputSlots = {0};
  p->outputSlots = {1};
  Graph& g = p->graph;
  const Ex x = slot(*p, 0), y = slot(*p, 1), k = slot(*p, 2);
  p->steps.push_back(Step{Step::Kind::Assign, {1, 2}, {g.one(), g.zero()}, 0});
  p->steps.push_back(Step{Step::Kind::JumpUnless, {}, {g.make(Op::Lt, k, g.constant(3))}, 4});
  p->steps.push_back(Step{Step::Kind::Assign, {1, 2}, {g.mul(y, x), g.add(k, g.one())}, 0});
  p->steps.push_back(Step{Step::Kind::Jump, {}, {}, 1});
  p->finish();
  const auto t = p->tangent();
  const double at[2] = {1.5, 2.0};
  EXPECT_EQ(p->evaluate(at, 0), 1.5 * 1.5 * 1.5);
  EXPECT_DOUBLE_EQ(t->evaluate(at, 0), 2.0 * 3.0 * 1.5 * 1.5);
}

}  // namespace
}  // namespace pneumo::sym
