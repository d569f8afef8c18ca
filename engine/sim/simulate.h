// Running a compiled model: the options of a run, its result, and simulate(), which streams the
// output rows to a RowSink. The compiled model is only read: runs of one model may go at once.
#pragma once

#include <array>
#include <csignal>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/sim/dae_run.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/parameters.h"
#include "engine/structure/compiled_model.h"
#include "runtime/fixed_step.h"

namespace pneumo::sim {

// Initialisation: start values and initial equations (Start), or der(x) = 0 (Steady).
enum class InitMode { Start, Steady };

// Vector arithmetic inside IDA: pneumo's kernels or SUNDIALS' serial ones.
enum class VectorKernels { Pneumo, Sundials };

struct SimulationOptions {
  // Unset values come from annotation(experiment(...)), then built-in defaults.
  std::optional<double> start, stop, interval, rtol, atol;
  // Rows at these times (increasing; the first is the start, the last the stop) instead of
  // every interval; IDA only (pneumo fit writes a row at every measured sample).
  std::vector<double> outputTimes;
  // --set NAME=VALUE parameter overrides.
  std::vector<std::pair<std::string, double>> overrides;
  // Output columns; empty means every variable of the model.
  std::vector<std::string> vars;
  // Which unknowns IDA's local error test covers (--error-test): ErrorTest::States (the
  // algebraic values of each output row are then solved from the interpolated states),
  // ErrorTest::All, or unset for the default: the states, and in index-reduced models also
  // the dummy states and dummy derivatives (CompiledModel::indexReductionMotion: the
  // constrained coordinates).
  std::optional<ErrorTest> errorTest;
  // Initialisation (--init): start values and initial equations, or a steady state.
  InitMode init = InitMode::Start;
  // Vector arithmetic inside IDA (--vector-kernels): pneumo's optimised kernels (the same
  // results bit for bit) or the library's serial vector operations.
  VectorKernels vectorKernels = VectorKernels::Pneumo;
  // The first step after a sample's restart (--restart): learned from the first step after
  // the previous sample, or IDA's own estimate.
  IdaSolver::RestartStep restartStep = IdaSolver::RestartStep::Learned;
  // --solver: unset for IDA (the default), or a fixed-step scheme of the generated runtime
  // (sdirk2, sdirk3, bdf2, euler) with the step --step (default: the output interval, at
  // most 1 ms).
  std::optional<rt::Scheme> fixedStep;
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
  // Jumps of the algebraic unknowns after IDA's step size collapsed (Run::jumpAlgebraic).
  long algebraicJumps = 0;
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

// Simulate and stream rows to sink. Throws lang::ModelError for bad options
// and SolverError (with the time reached) when integration fails.
SimulationResult simulate(const structure::CompiledModel& model, const SimulationOptions& options,
                          RowSink& sink);

}  // namespace pneumo::sim
