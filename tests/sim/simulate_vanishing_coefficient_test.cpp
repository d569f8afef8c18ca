// Equations whose coefficient can pass through zero are not divided by it: a heated resistor on
// a sine source (P = v i solved for i would divide by v = 0 at every half period) and an ideal
// diode (v = s (if off then 1 else Ron) with Ron = 0) run through those instants, against closed
// forms. And an event one rounding error before the stop time restarts IDA.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

struct CircuitRun {
  structure::CompiledModel model;
  testing::TableSink sink;
};

void simulateText(CircuitRun& run, const std::string& text, double stop, double interval) {
  lang::SourceManager sources;
  run.model = structure::compileStructure(flattenText(sources, "circuit.mo", text, {}));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = interval;
  options.rtol = 1e-8;
  sim::simulate(run.model, options, run.sink);
}

// A resistor R (1 + alpha (T - Tref)) on 220 sin(2 pi t), its loss P = v i conducted (G) to an
// ambient at Tref: a loop of four equations with no state.
constexpr const char* kHeatedResistor = R"(model HeatedResistor
  parameter Real R = 100, alpha = 1e-3, Tref = 293.15, G = 50;
  Real v, i(start = 0), Ract, T(start = 288.15, nominal = 300), P;
equation
  v = 220*sin(6.283185307179586*time);
  Ract = R*(1 + alpha*(T - Tref));
  v = Ract*i;
  P = v*i;
  T = Tref + P/G;
end HeatedResistor;
)";

// With d = T - Tref: G d = v^2/(R (1 + alpha d)), so alpha d^2 + d - v^2/(G R) = 0.
double heatedRise(double v) {
  const double R = 100, alpha = 1e-3, G = 50;
  return (-1 + std::sqrt(1 + 4 * alpha * v * v / (G * R))) / (2 * alpha);
}

TEST(SimulateVanishingCoefficient, HeatedResistorRunsThroughTheZerosOfItsSource) {
  CircuitRun run;
  simulateText(run, kHeatedResistor, 1.0, 0.125);
  const std::vector<double>& t = run.sink.times();
  ASSERT_EQ(t.size(), 9u);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double v = 220 * std::sin(2 * std::numbers::pi * t[k]);
    const double d = heatedRise(v);
    EXPECT_NEAR(run.sink.column("T")[k], 293.15 + d, 1e-6) << "t = " << t[k];
    EXPECT_NEAR(run.sink.column("i")[k], v / (100 * (1 + 1e-3 * d)), 1e-8) << "t = " << t[k];
  }
  // i is not solved from P = v i (v vanishes at t = 0, 0.5, 1): it stays an IDA unknown.
  const int i = run.model.flat.find("i");
  ASSERT_GE(i, 0);
  EXPECT_EQ(run.model.varInfo[i].role, structure::VarRole::Unknown);
}

// The MSL's ideal diode (on: v = Ron s, i = s; off: v = s, i = Goff s) with Ron = Goff = 0 in
// series with a resistor on 5 sin(2 pi t): a half-wave rectifier, i = max(vs, 0)/R. Torn at v,
// s = v/(if off then 1 else Ron) would divide by Ron = 0 while the diode conducts.
constexpr const char* kIdealRectifier = R"(model IdealRectifier
  parameter Real Ron = 0, Goff = 0, Vknee = 0, R = 10;
  Real vs, v, i, s(start = 0), vr, ir;
  Boolean off(start = true);
equation
  vs = 5*sin(6.283185307179586*time);
  vs = v + vr;
  vr = R*ir;
  ir = i;
  v = s*(if off then 1 else Ron) + Vknee;
  i = s*(if off then Goff else 1) + Goff*Vknee;
  off = s < 0;
end IdealRectifier;
)";

TEST(SimulateVanishingCoefficient, IdealDiodeWithoutResistanceRectifies) {
  CircuitRun run;
  simulateText(run, kIdealRectifier, 2.0, 0.05);
  const std::vector<double>& t = run.sink.times();
  // The rows every 0.05 s and, at the switching instants, both sides of the event.
  ASSERT_GE(t.size(), 41u);
  for (std::size_t k = 0; k < t.size(); ++k) {
    // A model without unknowns for IDA has its events located at the output rows: the left
    // limit row there is still in the old mode.
    if (k + 1 < t.size() && t[k + 1] == t[k]) continue;
    const double vs = 5 * std::sin(2 * std::numbers::pi * t[k]);
    EXPECT_NEAR(run.sink.column("i")[k], std::max(vs, 0.0) / 10, 1e-7) << "t = " << t[k];
    EXPECT_NEAR(run.sink.column("v")[k], std::min(vs, 0.0), 1e-6) << "t = " << t[k];
  }
}

// A sampled discharge: every 0.02 s the charge q is halved by reinit, so the sample instants
// accumulate to one rounding error before the stop time 0.2 (0.02 is not exact in binary).
constexpr const char* kHalvedEverySample = R"(model HalvedEverySample
  Real q(start = 1, fixed = true);
equation
  der(q) = 0;
  when sample(0.02, 0.02) then
    reinit(q, 0.5*pre(q));
  end when;
end HalvedEverySample;
)";

TEST(SimulateVanishingCoefficient, EventJustBeforeTheStopTimeRestarts) {
  CircuitRun run;
  simulateText(run, kHalvedEverySample, 0.2, 0.01);
  const std::vector<double>& t = run.sink.times();
  const std::vector<double>& q = run.sink.column("q");
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.back(), 0.2, 1e-12);
  // Each row after the k-th sample instant (0.02 k) holds 2^-k; the last is the tenth.
  for (std::size_t k = 0; k < t.size(); ++k) {
    const bool after = k + 1 == t.size() || t[k + 1] > t[k];
    const double samples = std::floor(t[k] / 0.02 + 1e-9) - (after ? 0.0 : 1.0);
    EXPECT_EQ(q[k], std::pow(0.5, std::max(samples, 0.0))) << "t = " << t[k];
  }
  EXPECT_EQ(q.back(), std::pow(0.5, 10));
}

}  // namespace
}  // namespace pneumo
