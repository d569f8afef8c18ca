// Events: state events with reinit, sampled controllers, hysteresis, a slack
// cable and two sample rates, each against a hand-derived reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "tests/support/table_sink.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

// Every output row, by column name.
using testing::TableSink;

struct ExampleRun {
  TableSink table;
  sim::SimulationResult result;
};

ExampleRun simulateExample(const std::string& file, sim::SimulationOptions options = {}) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(
      flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/examples/events/" + file, {}));
  ExampleRun run;
  run.result = sim::simulate(model, options, run.table);
  return run;
}

// Times at which a column jumps between two rows with the same time stamp (left/right limits).
std::vector<double> eventTimes(const TableSink& t, const std::string& column) {
  const std::vector<double>& c = t.column(column);
  std::vector<double> out;
  for (std::size_t i = 1; i < t.times().size(); ++i) {
    if (t.times()[i] == t.times()[i - 1] && c[i] != c[i - 1]) out.push_back(t.times()[i]);
  }
  return out;
}

TEST(Events, BouncingBallImpactTimesMatchTheClosedForm) {
  ExampleRun run = simulateExample("BouncingBall.mo");
  const double g = 9.81, e = 0.8, h0 = 1.0;
  std::vector<double> impacts = eventTimes(run.table, "impacts");
  ASSERT_GE(impacts.size(), 10u);
  // t1 = sqrt(2 h0 / g); then each flight lasts 2 e^k v1 / g.
  double t = std::sqrt(2 * h0 / g), v = g * t;
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(impacts[k], t, 1e-6) << "impact " << k + 1;
    v *= e;
    t += 2 * v / g;
  }
  // Each impact also reverses the velocity: left and right limits in the output.
  const std::vector<double>& vel = run.table.column("v");
  for (std::size_t i = 1; i < run.table.times().size(); ++i) {
    if (run.table.times()[i] == run.table.times()[i - 1] && vel[i] != vel[i - 1] && vel[i - 1] < 0) {
      EXPECT_NEAR(vel[i], -e * vel[i - 1], 1e-9 * std::abs(vel[i - 1]) + 1e-12);
    }
  }
  EXPECT_GE(run.result.stateEvents, 10);
}

TEST(Events, SampledPIMatchesTheExactZeroOrderHoldSolution) {
  ExampleRun run = simulateExample("SampledPI.mo");
  const double T = 0.5, K = 2, Ts = 0.01, kp = 0.8, ki = 2, r = 1;
  const double a = std::exp(-Ts / T);
  // The exact discrete-time recursion, compared at every sample instant (right limits).
  double x = 0, I = 0;
  const std::vector<double>& xs = run.table.column("x");
  std::size_t row = 0;
  double worst = 0;
  for (int k = 0; k <= 200; ++k) {
    double tk = k * Ts;
    // The last row stamped tk holds the value after the event.
    while (row + 1 < run.table.times().size() && run.table.times()[row + 1] <= tk + 1e-12) ++row;
    ASSERT_NEAR(run.table.times()[row], tk, 1e-12);
    worst = std::max(worst, std::abs(xs[row] - x));
    double err = r - x;
    I += Ts * err;
    double u = kp * err + ki * I;
    x = a * x + (1 - a) * K * u;
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_EQ(run.result.timeEvents, 200);  // t = 0.01 ... 2 (t = 0 is the initial event)
}

TEST(Events, ThermostatSwitchesAtTheHandDerivedTimes) {
  ExampleRun run = simulateExample("Thermostat.mo");
  const double tau = 100, Tamb = 288.15, dT = 20, Tlow = 292.15, Thigh = 294.15;
  std::vector<double> switches = eventTimes(run.table, "on");
  ASSERT_GE(switches.size(), 4u);
  // Heat from T_amb to T_high, then alternate cooling to T_low and heating to T_high.
  double heatFirst = tau * std::log((Tamb - (Tamb + dT)) / (Thigh - (Tamb + dT)));
  double cool = tau * std::log((Thigh - Tamb) / (Tlow - Tamb));
  double heat = tau * std::log((Tlow - (Tamb + dT)) / (Thigh - (Tamb + dT)));
  std::vector<double> expected = {heatFirst, heatFirst + cool, heatFirst + cool + heat, heatFirst + 2 * cool + heat};
  // The switching instant moves by (temperature error) / (slope): with rtol = 1e-8 on
  // about 300 K and slopes near 0.1 K/s, a few 1e-4 s.
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(switches[k], expected[k], 1e-3) << "switch " << k;
}

TEST(Events, SlackCableAlternatesSlackAndTautPhases) {
  ExampleRun run = simulateExample("SlackCable.mo");
  const double m = 1, k = 400, g = 9.81, v0 = 1;
  const double w = std::sqrt(k / m), xeq = m * g / k;
  const double slack = 2 * v0 / g;
  const double taut = 2 / w * (std::numbers::pi - std::atan(v0 / (w * xeq)));
  const std::vector<double>& tension = run.table.column("tension");
  // Crossings of x through zero, from the sign of x at consecutive distinct rows.
  const std::vector<double>& x = run.table.column("x");
  std::vector<double> crossings;
  for (std::size_t i = 1; i < run.table.times().size(); ++i) {
    if (run.table.times()[i] == run.table.times()[i - 1] && std::abs(x[i]) < 1e-9) crossings.push_back(run.table.times()[i]);
  }
  ASSERT_GE(crossings.size(), 4u);
  double t = slack;
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_NEAR(crossings[c], t, 1e-6) << "crossing " << c;
    t += (c % 2 == 0) ? taut : slack;
  }
  // Tension is never negative (up to the left limit at a crossing, where x is within the
  // root-finding tolerance of zero).
  for (double T : tension) EXPECT_GE(T, -1e-9);
}

TEST(Events, DirectionDependentDampingAlternatesTheDecayRatios) {
  ExampleRun run = simulateExample("AsymmetricDamping.mo");
  const double m = 1, k = 100, dOut = 1, dIn = 4;
  // Amplitude ratio between consecutive extrema for a damping coefficient d.
  auto ratio = [&](double d) {
    double zeta = d / (2 * std::sqrt(k * m));
    return std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
  };
  // Extrema: rows where the damping law switches (v changes sign).
  const std::vector<double>& x = run.table.column("x");
  const std::vector<double>& d = run.table.column("d");
  std::vector<double> extrema = {x.front()};
  for (std::size_t i = 1; i < x.size(); ++i) {
    if (run.table.times()[i] == run.table.times()[i - 1] && d[i] != d[i - 1]) extrema.push_back(x[i]);
  }
  ASSERT_GE(extrema.size(), 6u);
  // From x0 > 0 the mass first moves back (d_in), then outwards (d_out), and so on.
  for (std::size_t e = 1; e < 6; ++e) {
    double expected = (e % 2 == 1) ? ratio(dIn) : ratio(dOut);
    EXPECT_NEAR(std::abs(extrema[e] / extrema[e - 1]), expected, 1e-6) << "extremum " << e;
  }
}

TEST(Events, ElasticEndStopContactMatchesTheSpringHalfPeriod) {
  ExampleRun run = simulateExample("EndStop.mo");
  const double m = 0.5, k = 1e5, xMax = 0.05, v0 = 0.2;
  const std::vector<double>& f = run.table.column("f_stop");
  const std::vector<double>& v = run.table.column("v");
  const std::vector<double>& x = run.table.column("x");
  // Contact begins and ends at the two state events.
  std::vector<double> contacts;
  for (std::size_t i = 1; i < f.size(); ++i) {
    if (run.table.times()[i] == run.table.times()[i - 1]) contacts.push_back(run.table.times()[i]);
  }
  ASSERT_GE(contacts.size(), 2u);
  EXPECT_NEAR(contacts[0], xMax / v0, 1e-7);
  EXPECT_NEAR(contacts[1] - contacts[0], std::numbers::pi * std::sqrt(m / k), 1e-7);
  EXPECT_NEAR(v.back(), -v0, 1e-6);
  // The deepest penetration, seen on the 0.5 ms output grid (the peak is flat to 1e-4 there).
  double deepest = *std::max_element(x.begin(), x.end());
  EXPECT_NEAR(deepest - xMax, v0 * std::sqrt(m / k), 1e-4 * v0 * std::sqrt(m / k));
}

TEST(Events, TwoSampleRatesGiveTheRightNumberOfEvents) {
  ExampleRun run = simulateExample("TwoRates.mo");
  EXPECT_EQ(run.table.column("fastTicks").back(), 1001);
  EXPECT_EQ(run.table.column("slowTicks").back(), 101);
  // 1000 distinct instants after t = 0 (the slow ones coincide with fast ones).
  EXPECT_EQ(run.result.timeEvents, 1000);
}

TEST(Events, ChatteringIsReportedWithTheRelation) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenText(sources, "chatter.mo",
                                                                  "model Chatter\n"
                                                                  "  Real x(start = 0.5, fixed = true);\n"
                                                                  "equation\n"
                                                                  "  der(x) = if x > 0 then -1 else 1;\n"
                                                                  "end Chatter;\n",
                                                                  {}));
  TableSink table;
  try {
    sim::SimulationOptions options;
    options.stop = 2.0;
    sim::simulate(model, options, table);
    FAIL() << "expected chattering to be reported";
  } catch (const sim::SolverError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("chattering"), std::string::npos) << msg;
    EXPECT_NE(msg.find("x > 0"), std::string::npos) << msg;
    EXPECT_NEAR(e.time(), 0.5, 1e-6);
  }
}

TEST(Events, TimeEventsAreHitExactly) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenText(sources, "step.mo",
                                                                  "model Step\n"
                                                                  "  Real x(start = 0, fixed = true);\n"
                                                                  "equation\n"
                                                                  "  der(x) = if time >= 0.3 then 1 else 0;\n"
                                                                  "end Step;\n",
                                                                  {}));
  ASSERT_EQ(model.events.timeRelations.size(), 1u);
  EXPECT_TRUE(model.events.crossingRelations.empty());
  TableSink table;
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.25;
  sim::SimulationResult result = sim::simulate(model, options, table);
  EXPECT_EQ(result.timeEvents, 1);
  // Left and right limits at exactly t = 0.3, then x = t - 0.3.
  bool found = false;
  for (std::size_t i = 1; i < table.times().size(); ++i) found = found || (table.times()[i] == 0.3 && table.times()[i - 1] == 0.3);
  EXPECT_TRUE(found);
  EXPECT_NEAR(table.column("x").back(), 0.7, 1e-6);
}

// An event iteration refreshes the pre() values the tapes read, of every kind of variable:
// pre(v) of an eliminated algebraic v (its left limit, 2 e^-t at the sample) and pre() of a
// discrete counter, against the closed forms on every row between two samples.
TEST(Events, SamplesHoldThePreValuesOfAlgebraicAndDiscreteVariables) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenText(sources, "held.mo",
                                                                  "model HeldSamples\n"
                                                                  "  Real x(start = 1, fixed = true);\n"
                                                                  "  Real v;\n"
                                                                  "  discrete Real held(start = 0, fixed = true);\n"
                                                                  "  discrete Real count(start = 0, fixed = true);\n"
                                                                  "equation\n"
                                                                  "  der(x) = -x;\n"
                                                                  "  v = 2*x;\n"
                                                                  "  when sample(0.1, 0.1) then\n"
                                                                  "    held = pre(v);\n"
                                                                  "    count = pre(count) + 1;\n"
                                                                  "  end when;\n"
                                                                  "end HeldSamples;\n",
                                                                  {}));
  // The compiled model lists exactly the variables whose pre() a tape reads (v and count, not
  // x or held), and its pre() tape has one value for each.
  std::vector<std::uint32_t> expected;
  for (const char* name : {"v", "count"})
    expected.push_back(static_cast<std::uint32_t>(model.flat.find(name)));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(model.preRead, expected);
  ASSERT_EQ(model.preTape.numOutputs(), 2u);
  TableSink table;
  sim::SimulationOptions options;
  options.stop = 0.95;
  options.interval = 0.01;
  options.rtol = 1e-9;
  options.atol = 1e-12;
  sim::simulate(model, options, table);
  const std::vector<double>& held = table.column("held");
  const std::vector<double>& count = table.column("count");
  int checked = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    const double t = table.times()[i];
    const double samples = std::floor(t / 0.1 + 1e-9);
    if (std::abs(t - 0.1 * samples) < 1e-6) continue;  // an event row: either limit
    EXPECT_EQ(count[i], samples) << "t = " << t;
    EXPECT_NEAR(held[i], samples == 0 ? 0.0 : 2.0 * std::exp(-0.1 * samples), 1e-7) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 80);
}

}  // namespace
}  // namespace pneumo
