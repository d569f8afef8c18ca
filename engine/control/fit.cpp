#include "engine/control/fit.h"

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "engine/control/fit_collocation.h"
#include "engine/control/fit_experiment.h"
#include "engine/control/linearize.h"
#include "engine/control/operating_point.h"
#include "engine/lang/number_text.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::control {

namespace {

using structure::VarRole;

// Every row of a run; of rows at one time (an event's left and right limits) the last.
class AllRows : public sim::RowSink {
 public:
  void header(const std::vector<std::string>&) override {}
  void row(double time, const std::vector<double>& values) override {
    if (!times.empty() && times.back() == time) {
      rows.back() = values;
      return;
    }
    times.push_back(time);
    rows.push_back(values);
  }
  std::vector<double> times;
  std::vector<std::vector<double>> rows;
};

std::vector<std::pair<std::string, double>> withParameters(const FitOptions& options,
                                                           const std::vector<std::string>& names,
                                                           const Eigen::VectorXd& theta) {
  std::vector<std::pair<std::string, double>> overrides = options.overrides;
  for (std::size_t j = 0; j < names.size(); ++j)
    overrides.push_back({names[j], theta(static_cast<Eigen::Index>(j))});
  return overrides;
}

// The states of a run at its start for some parameter values.
Eigen::VectorXd initialStates(const FitRun& run, const std::vector<int>& stateUnknowns,
                              const std::vector<std::pair<std::string, double>>& overrides,
                              const FitOptions& options) {
  OperatingPointOptions o;
  o.start = run.start;
  o.overrides = overrides;
  o.rtol = options.rtol;
  OperatingPoint p = simulateToOperatingPoint(*run.model, o);
  Eigen::VectorXd x(static_cast<Eigen::Index>(stateUnknowns.size()));
  for (std::size_t k = 0; k < stateUnknowns.size(); ++k)
    x(static_cast<Eigen::Index>(k)) = p.y[stateUnknowns[k]];
  return x;
}

struct Evaluation {
  Eigen::VectorXd residual;                 // weighted
  Eigen::MatrixXd jacobian;                 // d residual / d theta
  std::vector<std::vector<double>> fitted;  // per measured variable, per sample
};

Evaluation evaluate(const FitRun& run, const std::vector<std::string>& names,
                    const Eigen::VectorXd& theta, const FitOptions& options, bool withJacobian) {
  const structure::CompiledModel& model = *run.model;
  const flat::Model& fm = model.flat;
  const std::vector<std::pair<std::string, double>> overrides =
      withParameters(options, names, theta);
  sim::SimulationOptions sim;
  sim.outputTimes = run.outputTimes;
  sim.rtol = options.rtol;
  sim.overrides = overrides;
  for (int var : model.unknownVar) sim.vars.push_back(fm.variables[var].name);
  for (int var : model.parameterVar) sim.vars.push_back(fm.variables[var].name);
  for (int var : run.measured) sim.vars.push_back(fm.variables[var].name);
  AllRows rows;
  sim::simulate(model, sim, rows);
  // The row of every sample (event times add rows between them).
  const std::size_t samples = run.data->time.size();
  std::vector<std::size_t> sampleRow;
  for (std::size_t r = 0; r < rows.times.size() && sampleRow.size() < samples; ++r) {
    const double t = run.data->time[sampleRow.size()];
    if (std::abs(rows.times[r] - t) <= 1e-12 * std::max(1.0, std::abs(t))) sampleRow.push_back(r);
  }
  if (sampleRow.size() != samples) {
    throw lang::ModelError({}, "the simulation of " + run.data->path + " wrote no row at t = " +
                                   lang::shortNumber(run.data->time[sampleRow.size()]) +
                                   ", a sample time");
  }
  const std::size_t n = model.unknownVar.size(), np = model.parameterVar.size(),
                    nm = run.measured.size();
  const Eigen::Index P = static_cast<Eigen::Index>(names.size());
  Evaluation e;
  e.residual.resize(static_cast<Eigen::Index>(samples * nm));
  e.fitted.assign(nm, std::vector<double>(samples));
  for (std::size_t i = 0; i < samples; ++i) {
    const std::vector<double>& row = rows.rows[sampleRow[i]];
    for (std::size_t k = 0; k < nm; ++k) {
      const double y = row[n + np + k];
      e.fitted[k][i] = y;
      e.residual(static_cast<Eigen::Index>(k * samples + i)) =
          std::sqrt(run.weight[k]) * (y - run.data->values[run.column[k]][i]);
    }
  }
  if (!withJacobian) return e;
  // Sensitivities along the rows: implicit trapezoidal rule on ds/dt = A s + B.
  e.jacobian.resize(e.residual.size(), P);
  std::vector<int> stateUnknowns;
  Eigen::MatrixXd s, aPrev, bPrev;
  std::vector<std::string> states;
  std::size_t next = 0;
  for (std::size_t r = 0; r < rows.rows.size(); ++r) {
    OperatingPoint point;
    point.time = rows.times[r];
    point.y.assign(rows.rows[r].begin(), rows.rows[r].begin() + static_cast<long>(n));
    point.parameters.assign(rows.rows[r].begin() + static_cast<long>(n),
                            rows.rows[r].begin() + static_cast<long>(n + np));
    run.linearizer->complete(point);
    LinearModel lin = run.linearizer->at(point);
    if (r == 0) {
      states = lin.states;
      for (const std::string& name : states)
        stateUnknowns.push_back(model.unknownOf(fm.find(name)));
      // The initial states' dependence on the parameters, by central differences of the
      // initialisation.
      s.resize(static_cast<Eigen::Index>(states.size()), P);
      for (Eigen::Index j = 0; j < P; ++j) {
        const double h = 1e-6 * std::max(std::abs(theta(j)), 1e-3);
        Eigen::VectorXd up = theta, down = theta;
        up(j) += h;
        down(j) -= h;
        s.col(j) =
            (initialStates(run, stateUnknowns, withParameters(options, names, up), options) -
             initialStates(run, stateUnknowns, withParameters(options, names, down), options)) /
            (2 * h);
      }
    } else {
      if (lin.states != states) {
        throw lang::ModelError(
            fm.loc, "the states of model '" + fm.name + "' change along " + run.data->path +
                        " (dynamic state selection at t = " + lang::shortNumber(point.time) +
                        "): the sensitivities cannot follow that");
      }
      const double h = rows.times[r] - rows.times[r - 1];
      const Eigen::Index ns = lin.A.rows();
      const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(ns, ns);
      s = (identity - h / 2 * lin.A)
              .partialPivLu()
              .solve((identity + h / 2 * aPrev) * s + h / 2 * (bPrev + lin.B));
    }
    aPrev = lin.A;
    bPrev = lin.B;
    if (next < samples && sampleRow[next] == r) {
      const std::size_t i = next++;
      const Eigen::MatrixXd dy = lin.C * s + lin.D;
      for (std::size_t k = 0; k < nm; ++k) {
        e.jacobian.row(static_cast<Eigen::Index>(k * samples + i)) =
            std::sqrt(run.weight[k]) * dy.row(static_cast<Eigen::Index>(k));
      }
    }
  }
  return e;
}

// Residuals and Jacobian of all experiments, stacked.
struct Total {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
  std::vector<Evaluation> parts;
  double cost() const { return residual.squaredNorm(); }
};

Total evaluateAll(const std::vector<FitRun>& runs, const std::vector<std::string>& names,
                  const Eigen::VectorXd& theta, const FitOptions& options, bool withJacobian) {
  Total t;
  Eigen::Index rows = 0;
  for (const FitRun& run : runs) {
    t.parts.push_back(evaluate(run, names, theta, options, withJacobian));
    rows += t.parts.back().residual.size();
  }
  t.residual.resize(rows);
  if (withJacobian) t.jacobian.resize(rows, theta.size());
  Eigen::Index at = 0;
  for (const Evaluation& e : t.parts) {
    t.residual.segment(at, e.residual.size()) = e.residual;
    if (withJacobian) t.jacobian.middleRows(at, e.residual.size()) = e.jacobian;
    at += e.residual.size();
  }
  return t;
}

// An error when the data cannot tell the parameters apart: the direction (in parameters
// relative to their scale) along which the residuals do not change to first order.
void requireIdentifiable(const structure::CompiledModel& model, const std::vector<int>& params,
                         const std::vector<std::string>& names, const Eigen::MatrixXd& jacobian,
                         const Eigen::VectorXd& scale) {
  const Eigen::MatrixXd scaled = jacobian * scale.asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::Index last = sv.size() - 1;
  if (sv.size() > 0 && sv(0) > 0.0 && sv(last) > 1e-8 * sv(0)) return;
  const Eigen::VectorXd v = svd.matrixV().col(last);
  std::string combination;
  int first = -1;
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (std::abs(v(j)) < 1e-3) continue;
    if (first < 0) first = static_cast<int>(j);
    char term[160];
    std::snprintf(term, sizeof term, "%s%.3g %s/%s",
                  combination.empty() ? ""
                  : v(j) < 0          ? " - "
                                      : " + ",
                  combination.empty() ? v(j) : std::abs(v(j)), names[j].c_str(),
                  lang::shortNumber(scale(j)).c_str());
    combination += term;
  }
  const lang::SourceLoc loc =
      first >= 0 ? model.flat.variables[params[first]].loc : lang::SourceLoc{};
  throw lang::ModelError(
      loc, "the data cannot determine the parameters (a singular fit): changing them along " +
               combination +
               " leaves every residual unchanged to first order; fix one of them, or add data "
               "that tells them apart");
}

}  // namespace

FitResult fitParameters(const flat::Model& model, const std::vector<Experiment>& experiments,
                        const FitOptions& options) {
  if (options.method == "collocation") return fitByCollocation(model, experiments, options);
  if (options.method == "shooting") return fitByShooting(model, experiments, options);
  throw lang::ModelError({},
                         "--method takes collocation or shooting, got '" + options.method + "'");
}

FitResult fitByShooting(const flat::Model& model, const std::vector<Experiment>& experiments,
                        const FitOptions& options) {
  const auto clockStart = std::chrono::steady_clock::now();
  if (options.params.empty())
    throw lang::ModelError({}, "--params: name at least one parameter to estimate");
  std::vector<FitRun> runs = prepareExperiments(model, experiments, options);
  const structure::CompiledModel& first = *runs.front().model;
  const Eigen::Index P = static_cast<Eigen::Index>(options.params.size());
  FitResult result;
  result.method = "shooting";
  const FitStart fitStart = startingValues(runs.front(), options);
  result.names = options.params;
  result.initial = fitStart.value;
  result.bounds = fitStart.bounds;
  const Eigen::VectorXd &scale = fitStart.scale, &lower = fitStart.lower, &upper = fitStart.upper;
  Eigen::VectorXd theta = result.initial;
  Total current = evaluateAll(runs, options.params, theta, options, true);
  result.points = static_cast<int>(current.residual.size());
  if (result.points <= P) {
    throw lang::ModelError({}, "the data have " + std::to_string(result.points) + " values for " +
                                   std::to_string(P) + " parameters: more measurements are needed");
  }
  requireIdentifiable(first, runs.front().params, options.params, current.jacobian, scale);
  // Levenberg-Marquardt in the parameters relative to their scale, within their bounds.
  double lambda = -1.0;
  for (int iteration = 0; iteration < options.maxIterations; ++iteration) {
    result.iterations = iteration + 1;
    const Eigen::MatrixXd j = current.jacobian * scale.asDiagonal();
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd gradient = j.transpose() * current.residual;
    if (lambda < 0.0) lambda = 1e-3 * jtj.diagonal().maxCoeff();
    bool accepted = false;
    Eigen::VectorXd step;
    for (int attempt = 0; attempt < 30 && !accepted; ++attempt) {
      Eigen::MatrixXd m = jtj;
      m.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12 * jtj.diagonal().maxCoeff());
      step = -m.ldlt().solve(gradient);
      Eigen::VectorXd trial = (theta + scale.cwiseProduct(step)).cwiseMax(lower).cwiseMin(upper);
      try {
        Total next = evaluateAll(runs, options.params, trial, options, true);
        if (next.cost() <= current.cost()) {
          const double reduction = current.cost() - next.cost();
          step = (trial - theta).cwiseQuotient(scale);
          theta = trial;
          current = std::move(next);
          lambda = std::max(lambda / 3, 1e-12);
          accepted = true;
          if (reduction <= 1e-14 * current.cost() || step.norm() <= 1e-10) result.converged = true;
        } else {
          lambda *= 4;
        }
      } catch (const std::exception&) {
        // The model fails at these values (an assertion, a solver failure): a shorter step.
        lambda *= 4;
      }
    }
    if (!accepted) {
      // No step lowers the cost any more: a minimum to rounding.
      result.converged = gradient.norm() <= 1e-6 * (1.0 + current.cost());
      break;
    }
    if (result.converged) break;
  }
  requireIdentifiable(first, runs.front().params, options.params, current.jacobian, scale);
  result.value = theta;
  result.cost = current.cost();
  result.residual = current.residual;
  result.jacobian = current.jacobian;
  // Covariance: s^2 (J^T J)^-1 with s^2 the residual variance.
  const double variance = result.cost / static_cast<double>(result.points - P);
  const Eigen::MatrixXd covariance =
      variance * (current.jacobian.transpose() * current.jacobian).inverse();
  result.stderrs = covariance.diagonal().cwiseSqrt();
  result.correlation = covariance.array() / (result.stderrs * result.stderrs.transpose()).array();
  result.correlation.diagonal().setOnes();
  // Measured against fitted, and the residuals' RMS.
  std::map<std::string, std::pair<double, int>> sums;
  for (std::size_t e = 0; e < runs.size(); ++e) {
    const FitRun& run = runs[e];
    for (std::size_t k = 0; k < run.measured.size(); ++k) {
      FitSeries s;
      s.experiment = run.data->path;
      s.variable = run.data->columns[run.column[k]];
      s.time = run.data->time;
      s.measured = run.data->values[run.column[k]];
      s.fitted = current.parts[e].fitted[k];
      double sum = 0.0;
      for (std::size_t i = 0; i < s.time.size(); ++i)
        sum += (s.fitted[i] - s.measured[i]) * (s.fitted[i] - s.measured[i]);
      s.rms = std::sqrt(sum / static_cast<double>(s.time.size()));
      sums[s.variable].first += sum;
      sums[s.variable].second += static_cast<int>(s.time.size());
      result.series.push_back(std::move(s));
    }
  }
  for (const auto& [name, sum] : sums)
    result.rms.push_back({name, std::sqrt(sum.first / sum.second)});
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clockStart).count();
  return result;
}

}  // namespace pneumo::control
