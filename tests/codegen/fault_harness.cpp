// Fault injection on the rig loop (runtime/rig_loop.h) around a generated controller
// (tests/codegen/models/RigController.mo, compiled with this file by test_codegen).
// A scripted device feeds a slowly moving angle and two pressures; at period kFault one
// fault is injected. For each fault the harness checks that the safe state (both valve
// outputs at their vent value 0 V) comes in the expected period, is held after the fault
// has gone, ends with reset(), and that the log holds every period up to the fault.
// Prints one "PASS name ..." or "FAIL name: why" line per fault.
// MODEL_NS and MODEL_HEADER name the generated model.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include MODEL_HEADER
#include "runtime/rig_loop.h"

namespace {

using M = MODEL_NS::Model;
static_assert(M::kNumInputs == 3 && M::kNumOutputs == 2, "theta, p_flexor, p_extensor -> 2 valves");

constexpr long kFault = 100;
constexpr double kVent = 0.0;

enum class Inject { EncoderStuck, NanPressure, OverPressure, Overrun, Watchdog };

// The rig as the controller sees it: a scripted frame per period, and the injected fault.
class ScriptedDevice final : public pneumo::rt::Device {
 public:
  Inject inject = Inject::NanPressure;
  bool faultActive = false;  // the fault is present in this period
  long period = 0;
  bool safe = false;
  double written[2] = {5.0, 5.0};

  int numInputs() const override { return 3; }
  int numOutputs() const override { return 2; }
  bool read(double* in) override {
    // The knee moves 0.1 mrad per period (an encoder count is 0.05 mrad); pressures swing.
    const double theta = 0.5 + 1e-4 * static_cast<double>(period);
    const double pf = 3e5 + 1e4 * std::sin(0.01 * static_cast<double>(period));
    in[0] = theta;
    in[1] = pf;
    in[2] = 3e5;
    if (!faultActive) {
      stuckAt_ = theta;
      return true;
    }
    switch (inject) {
      case Inject::EncoderStuck:
        in[0] = stuckAt_;
        return true;
      case Inject::NanPressure:
        in[1] = std::numeric_limits<double>::quiet_NaN();
        return true;
      case Inject::OverPressure:
        in[1] = 6.8e5;
        return true;
      case Inject::Watchdog:
        return false;  // the DAQ stopped answering: no fresh frame
      case Inject::Overrun:
        return true;
    }
    return true;
  }
  bool write(const double* out) override {
    written[0] = out[0];
    written[1] = out[1];
    safe = false;
    return true;
  }
  void safeState() override {
    written[0] = written[1] = kVent;
    safe = true;
  }

 private:
  double stuckAt_ = 0.0;
};

M model;
ScriptedDevice device;
pneumo::rt::Supervisor<8> supervisor;
using Loop = pneumo::rt::RigLoop<M, 8, 4096>;
Loop::Log ringLog;
Loop loop(model, device, supervisor, ringLog);

int fail(const char* name, const char* why, long period) {
  std::printf("FAIL %s: %s (period %ld)\n", name, why, period);
  return 1;
}

// One scenario; the trip is expected in period expectTrip with fault code expectFault.
int scenario(const char* name, Inject inject, long faultLength, long expectTrip,
             pneumo::rt::Fault expectFault) {
  if (!model.init()) return fail(name, "init failed", 0);
  supervisor.reset();
  loop.start();
  // Rows of the scenario before (the reset check) are not this one's.
  std::FILE* old = std::tmpfile();
  ringLog.drain(old);
  std::fclose(old);
  device.inject = inject;
  device.safe = false;
  long tripped = -1;
  for (long k = 0; k < 300; ++k) {
    device.period = k;
    device.faultActive = k >= kFault && k < kFault + faultLength;
    const bool overrun = inject == Inject::Overrun && device.faultActive;
    loop.cycle(overrun);
    if (!loop.safe() && tripped < 0) tripped = k;
    if (tripped < 0) {
      // While safe the outputs are the controller's.
      if (device.safe) return fail(name, "safe state without a fault", k);
      if (device.written[0] != loop.values()[M::kOutputVariables[0]])
        return fail(name, "outputs are not the model's", k);
    } else {
      // From the trip on, both valves vent, also after the fault has gone.
      if (!device.safe || device.written[0] != kVent || device.written[1] != kVent)
        return fail(name, "not in the safe state", k);
    }
  }
  if (tripped != expectTrip) {
    std::printf("FAIL %s: tripped in period %ld, expected %ld\n", name, tripped, expectTrip);
    return 1;
  }
  if (supervisor.fault() != expectFault)
    return fail(name, pneumo::rt::faultName(supervisor.fault()), tripped);
  // The log: one row per period from the start, in order, the fault code in the trip row.
  std::FILE* f = std::tmpfile();
  ringLog.drain(f);
  std::rewind(f);
  char line[65536];
  long rows = 0, faultRows = 0, firstFaultRow = -1;
  double lastTime = -1.0;
  bool ordered = true, wrongCode = false;
  while (std::fgets(line, sizeof line, f)) {
    const double t = std::strtod(line, nullptr);
    const char* lastComma = std::strrchr(line, ',');
    const double code = lastComma ? std::strtod(lastComma + 1, nullptr) : -1.0;
    ordered = ordered && t > lastTime;
    lastTime = t;
    if (code != 0.0) {
      if (code != static_cast<double>(static_cast<int>(expectFault))) wrongCode = true;
      if (firstFaultRow < 0) firstFaultRow = rows;
      ++faultRows;
    }
    ++rows;
  }
  std::fclose(f);
  if (rows != 300 || ringLog.dropped() != 0) return fail(name, "log lost rows", rows);
  if (!ordered) return fail(name, "log rows out of order", rows);
  if (wrongCode) return fail(name, "the log names another fault", rows);
  if (firstFaultRow != tripped)
    return fail(name, "the first fault row is not the trip period", firstFaultRow);
  const int code = static_cast<int>(supervisor.fault());
  // Reset: the outputs are the controller's again in the next period.
  loop.reset();
  device.faultActive = false;
  device.period = 300;
  loop.cycle(false);
  if (!loop.safe() || device.safe) return fail(name, "reset did not leave the safe state", 300);
  std::printf(
      "PASS %s fault %d (%s) injected in period %ld, safe state in period %ld, held %ld "
      "periods, %ld log rows up to the fault, reset resumes\n",
      name, code, pneumo::rt::faultName(expectFault), kFault, tripped, 300 - tripped,
      firstFaultRow + 1);
  return 0;
}

}  // namespace

int main() {
  // Limits and plausibility of the rig: flexor pressure at most 6.5 bar, the encoder stuck for
  // 20 periods while the flexor valve is driven more than 0.2 V off its 5 V centre, one
  // overrun trips, the watchdog after 5 periods without a fresh frame.
  pneumo::rt::Limit pressure;
  pressure.index = 1;
  pressure.min = 0.0;
  pressure.max = 6.5e5;
  pressure.name = "p_flexor";
  supervisor.addInputLimit(pressure);
  pneumo::rt::StuckCheck encoder;
  encoder.channel = 0;
  encoder.periods = 20;
  encoder.witness = 0;
  encoder.centre = 5.0;
  encoder.band = 0.2;
  encoder.name = "theta";
  supervisor.addStuck(encoder);
  supervisor.setOverrunTolerance(0);
  supervisor.setWatchdog(5);
  using pneumo::rt::Fault;
  int failures = 0;
  // A frozen count repeats from period kFault: the 20th identical frame is period kFault + 19.
  failures += scenario("encoder_stuck", Inject::EncoderStuck, 1000, kFault + 19, Fault::Stuck);
  failures += scenario("nan_pressure", Inject::NanPressure, 1, kFault, Fault::NotFinite);
  failures += scenario("pressure_over_limit", Inject::OverPressure, 1, kFault, Fault::AboveMax);
  // The loop reports an overrun to the period after it: here the flag arrives in kFault.
  failures += scenario("deadline_overrun", Inject::Overrun, 1, kFault, Fault::Overrun);
  // No fresh frame from kFault on: the 5th such period trips.
  failures += scenario("watchdog_timeout", Inject::Watchdog, 10, kFault + 4, Fault::Watchdog);
  return failures == 0 ? 0 : 1;
}
