// pneumo's public C++ API: control design on a loaded model. The linear model at an operating
// point (Model::linearize), its frequency response, its files (LIN.json, a Modelica model),
// and least-squares estimation of parameters from measured trajectories (fitParameters).
//
//   pneumo::Model m = pneumo::Model::fromFile("models/KneeRig/KneeRigAt40.mo");
//   pneumo::LinearModel lin = m.linearize({});
//   std::vector<pneumo::BodePoint> bode = pneumo::frequencyResponse(lin, 0, 0, 0.1, 100, 200);
//
// Every call throws pneumo::Error (errors.h) on failure.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pneumo/flat_model.h"
#include "pneumo/model.h"
#include "pneumo/options.h"

namespace pneumo {

// A dense matrix, row by row.
struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> values;  // rows * cols, row-major
  double operator()(int r, int c) const { return values[static_cast<std::size_t>(r) * cols + c]; }
};

// dx = A x + B u, y = C x + D u in deviations from an operating point.
struct LinearModel {
  std::string model;
  // The operating point: time, the states and their derivatives there, inputs and outputs.
  double time = 0;
  std::vector<std::string> states, inputs, outputs;
  std::vector<double> stateValues, stateDerivatives, inputValues, outputValues;
  Matrix A, B, C, D;
};

// Where to linearise (`pneumo linearize`).
struct LinearizeOptions {
  // Simulate from the start to this time first (`--at`); unset: the initialisation's point.
  std::optional<double> at{};
  // The start time; unset: the model's experiment StartTime, else 0.
  std::optional<double> start{};
  // The initialisation (`--init`); Steady does not go with at.
  InitMode init = InitMode::Start;
  // Parameter values, after those of Model::setParameter (`--set`).
  std::vector<std::pair<std::string, double>> parameters{};
  // The run's tolerance and output interval (unset: the model's experiment annotation).
  std::optional<double> rtol{}, interval{};
  // Inputs (top-level inputs or free parameters) and outputs (any variable) by name; unset:
  // the top-level inputs and outputs (`--inputs`, `--outputs`).
  std::optional<std::vector<std::string>> inputs{}, outputs{};
};

// The linear model as LIN.json (numbers with 17 significant digits: they read back bit for
// bit), as readLinearModel reads it.
std::string linearModelJson(const LinearModel& lin);
// A Modelica model of the linear model named className (deviations dx, du, dy from the point).
std::string linearModelModelica(const LinearModel& lin, const std::string& className);
// Reads LIN.json; throws when it is unreadable, not JSON, or its matrices do not fit.
LinearModel readLinearModel(const std::string& path);
// Writes text to path through path.part, renamed when complete.
void writeFileAtomically(const std::string& path, const std::string& text);

// Lines describing the eigenvalues of A (time constants, natural frequencies, damping).
std::vector<std::string> describeEigenvalues(const LinearModel& lin);

// One frequency of a frequency response.
struct BodePoint {
  double hz = 0, magnitudeDb = 0;
  // Unwrapped: consecutive points differ by less than 180 degrees, the first in (-180, 180].
  double phaseDeg = 0;
};
// A decade below the slowest and above the fastest non-zero eigenvalue of A, in Hz.
std::pair<double, double> defaultFrequencyRange(const LinearModel& lin);
// G(j w) from inputs[input] to outputs[output] at points frequencies spaced logarithmically
// from fromHz to toHz.
std::vector<BodePoint> frequencyResponse(const LinearModel& lin, int input, int output,
                                         double fromHz, double toHz, int points);

// One experiment of a fit: a CSV file of measurements (time, then columns; columns naming
// top-level inputs are replayed as inputs), and optionally files of further inputs.
struct FitExperiment {
  std::string data;
  std::vector<std::string> inputs{};
};

// Least-squares estimation (`pneumo fit`).
struct FitOptions {
  // The parameters to estimate, starting at their values in the model or in parameters.
  std::vector<std::string> estimate{};
  // Weight of each measured variable's squared residuals (default 1).
  std::map<std::string, double> weights{};
  std::vector<std::pair<std::string, double>> parameters{};
  double rtol = 1e-8;
  // Levenberg-Marquardt or Ipopt iterations at most (shooting with 0: the residuals and their
  // Jacobian at the start).
  int maxIterations = 100;
  // Shooting: simulation rows per sampling interval of the data.
  int substeps = 4;
  // "collocation" (Ipopt on the collocation transcription of pneumo optimize, the default) or
  // "shooting" (Levenberg-Marquardt on simulations with sensitivities).
  std::string method = "collocation";
  // Collocation: Radau points per mesh interval (1..5), mesh intervals per sampling interval,
  // the Hessian ("gauss-newton": J^T W J of the residuals plus the constraints' exact second
  // derivatives; "exact"; "gauss-newton-only": J^T W J alone), Ipopt options (name, value) and
  // Ipopt's print level (0: silent).
  int order = 3;
  int meshPerSample = 1;
  std::string hessian = "gauss-newton";
  std::vector<std::pair<std::string, std::string>> ipopt{};
  int printLevel = 0;
};

// One measured series, with the fitted model's values at its times.
struct FitSeries {
  std::string experiment, variable;
  std::vector<double> time, measured, fitted;
  double rms = 0;
};

struct FitResult {
  std::vector<std::string> names;
  std::vector<double> initial, value, stderrs;
  std::vector<std::pair<double, double>> bounds;  // min, max (+-inf when not declared)
  Matrix correlation;
  double cost = 0;  // sum of the weighted squared residuals
  int points = 0, iterations = 0;
  bool converged = false;
  std::vector<FitSeries> series;
  // Root mean square residual per measured variable over all experiments.
  std::vector<std::pair<std::string, double>> rms;
  // "collocation" or "shooting"; wall time in seconds.
  std::string method;
  double seconds = 0;
  // Collocation: Ipopt's outcome, the NLP's size, notes (where the start came from).
  std::string status;
  int nlpVariables = 0, nlpConstraints = 0;
  std::vector<std::string> notes;
  // Collocation: the standard errors from the collocation's own reduced Jacobian (the
  // residuals' sensitivity through the collocation equations; empty when it cannot be formed),
  // a cross-check of stderrs, which come from a shooting pass at the estimates.
  std::vector<double> collocationStderrs;
};

// Fits options.estimate to the experiments by collocation with Ipopt or by single shooting and
// Levenberg-Marquardt (options.method), with standard errors and correlations (the
// measurement files are read in order).
FitResult fitParameters(FlatModel& model, const std::vector<FitExperiment>& experiments,
                        const FitOptions& options);

}  // namespace pneumo
