// The safety supervisor: limits on named model values and on the device's
// input channels, sensor plausibility (NaN, a stuck channel), deadline
// overruns, the solver's convergence, every output finite, the model's own stop (a failed
// assertion) and a watchdog. Once tripped it latches
// the safe state until reset() is called; the first fault's cause is kept.
//
// Watchdog: the loop kicks it after every period whose device read delivered a
// fresh input frame; setWatchdog(N) trips when N periods pass without a kick
// (a DAQ that stopped answering, a stalled sensor bus).
//
// Stuck channel: addStuck(channel, periods, witness, band) trips when the input
// channel keeps exactly the same value for `periods` consecutive frames while the
// output channel `witness` is driven more than `band` away from its centre value
// (an encoder whose count stays fixed while a valve is commanded open). A
// joint at rest with its valves closed does not trip it.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_SUPERVISOR_H_
#define PNEUMO_RUNTIME_SUPERVISOR_H_

#include <cmath>

namespace pneumo::rt {

enum class Fault : int {
  None = 0,
  BelowMin,
  AboveMax,
  NotFinite,
  Overrun,
  Watchdog,
  Solver,
  Stuck,
  Model
};

inline const char* faultName(Fault f) {
  switch (f) {
    case Fault::None:
      return "none";
    case Fault::BelowMin:
      return "below minimum";
    case Fault::AboveMax:
      return "above maximum";
    case Fault::NotFinite:
      return "not finite";
    case Fault::Overrun:
      return "deadline overrun";
    case Fault::Watchdog:
      return "watchdog timeout";
    case Fault::Solver:
      return "solver did not converge";
    case Fault::Stuck:
      return "sensor stuck";
    case Fault::Model:
      return "the model stopped with an error";
  }
  return "unknown";
}

// One limit: value index (in the model's flat variable order) and its range.
struct Limit {
  int index = -1;
  double min = -HUGE_VAL, max = HUGE_VAL;
  const char* name = "";
};

// A plausibility check of one input channel: unchanged while it should move.
struct StuckCheck {
  int channel = -1;
  long periods = 0;
  int witness = -1;  // output channel whose drive means the input should change
  double centre = 0.0, band = 0.0;
  const char* name = "";
};

// Up to K limits (on model values and on input channels) and K stuck checks.
template <int K>
class Supervisor {
 public:
  // Adds a limit; false when K are already set.
  bool addLimit(const Limit& limit) {
    if (count_ >= K) return false;
    limits_[count_++] = limit;
    return true;
  }
  // A limit on input channel limit.index of the device frame (checked before the model runs).
  bool addInputLimit(const Limit& limit) {
    if (inputCount_ >= K) return false;
    inputLimits_[inputCount_++] = limit;
    return true;
  }
  bool addStuck(const StuckCheck& check) {
    if (stuckCount_ >= K) return false;
    stuck_[stuckCount_++] = check;
    return true;
  }
  // Periods without a kick() before the watchdog trips (0: no watchdog).
  void setWatchdog(long periods) { watchdogPeriods_ = periods; }
  void kick() { sinceKick_ = 0; }
  // Deadline overruns tolerated before the supervisor trips (default 0: the first one trips).
  void setOverrunTolerance(long overruns) { overrunTolerance_ = overruns; }

  // Checks the input frame of one period before the model uses it; true while safe. Every
  // channel must be finite; limits and stuck checks as configured. lastOutputs are the
  // outputs written in the previous period (the witnesses of the stuck checks).
  // fresh: the frame was read this period (stuck checks count fresh frames only).
  bool checkInputs(const double* inputs, int numInputs, const double* lastOutputs,
                   bool fresh = true) {
    if (tripped_) return false;
    for (int c = 0; c < numInputs; ++c) {
      if (!std::isfinite(inputs[c])) {
        inputFault_ = c;
        return trip(Fault::NotFinite, -1);
      }
    }
    for (int k = 0; k < inputCount_; ++k) {
      const double v = inputs[inputLimits_[k].index];
      inputFault_ = inputLimits_[k].index;
      if (v < inputLimits_[k].min) return tripInput(Fault::BelowMin, k);
      if (v > inputLimits_[k].max) return tripInput(Fault::AboveMax, k);
    }
    inputFault_ = -1;
    for (int k = 0; k < stuckCount_ && fresh; ++k) {
      StuckCheck& c = stuck_[k];
      const double v = inputs[c.channel];
      const bool driven = c.witness < 0 || std::fabs(lastOutputs[c.witness] - c.centre) > c.band;
      if (driven && haveLast_[k] && v == last_[k]) {
        ++same_[k];
      } else {
        same_[k] = 0;
      }
      last_[k] = v;
      haveLast_[k] = true;
      if (c.periods > 0 && same_[k] >= c.periods) {
        inputFault_ = c.channel;
        stuckFault_ = k;
        return trip(Fault::Stuck, -1);
      }
    }
    return true;
  }

  // Checks one period; true while safe. values are the model's flat variables.
  bool check(const double* values, bool overrun, bool solverOk) {
    if (tripped_) return false;
    for (int k = 0; k < count_; ++k) {
      const double v = values[limits_[k].index];
      if (!std::isfinite(v)) return trip(Fault::NotFinite, k);
      if (v < limits_[k].min) return trip(Fault::BelowMin, k);
      if (v > limits_[k].max) return trip(Fault::AboveMax, k);
    }
    if (overrun && ++overruns_ > overrunTolerance_) return trip(Fault::Overrun, -1);
    if (!solverOk) return trip(Fault::Solver, -1);
    if (watchdogPeriods_ > 0 && ++sinceKick_ > watchdogPeriods_) return trip(Fault::Watchdog, -1);
    return true;
  }

  // Checks the outputs about to be written; a non-finite one trips (NotFinite) so the device
  // gets the safe state instead, in the same period. True while safe.
  bool checkOutputs(const double* outputs, int numOutputs) {
    if (tripped_) return false;
    for (int k = 0; k < numOutputs; ++k) {
      if (!std::isfinite(outputs[k])) {
        outputFault_ = k;
        return trip(Fault::NotFinite, -1);
      }
    }
    return true;
  }
  // Trips for a cause found outside the supervisor (the model stopped: a failed assertion).
  bool raise(Fault f) { return tripped_ ? false : trip(f, -1); }

  bool tripped() const { return tripped_; }
  Fault fault() const { return fault_; }
  // The limit that tripped (or null): on a model value, or on an input channel.
  const Limit* faultLimit() const {
    if (faultLimit_ >= 0) return &limits_[faultLimit_];
    if (faultInputLimit_ >= 0) return &inputLimits_[faultInputLimit_];
    return nullptr;
  }
  // The input channel that tripped (or -1), and the stuck check (or null).
  int faultChannel() const { return tripped_ ? inputFault_ : -1; }
  // The output (by position among the model's outputs) that was not finite, or -1.
  int faultOutput() const { return tripped_ ? outputFault_ : -1; }
  const StuckCheck* faultStuck() const { return stuckFault_ >= 0 ? &stuck_[stuckFault_] : nullptr; }
  void reset() {
    tripped_ = false;
    fault_ = Fault::None;
    faultLimit_ = -1;
    faultInputLimit_ = -1;
    inputFault_ = -1;
    stuckFault_ = -1;
    outputFault_ = -1;
    sinceKick_ = 0;
    overruns_ = 0;
    for (int k = 0; k < stuckCount_; ++k) {
      same_[k] = 0;
      haveLast_[k] = false;
    }
  }

 private:
  bool trip(Fault f, int limit) {
    tripped_ = true;
    fault_ = f;
    faultLimit_ = limit;
    return false;
  }
  bool tripInput(Fault f, int limit) {
    trip(f, -1);
    faultInputLimit_ = limit;
    return false;
  }

  Limit limits_[K > 0 ? K : 1] = {};
  int count_ = 0;
  Limit inputLimits_[K > 0 ? K : 1] = {};
  int inputCount_ = 0;
  StuckCheck stuck_[K > 0 ? K : 1] = {};
  double last_[K > 0 ? K : 1] = {};
  long same_[K > 0 ? K : 1] = {};
  bool haveLast_[K > 0 ? K : 1] = {};
  int stuckCount_ = 0;
  int faultInputLimit_ = -1, inputFault_ = -1, stuckFault_ = -1, outputFault_ = -1;
  long watchdogPeriods_ = 0, sinceKick_ = 0, overrunTolerance_ = 0, overruns_ = 0;
  bool tripped_ = false;
  Fault fault_ = Fault::None;
  int faultLimit_ = -1;
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_SUPERVISOR_H_
