// Coulomb friction written as the Modelica Standard Library writes it: a mode state machine
// (startForward, startBackward, locked, mode with pre()) whose equations for the acceleration
// and the friction force are linear in the path parameter sa with a coefficient that vanishes
// in some mode (`a = if locked then 0 else sa - F_s`). A mass breaking away, a clutch locking
// and a clutch passing through zero relative speed, each against its closed form.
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
      structure::compileStructure(flattenText(sources, "friction.mo", text, LoadOptions{}));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = interval;
  TableSink table;
  sim::simulate(model, options, table);
  return table;
}

// The friction element's state machine, for a relative speed w and the path parameter sa, with
// sliding friction Fc and breakaway (peak) friction Fs.
const char* kModeMachine = R"mo(
  startForward = pre(mode) == 0 and (sa > Fs or pre(startForward) and sa > Fc)
    or pre(mode) == -1 and w > w_small or initial() and w > 0;
  startBackward = pre(mode) == 0 and (sa < -Fs or pre(startBackward) and sa < -Fc)
    or pre(mode) == 1 and w < -w_small or initial() and w < 0;
  locked = not (pre(mode) == 1 or startForward or pre(mode) == -1 or startBackward);
  a = if locked then 0 else if startForward then sa - Fs else if startBackward then sa + Fs
    else if pre(mode) == 1 then sa - Fs else sa + Fs;
  f = if locked then sa else if startForward then Fc else if startBackward then -Fc
    else if pre(mode) == 1 then Fc else -Fc;
  mode = if (pre(mode) == 1 or startForward) and w > 0 then 1
    else if (pre(mode) == -1 or startBackward) and w < 0 then -1 else 0;
)mo";

const char* kModeVariables = R"mo(
  parameter Real w_small = 1e10;
  Real sa, a, f;
  Boolean startForward(start = false, fixed = true);
  Boolean startBackward(start = false, fixed = true);
  Boolean locked(start = false);
  Integer mode(start = 3, fixed = true);
)mo";

// A mass at rest pushed by F = k t: it sticks while F < Fs and breaks away at t = Fs/k, then
// slides against Fc: v = k (t^2 - t1^2)/(2 m) - Fc (t - t1)/m.
std::string slidingMass() {
  return std::string("model SlidingMass\n  parameter Real m = 2, Fc = 2, Fs = 3, k = 1;\n") +
         kModeVariables +
         "  Real s(start = 0, fixed = true), v(start = 0, fixed = true), w;\nequation\n"
         "  der(s) = v;\n  der(v) = a;\n  w = v;\n  m*a = k*time - f;\n" +
         kModeMachine + "end SlidingMass;\n";
}

TEST(CoulombFriction, MassSticksUntilTheBreakawayForceThenSlides) {
  TableSink t = simulateText(slidingMass(), 6.0, 0.05);
  const double m = 2, Fc = 2, Fs = 3, k = 1, t1 = Fs / k;
  ASSERT_GT(t.times().size(), 100u);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double time = t.times()[i];
    const double v = t.column("v")[i];
    if (time < t1 - 1e-9) {
      // Stuck: the friction force carries the push, sa is that force.
      EXPECT_EQ(t.column("locked")[i], 1.0) << "t = " << time;
      EXPECT_EQ(v, 0.0) << "t = " << time;
      EXPECT_NEAR(t.column("f")[i], k * time, 1e-9) << "t = " << time;
    } else if (time > t1 + 1e-6) {
      EXPECT_EQ(t.column("mode")[i], 1.0) << "t = " << time;
      EXPECT_NEAR(v, k * (time * time - t1 * t1) / (2 * m) - Fc * (time - t1) / m, 1e-6)
          << "t = " << time;
      EXPECT_NEAR(t.column("f")[i], Fc, 1e-12) << "t = " << time;
    }
  }
}

// Two inertias joined by a clutch: J1 spins at w0, J2 at rest. Sliding torque Fc slows J1 and
// speeds J2 until they lock at t* = w0 / (Fc (1/J1 + 1/J2)) with the common speed of the
// conserved momentum, J1 w0 / (J1 + J2); locked, the clutch carries no torque.
const char* kClutchLock = R"mo(model ClutchLock
  parameter Real J1 = 1, J2 = 2, Fc = 2, Fs = 3, w0 = 3;
  Real w1(start = w0, fixed = true), w2(start = 0, fixed = true), w;
)mo";

TEST(CoulombFriction, ClutchLocksAtTheClosedFormTimeAndSpeed) {
  const std::string text = std::string(kClutchLock) + kModeVariables +
                           "equation\n  J1*der(w1) = -f;\n  J2*der(w2) = f;\n  w = w1 - w2;\n"
                           "  a = der(w1) - der(w2);\n" +
                           kModeMachine + "end ClutchLock;\n";
  TableSink t = simulateText(text, 2.0, 0.01);
  const double J1 = 1, J2 = 2, Fc = 2, w0 = 3;
  const double tLock = w0 / (Fc * (1 / J1 + 1 / J2)), wLock = J1 * w0 / (J1 + J2);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double time = t.times()[i];
    if (time < tLock - 1e-9) {
      EXPECT_EQ(t.column("mode")[i], 1.0) << "t = " << time;
      EXPECT_NEAR(t.column("w1")[i], w0 - Fc * time / J1, 1e-9) << "t = " << time;
    } else if (time > tLock + 1e-6) {
      EXPECT_EQ(t.column("locked")[i], 1.0) << "t = " << time;
      EXPECT_NEAR(t.column("w1")[i], wLock, 1e-9) << "t = " << time;
      EXPECT_NEAR(t.column("w2")[i], wLock, 1e-9) << "t = " << time;
      EXPECT_NEAR(t.column("f")[i], 0.0, 1e-9) << "t = " << time;
    }
  }
}

// The clutch reaches zero relative speed from backward sliding where neither sliding mode is
// consistent (forward sliding would decelerate it again, backward sliding accelerate it on)
// and the locking torque is within the breakaway torque: it must stick. J2 is light, so at the
// event sa, read in the old mode, says "break away" in both directions: the relations depend
// on the mode they select, and the event iteration settles them against consistent values.
// Backward: w' = (T + Fc)/J1 - (-Fc)/J2 until w = 0 at t* = w0 / ((T + Fc)/J1 + Fc/J2); locked:
// both accelerate at T/(J1 + J2) with the clutch torque T J2/(J1 + J2).
TEST(CoulombFriction, ClutchSticksWhenNeitherSlidingDirectionIsConsistent) {
  const std::string text =
      "model ClutchCatch\n  parameter Real J1 = 1, J2 = 0.05, Fc = 2, Fs = 3, T = 10;\n"
      "  Real w1(start = 0, fixed = true), w2(start = 3, fixed = true), w;\n" +
      std::string(kModeVariables) +
      "equation\n  J1*der(w1) = T - f;\n  J2*der(w2) = f;\n  w = w1 - w2;\n"
      "  a = der(w1) - der(w2);\n" +
      kModeMachine + "end ClutchCatch;\n";
  TableSink t = simulateText(text, 0.2, 0.002);
  const double J1 = 1, J2 = 0.05, Fc = 2, T = 10, w0 = 3;
  const double tLock = w0 / ((T + Fc) / J1 + Fc / J2), wLock = (T + Fc) / J1 * tLock;
  const double aLocked = T / (J1 + J2);
  int lockedRows = 0;
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double time = t.times()[i];
    if (time < tLock - 1e-9) {
      EXPECT_EQ(t.column("mode")[i], -1.0) << "t = " << time;
    } else if (time > tLock + 1e-6) {
      ++lockedRows;
      EXPECT_EQ(t.column("locked")[i], 1.0) << "t = " << time;
      EXPECT_NEAR(t.column("w1")[i], wLock + aLocked * (time - tLock), 1e-9) << "t = " << time;
      EXPECT_NEAR(t.column("w2")[i], t.column("w1")[i], 1e-9) << "t = " << time;
      EXPECT_NEAR(t.column("f")[i], T * J2 / (J1 + J2), 1e-9) << "t = " << time;
    }
  }
  EXPECT_GT(lockedRows, 50);
}

}  // namespace
}  // namespace pneumo
