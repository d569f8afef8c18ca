// assert() in a function run at simulation time (a while-loop on a state): a failing assert of
// level error stops the run at the first output point where it fails, naming its place in the
// function; one of level warning is reported once and the run goes on.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "tests/functions/function_test_support.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

// x = t; quarters(x) counts quarters in a loop up to x, so it takes a second quarter (n = 2)
// exactly when x > 0.25: with a row every 0.1 the first row past that is t = 0.3.
std::string stepsModel(const std::string& level) {
  return R"mo(model Steps
  function quarters "the smallest multiple of 0.25 not below x, counted in a loop"
    input Real x;
    output Real y;
  protected
    Integer n;
  algorithm
    y := 0;
    n := 0;
    while y < x loop
      y := y + 0.25;
      n := n + 1;
      assert(n <= 1, "more than one quarter")mo" +
         level + R"mo();
    end while;
  end quarters;
  Real x(start = 0, fixed = true);
  Real y;
equation
  der(x) = 1;
  y = quarters(x);
end Steps;
)mo";
}

sim::SimulationResult run(const structure::CompiledModel& model, TableSink& sink) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = 1.0;
  options.interval = 0.1;
  options.rtol = 1e-9;
  return sim::simulate(model, options, sink);
}

TEST(FunctionAsserts, AFailingAssertInALoopStopsTheRunWhereItFirstFails) {
  auto c = testing::compileModelText(stepsModel(""), "Steps", "steps.mo");
  TableSink sink;
  try {
    run(c->model, sink);
    ADD_FAILURE() << "expected the run to stop at t = 0.3";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("assertion failed at t = 0.3: more than one quarter"),
              std::string::npos)
        << e.format();
    // The assert's place in the function.
    EXPECT_EQ(e.loc().line, 13u) << e.format();
    EXPECT_EQ(e.loc().col, 7u) << e.format();
  }
  // The rows before the failure: y = 0 at t = 0, then one quarter.
  ASSERT_EQ(sink.times().size(), 3u);
  EXPECT_DOUBLE_EQ(sink.column("y")[0], 0.0);
  EXPECT_DOUBLE_EQ(sink.column("y")[1], 0.25);
  EXPECT_DOUBLE_EQ(sink.column("y")[2], 0.25);
}

TEST(FunctionAsserts, AWarningLevelAssertIsReportedOnceAndTheRunGoesOn) {
  auto c = testing::compileModelText(stepsModel(", AssertionLevel.warning"), "Steps", "steps.mo");
  TableSink sink;
  const sim::SimulationResult r = run(c->model, sink);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].message.find("assertion failed at t = 0.3: more than one quarter"),
            std::string::npos)
      << r.warnings[0].message;
  EXPECT_EQ(r.warnings[0].loc.line, 13u);
  // Every row, y the closed form ceil(4 x)/4.
  ASSERT_EQ(sink.times().size(), 11u);
  for (std::size_t k = 0; k < sink.times().size(); ++k) {
    const double x = sink.column("x")[k];
    EXPECT_NEAR(x, sink.times()[k], 1e-9);
    if (std::fabs(4 * x - std::round(4 * x)) < 1e-6) continue;  // (on a quarter)
    EXPECT_DOUBLE_EQ(sink.column("y")[k], std::ceil(4 * x) / 4) << "at x = " << x;
  }
}

// An assert in a branch the run does not take, and one whose condition always holds, never fail.
TEST(FunctionAsserts, AnAssertOnAPathNotTakenDoesNotFail) {
  auto c = testing::compileModelText(R"mo(model Branches
  function halve "halvings of x down to 1; an assert only where x is negative"
    input Real x;
    output Real n = 0;
  protected
    Real y = x;
  algorithm
    if y < 0 then
      assert(false, "negative argument");
    end if;
    while y >= 1 loop
      y := y/2;
      n := n + 1;
      assert(y > 0, "halving went to zero");
    end while;
  end halve;
  Real x(start = 1, fixed = true);
  Real n;
equation
  der(x) = 1;
  n = halve(x);
end Branches;
)mo",
                                     "Branches", "branches.mo");
  TableSink sink;
  const sim::SimulationResult r = run(c->model, sink);
  EXPECT_TRUE(r.warnings.empty());
  ASSERT_EQ(sink.times().size(), 11u);
  for (std::size_t k = 0; k < sink.times().size(); ++k)
    EXPECT_EQ(sink.column("n")[k], std::floor(std::log2(sink.column("x")[k])) + 1.0);
}

}  // namespace
}  // namespace pneumo
