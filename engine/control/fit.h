// Least-squares estimation of model parameters from measured trajectories, by collocation
// (fit_collocation.h, the default) or by single shooting (here): Levenberg-Marquardt on the
// weighted residuals y_model(t_i) - y_measured(t_i) of every experiment, with the residual Jacobian
// from the sensitivity equations ds/dt = A(t) s + B(t), dy/dp = C(t) s + D(t) along the simulated
// trajectory (A, B, C, D the exact linearisation with respect to the states and the parameters at
// every output row, integrated by the trapezoidal rule). Standard errors and correlations come from
// that Jacobian at the optimum.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/control/measurement.h"
#include "engine/flatten/flat_model.h"

namespace pneumo::control {

struct FitOptions {
  // The parameters to estimate (dotted names), starting at their values in the model or --set.
  std::vector<std::string> params;
  // Weight of each measured variable's squared residuals (default 1).
  std::map<std::string, double> weights;
  std::vector<std::pair<std::string, double>> overrides;
  double rtol = 1e-8;
  // Levenberg-Marquardt iterations at most (0: the residuals and their Jacobian at the start).
  int maxIterations = 100;
  // Simulation rows per interval between two samples (the sensitivities' trapezoidal steps);
  // the samples may be unevenly spaced, each one a row.
  int substeps = 4;
  // "collocation" (Ipopt on the collocation transcription, fit_collocation.h) or "shooting".
  std::string method = "collocation";
  // Collocation: Radau points per mesh interval, mesh intervals per sampling interval, the
  // Hessian ("gauss-newton": J^T W J of the residuals plus the constraints' exact second
  // derivatives; "exact": the residuals' second derivatives too; "gauss-newton-only": J^T W J
  // alone), Ipopt's options (name, value) and print level.
  int order = 3;
  int meshPerSample = 1;
  std::string hessian = "gauss-newton";
  std::vector<std::pair<std::string, std::string>> ipopt;
  int printLevel = 0;
};

// One experiment: its measurement (columns naming top-level inputs are replayed as inputs,
// linearly interpolated; the others are measured outputs) and, optionally, a second file of
// inputs for it.
struct Experiment {
  Measurement data;
  std::vector<Measurement> inputs;
};

struct FitSeries {
  std::string experiment, variable;
  std::vector<double> time, measured, fitted;
  double rms = 0.0;
};

struct FitResult {
  std::vector<std::string> names;
  Eigen::VectorXd initial, value, stderrs;
  std::vector<std::pair<double, double>> bounds;  // min, max (+-inf when not declared)
  Eigen::MatrixXd correlation;
  double cost = 0.0;  // sum of the weighted squared residuals
  int points = 0, iterations = 0;
  bool converged = false;
  std::vector<FitSeries> series;
  // The weighted residuals at the estimates, all experiments stacked (each experiment's
  // variables in turn, every sample), and their Jacobian with respect to the parameters.
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
  // Root mean square residual per measured variable over all experiments.
  std::vector<std::pair<std::string, double>> rms;
  // "collocation" or "shooting"; wall time of the estimation (statistics included), in seconds.
  std::string method;
  double seconds = 0.0;
  // Collocation: Ipopt's outcome, the NLP's size, what the user should know (the start).
  std::string status;
  int nlpVariables = 0, nlpConstraints = 0;
  // Collocation: the standard errors from the collocation's own reduced Jacobian (empty when
  // it cannot be formed), a cross-check of stderrs.
  Eigen::VectorXd collocationStderrs;
  std::vector<std::string> notes;
};

// By options.method. Throws lang::ModelError for a column naming no variable, a parameter that
// is structural or not free, sample times not increasing, an unidentifiable parameter
// combination (naming it), or (shooting) a simulation that fails at the starting values.
FitResult fitParameters(const flat::Model& model, const std::vector<Experiment>& experiments,
                        const FitOptions& options);
// Single shooting, whatever options.method says.
FitResult fitByShooting(const flat::Model& model, const std::vector<Experiment>& experiments,
                        const FitOptions& options);

}  // namespace pneumo::control
