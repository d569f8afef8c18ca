// The hot tapes compute their parameter-only instructions again only when the discrete state
// (parameters, inputs, discrete variables) has a new version: every way it changes (a
// when-clause's assignment, DaeRun::setDiscreteValue and setDiscreteState) must give it one, or
// the residual would go on with the old values. Checked against closed forms, on tapes whose
// parameter-only part is long enough to be cached rather than rerun.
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

// der(x) = -g x with g = k (c_1 + ... + c_20) = k: a 39-instruction parameter-only sum in
// the discrete k, which a when-clause doubles at t = 0.5.
std::string discreteGainModel() {
  std::string text = "model DiscreteGain\n";
  std::string sum;
  for (int i = 1; i <= 20; ++i) {
    text += "  parameter Real c" + std::to_string(i) + " = 0.05;\n";
    sum += (i > 1 ? " + k*c" : "k*c") + std::to_string(i);
  }
  text += "  discrete Real k(start = 1, fixed = true);\n  Real x(start = 1, fixed = true);\n";
  text += "equation\n  when time > 0.5 then\n    k = 2;\n  end when;\n";
  text += "  der(x) = -(" + sum + ")*x;\nend DiscreteGain;\n";
  return text;
}

structure::CompiledModel compileText(const std::string& text) {
  lang::SourceManager sources;
  return structure::compileStructure(flattenText(sources, "gain.mo", text, {}));
}

TEST(SimulateParameterVersion, ADiscreteAssignmentReachesTheCachedParameterOnlyPart) {
  const structure::CompiledModel model = compileText(discreteGainModel());
  ASSERT_GT(model.residualTape.numInvariant(), 32u);
  testing::TableSink sink;
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.05;
  options.rtol = 1e-9;
  options.atol = 1e-12;
  sim::simulate(model, options, sink);
  // x = e^-t up to 0.5, then e^-0.5 e^-2(t - 0.5).
  const std::vector<double>& x = sink.column("x");
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    const double t = sink.times()[i];
    const double exact = t <= 0.5 ? std::exp(-t) : std::exp(-0.5 - 2.0 * (t - 0.5));
    EXPECT_NEAR(x[i], exact, 1e-6) << "t = " << t;
  }
  EXPECT_NEAR(x.back(), std::exp(-1.5), 1e-6);
}

TEST(SimulateParameterVersion, SetDiscreteValueAndSetDiscreteStateReachTheResidual) {
  const structure::CompiledModel model = compileText(discreteGainModel());
  sim::DaeRun dae(model, sim::parameterValues(model, {}));
  std::vector<double> y = dae.initialY(), yp(y.size(), 0.0), r(y.size());
  ASSERT_EQ(y.size(), 1u);
  // r = der(x) + g x, with der(x) = 0 and x = 1: r = g.
  dae.residual(0.0, y.data(), yp.data(), r.data());
  const double atOne = r[0];
  EXPECT_NEAR(std::abs(atOne), 1.0, 1e-12);
  const int kSlot = model.varInfo[model.flat.find("k")].parameter;
  ASSERT_GE(kSlot, 0);
  const std::uint64_t before = dae.discreteStateVersion();
  dae.setDiscreteValue(static_cast<std::size_t>(kSlot), 3.0);
  EXPECT_NE(dae.discreteStateVersion(), before);
  dae.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_NEAR(r[0], 3.0 * atOne, 1e-12);
  std::vector<double> values = dae.discreteState();
  values[static_cast<std::size_t>(kSlot)] = 0.5;
  dae.setDiscreteState(values);
  dae.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_NEAR(r[0], 0.5 * atOne, 1e-12);
  // Another bank's versions are its own: a second DaeRun never shares one.
  sim::DaeRun other(model, sim::parameterValues(model, {}));
  EXPECT_NE(other.discreteStateVersion(), dae.discreteStateVersion());
}

}  // namespace
}  // namespace pneumo
