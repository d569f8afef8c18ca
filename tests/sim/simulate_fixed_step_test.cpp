// simulate --solver SCHEME --step DT (engine/sim/fixed_step_solver.h): each scheme's order on a
// closed-form ODE, an index-reduced model against its closed form, and a sampled loop against its
// discrete-time solution at every sample.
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

// Two masses joined rigidly (s2 = s1) on a spring to ground: index 3, reduced with dummy
// derivatives. (m1 + m2) s1'' = -c s1: s1 = s0 cos(w t), w = sqrt(c / (m1 + m2)) = 5 rad/s, and
// the joint carries f = -m2 s1'' = m2 s0 w^2 cos(w t).
const char* const kRigidPair = R"(model RigidPair
  parameter Real m1 = 1, m2 = 3, c = 100, s0 = 0.1;
  Real s1(start = s0, fixed = true), v1(start = 0, fixed = true);
  Real s2, v2, f;
equation
  der(s1) = v1;
  m1*der(v1) = -c*s1 + f;
  der(s2) = v2;
  m2*der(v2) = -f;
  s2 = s1;
end RigidPair;
)";

struct PairErrors {
  double position = 0.0, force = 0.0;
};

PairErrors rigidPairErrors(const structure::CompiledModel& model, rt::Scheme scheme, double step) {
  sim::SimulationOptions options;
  options.fixedStep = scheme;
  options.step = step;
  options.stop = 2.0;
  options.interval = 0.01;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  EXPECT_EQ(result.stats.steps, std::lround(2.0 / step));
  EXPECT_EQ(result.unconvergedSteps, 0);
  EXPECT_EQ(sink.times().size(), 201u);
  const double w = 5.0;
  PairErrors e;
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double t = sink.times()[i];
    e.position = std::max(e.position, std::abs(sink.column("s1")[i] - 0.1 * std::cos(w * t)));
    // The constraint holds at every row, whatever the integration error.
    EXPECT_NEAR(sink.column("s2")[i], sink.column("s1")[i], 1e-12) << "t = " << t;
    EXPECT_NEAR(sink.column("v2")[i], sink.column("v1")[i], 1e-9) << "t = " << t;
    e.force =
        std::max(e.force, std::abs(sink.column("f")[i] - 3.0 * 0.1 * w * w * std::cos(w * t)));
  }
  return e;
}

TEST(SimulateFixedStep, IndexReducedModelFollowsItsClosedFormAtTheSchemesOrder) {
  const structure::CompiledModel model = compileText(kRigidPair);
  ASSERT_GT(model.report.index, 1);
  ASSERT_FALSE(model.report.dummyDerivatives.empty());
  for (rt::Scheme scheme : {rt::Scheme::Sdirk2, rt::Scheme::Sdirk3}) {
    const int order = scheme == rt::Scheme::Sdirk2 ? 2 : 3;
    const PairErrors coarse = rigidPairErrors(model, scheme, 2e-3),
                     fine = rigidPairErrors(model, scheme, 1e-3);
    // SDIRK2 at 1 ms on w = 5 rad/s: a phase error near 1e-6 of the 0.1 m amplitude.
    EXPECT_LT(fine.position, 1e-5) << sim::fixedStepSchemeName(scheme);
    EXPECT_LT(fine.force, 1e-3) << sim::fixedStepSchemeName(scheme);
    EXPECT_NEAR(std::log2(coarse.position / fine.position), order, 0.25)
        << sim::fixedStepSchemeName(scheme) << ": errors " << coarse.position << ", "
        << fine.position;
  }
}

// The Cartesian pendulum needs dynamic state selection, which neither the fixed-step solver nor
// the generated code has: refused with a message that names the way out.
TEST(SimulateFixedStep, RefusesDynamicStateSelection) {
  const structure::CompiledModel model = compileText(R"(model Pendulum
  parameter Real L = 1, g = 9.81;
  Real x(start = 0.5, fixed = true), y, vx(start = 0, fixed = true), vy, F;
equation
  der(x) = vx;
  der(y) = vy;
  der(vx) = -F*x/L;
  der(vy) = -F*y/L - g;
  x^2 + y^2 = L^2;
end Pendulum;
)");
  ASSERT_FALSE(model.stateSets.empty());
  sim::SimulationOptions options;
  options.fixedStep = rt::Scheme::Sdirk2;
  options.step = 1e-3;
  testing::TableSink sink;
  try {
    sim::simulate(model, options, sink);
    FAIL() << "simulated with dynamic state selection";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("dynamic state selection"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("use --solver ida"), std::string::npos) << e.message();
  }
  EXPECT_TRUE(sink.times().empty());
}

}  // namespace
}  // namespace pneumo
