// simulate() with the algebraic unknowns out of IDA's error test (the default) and in it
// (SimulationOptions::errorTest), against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// x = e^-t; z + z^3 = 10 sin(20 x) is nonlinear in z, so z stays an algebraic unknown of IDA.
constexpr const char* kModel = R"(model ImplicitAlgebraic
  Real x(start = 1, fixed = true);
  Real z(start = 0);
equation
  der(x) = -x;
  z + z^3 = 10*sin(20*x);
end ImplicitAlgebraic;
)";

// The root of z + z^3 = c (increasing in z), by bisection: independent of the solver.
double cubicRoot(double c) {
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mid + mid * mid * mid < c ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct ModelRun {
  long steps = 0;
  double stateError = 0.0, algebraicError = 0.0;
};

ModelRun simulateModel(std::optional<sim::ErrorTest> errorTest) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "implicit.mo", kModel, {}));
  sim::SimulationOptions options;
  options.stop = 2.0;
  options.interval = 0.002;
  options.rtol = 1e-6;
  options.errorTest = errorTest;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  ModelRun run;
  run.steps = result.stats.steps;
  const std::vector<double>& x = sink.column("x");
  const std::vector<double>& z = sink.column("z");
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double xExact = std::exp(-sink.times()[i]);
    run.stateError = std::max(run.stateError, std::abs(x[i] - xExact));
    run.algebraicError =
        std::max(run.algebraicError, std::abs(z[i] - cubicRoot(10 * std::sin(20 * xExact))));
  }
  return run;
}

// Both ways z is as accurate as x allows (|dz/dx| <= 200, at z = 0); the states-only test
// needs fewer steps.
TEST(SimulateAlgebraic, StatesOnlyErrorTestKeepsAlgebraicOutputsAccurate) {
  const ModelRun statesOnly = simulateModel(std::nullopt);
  const ModelRun all = simulateModel(sim::ErrorTest::All);
  EXPECT_LT(statesOnly.stateError, 2e-5);
  EXPECT_LT(all.stateError, 2e-5);
  EXPECT_LT(statesOnly.algebraicError, 200 * statesOnly.stateError + 1e-6);
  EXPECT_LT(all.algebraicError, 200 * all.stateError + 1e-6);
  EXPECT_LT(statesOnly.steps, all.steps);
  // An index-1 model is tested on its states by default.
  EXPECT_EQ(simulateModel(sim::ErrorTest::States).steps, statesOnly.steps);
}

// Two unit masses joined by a rigid rod (s1 = s2: index 3, reduced with dummy derivatives), a
// unit spring on the first: s = sqrt(2) sin(t / sqrt(2)) for v(0) = 1. z steps from 0 to the
// root of z + z^3 = 10 within 0.1 ms where s passes 0.5 (a sharp smooth switch, like a valve
// path's outflow enthalpy when its flow reverses); nothing depends on z.
constexpr const char* kRodModel = R"(model RodAndSwitch
  Real s1(start = 0, fixed = true);
  Real v1(start = 1, fixed = true);
  Real s2;
  Real v2;
  Real f;
  Real z(start = 0);
equation
  der(s1) = v1;
  der(s2) = v2;
  der(v1) = -s1 + f;
  der(v2) = -f;
  s1 = s2;
  z + z^3 = 5*(1 + tanh((s1 - 0.5)/1e-4));
end RodAndSwitch;
)";

struct RodRun {
  sim::SimulationResult result;
  double positionError = 0.0, switchError = 0.0;
};

RodRun simulateRod(std::optional<sim::ErrorTest> errorTest) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "rod.mo", kRodModel, {}));
  EXPECT_GT(model.report.index, 1);
  sim::SimulationOptions options;
  options.stop = 3.0;
  options.interval = 0.01;
  options.rtol = 1e-6;
  options.errorTest = errorTest;
  testing::TableSink sink;
  RodRun run;
  run.result = sim::simulate(model, options, sink);
  const double w = 1.0 / std::sqrt(2.0);
  const std::vector<double>& s1 = sink.column("s1");
  const std::vector<double>& s2 = sink.column("s2");
  const std::vector<double>& z = sink.column("z");
  const double zHigh = cubicRoot(10.0);
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double exact = std::sqrt(2.0) * std::sin(w * sink.times()[i]);
    run.positionError =
        std::max({run.positionError, std::abs(s1[i] - exact), std::abs(s2[i] - exact)});
    // Rows near the switch may sit on either side of it within the states' error.
    if (std::abs(exact - 0.5) > 2e-3)
      run.switchError = std::max(run.switchError, std::abs(z[i] - (exact > 0.5 ? zHigh : 0.0)));
  }
  return run;
}

// An index-reduced model's default error test covers its states and its dummy states and
// derivatives, not the other algebraic unknowns: the switch of z costs no small steps (with
// the test over all unknowns, the former default, it takes over twice as many; in the knee rig
// with hoses a valve path's outflow enthalpy made IDA fail that way).
TEST(SimulateAlgebraic, IndexReducedModelLeavesSwitchingAlgebraicsOutOfTheErrorTest) {
  const RodRun run = simulateRod(std::nullopt);
  const RodRun all = simulateRod(sim::ErrorTest::All);
  EXPECT_EQ(run.result.algebraicJumps, 0);
  EXPECT_TRUE(run.result.warnings.empty());
  EXPECT_LT(run.positionError, 1e-4);
  EXPECT_LT(run.switchError, 1e-6);
  EXPECT_LT(all.positionError, 1e-4);
  EXPECT_LT(2 * run.result.stats.steps, all.result.stats.steps);
}

// Output rows that read only states (and time) skip the algebraic solve between steps; the
// states are the same values either way, and z, when asked for, is solved at every row.
TEST(SimulateAlgebraic, RowsOfStatesAloneNeedNoAlgebraicSolve) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "implicit.mo", kModel, {}));
  auto run = [&](std::vector<std::string> vars, testing::TableSink& sink) {
    sim::SimulationOptions options;
    options.stop = 2.0;
    options.interval = 0.002;
    options.rtol = 1e-6;
    options.vars = std::move(vars);
    return sim::simulate(model, options, sink);
  };
  testing::TableSink statesSink, bothSink;
  const sim::SimulationResult states = run({"x"}, statesSink);
  const sim::SimulationResult both = run({"x", "z"}, bothSink);
  EXPECT_EQ(states.stats.outputProjections, 0);
  // Every row between steps (1001 rows, fewer steps) has its z solved.
  EXPECT_GT(both.stats.outputProjections, 1001 - both.stats.steps - 2);
  EXPECT_EQ(statesSink.column("x"), bothSink.column("x"));
}

}  // namespace
}  // namespace pneumo
