// Dynamic state selection while simulating. The constraint blocks of index
// reduction whose choice of states depends on the solution
// (structure/state_sets.h) are checked after every IDA step: a dynamic block
// whose states have become poorly conditioned switches to the best choice at
// that point (its selection coefficients in the parameter bank change and IDA
// restarts from the current, consistent values), and a block with a static
// choice that has become singular stops the run with a message naming the
// states chosen and the candidates.
#pragma once

#include <string>
#include <vector>

#include "engine/sim/ida_solver.h"
#include "engine/sim/simulate.h"

namespace pneumo::sim {

class StateSelector {
 public:
  StateSelector(const structure::CompiledModel& model, DaeRun& dae);

  // True when the model has a block to watch.
  bool active() const { return !current_.empty(); }

  // solver.advanceTo(tout, stop) in pieces of about IDA's step size, checking the states
  // after each piece. Returns true at a root of the model's root functions, as
  // IdaSolver::advanceTo does. A solver failure near a singular choice says so.
  bool advanceTo(IdaSolver& solver, double tout, double stop);

  // Checks every block at the solver's current point; switches the states of dynamic blocks
  // that need it (IDA restarts, with consistent values towards nextTime). Throws
  // SolverError when a static choice has become singular.
  void check(IdaSolver& solver, double nextTime);

  // Number of switches so far, and the current states (flat variables) of every block.
  int switches() const { return switches_; }
  std::vector<int> currentStates() const;

 private:
  void evaluate(double t, const double* y, const double* yp);
  void apply(std::size_t set, const std::vector<int>& trueDerivatives, std::vector<double>& y,
             std::vector<double>& yp);
  std::string names(const std::vector<int>& vars) const;
  std::string blockText(std::size_t set) const;
  std::string diagnosis(IdaSolver& solver);

  const structure::CompiledModel& model_;
  DaeRun& dae_;
  // True derivatives per column of each watched block, as IDA integrates now.
  std::vector<std::vector<int>> current_;
  std::vector<double> values_, work_;
  int switches_ = 0;
};

}  // namespace pneumo::sim
