// Consistent initial values: solves the initialisation problem of a compiled
// model (structure/initial_problem.h) by a damped Newton method on the
// sparse system (KLU), with homotopy continuation as the fallback.
#pragma once

#include <string>
#include <vector>

#include "engine/structure/compiled_model.h"

namespace pneumo::sim {

struct InitOptions {
  // der(x) = 0 for every state instead of the states' start values (--init steady).
  bool steady = false;
  // Continue from homotopy(actual, simplified)'s simplified model when Newton fails.
  bool homotopy = true;
  double time = 0.0;
  // Converged when every residual, divided by the largest scaled entry of its Jacobian row
  // (so measured in units of the unknowns' nominal values), is below this.
  double tolerance = 1e-10;
  int maxIterations = 50;
  // Banks from structure::kBankPre on (pre(), relations, samples), as the caller holds
  // them; banks left out read as zeros.
  std::vector<const double*> eventBanks;
};

struct InitResult {
  // Consistent y and y' at options.time (y' of algebraic unknowns is 0).
  std::vector<double> y, yp;
  // The parameter bank with the free parameters (and those computed from them) solved.
  std::vector<double> parameters;
  int newtonIterations = 0;
  // Continuation steps in lambda; 0 when Newton converged from the start values.
  int homotopySteps = 0;
  // Largest scaled residual at the solution.
  double residualNorm = 0.0;
  // States without fixed = true or an initial equation, held at their start values.
  std::vector<std::string> defaultedStates;
  // Redundant initial equations (or fixed start values) that held and were dropped, one note
  // each, to be shown as warnings.
  std::vector<lang::Note> warnings;
};

// Solves the initialisation at options.time starting from the start values,
// y' = 0 and the given parameter values. Throws lang::ModelError when the
// system is over- or under-determined (naming equations and variables) or
// when Newton and homotopy fail (naming the residuals that did not converge
// and the variables with the largest updates).
InitResult initialize(const structure::CompiledModel& model, std::vector<double> parameters,
                      const InitOptions& options);

}  // namespace pneumo::sim
