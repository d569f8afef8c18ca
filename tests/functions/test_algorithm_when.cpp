// when-statements in a model's algorithm section (sampled counters and holds, elsewhen, two
// when-statements assigning one variable, the value before the event read by a variable not yet
// assigned in the branch), short function
// definitions (function F = G(k = 3)) and the MSL's error() in functions, simulated against
// hand-computed values; the errors name the file, line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/functions/function_test_support.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

TableSink simulateText(const std::string& text, const std::string& name, double stop) {
  return testing::runModel(testing::compileModelText(text, name, "when.mo")->model, stop, 0.01);
}

void expectError(const std::string& text, const std::string& name, std::uint32_t line,
                 std::uint32_t col, const std::string& phrase) {
  testing::expectModelError(text, name, line, col, phrase);
}

TEST(AlgorithmWhen, ASampledCounterAndHoldTakeTheirValuesAtEachSample) {
  // Samples at 0, 0.25, 0.5, ...: after the k-th (k = 1, 2, ...) n = k, h = its time, and
  // m = 2 h + n uses the values just assigned in the same branch.
  TableSink t = simulateText(R"mo(model W
  Integer n(start = 0, fixed = true);
  discrete Real h(start = 0, fixed = true);
  discrete Real m(start = 0, fixed = true);
  Real x(start = 0, fixed = true);
algorithm
  when sample(0, 0.25) then
    n := n + 1;
    h := time;
    m := 2*h + n;
  end when;
equation
  der(x) = 1;
end W;
)mo",
                             "W", 1.2);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    // Rows at an event instant show the values before and after it: skip them.
    double phase = std::fmod(tm, 0.25);
    if (phase < 1e-9 || 0.25 - phase < 1e-9) continue;
    int k = static_cast<int>(std::floor(tm / 0.25)) + 1;
    EXPECT_EQ(t.column("n")[i], k) << tm;
    EXPECT_NEAR(t.column("h")[i], 0.25 * (k - 1), 1e-12) << tm;
    EXPECT_NEAR(t.column("m")[i], 0.5 * (k - 1) + k, 1e-12) << tm;
  }
  EXPECT_EQ(t.last("n"), 5.0);
}

TEST(AlgorithmWhen, ElsewhenResetsWhatTheFirstBranchCounts) {
  // n counts samples every 0.1 s; when x = time passes 0.55 the elsewhen branch resets it to
  // 0, and the samples after that count again from 0: 0.6 -> 1, 0.7 -> 2.
  TableSink t = simulateText(R"mo(model R
  Integer n(start = 0, fixed = true);
  Real x(start = 0, fixed = true);
algorithm
  when sample(0, 0.1) then
    n := n + 1;
  elsewhen x > 0.55 then
    n := 0;
  end when;
equation
  der(x) = 1;
end R;
)mo",
                             "R", 0.75);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    if (std::fabs(tm - 0.525) < 0.02) {
      EXPECT_EQ(t.column("n")[i], 6) << tm;
    }
    if (std::fabs(tm - 0.58) < 0.01) {
      EXPECT_EQ(t.column("n")[i], 0) << tm;
    }
  }
  EXPECT_EQ(t.last("n"), 2.0);
}

TEST(ShortFunctions, AShortDefinitionTakesTheBaseWithItsNewDefaults) {
  TableSink t = simulateText(R"mo(package P
  function gain
    input Real u;
    input Real k = 1;
    output Real y;
  algorithm
    y := k*u;
  end gain;
  function triple = gain(k = 3);
  function same = gain;
end P;
model M
  Real a = P.triple(time);
  Real b = P.triple(time, k = 5);
  Real c = P.same(2*time);
end M;
)mo",
                             "M", 1.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    EXPECT_NEAR(t.column("a")[i], 3 * tm, 1e-14);
    EXPECT_NEAR(t.column("b")[i], 5 * tm, 1e-14);
    EXPECT_NEAR(t.column("c")[i], 2 * tm, 1e-14);
  }
}

TEST(ShortFunctions, AnErrorCallFailsTheRunOnlyWhereItIsReached) {
  // error() of the MSL's Streams is external "C" ModelicaError: a branch that constant
  // arguments rule out is dropped; one reached at run time stops the run with its message.
  const std::string text = R"mo(package S
  function error
    input String string;
  external "C" ModelicaError(string);
  end error;
  function checked
    input Real u;
    input Real limit;
    output Real y;
  algorithm
    if u > limit then
      error("u = " + String(u) + " is above the limit");
    end if;
    y := 2*u;
  end checked;
end S;
model M
  Real a = S.checked(3, 5);
  Real b = S.checked(time, 0.5);
end M;
)mo";
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = "M";
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "err.mo", text, options));
  sim::SimulationOptions sim;
  sim.stop = 1.0;
  sim.interval = 0.1;
  TableSink sink;
  try {
    sim::simulate(model, sim, sink);
    ADD_FAILURE() << "expected the run to stop after t = 0.5";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("u = ... is above the limit"), std::string::npos) << e.message();
    // Relations in functions make no events: the failure is seen at the first check after 0.5.
    std::size_t at = e.message().find("t = ");
    ASSERT_NE(at, std::string::npos) << e.message();
    double when = std::stod(e.message().substr(at + 4));
    EXPECT_GT(when, 0.5);
    EXPECT_LE(when, 0.6 + 1e-12);
    EXPECT_EQ(e.loc().line, 12u);
  }
  EXPECT_NEAR(sink.column("a")[0], 6.0, 1e-15);
}

TEST(AlgorithmWhenErrors, AWhenStatementInAFunctionIsRefused) {
  expectError(R"mo(function f
  input Real u;
  output Real y;
algorithm
  y := u;
  when u > 1 then
    y := 0;
  end when;
end f;
model M
  Real z = f(time);
end M;
)mo",
              "M", 6, 3, "a when-statement is not allowed in a function ('f')");
}

TEST(AlgorithmWhen, TwoWhenStatementsMayAssignOneVariableAndTheLaterOneWins) {
  // Modelica 3.6, 11.2.7: the statements run in order. on switches on at 0.3 and off at 0.6;
  // at 0.5 both statements on k fire and the second one's value, 2, stands.
  TableSink t = simulateText(R"mo(model S
  Boolean on(start = false, fixed = true);
  Integer k(start = 0, fixed = true);
  Real x(start = 0, fixed = true);
algorithm
  when x > 0.3 then
    on := true;
  end when;
  when x > 0.6 then
    on := false;
  end when;
  when x > 0.5 then
    k := 1;
  end when;
  when x > 0.5 then
    k := 2;
  end when;
equation
  der(x) = 1;
end S;
)mo",
                             "S", 0.8);
  int checked = 0;
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    if (std::abs(tm - 0.3) < 1e-6 || std::abs(tm - 0.5) < 1e-6 || std::abs(tm - 0.6) < 1e-6)
      continue;
    EXPECT_EQ(t.column("on")[i], tm > 0.3 && tm < 0.6 ? 1.0 : 0.0) << tm;
    EXPECT_EQ(t.column("k")[i], tm > 0.5 ? 2.0 : 0.0) << tm;
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(t.last("on"), 0.0);
  EXPECT_EQ(t.last("k"), 2.0);
}

TEST(AlgorithmWhenErrors, ALaterWhenStatementAssigningFewerVariablesIsRefused) {
  expectError(R"mo(model M
  discrete Real a(start = 0, fixed = true);
  discrete Real b(start = 0, fixed = true);
algorithm
  when time > 0.5 then
    a := 1;
    b := 1;
  end when;
  when time > 0.7 then
    a := 2;
  end when;
end M;
)mo",
              "M", 9, 3, "but not 'b', which that one also assigns");
}

TEST(AlgorithmWhenErrors, AVariableAssignedInsideAndOutsideAWhenIsRefused) {
  expectError(R"mo(model M
  discrete Real h(start = 0, fixed = true);
algorithm
  when sample(0, 0.1) then
    h := time;
  end when;
  h := 1;
end M;
)mo",
              "M", 7, 3, "'h' is assigned both inside and outside a when-statement");
}

TEST(ExternalCode, AnExternalObjectWhoseConstructorIsDefinedNowhereIsNamed) {
  expectError(R"mo(class Table
  extends ExternalObject;
  function constructor
    input Real x;
    output Table t;
  external "C" t = table_init(x);
  end constructor;
end Table;
model M
  parameter Table id = Table(1);
end M;
)mo",
              "M", 10, 24,
              "'Table.constructor' (the C function 'table_init') cannot be called: the C function "
              "'table_init' is defined neither by the Include annotation nor by a library");
}

}  // namespace
}  // namespace pneumo
