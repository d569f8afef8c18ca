// Device I/O: the channels a generated model exchanges with the rig
// (analog outputs for valve voltages; encoder counts and analog inputs for
// angles, pressures and forces), and a simulated device for tests and the
// SIL build. Channels carry physical values (scaling lives in the device).
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_DEVICE_H_
#define PNEUMO_RUNTIME_DEVICE_H_

namespace pneumo::rt {

class Device {
 public:
  virtual ~Device() = default;
  virtual int numInputs() const = 0;
  virtual int numOutputs() const = 0;
  // Reads every input channel (model inputs) at the start of a period; false on a fault.
  virtual bool read(double* inputs) = 0;
  // Writes every output channel (model outputs); false on a fault.
  virtual bool write(const double* outputs) = 0;
  // Drives the outputs to their safe values (valves vented).
  virtual void safeState() = 0;
};

// A simulated device: inputs come from a callback of the last outputs (a
// plant model, or a loopback), held in fixed arrays.
template <int NIn, int NOut>
class SimulatedDevice final : public Device {
 public:
  static constexpr int kIn = NIn > 0 ? NIn : 1;
  static constexpr int kOut = NOut > 0 ? NOut : 1;
  // Plant: fills inputs[NIn] from outputs[NOut] (and its own state); may be null.
  using Plant = void (*)(void* context, const double* outputs, double* inputs);

  explicit SimulatedDevice(Plant plant = nullptr, void* context = nullptr)
      : plant_(plant), context_(context) {}

  int numInputs() const override { return NIn; }
  int numOutputs() const override { return NOut; }
  bool read(double* inputs) override {
    // A DAQ that stopped answering (stallAfter): no fresh frame, the caller keeps the last one.
    if (stallAfter_ >= 0 && frames_ >= stallAfter_) return false;
    ++frames_;
    if (plant_) plant_(context_, outputs_, inputs_);
    for (int i = 0; i < NIn; ++i) inputs[i] = inputs_[i];
    return true;
  }
  bool write(const double* outputs) override {
    for (int i = 0; i < NOut; ++i) outputs_[i] = outputs[i];
    safe_ = false;
    return true;
  }
  void safeState() override {
    for (int i = 0; i < NOut; ++i) outputs_[i] = safeValue_[i];
    safe_ = true;
  }
  // Test hooks: set an input directly, the safe values, and what was last written. The safe
  // values default to 0 (for the rig's MPYE valves, 0 V vents the muscle: A to R fully open).
  void setInput(int i, double v) { inputs_[i] = v; }
  void setSafeValue(int i, double v) { safeValue_[i] = v; }
  double output(int i) const { return outputs_[i]; }
  bool inSafeState() const { return safe_; }
  // Fault injection: read() delivers `frames` fresh frames, then none (-1: always fresh).
  void stallAfter(long frames) { stallAfter_ = frames; }

 private:
  Plant plant_;
  void* context_;
  double inputs_[kIn] = {};
  double outputs_[kOut] = {};
  double safeValue_[kOut] = {};
  bool safe_ = false;
  long frames_ = 0, stallAfter_ = -1;
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_DEVICE_H_
