// One experiment of a fit prepared for either method: the model compiled with the experiment's
// inputs replayed from its data (linearly interpolated columns), the estimated parameters and
// the measured variables resolved, the data checked; and the parameters' starting values,
// scales and bounds (the model's min/max).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <utility>
#include <vector>

#include "engine/control/fit.h"
#include "engine/control/linearize.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::control {

// One experiment, compiled with its inputs replayed from the data.
struct FitRun {
  const Measurement* data = nullptr;
  std::unique_ptr<structure::CompiledModel> model;
  std::vector<int> params;    // flat variables, in FitOptions::params order
  std::vector<int> measured;  // flat variables of the measured columns
  std::vector<int> column;    // their columns in data
  std::vector<double> weight;
  std::unique_ptr<Linearizer> linearizer;
  double start = 0.0, stop = 0.0;
  // The simulation's rows: the samples and the substeps between them.
  std::vector<double> outputTimes;
};

// Throws lang::ModelError for a column naming no variable, a parameter that is an input or not
// a parameter, a measured column naming a parameter, data with input columns only, time not
// increasing, fewer than two rows.
FitRun prepareExperiment(const flat::Model& base, const Experiment& e, const FitOptions& options);
// Every experiment, and the weights checked against their columns.
std::vector<FitRun> prepareExperiments(const flat::Model& base,
                                       const std::vector<Experiment>& experiments,
                                       const FitOptions& options);

struct FitStart {
  Eigen::VectorXd value, scale, lower, upper;
  std::vector<std::pair<double, double>> bounds;
};
// The parameters' values in the model (or options.overrides), their scale (|value|, or 1 at
// zero) and bounds (+-inf where the model declares none).
FitStart startingValues(const FitRun& run, const FitOptions& options);

}  // namespace pneumo::control
