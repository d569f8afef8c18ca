// Restarts of IDA at sample instants (simulate.cpp's handleEvent, IdaSolver::RestartStep):
// a sampled loop against its closed-form discrete-time solution at every sample, with the first
// step after each sample learned from the previous one and with IDA's own estimate; and a
// sample whose value the integration does not read, which needs no restart at all.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

structure::CompiledModel compileText(const std::string& text) {
  lang::SourceManager sources;
  return structure::compileStructure(flattenText(sources, "sampled.mo", text, {}));
}

// T x' + x = K u with u = kp (r - x(t_k)) held from the sample t_k = k Ts to the next.
constexpr double kT = 0.5, kK = 2.0, kKp = 0.8, kR = 1.0, kTs = 0.01, kStop = 2.0;

const char* const kSampledLoop = R"(model SampledLoop
  parameter Real T = 0.5;
  parameter Real K = 2;
  parameter Real kp = 0.8;
  parameter Real r = 1;
  parameter Real Ts = 0.01;
  Real x(start = 0, fixed = true);
  discrete Real u(start = 0);
equation
  T*der(x) + x = K*u;
  when sample(0, Ts) then
    u = kp*(r - x);
  end when;
end SampledLoop;
)";

// x at t_k from the exact discretisation x_{k+1} = a x_k + (1 - a) K u_k, a = exp(-Ts / T).
std::vector<double> exactSamples(int count) {
  const double a = std::exp(-kTs / kT);
  std::vector<double> x = {0.0};
  for (int k = 0; k + 1 < count; ++k)
    x.push_back(a * x.back() + (1.0 - a) * kK * kKp * (kR - x.back()));
  return x;
}

struct LoopRun {
  sim::SimulationResult result;
  testing::TableSink sink;
};

// The same loop with the plant's input through an implicit algebraic unknown w
// (w + 0.1 w^3 = u, so K (w + 0.1 w^3) = K u): after each sample w must be solved anew.
const char* const kSampledLoopAlgebraic = R"(model SampledLoopAlgebraic
  parameter Real T = 0.5;
  parameter Real K = 2;
  parameter Real kp = 0.8;
  parameter Real r = 1;
  parameter Real Ts = 0.01;
  Real x(start = 0, fixed = true);
  Real w(start = 0);
  discrete Real u(start = 0);
equation
  T*der(x) + x = K*(w + 0.1*w^3);
  w + 0.1*w^3 = u;
  when sample(0, Ts) then
    u = kp*(r - x);
  end when;
end SampledLoopAlgebraic;
)";

void simulateLoop(sim::IdaSolver::RestartStep restartStep, LoopRun& run,
                  const char* text = kSampledLoop) {
  const structure::CompiledModel model = compileText(text);
  sim::SimulationOptions options;
  options.stop = kStop;
  options.interval = kTs;
  options.rtol = 1e-6;
  options.atol = 1e-8;
  options.restartStep = restartStep;
  run.result = sim::simulate(model, options, run.sink);
}

// Every row at a sample instant t_k (both the left and the right limit) holds x(t_k).
void expectMatchesEverySample(const LoopRun& run) {
  const int samples = static_cast<int>(std::lround(kStop / kTs)) + 1;
  const std::vector<double> exact = exactSamples(samples);
  const std::vector<double>& x = run.sink.column("x");
  int matched = 0;
  for (std::size_t i = 0; i < run.sink.times().size(); ++i) {
    const double k = run.sink.times()[i] / kTs;
    const long index = std::lround(k);
    ASSERT_NEAR(k, static_cast<double>(index), 1e-6)
        << "a row between samples at t = " << run.sink.times()[i];
    EXPECT_NEAR(x[i], exact[static_cast<std::size_t>(index)], 2e-6)
        << "t = " << run.sink.times()[i];
    ++matched;
  }
  EXPECT_GE(matched, samples);
}

TEST(SimulateSampledRestart, LearnedFirstStepMatchesTheDiscreteTimeSolutionAtEverySample) {
  LoopRun run;
  simulateLoop(sim::IdaSolver::RestartStep::Learned, run);
  expectMatchesEverySample(run);
  // Every sample changes u, which the residual reads: a restart each, all but the first one
  // (IDA's estimate, to learn from) with the learned first step.
  EXPECT_EQ(run.result.restarts, 200);
  EXPECT_EQ(run.result.stats.learnedRestarts, 199);
}

// After the first learned restart, every one keeps the Jacobian's parts (combined for each
// new cj, not evaluated) and is made consistent by Newton with the kept factorisation instead
// of IDACalcIC; the rows still match the discrete-time solution at every sample.
TEST(SimulateSampledRestart, LearnedRestartsKeepTheJacobianAndSkipCalcIC) {
  LoopRun run;
  simulateLoop(sim::IdaSolver::RestartStep::Learned, run);
  expectMatchesEverySample(run);
  const sim::IdaStats& st = run.result.stats;
  // The first learned restart has no learned step yet (IDA's estimate, IDACalcIC).
  EXPECT_EQ(st.directConsistentRestarts, st.learnedRestarts - 1);
  EXPECT_GT(st.jacobianReuses, 0);
  // The plant is linear: one evaluation serves kJacobianMaxAge (50) steps; the rest of the
  // setups (those before the first learned restart among them) are few.
  EXPECT_GT(st.jacobianReuses, st.jacobianEvals * 3 / 4);
  LoopRun ida;
  simulateLoop(sim::IdaSolver::RestartStep::Estimate, ida);
  EXPECT_EQ(ida.result.stats.jacobianReuses, 0);
  EXPECT_EQ(ida.result.stats.directConsistentRestarts, 0);
}

// The direct consistency solve updates the algebraic unknown too: with w left at its value
// before the sample, x would follow the previous u and miss the closed form.
TEST(SimulateSampledRestart, DirectConsistencySolvesTheAlgebraicUnknowns) {
  LoopRun run;
  simulateLoop(sim::IdaSolver::RestartStep::Learned, run, kSampledLoopAlgebraic);
  ASSERT_GT(run.result.stats.directConsistentRestarts, 150);
  expectMatchesEverySample(run);
  const std::vector<double>& w = run.sink.column("w");
  const std::vector<double>& u = run.sink.column("u");
  for (std::size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(w[i] + 0.1 * w[i] * w[i] * w[i], u[i], 1e-6) << "t = " << run.sink.times()[i];
}

TEST(SimulateSampledRestart, IdaEstimateMatchesTooAndTakesMoreSteps) {
  LoopRun ida, learned;
  simulateLoop(sim::IdaSolver::RestartStep::Estimate, ida);
  simulateLoop(sim::IdaSolver::RestartStep::Learned, learned);
  expectMatchesEverySample(ida);
  EXPECT_EQ(ida.result.stats.learnedRestarts, 0);
  // IDA's estimate (0.001 of the distance to the next output) ramps up from a far smaller step.
  EXPECT_LT(learned.result.stats.steps, ida.result.stats.steps);
}

TEST(SimulateSampledRestart, ASampleTheIntegrationDoesNotReadRestartsNothing) {
  const structure::CompiledModel model = compileText(R"(model Logger
  Real x(start = 1, fixed = true);
  discrete Real held(start = 0);
equation
  der(x) = -x;
  when sample(0, 0.1) then
    held = x;
  end when;
end Logger;
)");
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.1;
  options.rtol = 1e-9;
  options.atol = 1e-12;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  EXPECT_EQ(result.timeEvents, 10);
  EXPECT_EQ(result.restarts, 0);
  // x = e^-t throughout; after each sample held = x(t_k).
  const std::vector<double>& x = sink.column("x");
  const std::vector<double>& held = sink.column("held");
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double t = sink.times()[i];
    EXPECT_NEAR(x[i], std::exp(-t), 1e-7) << "t = " << t;
    if (i + 1 < sink.times().size() && sink.times()[i + 1] == t) continue;  // the left limit
    EXPECT_NEAR(held[i], std::exp(-0.1 * std::floor(t / 0.1 + 1e-9)), 1e-7) << "t = " << t;
  }
}

}  // namespace
}  // namespace pneumo
