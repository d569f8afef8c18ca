// simulate --solver SCHEME --step DT (engine/sim/fixed_step_solver.h): each scheme's order on a
// closed-form ODE, and a sampled loop against its discrete-time solution at every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

structure::CompiledModel compileText(const std::string& text) {
  static lang::SourceManager sources;
  return structure::compileStructure(flattenText(sources, "fixed.mo", text, {}));
}

// x' = -x + sin(t), x(0) = 1: x = 1.5 e^-t + (sin t - cos t) / 2.
const char* const kForcedDecay = R"(model ForcedDecay
  Real x(start = 1, fixed = true);
equation
  der(x) = -x + sin(time);
end ForcedDecay;
)";

double largestError(const structure::CompiledModel& model, rt::Scheme scheme, double step) {
  sim::SimulationOptions options;
  options.fixedStep = scheme;
  options.step = step;
  options.stop = 2.0;
  options.interval = 0.1;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  EXPECT_EQ(result.stats.steps, std::lround(2.0 / step)) << sim::fixedStepSchemeName(scheme);
  EXPECT_EQ(result.unconvergedSteps, 0) << sim::fixedStepSchemeName(scheme);
  double worst = 0.0;
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double t = sink.times()[i];
    const double exact = 1.5 * std::exp(-t) + 0.5 * (std::sin(t) - std::cos(t));
    worst = std::max(worst, std::abs(sink.column("x")[i] - exact));
  }
  EXPECT_EQ(sink.times().size(), 21u);
  return worst;
}

TEST(SimulateFixedStep, EachSchemeConvergesAtItsOrder) {
  const structure::CompiledModel model = compileText(kForcedDecay);
  const struct {
    rt::Scheme scheme;
    int order;
  } schemes[] = {{rt::Scheme::ImplicitEuler, 1},
                 {rt::Scheme::Bdf2, 2},
                 {rt::Scheme::Sdirk2, 2},
                 {rt::Scheme::Sdirk3, 3}};
  for (const auto& s : schemes) {
    const double coarse = largestError(model, s.scheme, 0.02),
                 fine = largestError(model, s.scheme, 0.01);
    const double observed = std::log2(coarse / fine);
    EXPECT_NEAR(observed, s.order, 0.2)
        << sim::fixedStepSchemeName(s.scheme) << ": errors " << coarse << ", " << fine;
  }
}

// T x' + x = K u, u = kp (r - x(t_k)) held between samples every 10 ms; 1 ms steps.
TEST(SimulateFixedStep, SamplesFallOnStepEndsAndMatchTheDiscreteTimeSolution) {
  const structure::CompiledModel model = compileText(R"(model SampledLoop
  Real x(start = 0, fixed = true);
  discrete Real u(start = 0);
equation
  0.5*der(x) + x = 2*u;
  when sample(0, 0.01) then
    u = 0.8*(1 - x);
  end when;
end SampledLoop;
)");
  sim::SimulationOptions options;
  options.fixedStep = rt::Scheme::Sdirk3;
  options.step = 1e-3;
  options.stop = 1.0;
  options.interval = 0.01;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  EXPECT_EQ(result.timeEvents, 100);
  const double a = std::exp(-0.01 / 0.5);
  double x = 0.0;
  ASSERT_EQ(sink.times().size(), 101u);
  for (std::size_t k = 0; k < sink.times().size(); ++k) {
    EXPECT_NEAR(sink.times()[k], 0.01 * static_cast<double>(k), 1e-12);
    // SDIRK3 at 1 ms on a 0.5 s lag: a local error near 1e-10 per step.
    EXPECT_NEAR(sink.column("x")[k], x, 1e-8) << "t = " << sink.times()[k];
    x = a * x + (1.0 - a) * 2.0 * 0.8 * (1.0 - x);
  }
}

TEST(SimulateFixedStep, RejectsAStepTheSamplesDoNotFallOn) {
  const structure::CompiledModel model = compileText(R"(model M
  Real x(start = 0, fixed = true);
  discrete Real u(start = 0);
equation
  der(x) = u - x;
  when sample(0, 0.01) then
    u = 1;
  end when;
end M;
)");
  sim::SimulationOptions options;
  options.fixedStep = rt::Scheme::Sdirk2;
  options.step = 3e-3;
  testing::TableSink sink;
  EXPECT_THROW(sim::simulate(model, options, sink), lang::ModelError);
}

}  // namespace
}  // namespace pneumo
