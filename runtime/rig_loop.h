// One period of the rig's real-time loop, shared by the generated RT binary and the
// fault-injection tests: read the device, check the input frame, step the model, check
// its values, write the outputs (or hold the safe state), log the period.
//
// Order within a period k:
//   1. device.read(): a fresh frame kicks the watchdog (a failed read keeps the last frame);
//   2. supervisor.checkInputs(): NaN, input limits, stuck channels, on the frame as read;
//   3. the model steps on the frame (skipped once the supervisor has tripped);
//   4. the model's own stop (a failed assertion, an event iteration that did not settle), then
//      supervisor.check(): limits on model values, the overrun flag of the previous period,
//      the solver's convergence, the watchdog;
//   5. the outputs about to be written must all be finite (a NaN valve command trips);
//   6. tripped: device.safeState() (both muscles vented) in this same period, and in every
//      period after it until reset(); otherwise device.write() of the model outputs;
//   7. one log row at the period's time: the model's log columns and the fault code (0 while
//      safe); while the safe state holds, the model is not stepped and its last values are
//      logged.
// So a fault seen in period k puts the device in the safe state in period k, and the log
// holds every period up to and including k. Nothing allocates, throws or locks.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_RIG_LOOP_H_
#define PNEUMO_RUNTIME_RIG_LOOP_H_

#include "runtime/device.h"
#include "runtime/ring_log.h"
#include "runtime/supervisor.h"

namespace pneumo::rt {

// M: a generated Model (kNumInputs, kNumOutputs, kNumVariables, kNumLogColumns,
// kOutputVariables, kLogColumns, setInput, step, variables, time, error, terminated).
template <class M, int Limits, int LogCapacity>
class RigLoop {
 public:
  static constexpr int kIn = M::kNumInputs > 0 ? M::kNumInputs : 1;
  static constexpr int kOut = M::kNumOutputs > 0 ? M::kNumOutputs : 1;
  static constexpr int kVars = M::kNumVariables > 0 ? M::kNumVariables : 1;
  // Log rows: the model's log columns, then the fault code.
  static constexpr int kLogCols = M::kNumLogColumns + 1;
  using Log = RingLog<kLogCols, LogCapacity>;

  RigLoop(M& model, Device& device, Supervisor<Limits>& supervisor, Log& log)
      : model_(model), device_(device), supervisor_(supervisor), log_(log) {}

  // One period; overrun: the previous period missed its deadline. True while safe.
  bool cycle(bool overrun) {
    const bool fresh = device_.read(frame_);
    if (fresh) {
      for (int k = 0; k < M::kNumInputs; ++k) inputs_[k] = frame_[k];
      supervisor_.kick();
    }
    bool ok = supervisor_.checkInputs(inputs_, M::kNumInputs, outputs_, fresh);
    if (ok) {
      for (int k = 0; k < M::kNumInputs; ++k) model_.setInput(k, inputs_[k]);
      const bool converged = model_.step();
      model_.variables(values_);
      time_ = model_.time();
      if (static_cast<int>(model_.error()) != 0) supervisor_.raise(Fault::Model);
      ok = supervisor_.check(values_, overrun, converged || model_.terminated());
    } else {
      time_ += model_.stepSize();
      // The model does not run on a bad frame; its last values are logged.
      supervisor_.check(values_, overrun, true);
    }
    if (!supervisor_.tripped()) {
      for (int k = 0; k < M::kNumOutputs; ++k) candidate_[k] = values_[M::kOutputVariables[k]];
      supervisor_.checkOutputs(candidate_, M::kNumOutputs);
    }
    if (supervisor_.tripped()) {
      device_.safeState();
    } else {
      for (int k = 0; k < M::kNumOutputs; ++k) outputs_[k] = candidate_[k];
      device_.write(outputs_);
    }
    for (int k = 0; k < M::kNumLogColumns; ++k) row_[k] = values_[M::kLogColumns[k]];
    row_[M::kNumLogColumns] = static_cast<double>(static_cast<int>(supervisor_.fault()));
    log_.push(time_, row_);
    ++cycles_;
    return ok && !supervisor_.tripped();
  }

  // After model.init(): the loop's clock starts at the model's time.
  void start() { time_ = model_.time(); }
  // Leaves the safe state: the supervisor is re-armed, outputs resume next period.
  void reset() { supervisor_.reset(); }
  bool safe() const { return !supervisor_.tripped(); }
  long cycles() const { return cycles_; }
  const double* inputs() const { return inputs_; }
  const double* outputs() const { return outputs_; }
  const double* values() const { return values_; }

 private:
  M& model_;
  Device& device_;
  Supervisor<Limits>& supervisor_;
  Log& log_;
  double frame_[kIn] = {};
  double inputs_[kIn] = {};
  double outputs_[kOut] = {};
  double candidate_[kOut] = {};
  double values_[kVars] = {};
  double row_[kLogCols] = {};
  long cycles_ = 0;
  // Time of the period (the model's; advanced by the step while the model is held).
  double time_ = 0.0;
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_RIG_LOOP_H_
