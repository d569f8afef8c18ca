// Relations with a step function as an operand (floor, integer, ceil): the event comes where the
// step's argument reaches the next integer, although a - b itself jumps over zero there without
// crossing it. Expected values are closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

TableSink simulateText(const std::string& text, double stop, double interval) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "step.mo", text, LoadOptions{}));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = interval;
  TableSink table;
  sim::simulate(model, options, table);
  return table;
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

// The value of a column in the last row stamped at most t (the right limit at an event).
double valueAt(const TableSink& table, const std::string& column, double t) {
  const std::vector<double>& c = table.column(column);
  std::size_t row = 0;
  while (row + 1 < table.times().size() && table.times()[row + 1] <= t + 1e-12) ++row;
  return c[row];
}

// A trapezoid source written like the library's: the period count starts in the initial
// algorithm and advances when integer((time - startTime)/period) passes it. The start time is
// negative, so the run begins on the plateau of the period that started at -0.035.
const char* kTrapezoid = R"mo(model Trapezoid
  parameter Real amplitude = 10, offset = -5;
  parameter Real rising = 0.02, width = 0.03, falling = 0.02, period = 0.1;
  parameter Real startTime = -(rising + width/2);
  Real T_start;
  Integer count;
  Real y;
initial algorithm
  count := integer((time - startTime)/period);
  T_start := startTime + count*period;
equation
  when integer((time - startTime)/period) > pre(count) then
    count = pre(count) + 1;
    T_start = time;
  end when;
  y = offset + (if time < startTime then 0 else if time < T_start + rising then
    amplitude*(time - T_start)/rising else if time < T_start + rising + width then amplitude
    else if time < T_start + rising + width + falling then
    amplitude*(T_start + rising + width + falling - time)/falling else 0);
end Trapezoid;
)mo";

// The trapezoid in closed form: phase tau = (t - t0) mod T.
double trapezoid(double t) {
  const double amplitude = 10, offset = -5, rising = 0.02, width = 0.03, falling = 0.02;
  const double period = 0.1, t0 = -(rising + width / 2);
  double tau = t - t0 - std::floor((t - t0) / period) * period;
  if (tau < rising) return offset + amplitude * tau / rising;
  if (tau < rising + width) return offset + amplitude;
  if (tau < rising + width + falling)
    return offset + amplitude * (rising + width + falling - tau) / falling;
  return offset;
}

TEST(StepRelations, TrapezoidWithANegativeStartTimeFollowsTheClosedForm) {
  TableSink table = simulateText(kTrapezoid, 0.4, 0.001);
  // A new period starts at t0 + k T = 0.065, 0.165, 0.265, 0.365.
  std::vector<double> starts = eventTimes(table, "count");
  ASSERT_EQ(starts.size(), 4u);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    EXPECT_NEAR(starts[k], 0.065 + 0.1 * static_cast<double>(k), 1e-9) << "period " << k + 1;
  }
  EXPECT_EQ(table.column("count").front(), 0);
  EXPECT_EQ(table.last("count"), 4);
  // On the plateau at the start, rising, falling and low, in several periods.
  for (double t : {0.0, 0.01, 0.075, 0.12, 0.14, 0.2, 0.275, 0.2955, 0.33, 0.38}) {
    EXPECT_NEAR(valueAt(table, "y", t), trapezoid(t), 1e-9) << "t = " << t;
  }
}

// floor() and ceil() of a state on either side of the relation: events at x = e^t = n and at
// 2 x = m, found by root finding on x itself.
const char* kStepsOfAState = R"mo(model StepsOfAState
  Real x(start = 1, fixed = true);
  Integer n(start = 1), m(start = 3);
equation
  der(x) = x;
  when floor(x) > pre(n) then
    n = pre(n) + 1;
  end when;
  when pre(m) < ceil(2*x) then
    m = pre(m) + 1;
  end when;
end StepsOfAState;
)mo";

TEST(StepRelations, FloorAndCeilOfAStateFireWhereTheStateReachesTheStep) {
  TableSink table = simulateText(kStepsOfAState, 1.5, 0.01);
  // The root is located on the integrated x, so x is on the step there to the root finder's
  // precision, and the time is the closed form's to the integration's tolerance.
  auto expectEventsAt = [&](const std::string& column, const std::vector<double>& xs) {
    std::vector<double> events = eventTimes(table, column);
    ASSERT_EQ(events.size(), xs.size()) << column;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      EXPECT_NEAR(valueAt(table, "x", events[k]), xs[k], 1e-8) << column << " event " << k + 1;
      EXPECT_NEAR(events[k], std::log(xs[k]), 1e-4) << column << " event " << k + 1;
    }
  };
  // floor(x) > n when x reaches n + 1.
  expectEventsAt("n", {2, 3, 4});
  // ceil(2 x) > m when 2 x passes m, for m = 3 ... 8.
  expectEventsAt("m", {1.5, 2, 2.5, 3, 3.5, 4});
  EXPECT_EQ(table.last("n"), 4);
  EXPECT_EQ(table.last("m"), 9);
}

}  // namespace
}  // namespace pneumo
