// Switching equations and sliding modes: if-equations whose branches fix different unknowns,
// relations whose function is zero after an event, sample intervals at the limit of the time
// resolution, and the flattener's checks on pre() and a variable named time. Expected values
// are closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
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

using lang::ModelError;

using testing::TableSink;

struct Compiled {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  std::optional<structure::CompiledModel> model;
  explicit Compiled(const std::string& text) {
    model = structure::compileStructure(flattenText(*sources, "switch.mo", text, LoadOptions{}));
  }
  TableSink simulate(double stop, double interval,
                     std::vector<std::pair<std::string, double>> overrides = {}) const {
    sim::SimulationOptions options;
    options.stop = stop;
    options.interval = interval;
    options.overrides = std::move(overrides);
    TableSink table;
    sim::simulate(*model, options, table);
    return table;
  }
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// An ideal switch: v = 0 while closed, i = 0 while open, with a 3 V source behind 2 ohm.
const char* kDiode = R"mo(model Diode
  Real v, i, j;
  Boolean open = time >= 0.4;
equation
  3 - v - 2*i = 0;
  if open then i = 0; else v = 0; end if;
  j = i + 1;
end Diode;
)mo";

TEST(SwitchingEquations, IdealSwitchHasTheRightValuesInBothModes) {
  Compiled c(kDiode);
  TableSink t = c.simulate(1.0, 0.1);
  bool sawChange = false;
  for (std::size_t k = 0; k < t.times().size(); ++k) {
    bool open = t.column("open")[k] != 0.0;
    // Open after 0.4, and in the second (right-limit) row at 0.4.
    bool second = k > 0 && t.times()[k] == t.times()[k - 1];
    EXPECT_EQ(open, t.times()[k] > 0.4 + 1e-12 || (std::abs(t.times()[k] - 0.4) <= 1e-12 && second))
        << "t = " << t.times()[k];
    // Closed: v = 0, i = 3/2, j = 5/2; open: i = 0, v = 3, j = 1.
    EXPECT_DOUBLE_EQ(t.column("v")[k], open ? 3.0 : 0.0) << "t = " << t.times()[k];
    EXPECT_DOUBLE_EQ(t.column("i")[k], open ? 0.0 : 1.5) << "t = " << t.times()[k];
    EXPECT_DOUBLE_EQ(t.column("j")[k], open ? 1.0 : 2.5) << "t = " << t.times()[k];
    if (k > 0 && t.times()[k] == t.times()[k - 1]) {
      // The mode change: left limit closed, right limit open.
      EXPECT_NEAR(t.times()[k], 0.4, 1e-12);
      EXPECT_EQ(t.column("open")[k - 1], 0.0);
      EXPECT_EQ(t.column("open")[k], 1.0);
      sawChange = true;
    }
  }
  EXPECT_TRUE(sawChange);
}

TEST(SwitchingEquations, SwitchInSeriesWithACapacitorInitialisesInEitherMode) {
  // 3 V behind 2 ohm, a switch in series with C = 0.5: open, i = 0 and v = 3; closed, v = uc
  // and uc = 3 (1 - exp(-(t - t0)/(2 C))) from the closing time t0 on.
  for (double t0 : {0.0, 0.5}) {
    Compiled c(
        "model RC\n  parameter Real C = 0.5;\n  Real uc(start = 0, fixed = true), v, i;\n"
        "  Boolean closed = time >= " +
        std::to_string(t0) +
        ";\nequation\n  3 - v - 2*i = 0;\n  C*der(uc) = i;\n"
        "  if closed then v = uc; else i = 0; end if;\nend RC;\n");
    TableSink t = c.simulate(1.5, 0.25);
    for (std::size_t k = 0; k < t.times().size(); ++k) {
      bool closed = t.column("closed")[k] != 0.0;
      double uc = closed ? 3.0 * (1.0 - std::exp(-(t.times()[k] - t0) / (2.0 * 0.5))) : 0.0;
      EXPECT_NEAR(t.column("uc")[k], uc, 1e-5) << "t0 = " << t0 << ", t = " << t.times()[k];
      EXPECT_NEAR(t.column("v")[k], closed ? uc : 3.0, 1e-5)
          << "t0 = " << t0 << ", t = " << t.times()[k];
      EXPECT_NEAR(t.column("i")[k], closed ? (3.0 - uc) / 2.0 : 0.0, 1e-5)
          << "t0 = " << t0 << ", t = " << t.times()[k];
    }
  }
}

// Reaches the surface x = 2 at t = 1, where both sides drive it back.
const char* kSliding = R"mo(model Sliding
  Real x(start = 5, fixed = true);
equation
  der(x) = if x >= 2 then -3 else 1;
end Sliding;
)mo";

TEST(SlidingMode, ReportedWhereItStartsForAnyOutputInterval) {
  for (double interval : {0.5, 0.1, 0.01, 0.003, 0.001}) {
    Compiled c(kSliding);
    try {
      c.simulate(3.0, interval);
      ADD_FAILURE() << "no sliding mode reported with interval " << interval;
    } catch (const sim::SolverError& e) {
      EXPECT_NEAR(e.time(), 1.0, 1e-6) << "interval " << interval << ": " << e.what();
      EXPECT_TRUE(contains(e.what(), "sliding mode")) << e.what();
      EXPECT_TRUE(contains(e.what(), "x >= 2")) << e.what();
    }
  }
}

TEST(SlidingMode, ReportedAtTheReachingTimeOfASteeperApproach) {
  // der(x) = -4 above x = 2 from x = 5: the surface at t = 3/4, off the output grids.
  for (double interval : {0.1, 0.01, 0.001}) {
    Compiled c(R"mo(model Steep
  Real x(start = 5, fixed = true);
  Real y(start = 0, fixed = true);
equation
  der(x) = if 2 <= x then -4 else 1;
  der(y) = x;
end Steep;
)mo");
    try {
      c.simulate(3.0, interval);
      ADD_FAILURE() << "no sliding mode reported with interval " << interval;
    } catch (const sim::SolverError& e) {
      EXPECT_NEAR(e.time(), 0.75, 1e-6) << "interval " << interval << ": " << e.what();
      EXPECT_TRUE(contains(e.what(), "sliding mode")) << e.what();
    }
  }
}

TEST(SlidingMode, ASecondOrderSwitchReachingItsSurfaceIsReportedWhereItStarts) {
  // x1'' = -1 while s = x1 + x1' > 0 from (1, 0): s = 1 - t^2/2 - t reaches zero at
  // t = sqrt(3) - 1 heading down (s' = -1 - t), and below it s' = 1 - t > 0 drives it back up.
  for (double interval : {0.1, 0.01, 0.001}) {
    Compiled c(R"mo(model SecondOrder
  Real x1(start = 1, fixed = true), x2(start = 0, fixed = true);
equation
  der(x1) = x2;
  der(x2) = if x1 + x2 > 0 then -1 else 1;
end SecondOrder;
)mo");
    try {
      c.simulate(3.0, interval);
      ADD_FAILURE() << "no sliding mode reported with interval " << interval;
    } catch (const sim::SolverError& e) {
      EXPECT_NEAR(e.time(), std::sqrt(3.0) - 1.0, 1e-6) << "interval " << interval;
      // The root leaves s a hair on the new side, so IDA sees it cross back: found as a sliding
      // mode at the root, or as chattering (200 state events within picoseconds) right after.
      EXPECT_TRUE(contains(e.what(), "chattering")) << e.what();
      EXPECT_TRUE(contains(e.what(), "x1 + x2 > 0")) << e.what();
    }
  }
}

TEST(SlidingMode, StartingOnTheSurfaceIsReportedAtTheStart) {
  Compiled c(R"mo(model OnSurface
  Real x(start = 2, fixed = true);
equation
  der(x) = if x >= 2 then -3 else 1;
end OnSurface;
)mo");
  try {
    c.simulate(1.0, 0.1);
    ADD_FAILURE() << "no sliding mode reported";
  } catch (const sim::SolverError& e) {
    EXPECT_NEAR(e.time(), 0.0, 1e-12) << e.what();
  }
}

TEST(SlidingMode, ACrossingThatLeavesTheSurfaceIsNoSlidingMode) {
  // der(x) = 1 on both sides of x = 2 (only the when-clause watches it): passes at t = 1.
  Compiled c(R"mo(model Passing
  Real x(start = 1, fixed = true);
  Integer n(start = 0);
equation
  der(x) = 1;
  when x >= 2 then n = pre(n) + 1; end when;
end Passing;
)mo");
  TableSink t = c.simulate(2.0, 0.5);
  EXPECT_NEAR(t.column("x").back(), 3.0, 1e-6);
  EXPECT_EQ(t.column("n").back(), 1.0);
}

const char* kTicks = R"mo(model Ticks
  parameter Real Ts = 0.1;
  Integer n(start = 0);
equation
  when sample(0, Ts) then n = pre(n) + 1; end when;
end Ticks;
)mo";

TEST(SampleIntervals, TicksAreCountedExactly) {
  Compiled c(kTicks);
  // 1e-4 over [0, 1]: 10001 instants including both ends.
  TableSink t = c.simulate(1.0, 0.5, {{"Ts", 1e-4}});
  EXPECT_EQ(t.column("n").back(), 10001.0);
  TableSink t2 = c.simulate(1.0, 0.5, {{"Ts", 0.1}});
  EXPECT_EQ(t2.column("n").back(), 11.0);
}

TEST(SampleIntervals, PicosecondTicksOfANanosecondRunAreCountedExactly) {
  // The time resolution follows the run's span: 1e-12 s ticks over [0, 1e-8] are 10001.
  Compiled c(kTicks);
  sim::SimulationOptions options;
  options.stop = 1e-8;
  options.interval = 1e-9;
  options.overrides = {{"Ts", 1e-12}};
  TableSink t;
  sim::simulate(*c.model, options, t);
  EXPECT_EQ(t.column("n").back(), 10001.0);
  EXPECT_DOUBLE_EQ(t.times().back(), 1e-8);
}

TEST(SampleIntervals, IntervalsBelowTheTimeResolutionAreRefused) {
  for (double ts : {1e-300, 1e-12}) {
    Compiled c(kTicks);
    try {
      c.simulate(1.0, 0.5, {{"Ts", ts}});
      ADD_FAILURE() << "Ts = " << ts << " accepted";
    } catch (const ModelError& e) {
      EXPECT_TRUE(contains(e.message(), "time resolution")) << e.message();
      EXPECT_EQ(e.loc().line, 5u);
    }
  }
}

ModelError flattenError(const std::string& text) {
  lang::SourceManager sources;
  try {
    structure::compileStructure(flattenText(sources, "bad.mo", text, LoadOptions{}));
  } catch (const ModelError& e) {
    return ModelError(e.loc(), e.message(), {});
  }
  ADD_FAILURE() << "expected an error";
  return ModelError({}, "");
}

TEST(FlattenerChecks, PreOfAContinuousVariableOutsideWhenIsAnError) {
  ModelError e = flattenError(R"mo(model PreCont
  Real x(start = 1, fixed = true);
  Real z;
equation
  der(x) = -x;
  z = pre(x);
end PreCont;
)mo");
  EXPECT_TRUE(contains(e.message(), "pre(x) outside a when-clause")) << e.message();
  EXPECT_EQ(e.loc().line, 6u);
}

TEST(FlattenerChecks, PreInsideWhenAndOfDiscreteVariablesIsAccepted) {
  lang::SourceManager sources;
  EXPECT_NO_THROW(structure::compileStructure(flattenText(sources, "ok.mo", R"mo(model PreOk
  Real x(start = 1, fixed = true);
  Real held;
  Boolean b = x < 0.5;
  Boolean fell = b and not pre(b);
equation
  der(x) = -x;
  when sample(0, 0.1) then held = pre(x) + x; end when;
end PreOk;
)mo",
                                                          LoadOptions{})));
}

TEST(FlattenerChecks, AVariableNamedTimeIsAnError) {
  ModelError e = flattenError("model TimeVar\n  Real time;\nequation\n  time = 1;\nend TimeVar;\n");
  EXPECT_TRUE(contains(e.message(), "cannot be named 'time'")) << e.message();
  EXPECT_EQ(e.loc().line, 2u);
}

}  // namespace
}  // namespace pneumo
