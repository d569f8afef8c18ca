// Running a compiled model: parameters, initial values, IDA, output rows.
#pragma once

#include <array>
#include <csignal>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/sim/ida_solver.h"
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

struct SimulationOptions {
  // Unset values come from annotation(experiment(...)), then built-in defaults.
  std::optional<double> start, stop, interval, rtol, atol;
  // --set NAME=VALUE parameter overrides.
  std::vector<std::pair<std::string, double>> overrides;
  // Output columns; empty means every variable of the model.
  std::vector<std::string> vars;
  // Which unknowns IDA's local error test covers (--error-test): "states" (the algebraic
  // values of each output row are then solved from the interpolated states), "all", or ""
  // for the default: states for index-1 models, all for index-reduced ones (whose algebraic
  // unknowns include the dummy derivatives and the constrained coordinates).
  std::string errorTest;
  // Initialisation: "start" (start values and initial equations) or "steady" (der(x) = 0).
  std::string init = "start";
  // Vector arithmetic inside IDA (--vector-kernels): "pneumo" (optimised kernels, the same
  // results bit for bit) or "sundials" (the library's serial vector operations).
  std::string vectorKernels = "pneumo";
  // The first step after a sample's restart (--restart): "learned" from the first step after
  // the previous sample (IdaSolver::RestartStep::Learned), or "ida" (IDA's own estimate).
  std::string restartStep = "learned";
  // --solver: "ida" (the default) or a fixed-step scheme of the generated runtime (sdirk2,
  // sdirk3, bdf2, euler) with the step --step (default: the output interval, at most 1 ms).
  std::string solver = "ida";
  std::optional<double> step;
  // Set asynchronously (e.g. by a signal handler) to the signal number to stop the run;
  // checked before every output step and in every residual evaluation.
  const volatile std::sig_atomic_t* interrupt = nullptr;
  // The residual, Jacobian and root functions compiled to native code (simulate --compile).
  NativeFunctions native;
};

// The run was stopped through SimulationOptions::interrupt; the rows up to time() were written.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(double time, int signal);
  double time() const { return time_; }
  int signal() const { return signal_; }

 private:
  double time_;
  int signal_;
};

// Receives the result as it is computed.
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void header(const std::vector<std::string>& names) = 0;
  virtual void row(double time, const std::vector<double>& values) = 0;
};

struct SimulationResult {
  IdaStats stats;
  long timeEvents = 0, stateEvents = 0;
  // Events after the start after which IDA was restarted (the others changed nothing the
  // integration reads).
  long restarts = 0;
  // Fixed-step solvers: steps whose Newton iterations did not converge (the step stands).
  long unconvergedSteps = 0;
  // Set when the model called terminate(): the message, and the time.
  std::optional<std::string> terminated;
  double start = 0.0, stop = 0.0, interval = 0.0, rtol = 0.0, atol = 0.0;
  long rows = 0;
  double simulateMs = 0.0;
  // Of simulateMs, the time the sink took for the rows (formatting and writing the CSV text).
  double writeMs = 0.0;
  // Newton iterations and homotopy steps of the initialisation, and the states it held at
  // their start values for want of fixed = true or an initial equation.
  int initIterations = 0, initHomotopySteps = 0;
  std::vector<std::string> initDefaultedStates;
  // Redundant initial equations the initialisation dropped because they held (warnings).
  std::vector<lang::Note> initWarnings;
  // Failed assertions of level AssertionLevel.warning, each once (the first failure).
  std::vector<lang::Note> warnings;
};

// The parameter-bank values after overrides (throws lang::ModelError for a bad override).
std::vector<double> parameterValues(const structure::CompiledModel& model,
                                    const std::vector<std::pair<std::string, double>>& overrides);

// The compiled model as the implicit DAE IDA integrates.
class CompiledDae : public DaeSystem {
 public:
  CompiledDae(const structure::CompiledModel& model, std::vector<double> parameters);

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
  // The discrete state read by every tape: parameters, top-level inputs and discrete variables.
  // Changed only through setParameters and setParameter, which give the bank a new version, so
  // the hot tapes compare their parameter-only inputs only after a change.
  void setParameters(std::vector<double> values);
  void setParameter(std::size_t slot, double value);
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
  const std::vector<double>& parameters() const { return parameters_; }
  // The version of the parameter bank (a new number after every change; never 0).
  std::uint64_t parameterVersion() const { return parameterVersion_; }

 private:
  double evalParameterExpr(sym::Ex e) const;
  // The tape input banks (structure::Bank order) at y, y' with the current discrete state.
  using Banks = std::array<const double*, structure::kNumBanks>;
  Banks banksAt(const double* y, const double* yp) const {
    return {scalars_, y, yp, parameters_.data(), pre_.data(), relations_.data(), samples_.data()};
  }

  const structure::CompiledModel& model_;
  std::vector<double> parameters_;
  std::uint64_t parameterVersion_;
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
  // The variables whose pre() the simulation's tapes read, and their values' tape.
  std::vector<std::uint32_t> preRead_;
  sym::Tape preTape_;
  sym::TapeCache preCache_;
  std::vector<double> preValues_;
  const volatile std::sig_atomic_t* interrupt_ = nullptr;
  NativeFunctions native_;
};

// Simulate and stream rows to sink. Throws lang::ModelError for bad options
// and SolverError (with the time reached) when integration fails.
SimulationResult simulate(const structure::CompiledModel& model, const SimulationOptions& options,
                          RowSink& sink);

}  // namespace pneumo::sim
