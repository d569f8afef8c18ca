// Private to engine/sim: one simulation run of a compiled model, its solver, discrete state and
// event handling (the loop and rows in run.cpp, the events and samples in run_events.cpp).
#pragma once

#include <chrono>
#include <csignal>
#include <deque>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/sim/state_selection.h"

namespace pneumo::sim {

// One simulation run and all its data: the DaeRun (the tape banks it changes, the tapes' caches,
// the work array), the solver's memory (IDA and KLU, or the fixed-step scheme), the event and
// sample state and the row buffers. The compiled model is only read: several runs of one model
// (threads, sweeps) each have their own Run over one CompiledModel, which must outlive them.
class Run {
 public:
  // parameters: the discrete state at the start (parameterValues).
  Run(const structure::CompiledModel& model, std::vector<double> parameters,
      SimulationResult& result, RowSink& sink, std::vector<int> columns);

  // The run's DAE and banks (for the settings simulate() makes before execute()).
  DaeRun& dae() { return dae_; }

  // Initialises at the start time, then integrates to the stop time: output rows, time and
  // state events (run_events.cpp), the solver restarted after an event that needs it.
  void execute(const IdaOptions& ida, InitOptions init,
               const volatile std::sig_atomic_t* interrupt);

  // simulate --solver SCHEME --step DT instead of IDA.
  void useFixedStep(const rt::StepOptions& options, double step);

  // SimulationOptions::restartStep.
  void learnRestartStep(bool learn) { learnRestartStep_ = learn; }

  // SimulationOptions::outputTimes: rows at these times instead of every interval.
  void useOutputTimes(std::vector<double> times) { outputTimes_ = std::move(times); }

  // Milliseconds since the solver was ready (SimulationResult::simulateMs).
  double elapsedMs() const;

 private:
  const double* y() const { return solver_ ? solver_->y().data() : fixed_ ? fixed_->y() : nullptr; }
  const double* yp() const;

  // simulate --solver SCHEME --step DT: the generated code's loop (codegen's Model::substep, no
  // substeps and no mode redos): a step, then at its end the samples due and the relations that
  // changed are one event; a row every whole number of steps per output interval.
  void integrateFixedStep(const std::vector<double>& y0, const std::vector<double>& yp0);

  // True when a relation's literal value at t differs from its held value.
  bool relationsMoved(double t);
  // y' for a tape that reads it; none otherwise (the solver interpolates y' only on demand).
  const double* ypFor(const sym::Tape& tape) const {
    return tape.readsBank(structure::kBankYp) ? yp() : nullptr;
  }
  double firstTarget() const {
    return outputTimes_.empty() ? std::min(result_.stop, result_.start + result_.interval)
                                : outputTimes_[1];
  }

  // A root of a crossing relation at tr: left-limit row, event, right-limit row.
  void stateEvent(double tr);

  // +1 when relation rel is true just after a crossing in direction dir, else -1.
  int afterCrossing(int rel, int dir) const;

  // Throws SolverError when state events come too close together (chattering).
  void detectChattering(double t, const std::string& crossed);

  // After an event at t: a crossing relation whose function a - b is zero, or already past the
  // side its held value stands for, and moves (along the right limit) to the other side flips
  // now, in the event iteration: IDA sees no root that starts at zero. A relation that would
  // flip back at the same instant is a sliding mode (both sides drive a - b to zero): reported
  // where it starts.
  void settleAtSurfaces(double t);

  // Throws SolverError for a relation that flips back at once (a sliding mode).
  [[noreturn]] void slidingMode(double t, int rel, double g, double rate) const;

  // Sample instants: next index per sample, and which are due at t.
  void evalSamples();
  double sampleInstant(std::size_t k) const {
    return sampleStart_[k] + static_cast<double>(sampleNext_[k]) * sampleInterval_[k];
  }
  // The time resolution of events near t: 1e-12 relative to t, and to the run's time scale
  // (its span, at most 1 s) near zero, so a run of nanoseconds separates picosecond events.
  double timeTolerance(double t) const { return 1e-12 * std::max(timeScale_, std::abs(t)); }
  bool sameTime(double a, double b) const { return std::abs(a - b) <= timeTolerance(b); }
  std::vector<bool> samplesDueAt(double t) const;
  void advanceSamples(double t);

  // Roots of the relations that are linear in time, strictly after t.
  void timeRelationRoots(double t);
  std::vector<int> timeRelationsDueAt(double t);
  double nextTimeEvent(double t);

  // True when a crossing relation's literal value differs from its held value; the
  // literal values are then left in literalOverrides_.
  bool missedCrossing(double t);

  // Relations take their literal values, except those that just crossed: they take their
  // post-crossing value as long as their operands have not moved since the event began
  // (at the root the literal value may still read the old side); true if any changed.
  bool evaluateRelations(double t, const double* yv, const double* ypv,
                         const std::vector<int>& overrides, bool firstIteration = true);

  // With pre() fixed, relations whose operands depend on the mode they select, settled against
  // y and y' made consistent with them (run_mixed_relations.cpp); yv and ypv take those
  // consistent values when a relation moved. True if any relation changed.
  bool settleMixedRelations(double t, std::vector<double>& yv, std::vector<double>& ypv,
                            const std::vector<int>& overrides);
  // y and y' consistent at t with the discrete state as it stands, from the states of yv
  // (IDACalcIC), into yProbe_ and ypProbe_; false if there are none.
  bool consistentAt(double t, const std::vector<double>& yv, const std::vector<double>& ypv);

  // Event iteration at t until pre() values settle; then restart IDA if anything changed.
  void handleEvent(double t, const std::vector<int>& overrides, const std::vector<bool>& samplesDue,
                   bool initial);

  // Condition memory at initialisation: the conditions with initial() and samples false.
  void initialMemory(double t, const std::vector<double>& yv, const std::vector<double>& ypv);

  // The variables an event iteration that does not settle keeps changing, for its message.
  std::string unsettled() const;

  // One output row, after checking the model's assertions.
  void emit(double t);

  // After IDA failed with a collapsed step (failure.stalledUnknowns() not empty) on its way to
  // target: holds the states and looks for a solution of the algebraic equations a moment
  // later, from the values as they stand and then from each stalled algebraic unknown moved by
  // 1, 10 and 100 times its scale either way; restarts IDA there (rows before and after) and
  // returns true, or returns false with the solver as it failed (run_jumps.cpp).
  bool jumpAlgebraic(const SolverError& failure, double target);

  const structure::CompiledModel& model_;
  const structure::CompiledModel::Events& ev_;
  DaeRun dae_;
  SimulationResult& result_;
  // Warning-level assertions already reported (each once).
  std::set<std::size_t> warnedAssertions_;
  RowSink& sink_;
  std::vector<int> columns_;
  std::vector<double> outputTimes_;
  std::unique_ptr<IdaSolver> solver_;
  // The fixed-step integration (--solver other than ida): its options and step, and solver.
  std::optional<std::pair<rt::StepOptions, double>> fixedStep_;
  std::unique_ptr<FixedStepSolver> fixed_;
  // Dynamic state selection of index-reduced models; passes straight through otherwise.
  StateSelector selector_;
  std::chrono::steady_clock::time_point begin_;
  std::vector<double> sampleStart_, sampleInterval_, timeRoots_;
  std::vector<long> sampleNext_;
  std::vector<double> literal_, literalAtStart_, when_, memory_, out_, row_;
  std::vector<int> literalOverrides_;
  std::vector<double> yEvent_, ypEvent_, yProbe_, ypProbe_;
  std::vector<std::pair<int, double>> reinits_;
  std::vector<int> changedVars_;
  std::vector<char> readByIntegration_;
  bool learnRestartStep_ = true;
  // min(1, max(|start|, |stop|)) (1 when both are zero): see timeTolerance.
  double timeScale_ = 1.0;
  std::deque<double> recentStateEvents_;
  std::deque<double> recentJumps_;
  const volatile std::sig_atomic_t* interrupt_ = nullptr;
};

}  // namespace pneumo::sim
