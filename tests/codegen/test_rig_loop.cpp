// The rig loop (runtime/rig_loop.h) around a scripted stand-in for a generated model: a
// non-finite output trips the safe state in the period it appears, with no --limit on it, and
// so does the model's own stop (a failed assertion); the simulated device's stall (no fresh
// frames) trips the watchdog.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "runtime/device.h"
#include "runtime/rig_loop.h"

namespace pneumo {
namespace {

enum class ScriptError : int { None = 0, Assertion = 4 };

// The interface RigLoop reads of a generated Model: one input, two outputs (variables 1 and 2),
// output 1 turns NaN (or the model reports a failed assertion) from period kBad on.
struct ScriptedModel {
  static constexpr int kNumInputs = 1, kNumOutputs = 2, kNumVariables = 3, kNumLogColumns = 3;
  static constexpr int kOutputVariables[2] = {1, 2};
  static constexpr int kLogColumns[3] = {0, 1, 2};
  long bad = -1;
  bool nanOutput = true;
  long n = 0;
  double u = 0.0;
  void setInput(int, double v) { u = v; }
  bool step() {
    ++n;
    return true;
  }
  void variables(double* v) const {
    v[0] = u;
    v[1] = 4.0 + 1e-3 * static_cast<double>(n);
    v[2] = 6.0;
    if (bad >= 0 && n > bad && nanOutput) v[2] = std::numeric_limits<double>::quiet_NaN();
  }
  ScriptError error() const {
    return bad >= 0 && n > bad && !nanOutput ? ScriptError::Assertion : ScriptError::None;
  }
  double time() const { return 1e-3 * static_cast<double>(n); }
  double stepSize() const { return 1e-3; }
  bool terminated() const { return false; }
};

using Loop = rt::RigLoop<ScriptedModel, 4, 256>;

// Runs 20 periods; the period in which the loop left the safe operation (or -1).
long runUntilTrip(ScriptedModel& model, rt::SimulatedDevice<1, 2>& device,
                  rt::Supervisor<4>& supervisor) {
  static Loop::Log log;
  Loop loop(model, device, supervisor, log);
  loop.start();
  long tripped = -1;
  for (long k = 0; k < 20; ++k) {
    const bool safe = loop.cycle(false);
    if (!safe && tripped < 0) tripped = k;
    if (tripped < 0) {
      EXPECT_FALSE(device.inSafeState()) << "period " << k;
      EXPECT_EQ(device.output(1), 6.0) << "period " << k;
    } else {
      EXPECT_TRUE(device.inSafeState()) << "period " << k;
      EXPECT_EQ(device.output(0), 0.0) << "period " << k;
      EXPECT_EQ(device.output(1), 0.0) << "the NaN reached the device in period " << k;
    }
  }
  std::FILE* sink = std::tmpfile();
  log.drain(sink);
  std::fclose(sink);
  return tripped;
}

TEST(RigLoop, NonFiniteOutputTripsInTheSamePeriodWithoutALimit) {
  ScriptedModel model;
  model.bad = 7;  // the 8th step (period 7) gives NaN in output 1
  rt::SimulatedDevice<1, 2> device;
  rt::Supervisor<4> supervisor;  // no limit at all
  EXPECT_EQ(runUntilTrip(model, device, supervisor), 7);
  EXPECT_EQ(supervisor.fault(), rt::Fault::NotFinite);
  EXPECT_EQ(supervisor.faultOutput(), 1);
  EXPECT_EQ(supervisor.faultLimit(), nullptr);
}

TEST(RigLoop, FailedAssertionTripsInTheSamePeriod) {
  ScriptedModel model;
  model.bad = 4;
  model.nanOutput = false;
  rt::SimulatedDevice<1, 2> device;
  rt::Supervisor<4> supervisor;
  EXPECT_EQ(runUntilTrip(model, device, supervisor), 4);
  EXPECT_EQ(supervisor.fault(), rt::Fault::Model);
}

TEST(RigLoop, StalledDeviceTripsTheWatchdog) {
  ScriptedModel model;
  rt::SimulatedDevice<1, 2> device;
  device.stallAfter(5);  // frames in periods 0-4, none from period 5 on
  rt::Supervisor<4> supervisor;
  supervisor.setWatchdog(3);
  // Periods 5, 6 and 7 have no fresh frame: the third of them trips.
  EXPECT_EQ(runUntilTrip(model, device, supervisor), 7);
  EXPECT_EQ(supervisor.fault(), rt::Fault::Watchdog);
}

}  // namespace
}  // namespace pneumo
