// One run's data of a compiled model (banks, caches, work arrays) as the DAE IDA integrates.
#pragma once

#include <array>
#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/sim/dae_system.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::sim {

// Native code for the hot tapes (codegen/native_tapes.h), called with the tape banks in
// structure::Bank order; a null member leaves that tape to the interpreter. out = the tape's
// outputs; kept holds its values on parameters alone between calls (the tape's workSize()
// doubles), computed again when recompute is nonzero (the first call, and whenever an input
// they read has changed: Tape::refreshInvariants).
using NativeFn = void (*)(const double* const* banks, double* out, double* kept, int recompute);
struct NativeFunctions {
  NativeFn residual = nullptr, jacobian = nullptr, roots = nullptr;
};

// The data of one run of a compiled model, and that run as the implicit DAE the solvers
// integrate: the tape banks a run changes (the discrete state, pre() values, relations,
// samples), the tapes' caches and the work array, all sized when it is made. The compiled model
// is only read (several runs of one model, on several threads, each have their own DaeRun); it
// must outlive the run.
class DaeRun : public DaeSystem {
 public:
  DaeRun(const structure::CompiledModel& model, std::vector<double> parameters);

  int size() const override { return model_.pattern.n; }
  const SparsePattern& jacobianPattern() const override { return model_.pattern; }
  void residual(double t, const double* y, const double* yp, double* r) override;
  void jacobian(double t, const double* y, const double* yp, double cj, double* values) override;
  bool isDifferential(int i) const override { return differential_[i]; }
  std::string variableName(int i) const override;
  std::string equationDescription(int i) const override;
  double nominal(int i) const override;
  int numRoots() const override { return static_cast<int>(model_.events.crossingRelations.size()); }
  void roots(double t, const double* y, const double* yp, double* g) override;

  // Evaluate any of the model's tapes at (t, y, y') with the current discrete state.
  void eval(const sym::Tape& tape, double t, const double* y, const double* yp, double* out);
  // The discrete state read by every tape (the bank structure::kBankDiscreteState): parameters,
  // top-level inputs and discrete variables. Changed only through setDiscreteState and
  // setDiscreteValue, which give the bank a new version, so the hot tapes compare their
  // invariant inputs only after a change.
  void setDiscreteState(std::vector<double> values);
  void setDiscreteValue(std::size_t slot, double value);
  std::vector<double>& preBank() { return pre_; }
  std::vector<double>& relationBank() { return relations_; }
  std::vector<double>& sampleBank() { return samples_; }
  // Which unknowns are states now (dynamic state selection changes them; state_selection.h).
  std::vector<bool>& differentialFlags() { return differential_; }
  void setInitial(bool initial) { scalars_[2] = initial ? 1.0 : 0.0; }
  // Native code for the residual, Jacobian and root functions (the same values as their tapes).
  void useNative(const NativeFunctions& native) { native_ = native; }
  // Residual evaluations throw Interrupted once *flag is set.
  void setInterrupt(const volatile std::sig_atomic_t* flag) { interrupt_ = flag; }

  // Start values of y (from start attributes) and zero y'.
  std::vector<double> initialY() const;
  // atol * nominal per unknown.
  std::vector<double> absoluteTolerances(double atol) const;
  // pre(v) = v at (t, y, y'): for every flat variable (all), or only for those whose pre() one
  // of the simulation's tapes reads (an event iteration).
  void refreshPre(double t, const double* y, const double* yp, bool all);
  // Restrict outputs() to these flat variables (then the assertion conditions).
  void selectOutputs(const std::vector<int>& vars);
  // Values of the selected flat variables (default: all) followed by the assertion conditions.
  void outputs(double t, const double* y, const double* yp, std::vector<double>& out);
  // The tape outputs() evaluates.
  const sym::Tape& outputTape() const { return *outputTape_; }
  const std::vector<double>& discreteState() const { return discreteState_; }
  // The version of the discrete state (a new number after every change; never 0).
  std::uint64_t discreteStateVersion() const { return discreteStateVersion_; }

 private:
  double evalParameterExpr(sym::Ex e) const;
  // The tape input banks (structure::Bank order) at y, y' with the current discrete state.
  using Banks = std::array<const double*, structure::kNumBanks>;
  Banks banksAt(const double* y, const double* yp) const {
    return {scalars_,       y, yp, discreteState_.data(), pre_.data(), relations_.data(),
            samples_.data()};
  }

  const structure::CompiledModel& model_;
  std::vector<double> discreteState_;
  std::uint64_t discreteStateVersion_;
  double scalars_[3] = {0.0, 0.0, 0.0};
  std::vector<double> pre_, relations_, samples_;
  std::vector<bool> differential_;
  sym::Tape selectedOutputs_;
  const sym::Tape* outputTape_ = nullptr;
  mutable std::vector<double> work_;
  // A hot tape's parameter-only values between calls, for the interpreter and for its native
  // function (each with the inputs they came from: a run may switch between the two).
  struct HotCaches {
    sym::TapeCache interpreted, native;
  };
  // out = tape at banks, by its native function when there is one.
  void evalHot(const sym::Tape& tape, NativeFn native, HotCaches& caches, const Banks& banks,
               double* out);
  HotCaches residualCache_, jacobianCache_, rootsCache_;
  sym::TapeCache outputsCache_;
  // The cache of the model's preTape and its values.
  sym::TapeCache preCache_;
  std::vector<double> preValues_;
  const volatile std::sig_atomic_t* interrupt_ = nullptr;
  NativeFunctions native_;
};

}  // namespace pneumo::sim
