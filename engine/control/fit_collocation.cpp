#include "engine/control/fit_collocation.h"

#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "IpIpoptApplication.hpp"
#include "IpSolveStatistics.hpp"
#include "engine/control/fit_collocation_nlp.h"
#include "engine/control/fit_experiment.h"
#include "engine/lang/number_text.h"
#include "engine/optim/collocation.h"
#include "engine/optim/ipopt_nlp.h"
#include "engine/optim/optimize.h"
#include "engine/optim/problem.h"
#include "engine/optim/transcription.h"
#include "engine/sim/dae_run.h"
#include "engine/sim/simulate.h"

namespace pneumo::control {

namespace {

using lang::ModelError;

// Collects every row of a simulation.
class TrajectorySink : public sim::RowSink {
 public:
  explicit TrajectorySink(optim::Trajectory& out) : out_(out) {}
  void header(const std::vector<std::string>& names) override { out_.names = names; }
  void row(double time, const std::vector<double>& values) override {
    out_.time.push_back(time);
    out_.rows.push_back(values);
  }

 private:
  optim::Trajectory& out_;
};

std::vector<std::pair<std::string, double>> withValues(const FitOptions& options,
                                                       const Eigen::VectorXd& theta) {
  std::vector<std::pair<std::string, double>> overrides = options.overrides;
  for (std::size_t j = 0; j < options.params.size(); ++j)
    overrides.push_back({options.params[j], theta(static_cast<Eigen::Index>(j))});
  return overrides;
}

// One experiment's problem, mesh and least-squares terms.
struct Block {
  std::unique_ptr<optim::Problem> problem;
  optim::FitTerms terms;
  std::unique_ptr<optim::Transcription> nlp;
  optim::Trajectory simulated, data;
  std::vector<double> start;
};

// Mesh ends at every sample (normalised time), each sampling interval cut into `perSample`.
std::vector<double> sampleMesh(const std::vector<double>& time, int perSample) {
  const double t0 = time.front(), span = time.back() - time.front();
  std::vector<double> mesh{0.0};
  for (std::size_t i = 0; i + 1 < time.size(); ++i) {
    for (int j = 1; j <= perSample; ++j) {
      const double t =
          j == perSample ? time[i + 1] : time[i] + (time[i + 1] - time[i]) * j / perSample;
      mesh.push_back((t - t0) / span);
    }
  }
  mesh.back() = 1.0;
  return mesh;
}

// The starting trajectory of one experiment: a simulation at the starting values; where it
// fails, the data for the measured unknowns and the start values for the others.
optim::Transcription::GuessFunction makeGuess(const FitRun& run, Block& b,
                                              const FitOptions& options,
                                              const Eigen::VectorXd& theta,
                                              std::vector<std::string>& notes) {
  const optim::Problem& p = *b.problem;
  const flat::Model& fm = p.model.flat;
  bool simulated = true;
  try {
    sim::SimulationOptions so;
    so.start = run.start;
    so.stop = run.stop;
    so.outputTimes = run.outputTimes;
    so.rtol = options.rtol;
    so.overrides = withValues(options, theta);
    TrajectorySink sink(b.simulated);
    sim::simulate(*run.model, so, sink);
    notes.push_back(run.data->path +
                    ": starting trajectory from a simulation at the starting "
                    "values");
  } catch (const std::exception& e) {
    simulated = false;
    b.simulated = optim::Trajectory{};
    notes.push_back(run.data->path +
                    ": starting trajectory from the data and the start values (the simulation "
                    "at the starting values failed: " +
                    e.what() + ")");
  }
  const Measurement& m = *run.data;
  b.data.names = m.columns;
  b.data.time = m.time;
  for (std::size_t r = 0; r < m.time.size(); ++r) {
    std::vector<double> row;
    for (const std::vector<double>& column : m.values) row.push_back(column[r]);
    b.data.rows.push_back(std::move(row));
  }
  sim::DaeRun dae(p.model, p.parameters);
  const std::vector<double> startY = dae.initialY();
  // Per unknown: its column in the simulation, else (when that failed) in the data.
  std::vector<int> column(p.n, -1);
  std::vector<const optim::Trajectory*> source(p.n, nullptr);
  for (int k = 0; k < p.n; ++k) {
    const std::string& name = fm.variables[p.model.unknownVar[k]].name;
    if (simulated && (column[k] = b.simulated.column(name)) >= 0) {
      source[k] = &b.simulated;
    } else if (!simulated && (column[k] = b.data.column(name)) >= 0) {
      source[k] = &b.data;
    }
  }
  const double t0 = run.start, t1 = run.stop, dt = (t1 - t0) * 1e-3;
  return [&p, startY, column, source, t0, t1, dt](double t, double* y, double* yp, double*) {
    for (int k = 0; k < p.n; ++k) {
      if (!source[k]) {
        y[k] = startY[k];
        continue;
      }
      const optim::Trajectory& s = *source[k];
      y[k] = s.at(column[k], t);
      if (p.model.differential[k]) {
        const double lo = std::max(t - dt, t0), hi = std::min(t + dt, t1);
        yp[k] = hi > lo ? (s.at(column[k], hi) - s.at(column[k], lo)) / (hi - lo) : 0.0;
      }
    }
  };
}

// The weighted residuals' Jacobian with respect to the parameters through the collocation
// equations at a solution x of one block: with J_z and J_p the constraint Jacobian's columns
// of the trajectory and of the parameters (J_z square: the transcription determines the
// trajectory from the parameters), dz/dp = -J_z^-1 J_p and dr/dp = r_z dz/dp + r_p. Empty when
// J_z is not square or is singular.
Eigen::MatrixXd reducedJacobian(optim::Transcription& t, const std::vector<double>& x,
                                double& cost) {
  const int nz = t.pIndex(0), m = t.numConstraints(), P = t.problem().np;
  if (m != nz) return {};
  std::vector<double> values(t.jacobianRows().size());
  t.jacobian(x.data(), values.data());
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd jp = Eigen::MatrixXd::Zero(m, P);
  for (std::size_t e = 0; e < values.size(); ++e) {
    const int r = t.jacobianRows()[e], c = t.jacobianCols()[e];
    if (c < nz) {
      entries.emplace_back(r, c, values[e]);
    } else {
      jp(r, c - nz) += values[e];
    }
  }
  Eigen::SparseMatrix<double> jz(m, nz);
  jz.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(jz);
  if (lu.info() != Eigen::Success) return {};
  const Eigen::MatrixXd dz = lu.solve(-jp);
  if (lu.info() != Eigen::Success) return {};
  const std::vector<optim::LeastSquaresTerm>& squares = t.squares();
  Eigen::MatrixXd j(static_cast<Eigen::Index>(squares.size()), P);
  std::vector<std::pair<int, double>> gradient;
  for (std::size_t s = 0; s < squares.size(); ++s) {
    const double r = t.squareResidual(x.data(), s, gradient);
    const double w = std::sqrt(squares[s].weight);
    cost += squares[s].weight * r * r;
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(P);
    for (const auto& [var, d] : gradient)
      row += var < nz ? Eigen::RowVectorXd(d * dz.row(var))
                      : Eigen::RowVectorXd::Unit(P, var - nz) * d;
    j.row(static_cast<Eigen::Index>(s)) = w * row;
  }
  return j;
}

}  // namespace

FitResult fitByCollocation(const flat::Model& model, const std::vector<Experiment>& experiments,
                           const FitOptions& options) {
  const auto clockStart = std::chrono::steady_clock::now();
  if (options.params.empty())
    throw ModelError({}, "--params: name at least one parameter to estimate");
  if (options.order < 1 || options.order > 5)
    throw ModelError({}, "--order takes 1 to 5 Radau collocation points per interval");
  if (options.meshPerSample < 1 || options.meshPerSample > 100)
    throw ModelError({}, "--mesh takes 1 to 100 mesh intervals per sampling interval");
  if (options.hessian != "gauss-newton" && options.hessian != "exact" &&
      options.hessian != "gauss-newton-only") {
    throw ModelError({}, "--hessian takes gauss-newton, exact or gauss-newton-only, got '" +
                             options.hessian + "'");
  }
  std::vector<FitRun> runs = prepareExperiments(model, experiments, options);
  const FitStart fitStart = startingValues(runs.front(), options);
  const Eigen::Index P = fitStart.value.size();
  Eigen::VectorXd theta0 = fitStart.value.cwiseMax(fitStart.lower).cwiseMin(fitStart.upper);
  std::vector<double> theta0List(theta0.data(), theta0.data() + P);
  std::vector<std::string> notes;

  // One transcription per experiment.
  const optim::CollocationScheme scheme = optim::radauScheme(options.order);
  std::vector<Block> blocks(runs.size());
  std::vector<optim::Transcription*> transcriptions;
  std::vector<std::vector<double>> starts;
  for (std::size_t e = 0; e < runs.size(); ++e) {
    const FitRun& run = runs[e];
    Block& b = blocks[e];
    optim::FitProblemSpec spec;
    spec.freeVar = run.params;
    spec.measuredVar = run.measured;
    spec.parameters = sim::parameterValues(*run.model, withValues(options, theta0));
    spec.startTime = run.start;
    spec.finalTime = run.stop;
    b.problem = std::make_unique<optim::Problem>(
        optim::buildFitProblem(structure::CompiledModel(*run.model), spec));
    const std::vector<double>& time = run.data->time;
    b.terms.mesh = sampleMesh(time, options.meshPerSample);
    b.terms.gaussNewton = options.hessian != "exact";
    const int pointsPerSample = options.meshPerSample * scheme.points;
    for (std::size_t k = 0; k < run.measured.size(); ++k) {
      const std::vector<double>& values = run.data->values[run.column[k]];
      for (std::size_t i = 0; i < time.size(); ++i) {
        b.terms.squares.push_back(
            {static_cast<int>(i) * pointsPerSample, static_cast<int>(k), values[i], run.weight[k]});
      }
    }
    b.nlp = std::make_unique<optim::Transcription>(*b.problem, scheme, b.terms);
    optim::Transcription::GuessFunction guess = makeGuess(run, b, options, theta0, notes);
    b.start = b.nlp->initialPoint(guess, run.stop, theta0List);
    transcriptions.push_back(b.nlp.get());
    starts.push_back(b.start);
  }
  Ipopt::SmartPtr<StackedFitNlp> nlp =
      new StackedFitNlp(transcriptions, starts, options.hessian != "gauss-newton-only");

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  app->Options()->SetIntegerValue("print_level", options.printLevel);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("nlp_scaling_method", "user-scaling");
  app->Options()->SetStringValue("linear_solver", "mumps");
  app->Options()->SetIntegerValue("max_iter", std::max(options.maxIterations, 1));
  // The monotone barrier update: the adaptive one (pneumo optimize's) can take a long first
  // step into another basin of the least-squares objective (a lag's time constant driven to
  // its bound from a start a factor 2 off).
  app->Options()->SetStringValue("mu_strategy", "monotone");
  app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  for (const auto& [name, value] : options.ipopt) optim::setIpoptOption(*app, name, value);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw ModelError({}, "Ipopt could not be initialised (see its messages above)");
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  const int iterations =
      Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  const Ipopt::SolverReturn status = nlp->status();
  const bool converged = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
  if (!converged && status != Ipopt::MAXITER_EXCEEDED && status != Ipopt::CPUTIME_EXCEEDED) {
    throw ModelError(model.loc,
                     "the fit by collocation failed after " + std::to_string(iterations) +
                         " Ipopt iterations: " + optim::statusText(status) +
                         "; try other starting values (--set), a finer mesh (--mesh N) or "
                         "--method shooting");
  }
  std::vector<double> x = nlp->solution().empty() ? nlp->start() : nlp->solution();
  Eigen::VectorXd theta(P);
  // Ipopt relaxes the bounds by a relative 1e-8; the model's min/max do not.
  std::string atBound;
  for (Eigen::Index j = 0; j < P; ++j) {
    theta(j) = std::clamp(x[nlp->parameterIndex(static_cast<int>(j))], fitStart.lower(j),
                          fitStart.upper(j));
    const double margin = 1e-6 * std::max(std::abs(theta(j)), 1e-12);
    if (theta(j) - fitStart.lower(j) <= margin || fitStart.upper(j) - theta(j) <= margin) {
      atBound = options.params[j] + " = " + lang::shortNumber(theta(j));
      notes.push_back(options.params[j] + " = " + lang::shortNumber(theta(j)) +
                      " is at its bound: the least squares may have no minimum inside the "
                      "bounds, or the start led Ipopt there (try another start with --set, or "
                      "--method shooting)");
    }
  }

  // The collocation's own standard errors, from its reduced Jacobian (a cross-check of the
  // shooting pass's).
  Eigen::VectorXd collocationStderrs;
  {
    std::vector<Eigen::MatrixXd> parts;
    Eigen::Index rows = 0;
    double cost = 0.0;
    bool complete = true;
    for (std::size_t b = 0; b < blocks.size() && complete; ++b) {
      parts.push_back(reducedJacobian(*blocks[b].nlp, nlp->blockVariables(b, x.data()), cost));
      complete = parts.back().size() > 0;
      rows += parts.back().rows();
    }
    if (complete && rows > P) {
      Eigen::MatrixXd j(rows, P);
      Eigen::Index at = 0;
      for (const Eigen::MatrixXd& part : parts) {
        j.middleRows(at, part.rows()) = part;
        at += part.rows();
      }
      const Eigen::MatrixXd jtj = j.transpose() * j;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
      if (lu.isInvertible()) {
        collocationStderrs =
            (cost / static_cast<double>(rows - P) * lu.inverse()).diagonal().cwiseSqrt();
      }
    }
  }

  // Statistics from a shooting pass at the estimates.
  FitOptions at = options;
  at.overrides = withValues(options, theta);
  at.maxIterations = 0;
  FitResult result;
  try {
    result = fitByShooting(model, experiments, at);
  } catch (const ModelError& e) {
    // The sensitivities' central differences of the initialisation step beyond a bound.
    if (atBound.empty()) throw;
    throw ModelError(e.loc(), "the fit by collocation ended with " + atBound +
                                  " at its bound, where the statistics cannot be computed (" +
                                  e.message() +
                                  "); try another start (--set) or --method shooting");
  }
  result.method = "collocation";
  result.collocationStderrs = collocationStderrs;
  result.initial = fitStart.value;
  result.iterations = iterations;
  result.converged = converged;
  result.status = optim::statusText(status);
  result.nlpVariables = nlp->numVariables();
  result.nlpConstraints = nlp->numConstraints();
  result.notes = std::move(notes);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clockStart).count();
  return result;
}

}  // namespace pneumo::control
