#include "engine/optim/optimize.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "IpIpoptApplication.hpp"
#include "IpSolveStatistics.hpp"
#include "engine/lang/csv_table.h"
#include "engine/lang/input_file.h"
#include "engine/lang/number_text.h"
#include "engine/optim/collocation.h"
#include "engine/optim/ipopt_nlp.h"
#include "engine/optim/transcription.h"
#include "engine/sim/simulate.h"

namespace pneumo::optim {

using lang::ModelError;
using lang::SourceLoc;

int Trajectory::column(const std::string& name) const {
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (names[c] == name) return static_cast<int>(c);
  }
  return -1;
}

double Trajectory::at(int column, double t) const {
  if (time.empty()) return 0.0;
  if (t <= time.front()) return rows.front()[column];
  if (t >= time.back()) return rows.back()[column];
  // The last row at or before t (the right limit at an event), and the next.
  std::size_t hi =
      static_cast<std::size_t>(std::upper_bound(time.begin(), time.end(), t) - time.begin());
  std::size_t lo = hi - 1;
  double span = time[hi] - time[lo];
  double w = span > 0.0 ? (t - time[lo]) / span : 1.0;
  return (1.0 - w) * rows[lo][column] + w * rows[hi][column];
}

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread (Ipopt and the model functions run on it).
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Collects every row of a simulation.
class TrajectorySink : public sim::RowSink {
 public:
  explicit TrajectorySink(Trajectory& out) : out_(out) {}
  void header(const std::vector<std::string>& names) override { out_.names = names; }
  void row(double time, const std::vector<double>& values) override {
    out_.time.push_back(time);
    out_.rows.push_back(values);
  }

 private:
  Trajectory& out_;
};

// A CSV with a header row: time, then named columns (a name in double quotes may hold commas,
// as pneumo writes a header name such as 'a,b').
Trajectory readCsv(const std::string& path) {
  std::string text;
  try {
    text = lang::readInputFile(path, "a CSV table");
  } catch (const ModelError& e) {
    throw ModelError({}, "--guess: " + e.message());
  }
  const lang::SourceFile file(path, std::move(text));
  lang::CsvTable table;
  try {
    table = lang::readCsvTable(file, lang::CsvHeader::Required);
  } catch (const ModelError& e) {
    // The file's text lives only here: the location goes into the message.
    throw ModelError({}, "--guess " + e.loc().str() + ": " + e.message());
  }
  if (table.header.empty()) throw ModelError({}, "--guess " + path + ": no rows");
  if (table.header.size() < 2)
    throw ModelError({},
                     "--guess " + path + ": the header needs time and at least one variable name");
  if (table.rows.empty()) throw ModelError({}, "--guess " + path + ": no rows");
  Trajectory t;
  for (std::size_t c = 1; c < table.header.size(); ++c) t.names.push_back(table.header[c].text);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& cells = table.rows[r];
    if (!t.time.empty() && cells[0] < t.time.back())
      throw ModelError({}, "--guess " + table.rowLoc[r].str() + ": time must not decrease");
    t.time.push_back(cells[0]);
    t.rows.emplace_back(cells.begin() + 1, cells.end());
  }
  return t;
}

// The advice that goes with a failure.
std::string advice(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::MAXITER_EXCEEDED:
      return "raise the limit with --ipopt max_iter=N, or give a better starting trajectory with "
             "--guess FILE";
    case Ipopt::LOCAL_INFEASIBILITY:
    case Ipopt::RESTORATION_FAILURE:
      return "check that the constraints named below can hold together (bounds, final values, "
             "final time)";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "check the model's functions for sqrt or log of negative values and division by zero";
    default:
      return "try a finer mesh (--intervals), another starting trajectory (--guess) or bounds on "
             "the variables";
  }
}

// The starting trajectory: a CSV, else a simulation with the inputs at their start values,
// else the start values.
Transcription::GuessFunction makeGuess(const Problem& p, const OptimizeOptions& options,
                                       const OptimizeResult* coarse, double finalTime,
                                       Trajectory& storage, std::vector<std::string>& notes) {
  const flat::Model& fm = p.model.flat;
  if (coarse) {
    storage = coarse->trajectory;
  } else if (!options.guessFile.empty()) {
    storage = readCsv(options.guessFile);
    notes.push_back("starting trajectory from " + options.guessFile);
  } else {
    try {
      sim::SimulationOptions so;
      so.start = p.startTime;
      so.stop = finalTime;
      so.interval = (finalTime - p.startTime) / 500.0;
      TrajectorySink sink(storage);
      sim::simulate(p.model, so, sink);
      notes.push_back(
          "starting trajectory from a simulation with the inputs at their start values");
    } catch (const std::exception& e) {
      storage = Trajectory{};
      notes.push_back(
          std::string("starting trajectory from the start values (the simulation failed: ") +
          e.what() + ")");
    }
  }
  sim::DaeRun dae(p.model, p.parameters);
  std::vector<double> startY = dae.initialY();
  std::vector<int> yColumn(p.n, -1), uColumn(p.nu, -1);
  for (int k = 0; k < p.n; ++k)
    yColumn[k] = storage.column(fm.variables[p.model.unknownVar[k]].name);
  for (int j = 0; j < p.nu; ++j) uColumn[j] = storage.column(fm.variables[p.inputVar[j]].name);
  double span = finalTime - p.startTime;
  return [&p, &storage, startY, yColumn, uColumn, span, finalTime](double t, double* y, double* yp,
                                                                   double* u) {
    double dt = span * 1e-3;
    for (int k = 0; k < p.n; ++k) {
      int c = yColumn[k];
      y[k] = c >= 0 ? storage.at(c, t) : startY[k];
      if (c >= 0 && p.model.differential[k]) {
        double lo = std::max(t - dt, p.startTime), hi = std::min(t + dt, finalTime);
        yp[k] = hi > lo ? (storage.at(c, hi) - storage.at(c, lo)) / (hi - lo) : 0.0;
      }
    }
    for (int j = 0; j < p.nu; ++j)
      u[j] = uColumn[j] >= 0 ? storage.at(uColumn[j], t) : p.parameters[p.inputSlot[j]];
  };
}

// The failure as a model error at the most violated constraint, with the next ones as notes.
ModelError failure(Transcription& nlp, const std::vector<double>& x, Ipopt::SolverReturn status,
                   int iterations, const std::vector<double>& gScale) {
  std::vector<double> g(nlp.numConstraints());
  nlp.constraints(x.data(), g.data());
  struct Violation {
    double amount;
    int row;
  };
  std::vector<Violation> user, model;
  for (int r = 0; r < nlp.numConstraints(); ++r) {
    double v = std::max({nlp.constraintLower()[r] - g[r], g[r] - nlp.constraintUpper()[r], 0.0});
    double scaled = std::isfinite(g[r]) ? v * gScale[r] : std::numeric_limits<double>::infinity();
    // Violations below Ipopt's own tolerance are not worth naming.
    if (!(scaled > 1e-6)) continue;
    (nlp.isUserRow(r) ? user : model).push_back({scaled, r});
  }
  auto byAmount = [](const Violation& a, const Violation& b) { return a.amount > b.amount; };
  std::sort(user.begin(), user.end(), byAmount);
  std::sort(model.begin(), model.end(), byAmount);
  // The most violated rows, one per source: user constraints first, then model equations.
  std::vector<lang::Note> notes;
  std::vector<std::string> seen;
  SourceLoc first;
  std::string firstText;
  auto add = [&](const std::vector<Violation>& list, std::size_t max) {
    std::size_t taken = 0;
    for (const Violation& v : list) {
      if (taken >= max) break;
      double t = 0.0;
      RowSource src = nlp.rowSource(v.row, x.data(), &t);
      if (std::find(seen.begin(), seen.end(), src.what) != seen.end()) continue;
      seen.push_back(src.what);
      ++taken;
      std::string line =
          src.what + " is violated by " +
          lang::shortNumber(std::max({nlp.constraintLower()[v.row] - g[v.row],
                                      g[v.row] - nlp.constraintUpper()[v.row], 0.0})) +
          " at t = " + lang::shortNumber(t);
      if (firstText.empty()) {
        first = src.loc;
        firstText = line;
      } else {
        notes.push_back({src.loc, line});
      }
    }
  };
  add(user, 3);
  add(model, user.empty() ? 3 : 1);
  std::string message = "optimization failed after " + std::to_string(iterations) +
                        " Ipopt iterations: " + statusText(status) + "; " + advice(status);
  if (!firstText.empty()) message += "; most violated: " + firstText;
  return ModelError(first, message, notes);
}

// Whether the user set an Ipopt option (--ipopt name=value).
bool hasIpoptOption(const OptimizeOptions& options, const std::string& name) {
  for (const auto& [key, value] : options.ipopt) {
    if (key == name) return true;
  }
  return false;
}

}  // namespace

std::string statusText(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS:
      return "optimal solution found";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "solved to an acceptable level (not to the full tolerance)";
    case Ipopt::MAXITER_EXCEEDED:
      return "stopped at the iteration limit before converging";
    case Ipopt::CPUTIME_EXCEEDED:
      return "stopped at the time limit before converging";
    case Ipopt::STOP_AT_TINY_STEP:
      return "stopped because the steps became too small to make progress";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "the constraints cannot be satisfied (Ipopt converged to a point of locally minimal "
             "infeasibility)";
    case Ipopt::RESTORATION_FAILURE:
      return "the restoration phase failed: Ipopt could not find a less infeasible point";
    case Ipopt::DIVERGING_ITERATES:
      return "the iterates diverged (the problem may be unbounded)";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "the step computation failed (a singular or badly scaled system)";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "a model function returned NaN or infinity";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "there are more equality constraints than free variables";
    case Ipopt::USER_REQUESTED_STOP:
      return "stopped on request";
    case Ipopt::INTERNAL_ERROR:
      return "Ipopt failed with an internal error";
    default:
      return "Ipopt failed";
  }
}

void setIpoptOption(Ipopt::IpoptApplication& app, const std::string& name,
                    const std::string& value) {
  Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = app.RegOptions()->GetOption(name);
  if (!Ipopt::IsValid(option))
    throw ModelError({}, "--ipopt " + name + "=" + value + ": Ipopt has no option '" + name + "'");
  bool ok = false;
  try {
    switch (option->Type()) {
      case Ipopt::OT_Number:
        ok = app.Options()->SetNumericValue(name, std::stod(value));
        break;
      case Ipopt::OT_Integer:
        ok = app.Options()->SetIntegerValue(name, std::stoi(value));
        break;
      default:
        ok = app.Options()->SetStringValue(name, value);
        break;
    }
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok)
    throw ModelError({},
                     "--ipopt " + name + "=" + value + ": not a valid value for this Ipopt option");
}

OptimizeResult optimize(structure::CompiledModel model, const OptimizeOptions& options) {
  Problem problem = buildProblem(std::move(model));
  return optimize(problem, options);
}

OptimizeResult optimize(const Problem& problem, const OptimizeOptions& given) {
  const OptimizeOptions options = withModelSettings(problem, given);
  auto t0 = std::chrono::steady_clock::now();
  OptimizeResult result;
  if (options.intervals < 1) throw ModelError({}, "--intervals needs at least 1 interval");
  CollocationScheme scheme;
  if (options.scheme == "radau") {
    if (options.order < 1 || options.order > 5)
      throw ModelError({}, "--order takes 1 to 5 Radau collocation points per interval");
    scheme = radauScheme(options.order);
    result.scheme = "radau " + std::to_string(options.order);
  } else if (options.scheme == "trapezoidal") {
    scheme = trapezoidalScheme();
    result.scheme = "trapezoidal";
  } else {
    throw ModelError({}, "--scheme must be 'radau' or 'trapezoidal', got '" + options.scheme + "'");
  }
  // Mesh continuation: a coarse solution is a far better start than a simulation.
  std::optional<OptimizeResult> coarse;
  if (options.meshContinuation && options.guessFile.empty() &&
      options.intervals > OptimizeOptions::kCoarseIntervals) {
    OptimizeOptions c = options;
    c.intervals = OptimizeOptions::kCoarseIntervals;
    c.interval.reset();
    c.meshContinuation = false;
    c.printLevel = 0;
    c.log = nullptr;
    // Ipopt's probing barrier oracle (Mehrotra's predictor) finds the coarse solution from a
    // simulated start in far fewer and more even iteration counts than the quality function
    // (the knee flexion on 15..50 intervals: 42-91 against 52-389 iterations); the fine solve
    // keeps Ipopt's default. A user's own barrier options apply to both.
    if (!hasIpoptOption(options, "mu_oracle") && !hasIpoptOption(options, "mu_strategy"))
      c.ipopt.insert(c.ipopt.begin(), {"mu_oracle", "probing"});
    try {
      coarse = optimize(problem, c);
      result.coarseIterations = coarse->iterations;
      result.coarseCpuMs = coarse->solveCpuMs;
      result.notes.push_back("starting trajectory from the solution on " +
                             std::to_string(c.intervals) + " intervals (" +
                             std::to_string(coarse->iterations) + " Ipopt iterations, " +
                             lang::shortNumber(coarse->solveCpuMs) + " ms CPU)");
    } catch (const ModelError&) {
      result.notes.push_back("the solve on " + std::to_string(c.intervals) +
                             " intervals failed; starting from a simulation instead");
    }
  }
  double finalTimeGuess = coarse ? coarse->finalTime : problem.finalTime;
  std::vector<double> freeGuess = problem.freeGuess;
  if (coarse) {
    for (int j = 0; j < problem.np; ++j) freeGuess[j] = coarse->freeParameters[j].second;
  }
  Transcription nlp(problem, scheme, options.intervals);
  Trajectory guessStorage;
  Transcription::GuessFunction guess = makeGuess(problem, options, coarse ? &*coarse : nullptr,
                                                 finalTimeGuess, guessStorage, result.notes);
  std::vector<double> x0 = nlp.initialPoint(guess, finalTimeGuess, freeGuess);
  result.variables = nlp.numVariables();
  result.constraints = nlp.numConstraints();
  result.jacobianNonZeros = static_cast<int>(nlp.jacobianRows().size());
  result.hessianNonZeros = static_cast<int>(nlp.hessianRows().size());
  result.intervals = options.intervals;
  result.points = nlp.numPoints();

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  app->Options()->SetIntegerValue("print_level", options.printLevel);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("nlp_scaling_method", "user-scaling");
  app->Options()->SetStringValue("linear_solver", "mumps");
  app->Options()->SetIntegerValue("max_iter", 500);
  // The adaptive barrier update copes better with the stiff, nonconvex pneumatic problems.
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // MUMPS's permuting scaling (maximum-transversal, ICNTL(6)) costs more than it saves on the
  // collocation KKT systems, with the same iterations and objective without it (bench/cases/
  // optimisation times the default; --ipopt mumps_permuting_scaling=7 restores Ipopt's).
  app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  for (const auto& [name, value] : options.ipopt) setIpoptOption(*app, name, value);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw ModelError({}, "Ipopt could not be initialised (see its messages above)");

  Ipopt::SmartPtr<IpoptProblem> tnlp = new IpoptProblem(nlp, x0);
  result.setupMs = msSince(t0);
  double functionBefore = nlp.functionSeconds();
  long callsBefore = nlp.evaluations();
  if (options.log) {
    options.log("NLP: " + std::to_string(result.variables) + " variables, " +
                std::to_string(result.constraints) + " constraints, Jacobian " +
                std::to_string(result.jacobianNonZeros) + " non-zeros, Hessian " +
                std::to_string(result.hessianNonZeros) + " non-zeros");
  }
  auto solveStart = std::chrono::steady_clock::now();
  double cpuStart = cpuSeconds();
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  result.solveMs = msSince(solveStart);
  result.solveCpuMs = 1e3 * (cpuSeconds() - cpuStart);
  result.functionMs = 1e3 * (nlp.functionSeconds() - functionBefore);
  result.functionCalls = nlp.evaluations() - callsBefore;
  result.iterations =
      Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : tnlp->iterations();
  Ipopt::SolverReturn status = tnlp->status();
  result.status = statusText(status);
  std::vector<double> x = tnlp->solution();
  if (x.empty()) x = x0;

  if (status != Ipopt::SUCCESS && status != Ipopt::STOP_AT_ACCEPTABLE_POINT) {
    // Constraint scaling as Ipopt saw it, for ranking the violations.
    std::vector<double> gScale(nlp.numConstraints(), 1.0), xScale(nlp.numVariables());
    double objScale = 1.0;
    bool useX = false, useG = false;
    tnlp->get_scaling_parameters(objScale, useX, nlp.numVariables(), xScale.data(), useG,
                                 nlp.numConstraints(), gScale.data());
    throw failure(nlp, x, status, result.iterations, gScale);
  }
  if (status == Ipopt::STOP_AT_ACCEPTABLE_POINT) result.notes.push_back("Ipopt " + result.status);
  result.objective = nlp.objective(x.data());

  // Accuracy at the solution.
  std::vector<double> g(nlp.numConstraints());
  nlp.constraints(x.data(), g.data());
  for (int r = 0; r < nlp.numConstraints(); ++r) {
    double v = std::max({nlp.constraintLower()[r] - g[r], g[r] - nlp.constraintUpper()[r], 0.0});
    if (r >= nlp.collocationRowBegin()) {
      result.maxCollocationDefect = std::max(result.maxCollocationDefect, v);
    } else if (!nlp.isUserRow(r)) {
      result.maxResidual = std::max(result.maxResidual, v);
    }
  }
  result.finalTime = nlp.finalTime(x.data());
  for (int j = 0; j < problem.np; ++j) {
    result.freeParameters.push_back(
        {problem.model.flat.variables[problem.freeVar[j]].name, x[nlp.pIndex(j)]});
  }

  // Trajectory on the collocation points, then resampled when asked.
  Trajectory& traj = result.trajectory;
  for (int v : problem.outputVar) traj.names.push_back(problem.model.flat.variables[v].name);
  std::vector<double> out(problem.outputVar.size());
  for (int pt = 0; pt < nlp.numPoints(); ++pt) {
    nlp.outputs(x.data(), pt, out.data());
    traj.time.push_back(nlp.time(x.data(), pt));
    traj.rows.push_back(out);
  }
  Trajectory& inputs = result.inputs;
  for (int j = 0; j < problem.nu; ++j)
    inputs.names.push_back(problem.model.flat.variables[problem.inputVar[j]].name);
  for (int pt = 0; pt < nlp.numPoints(); ++pt) {
    std::vector<double> row;
    for (int j = 0; j < problem.nu; ++j) row.push_back(x[nlp.uIndex(pt, j)]);
    inputs.time.push_back(nlp.time(x.data(), pt));
    inputs.rows.push_back(row);
  }
  if (options.interval) {
    if (!(*options.interval > 0.0)) throw ModelError({}, "--interval must be positive");
    Trajectory resampled;
    resampled.names = traj.names;
    double tEnd = traj.time.back();
    long steps = std::lround(std::ceil((tEnd - traj.time.front()) / *options.interval - 1e-9));
    for (long s = 0; s <= steps; ++s) {
      double t = std::min(traj.time.front() + s * *options.interval, tEnd);
      std::vector<double> row;
      for (std::size_t c = 0; c < traj.names.size(); ++c)
        row.push_back(traj.at(static_cast<int>(c), t));
      resampled.time.push_back(t);
      resampled.rows.push_back(row);
    }
    traj = std::move(resampled);
  }
  return result;
}

}  // namespace pneumo::optim
