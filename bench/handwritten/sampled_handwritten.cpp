// Hand-written IDA + KLU baseline of the events benchmark: the first-order plant
// T x' + x = K u + d0 sin(w t) under a PI controller, either sampled every Ts with a zero-order
// hold (bench/models/SampledPlant.mo) or continuous (--continuous,
// bench/models/ContinuousPlant.mo).
//
// The sampled loop restarts IDA at every sample instant the way pneumo's driver does
// (engine/sim/simulate.cpp, engine/sim/ida_solver.cpp):
//   - IDA integrates to min(next sample, next output) with IDASetStopTime at the sample;
//   - at a sample it writes the left-limit row, runs the controller, and when u, I or err
//     changed calls IDAReInit and IDACalcIC(IDA_YA_YDP_INIT, min(stop, t + interval)), then
//     writes the right-limit row;
//   - the first sample, at t = 0, is handled before the single row at t = 0;
//   - IDA's counters are summed over the restarts (IDAReInit resets them);
//   - with --learned-restart, the first step after a restart is sized as pneumo's default
//     (IdaSolver::RestartStep::Learned): the restart at t = 0 (pneumo's initialisation event)
//     and the first one after it take IDA's estimate, each later one
//     h1 * clamp(sqrt(0.01 / e1), 0.25, 2), with h1 and e1 (IDA's weighted local error norm)
//     of the first step after the restart before (--restart ida in pneumo: without the flag);
//   - with --direct-restart too, each learned restart as pneumo's default after a sample
//     (IdaSolver::reinit): y' made consistent directly (the plant's explicit derivative)
//     instead of by IDACalcIC, IDA's cj bound 0.5 (IDASetDeltaCjLSetup) from the first
//     learned restart on; the plant's Jacobian is analytic and cheap, so nothing is kept.
// The continuous variant integrates x and I (u and err are explicit functions of them) with
// one stop time at the end and writes a row at every output time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "ida_support.h"

namespace {

using pneumo::bench::check;
using pneumo::bench::checkPtr;
using pneumo::bench::msSince;

// Plant, controller and solver settings; the defaults are those of the two .mo models.
struct Settings {
  double T = 0.5;                // s, plant time constant
  double K = 2.0;                // plant gain
  double Ts = 1e-3;              // s, sample period
  double kp = 0.8;               // proportional gain
  double ki = 2.0;               // integral gain, 1/s
  double r = 1.0;                // set point
  double d0 = 0.2;               // disturbance amplitude
  double w = 6.283185307179586;  // rad/s, disturbance angular frequency (1 Hz)
  double x0 = 0.0;               // plant output at t = 0
  double stop = 20.0;
  double interval = 1e-3;
  double rtol = 1e-6;
  double atol = 1e-8;  // absolute: the models' variables have no nominal value
  bool continuous = false;
  bool checkJacobian = false;
  bool learnedRestart = false;
  bool directRestart = false;
  std::string output;
};

// The DAE given to IDA, with the disturbance d = d0 sin(w t). Sampled: y = (x),
// F = T x' + x - K u - d with u held (a parameter of the residual). Continuous: y = (x, I),
// F0 = T x' + x - K (kp (r - x) + ki I) - d, F1 = I' - (r - x).
struct Plant {
  const Settings& s;
  double u = 0.0;  // held controller output (sampled form only)

  int size() const { return s.continuous ? 2 : 1; }
  int nonZeros() const { return s.continuous ? 4 : 1; }

  void residual(double t, const double* y, const double* yp, double* f) const {
    const double d = s.d0 * std::sin(s.w * t);
    if (s.continuous) {
      const double err = s.r - y[0];
      f[0] = s.T * yp[0] + y[0] - s.K * (s.kp * err + s.ki * y[1]) - d;
      f[1] = yp[1] - err;
    } else {
      f[0] = s.T * yp[0] + y[0] - s.K * u - d;
    }
  }

  // dF/dy + cj dF/dy' in CSC form (constant: the plant is linear).
  void jacobian(double cj, sunindextype* colPtr, sunindextype* rowIdx, double* values) const {
    if (s.continuous) {
      colPtr[0] = 0;
      colPtr[1] = 2;
      colPtr[2] = 4;
      rowIdx[0] = 0;
      values[0] = cj * s.T + 1.0 + s.K * s.kp;
      rowIdx[1] = 1;
      values[1] = 1.0;
      rowIdx[2] = 0;
      values[2] = -s.K * s.ki;
      rowIdx[3] = 1;
      values[3] = cj;
    } else {
      colPtr[0] = 0;
      colPtr[1] = 1;
      rowIdx[0] = 0;
      values[0] = cj * s.T + 1.0;
    }
  }

  // y' consistent with y (the plant is an ODE in disguise).
  void derivatives(double t, const double* y, double* yp) const {
    const double d = s.d0 * std::sin(s.w * t);
    if (s.continuous) {
      const double err = s.r - y[0];
      yp[0] = (s.K * (s.kp * err + s.ki * y[1]) + d - y[0]) / s.T;
      yp[1] = err;
    } else {
      yp[0] = (s.K * u + d - y[0]) / s.T;
    }
  }
};

int residualFn(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* data) {
  static_cast<const Plant*>(data)->residual(t, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp),
                                            N_VGetArrayPointer(rr));
  return 0;
}

int jacobianFn(sunrealtype, sunrealtype cj, N_Vector, N_Vector, N_Vector, SUNMatrix jac, void* data,
               N_Vector, N_Vector, N_Vector) {
  static_cast<const Plant*>(data)->jacobian(cj, SUNSparseMatrix_IndexPointers(jac),
                                            SUNSparseMatrix_IndexValues(jac),
                                            SUNSparseMatrix_Data(jac));
  return 0;
}

// Largest relative error of the analytic Jacobian against central differences of the
// residual, at a few states and values of cj, checked densely.
int runJacobianCheck(Settings s) {
  constexpr double kTolerance = 1e-6;
  double worst = 0.0;
  for (const bool continuous : {false, true}) {
    s.continuous = continuous;
    Plant plant{s};
    plant.u = 0.7;
    const int n = plant.size();
    for (const double cj : {0.0, 1.0, 1e3}) {
      for (const double x : {0.0, 0.4, 1.3}) {
        std::vector<double> y = {x, 0.2};
        std::vector<double> yp = {0.1, -0.3};
        std::vector<sunindextype> colPtr(n + 1);
        std::vector<sunindextype> rowIdx(plant.nonZeros());
        std::vector<double> values(plant.nonZeros());
        plant.jacobian(cj, colPtr.data(), rowIdx.data(), values.data());
        std::vector<double> dense(static_cast<size_t>(n) * n, 0.0);
        for (int j = 0; j < n; ++j) {
          for (sunindextype k = colPtr[j]; k < colPtr[j + 1]; ++k) {
            dense[static_cast<size_t>(j) * n + rowIdx[k]] += values[k];
          }
        }
        std::vector<double> fPlus(2);
        std::vector<double> fMinus(2);
        for (int j = 0; j < n; ++j) {
          const double h = 1e-6;
          std::vector<double> fd(n, 0.0);
          // d/dy_j, then cj * d/dy'_j.
          for (const bool derivative : {false, true}) {
            std::vector<double>& v = derivative ? yp : y;
            const double v0 = v[j];
            v[j] = v0 + h;
            plant.residual(0.3, y.data(), yp.data(), fPlus.data());
            v[j] = v0 - h;
            plant.residual(0.3, y.data(), yp.data(), fMinus.data());
            v[j] = v0;
            for (int i = 0; i < n; ++i) {
              fd[i] += (derivative ? cj : 1.0) * (fPlus[i] - fMinus[i]) / (2.0 * h);
            }
          }
          for (int i = 0; i < n; ++i) {
            const double a = dense[static_cast<size_t>(j) * n + i];
            const double err = std::abs(a - fd[i]) / std::max({std::abs(a), std::abs(fd[i]), 1.0});
            worst = err > worst || std::isnan(err) ? err : worst;
          }
        }
      }
    }
  }
  const bool ok = worst <= kTolerance;
  std::printf("check-jacobian: system_rel_err=%.3g tol=%.0e %s\n", worst, kTolerance,
              ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

// IDA's counters summed over restarts.
struct Counters {
  long steps = 0;
  long residuals = 0;
  long jacobians = 0;

  void add(void* mem) {
    long v = 0;
    check(IDAGetNumSteps(mem, &v), "IDAGetNumSteps");
    steps += v;
    check(IDAGetNumResEvals(mem, &v), "IDAGetNumResEvals");
    residuals += v;
    check(IDAGetNumJacEvals(mem, &v), "IDAGetNumJacEvals");
    jacobians += v;
  }
};

// Same time up to rounding, as pneumo's driver compares event and output times.
bool sameTime(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }

void simulate(const Settings& s) {
  if (s.output.empty()) throw std::runtime_error("no output file given (-o FILE)");
  if (!(s.interval > 0.0) || !(s.stop > 0.0) || !(s.Ts > 0.0)) {
    throw std::runtime_error("--stop, --interval and --Ts must be positive");
  }
  pneumo::bench::FilePtr out(std::fopen(s.output.c_str(), "w"));
  if (!out) throw std::runtime_error("cannot open " + s.output);

  const auto setupStart = std::chrono::steady_clock::now();
  Plant plant{s};
  const int n = plant.size();
  // Discrete state of the sampled controller, at its start values.
  double held = 0.0;
  double integral = 0.0;
  double sampledErr = 0.0;

  SUNContext rawCtx = nullptr;
  check(SUNContext_Create(nullptr, &rawCtx), "SUNContext_Create");
  pneumo::bench::ContextPtr ctx(rawCtx);
  pneumo::bench::VectorPtr yy(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  pneumo::bench::VectorPtr yp(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  pneumo::bench::VectorPtr id(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  double* y = N_VGetArrayPointer(yy.get());
  double* dy = N_VGetArrayPointer(yp.get());
  // Consistent start: x(0), I(0) = 0, u held at its start value.
  y[0] = s.x0;
  if (s.continuous) y[1] = 0.0;
  plant.u = held;
  plant.derivatives(0.0, y, dy);
  N_VConst(1.0, id.get());

  pneumo::bench::MatrixPtr jac(
      checkPtr(SUNSparseMatrix(n, n, plant.nonZeros(), CSC_MAT, ctx.get()), "SUNSparseMatrix"));
  pneumo::bench::LinearSolverPtr ls(
      checkPtr(SUNLinSol_KLU(yy.get(), jac.get(), ctx.get()), "SUNLinSol_KLU"));
  pneumo::bench::IdaPtr mem(checkPtr(IDACreate(ctx.get()), "IDACreate"));
  check(IDAInit(mem.get(), residualFn, 0.0, yy.get(), yp.get()), "IDAInit");
  check(IDASStolerances(mem.get(), s.rtol, s.atol), "IDASStolerances");
  check(IDASetUserData(mem.get(), &plant), "IDASetUserData");
  check(IDASetId(mem.get(), id.get()), "IDASetId");
  check(IDASetLinearSolver(mem.get(), ls.get(), jac.get()), "IDASetLinearSolver");
  check(IDASetJacFn(mem.get(), jacobianFn), "IDASetJacFn");
  std::string line = "time,x,u,I,err\n";
  const double setupMs = msSince(setupStart);

  const auto simStart = std::chrono::steady_clock::now();
  long rows = 0;
  const auto writeRow = [&](double t) {
    double u = held;
    double integ = integral;
    double err = sampledErr;
    if (s.continuous) {
      err = s.r - y[0];
      integ = y[1];
      u = s.kp * err + s.ki * integ;
    }
    line.clear();
    pneumo::bench::appendNumber(line, t);
    for (const double v : {y[0], u, integ, err}) {
      line += ',';
      pneumo::bench::appendNumber(line, v);
    }
    line += '\n';
    if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
      throw std::runtime_error("write to " + s.output + " failed");
    }
    ++rows;
  };
  if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
    throw std::runtime_error("write to " + s.output + " failed");
  }

  Counters counters;
  // Stop time currently set in IDA (NaN when none), as IdaSolver keeps it.
  double stopTime = std::numeric_limits<double>::quiet_NaN();
  long events = 0;
  long restarts = 0;
  // --learned-restart: the first step for the next restart (0: IDA's estimate), and whether the
  // first step after the current restart is still to be measured.
  double learnedStep = 0.0;
  bool measureFirstStep = false;
  pneumo::bench::VectorPtr errors(checkPtr(N_VClone(yy.get()), "N_VClone"));
  pneumo::bench::VectorPtr weights(checkPtr(N_VClone(yy.get()), "N_VClone"));
  // The controller at a sample instant t; a restart of IDA when the discrete state changed.
  const auto sample = [&](double t) {
    const double err = s.r - y[0];
    const double integ = integral + s.Ts * err;
    const double u = s.kp * err + s.ki * integ;
    const bool changed = err != sampledErr || integ != integral || u != held;
    sampledErr = err;
    integral = integ;
    held = u;
    plant.u = u;
    if (!changed) return;
    ++restarts;
    counters.add(mem.get());
    // The restarts after the first learned one: y' from the plant, no IDACalcIC.
    const bool direct = s.directRestart && s.learnedRestart && t > 0.0 && learnedStep > 0.0;
    if (direct) plant.derivatives(t, y, dy);
    check(IDAReInit(mem.get(), t, yy.get(), yp.get()), "IDAReInit");
    // The sample at t = 0 belongs to the initialisation: pneumo learns from the samples after it.
    if (s.learnedRestart && t > 0.0) {
      check(IDASetInitStep(mem.get(), learnedStep), "IDASetInitStep");
      measureFirstStep = true;
      if (s.directRestart) check(IDASetDeltaCjLSetup(mem.get(), 0.5), "IDASetDeltaCjLSetup");
    }
    stopTime = std::numeric_limits<double>::quiet_NaN();
    const double next = std::min(s.stop, t + s.interval);
    if (next > t && !direct) {
      check(IDACalcIC(mem.get(), IDA_YA_YDP_INIT, next), "IDACalcIC");
      check(IDAGetConsistentIC(mem.get(), yy.get(), yp.get()), "IDAGetConsistentIC");
    }
  };

  const long intervals = std::lround(std::ceil(s.stop / s.interval - 1e-9));
  long nextSample = 0;  // index of the next sample instant, nextSample * Ts
  const auto sampleTime = [&]() { return static_cast<double>(nextSample) * s.Ts; };
  if (!s.continuous) {
    sample(0.0);
    ++events;
    while (sampleTime() <= 1e-12) ++nextSample;
  }
  writeRow(0.0);
  for (long k = 1; k <= intervals;) {
    const double tOut = k == intervals ? s.stop : static_cast<double>(k) * s.interval;
    const double tEvent = s.continuous ? std::numeric_limits<double>::infinity() : sampleTime();
    const bool eventFirst = tEvent <= tOut + 1e-12 * std::max(1.0, std::abs(tOut));
    const double target = eventFirst ? tEvent : tOut;
    const double stopAt = std::min(eventFirst ? tEvent : s.stop, s.stop);
    // IDA keeps a stop time until it reaches it (and after IDAReInit forgets it).
    if (stopAt != stopTime) {
      check(IDASetStopTime(mem.get(), stopAt), "IDASetStopTime");
      stopTime = stopAt;
    }
    sunrealtype tret = 0.0;
    if (measureFirstStep) {
      // One step alone, to learn the next restart's first step from it.
      check(IDASolve(mem.get(), target, &tret, yy.get(), yp.get(), IDA_ONE_STEP), "IDASolve");
      measureFirstStep = false;
      sunrealtype h = 0.0;
      check(IDAGetLastStep(mem.get(), &h), "IDAGetLastStep");
      check(IDAGetEstLocalErrors(mem.get(), errors.get()), "IDAGetEstLocalErrors");
      check(IDAGetErrWeights(mem.get(), weights.get()), "IDAGetErrWeights");
      const double norm = N_VWrmsNorm(errors.get(), weights.get());
      learnedStep = std::abs(h) * std::clamp(norm > 0.0 ? std::sqrt(0.01 / norm) : 2.0, 0.25, 2.0);
    }
    // Short of the target IDA steps on; past it (the one step above) IDA_NORMAL interpolates.
    if (tret != target)
      check(IDASolve(mem.get(), target, &tret, yy.get(), yp.get(), IDA_NORMAL), "IDASolve");
    if (target == stopAt) stopTime = std::numeric_limits<double>::quiet_NaN();
    if (eventFirst) {
      writeRow(target);
      ++events;
      while (sampleTime() <= target + 1e-12 * std::max(1.0, std::abs(target))) ++nextSample;
      sample(target);
      writeRow(target);
      if (sameTime(tEvent, tOut)) ++k;
    } else {
      writeRow(tOut);
      ++k;
    }
  }
  if (std::fflush(out.get()) != 0) throw std::runtime_error("write to " + s.output + " failed");
  const double simulateMs = msSince(simStart);
  counters.add(mem.get());
  std::printf(
      "handwritten: setup_ms=%.3f simulate_ms=%.3f steps=%ld residuals=%ld jacobians=%ld "
      "rows=%ld events=%ld restarts=%ld\n",
      setupMs, simulateMs, counters.steps, counters.residuals, counters.jacobians, rows, events,
      restarts);
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  pneumo::bench::OptionParser parser("bench_sampled_handwritten");
  parser.add("--T", &s.T, "plant time constant, s");
  parser.add("--K", &s.K, "plant gain");
  parser.add("--Ts", &s.Ts, "sample period, s");
  parser.add("--kp", &s.kp, "proportional gain");
  parser.add("--ki", &s.ki, "integral gain, 1/s");
  parser.add("--r", &s.r, "set point");
  parser.add("--d0", &s.d0, "disturbance amplitude");
  parser.add("--w", &s.w, "disturbance angular frequency, rad/s");
  parser.add("--x0", &s.x0, "plant output at t = 0");
  parser.add("--stop", &s.stop, "stop time, s");
  parser.add("--interval", &s.interval, "output interval, s");
  parser.add("--rtol", &s.rtol, "relative tolerance");
  parser.add("--atol", &s.atol, "absolute tolerance (no nominal scaling)");
  parser.add("-o", &s.output, "output CSV file");
  parser.addFlag("--continuous", &s.continuous,
                 "continuous PI controller (no sampling): ContinuousPlant.mo");
  parser.addFlag("--learned-restart", &s.learnedRestart,
                 "size the first step after a restart as pneumo's default --restart learned");
  parser.addFlag("--direct-restart", &s.directRestart,
                 "with --learned-restart: y' from the plant instead of IDACalcIC and IDA's cj "
                 "bound 0.5 after learned restarts, as pneumo's default");
  parser.addFlag("--check-jacobian", &s.checkJacobian,
                 "compare the analytic Jacobian to finite differences, exit 0/1");
  if (!parser.parse(argc, argv)) return 2;
  try {
    if (s.checkJacobian) return runJacobianCheck(s);
    simulate(s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sampled_handwritten: %s\n", e.what());
    return 1;
  }
  return 0;
}
