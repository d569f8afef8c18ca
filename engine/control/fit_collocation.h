// Least-squares estimation by direct collocation (pneumo fit --method collocation): one
// collocation transcription of the DAE per experiment (as pneumo optimize's, Radau IIA on a
// mesh with a point at every sample time), the estimated parameters as decision variables
// constant in time and shared by the experiments, bounded by the model's min/max, the states
// and algebraics at every collocation point as decision variables, and the weighted sum of
// squared residuals at the sample times as the objective; solved by Ipopt with the
// Gauss-Newton Hessian of the residuals plus the constraints' exact second derivatives. The
// start: a simulation at the starting values, or, where that fails, the data for the measured
// states and the start values for the rest.
//
// Standard errors, correlations, fitted series and residual RMS come from a shooting pass at
// the estimates (fitByShooting with no iteration): the sensitivities of the simulated model,
// not of its discretisation, so that both methods report the same statistics for the same
// estimates.
#pragma once

#include "engine/control/fit.h"

namespace pneumo::control {

// Throws lang::ModelError as fitByShooting does (bad data, columns, parameters, an
// unidentifiable combination), for a model the collocation cannot take (when-clauses,
// dynamic state selection), and when Ipopt fails (not at the iteration limit: that is a
// result with converged = false).
FitResult fitByCollocation(const flat::Model& model, const std::vector<Experiment>& experiments,
                           const FitOptions& options);

}  // namespace pneumo::control
