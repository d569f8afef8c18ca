// The control-design calls of the public API (include/pneumo/control.h): Model::linearize,
// the linear model's files and frequency response, and fitParameters, on engine/control.
#include "pneumo/control.h"

#include <Eigen/Dense>

#include "engine/api/model_impl.h"
#include "engine/control/fit.h"
#include "engine/control/frequency_response.h"
#include "engine/control/linear_model_io.h"
#include "engine/control/linearize.h"
#include "engine/control/measurement.h"
#include "engine/control/operating_point.h"

namespace pneumo {

namespace {

Matrix matrixOf(const Eigen::MatrixXd& m) {
  Matrix out;
  out.rows = static_cast<int>(m.rows());
  out.cols = static_cast<int>(m.cols());
  out.values.reserve(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out.values.push_back(m(r, c));
  }
  return out;
}

Eigen::MatrixXd eigenOf(const Matrix& m) {
  Eigen::MatrixXd out(m.rows, m.cols);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) out(r, c) = m(r, c);
  }
  return out;
}

std::vector<double> vectorOf(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// The names and the operating point, alike in the public and the engine's linear model.
template <class From, class To>
void copyNamesAndPoint(const From& from, To& to) {
  to.model = from.model;
  to.time = from.time;
  to.states = from.states;
  to.inputs = from.inputs;
  to.outputs = from.outputs;
  to.stateValues = from.stateValues;
  to.stateDerivatives = from.stateDerivatives;
  to.inputValues = from.inputValues;
  to.outputValues = from.outputValues;
}

LinearModel publicOf(const control::LinearModel& lin) {
  LinearModel out;
  copyNamesAndPoint(lin, out);
  out.A = matrixOf(lin.A);
  out.B = matrixOf(lin.B);
  out.C = matrixOf(lin.C);
  out.D = matrixOf(lin.D);
  return out;
}

control::LinearModel engineOf(const LinearModel& lin) {
  control::LinearModel out;
  copyNamesAndPoint(lin, out);
  out.A = eigenOf(lin.A);
  out.B = eigenOf(lin.B);
  out.C = eigenOf(lin.C);
  out.D = eigenOf(lin.D);
  return out;
}

}  // namespace

LinearModel Model::linearize(const LinearizeOptions& options) {
  structure::CompiledModel& model = impl_->compiled;
  try {
    const std::vector<int> inputs = options.inputs ? control::resolveInputs(model, *options.inputs)
                                                   : control::topLevelInputs(model);
    const std::vector<int> outputs = options.outputs
                                         ? control::resolveOutputs(model, *options.outputs)
                                         : control::topLevelOutputs(model);
    control::OperatingPointOptions at;
    at.at = options.at;
    at.start = options.start;
    at.init = options.init == InitMode::Steady ? sim::InitMode::Steady : sim::InitMode::Start;
    at.overrides = impl_->overrides;
    at.overrides.insert(at.overrides.end(), options.parameters.begin(), options.parameters.end());
    at.rtol = options.rtol;
    at.interval = options.interval;
    control::OperatingPoint point = control::simulateToOperatingPoint(model, at);
    control::completeOperatingPoint(model, point);
    return publicOf(control::linearize(model, point, inputs, outputs));
  } catch (...) {
    api::rethrowAsError(api::Stage::Run, model);
  }
}

std::string linearModelJson(const LinearModel& lin) {
  return control::linearModelJson(engineOf(lin));
}

std::string linearModelModelica(const LinearModel& lin, const std::string& className) {
  return control::linearModelModelica(engineOf(lin), className);
}

LinearModel readLinearModel(const std::string& path) {
  try {
    return publicOf(control::readLinearModel(path));
  } catch (...) {
    api::rethrowAsError(api::Stage::Load);
  }
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  try {
    control::writeFileAtomically(path, text);
  } catch (...) {
    api::rethrowAsError(api::Stage::Run);
  }
}

std::vector<std::string> describeEigenvalues(const LinearModel& lin) {
  return control::describeEigenvalues(eigenOf(lin.A));
}

std::pair<double, double> defaultFrequencyRange(const LinearModel& lin) {
  return control::defaultFrequencyRange(engineOf(lin));
}

std::vector<BodePoint> frequencyResponse(const LinearModel& lin, int input, int output,
                                         double fromHz, double toHz, int points) {
  std::vector<BodePoint> out;
  try {
    for (const control::BodePoint& p :
         control::frequencyResponse(engineOf(lin), input, output, fromHz, toHz, points)) {
      out.push_back({p.hz, p.magnitudeDb, p.phaseDeg});
    }
  } catch (...) {
    api::rethrowAsError(api::Stage::Run);
  }
  return out;
}

FitResult fitParameters(FlatModel& model, const std::vector<FitExperiment>& experiments,
                        const FitOptions& options) {
  FlatModel::Impl& impl = *model.impl_;
  const api::Places places = api::placesOf(impl.flat);
  FitResult out;
  try {
    std::vector<control::Experiment> engineExperiments;
    for (const FitExperiment& e : experiments) {
      control::Experiment x;
      x.data = control::readMeasurement(*impl.sources, e.data);
      for (const std::string& file : e.inputs)
        x.inputs.push_back(control::readMeasurement(*impl.sources, file));
      engineExperiments.push_back(std::move(x));
    }
    control::FitOptions fit;
    fit.params = options.estimate;
    fit.weights = options.weights;
    fit.overrides = options.parameters;
    fit.rtol = options.rtol;
    fit.maxIterations = options.maxIterations;
    fit.substeps = options.substeps;
    fit.method = options.method;
    fit.order = options.order;
    fit.meshPerSample = options.meshPerSample;
    fit.hessian = options.hessian;
    fit.ipopt = options.ipopt;
    fit.printLevel = options.printLevel;
    control::FitResult r = control::fitParameters(impl.flat, engineExperiments, fit);
    out.names = r.names;
    out.initial = vectorOf(r.initial);
    out.value = vectorOf(r.value);
    out.stderrs = vectorOf(r.stderrs);
    out.bounds = r.bounds;
    out.correlation = matrixOf(r.correlation);
    out.cost = r.cost;
    out.points = r.points;
    out.iterations = r.iterations;
    out.converged = r.converged;
    for (const control::FitSeries& s : r.series)
      out.series.push_back({s.experiment, s.variable, s.time, s.measured, s.fitted, s.rms});
    out.rms = r.rms;
    out.method = r.method;
    out.seconds = r.seconds;
    out.status = r.status;
    out.nlpVariables = r.nlpVariables;
    out.nlpConstraints = r.nlpConstraints;
    out.notes = r.notes;
    out.collocationStderrs = vectorOf(r.collocationStderrs);
  } catch (...) {
    api::rethrowAsError(api::Stage::Run, &places);
  }
  return out;
}

}  // namespace pneumo
