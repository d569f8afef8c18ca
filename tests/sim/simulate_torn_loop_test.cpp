// Algebraic loops reach IDA torn: the inner variables of a loop are solved explicitly into the
// residuals and only the tearing variables (and inner variables whose coefficient varies) stay
// IDA unknowns; a loop linear in its one tearing variable is solved in closed form when the
// slope is constant or no state depends on the loop. Checked against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// The loop {a, b, c} is linear with constant coefficients: a = 8 + 2x, b = 4 + x/2,
// c = 5 + x/2; der(x) reads a, so x = e^-t only if a is right.
constexpr const char* kLinearLoop = R"(model LinearLoop
  Real x(start = 1, fixed = true);
  Real a, b, c;
equation
  der(x) = -x + (a - 8 - 2*x);
  a = 2*b + x;
  b = c - 1;
  c = 0.25*a + 3;
end LinearLoop;
)";

// The loop {a, b}: coefficient*a = b + 1 with b = a/2, a's coefficient varying with the state
// x or the time, under der(x) = derX.
std::string varyingLoop(const std::string& name, const std::string& derX,
                        const std::string& coefficient) {
  return "model " + name + "\n  Real x(start = 1, fixed = true);\n  Real a, b;\nequation\n" +
         "  der(x) = " + derX + ";\n  (" + coefficient + ")*a = b + 1;\n  b = 0.5*a;\nend " + name +
         ";\n";
}

// (1 + x) a = b + 1, so a = 1/(1/2 + x). der(x) = -x (1/2 + x) a = -x reads a: a stays an IDA
// unknown.
const std::string kVaryingCoefficient =
    varyingLoop("VaryingCoefficient", "-x*(0.5 + x)*a", "1 + x");

// The same loop with der(x) = -x: no state depends on it, so it is solved in closed form,
// a = -R(0)/R' with R' = 1/2 + x.
const std::string kVaryingCoefficientOutputsOnly =
    varyingLoop("VaryingCoefficientOutputsOnly", "-x", "1 + x");

// A slope that vanishes from t = 1 on: a = 1/(1 - t) is infinite there.
const std::string kVanishingSlope = varyingLoop("VanishingSlope", "-x", "max(0, 1 - time) + 0.5");

struct LoopRun {
  structure::CompiledModel model;
  testing::TableSink sink;
};

void simulateText(LoopRun& run, const std::string& text) {
  lang::SourceManager sources;
  run.model = structure::compileStructure(flattenText(sources, "loop.mo", text, {}));
  sim::SimulationOptions options;
  options.stop = 2.0;
  options.interval = 0.01;
  options.rtol = 1e-8;
  sim::simulate(run.model, options, run.sink);
}

double largestError(const testing::TableSink& sink, const std::string& name,
                    double (*exact)(double)) {
  double error = 0.0;
  const std::vector<double>& values = sink.column(name);
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    error = std::max(error, std::abs(values[i] - exact(std::exp(-sink.times()[i]))));
  }
  return error;
}

TEST(SimulateTornLoop, ConstantCoefficientLoopIsSolvedInClosedForm) {
  LoopRun run;
  simulateText(run, kLinearLoop);
  const structure::StructureReport& r = run.model.report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  EXPECT_EQ(r.tornBlocks[0].tearVariables.size(), 1u);
  EXPECT_TRUE(r.tornBlocks[0].closedForm);
  EXPECT_EQ(r.eliminatedInLoops, 3);
  // x alone.
  EXPECT_EQ(r.daeSize, 1);
  EXPECT_LT(largestError(run.sink, "x", [](double x) { return x; }), 1e-6);
  EXPECT_LT(largestError(run.sink, "a", [](double x) { return 8 + 2 * x; }), 1e-6);
  EXPECT_LT(largestError(run.sink, "b", [](double x) { return 4 + 0.5 * x; }), 1e-6);
  EXPECT_LT(largestError(run.sink, "c", [](double x) { return 5 + 0.5 * x; }), 1e-6);
}

TEST(SimulateTornLoop, VaryingCoefficientTheStatesNeedStaysInTheDae) {
  LoopRun run;
  simulateText(run, kVaryingCoefficient);
  const structure::StructureReport& r = run.model.report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  EXPECT_FALSE(r.tornBlocks[0].closedForm);
  const int a = run.model.flat.find("a");
  ASSERT_GE(a, 0);
  EXPECT_EQ(run.model.varInfo[a].role, structure::VarRole::Unknown);
  EXPECT_EQ(r.daeSize, 2);
  EXPECT_LT(largestError(run.sink, "x", [](double x) { return x; }), 1e-6);
  EXPECT_LT(largestError(run.sink, "a", [](double x) { return 1 / (0.5 + x); }), 1e-6);
  EXPECT_LT(largestError(run.sink, "b", [](double x) { return 0.5 / (0.5 + x); }), 1e-6);
}

TEST(SimulateTornLoop, VaryingCoefficientOnlyOutputsReadIsSolvedInClosedForm) {
  LoopRun run;
  simulateText(run, kVaryingCoefficientOutputsOnly);
  const structure::StructureReport& r = run.model.report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  EXPECT_TRUE(r.tornBlocks[0].closedForm);
  EXPECT_EQ(r.daeSize, 1);
  for (const char* name : {"a", "b"}) {
    const int v = run.model.flat.find(name);
    ASSERT_GE(v, 0);
    EXPECT_EQ(run.model.varInfo[v].role, structure::VarRole::Eliminated) << name;
  }
  EXPECT_LT(largestError(run.sink, "a", [](double x) { return 1 / (0.5 + x); }), 1e-6);
  EXPECT_LT(largestError(run.sink, "b", [](double x) { return 0.5 / (0.5 + x); }), 1e-6);
}

// A closed form whose slope vanishes gives no false rows: the run stops at the first row with
// an infinite value, naming the variable and the time, after the rows before it.
TEST(SimulateTornLoop, AVanishingSlopeStopsTheRunNamingTheVariableAndTheTime) {
  LoopRun run;
  try {
    simulateText(run, kVanishingSlope);
    FAIL() << "the run went through";
  } catch (const lang::ModelError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'a' is Inf at t = 1:"), std::string::npos) << message;
  }
  EXPECT_TRUE(run.model.report.tornBlocks.at(0).closedForm);
  ASSERT_GE(run.sink.times().size(), 100u);
  EXPECT_LT(run.sink.times().back(), 1.0);
  EXPECT_LT(largestError(run.sink, "x", [](double x) { return x; }), 1e-6);
}

}  // namespace
}  // namespace pneumo
