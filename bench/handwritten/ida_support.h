// Plumbing shared by the hand-written benchmark programs: SUNDIALS handles, command-line
// options, the IDA + KLU driver with CSV output, and the finite-difference Jacobian check.
//
// A model type M provides:
//   int size() const; int nonZeros() const;
//   std::vector<std::string> names() const; std::vector<double> initialState() const;
//   void rhs(const double* p, double* dpdt) const;        // dp/dt = f(p)
//   void jacobian(const double* p, double cj, sunindextype* colPtr, sunindextype* rowIdx,
//                 double* values) const;                    // CSC of cj I - df/dp
// The DAE handed to IDA is F(t, p, p') = p' - f(p), every unknown differential.
#pragma once

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/sim/serial_kernels.h"
#include "orifice_iso6358.h"

namespace pneumo::bench {

// Owning handles for the SUNDIALS objects, released in reverse order of creation; the free
// functions' return codes cannot be acted on in a destructor.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct IdaDeleter {
  void operator()(void* mem) const { IDAFree(&mem); }
};
struct FileDeleter {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using IdaPtr = std::unique_ptr<void, IdaDeleter>;
using FilePtr = std::unique_ptr<std::FILE, FileDeleter>;

// Throws when a SUNDIALS call returned a failure code.
inline void check(int flag, const char* call) {
  if (flag < 0) {
    throw std::runtime_error(std::string(call) + " failed with code " + std::to_string(flag));
  }
}

// Throws when a SUNDIALS constructor returned null.
template <class T>
T checkPtr(T ptr, const char* call) {
  if (ptr == nullptr) throw std::runtime_error(std::string(call) + " returned null");
  return ptr;
}

// Solver and output settings common to every benchmark program.
struct SolverOptions {
  double stop = 1.0;
  double interval = 1e-3;
  double rtol = 1e-6;
  // Absolute tolerance per unit nominal: IDA gets atol_i = atol * nominal (pneumo's convention).
  double atol = 1e-8;
  double nominal = 1e5;
  // Stop IDA at every output time (IDASetStopTime per output, as pneumo's IdaSolver::advanceTo
  // does) instead of stepping freely and interpolating the outputs.
  bool tstopEachOutput = false;
  std::string output;
  bool checkJacobian = false;
  // Vector arithmetic by pneumo's optimised kernels instead of SUNDIALS' own.
  bool pneumoKernels = false;
};

// Appends the shortest round-trip decimal form of v.
inline void appendNumber(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

// Minimal "--name value" parser over named double, integer and string targets.
class OptionParser {
 public:
  explicit OptionParser(std::string program) : program_(std::move(program)) {}

  void add(const char* name, double* target, const char* help) {
    options_.push_back({name, help, target, nullptr, nullptr, nullptr});
  }
  void add(const char* name, int* target, const char* help) {
    options_.push_back({name, help, nullptr, target, nullptr, nullptr});
  }
  void add(const char* name, std::string* target, const char* help) {
    options_.push_back({name, help, nullptr, nullptr, target, nullptr});
  }
  void addFlag(const char* name, bool* target, const char* help) {
    options_.push_back({name, help, nullptr, nullptr, nullptr, target});
  }

  // Registers the options of SolverOptions and the orifice parameters.
  void addCommon(SolverOptions* s, OrificeParams* o) {
    add("--stop", &s->stop, "stop time, s");
    add("--interval", &s->interval, "output interval, s");
    add("--rtol", &s->rtol, "relative tolerance");
    add("--atol", &s->atol, "absolute tolerance per unit nominal (atol_i = atol * nominal)");
    add("--nominal", &s->nominal, "nominal value of a pressure, Pa");
    add("-o", &s->output, "output CSV file");
    addFlag("--check-jacobian", &s->checkJacobian,
            "compare the analytic Jacobian to finite differences, exit 0/1");
    addFlag("--tstop-each-output", &s->tstopEachOutput,
            "stop IDA at every output time instead of interpolating (pneumo's driver)");
    addFlag("--pneumo-kernels", &s->pneumoKernels,
            "vector arithmetic by pneumo's kernels (engine/sim/serial_kernels.h), not SUNDIALS'");
    add("--C", &o->C, "orifice sonic conductance, m3/(s Pa)");
    add("--b", &o->b, "orifice critical pressure ratio");
    add("--m", &o->m, "orifice subsonic index");
    add("--pr-lam", &o->prLam, "pressure ratio where the laminar branch starts");
    add("--T", &o->T, "gas temperature in volumes and orifices, K");
  }

  // Parses argv; returns false (after printing why) on bad input or --help.
  bool parse(int argc, char** argv) const {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "-h" || arg == "--help") {
        usage(stdout);
        return false;
      }
      const Option* opt = find(arg);
      if (opt == nullptr) {
        std::fprintf(stderr, "%s: unknown option '%s'\n", program_.c_str(), arg.c_str());
        usage(stderr);
        return false;
      }
      if (opt->flag != nullptr) {
        *opt->flag = true;
        continue;
      }
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: option '%s' needs a value\n", program_.c_str(), arg.c_str());
        return false;
      }
      if (!assign(*opt, argv[++i])) {
        std::fprintf(stderr, "%s: bad value '%s' for '%s'\n", program_.c_str(), argv[i],
                     arg.c_str());
        return false;
      }
    }
    return true;
  }

 private:
  struct Option {
    const char* name;
    const char* help;
    double* real;
    int* integer;
    std::string* text;
    bool* flag;
  };

  const Option* find(const std::string& name) const {
    for (const Option& opt : options_) {
      if (name == opt.name) return &opt;
    }
    return nullptr;
  }

  static bool assign(const Option& opt, const char* value) {
    if (opt.text != nullptr) {
      *opt.text = value;
      return true;
    }
    char* end = nullptr;
    if (opt.integer != nullptr) {
      const long v = std::strtol(value, &end, 10);
      if (end == value || *end != '\0' || v < 0 || v > 1000000) return false;
      *opt.integer = static_cast<int>(v);
      return true;
    }
    const double v = std::strtod(value, &end);
    if (end == value || *end != '\0' || !std::isfinite(v)) return false;
    *opt.real = v;
    return true;
  }

  void usage(std::FILE* out) const {
    std::fprintf(out, "usage: %s [options]\n", program_.c_str());
    for (const Option& opt : options_) {
      std::string value;
      if (opt.real != nullptr) appendNumber(value, *opt.real);
      if (opt.integer != nullptr) value = std::to_string(*opt.integer);
      if (opt.text != nullptr) value = *opt.text;
      std::fprintf(out, "  %-18s %s%s%s%s\n", opt.name, opt.help, opt.flag ? "" : " [",
                   opt.flag ? "" : value.c_str(), opt.flag ? "" : "]");
    }
  }

  std::string program_;
  std::vector<Option> options_;
};

// Milliseconds elapsed since a steady_clock time point.
inline double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// IDA residual F = p' - f(p).
template <class Model>
int residualFn(sunrealtype, N_Vector yy, N_Vector yp, N_Vector rr, void* data) {
  const Model& model = *static_cast<const Model*>(data);
  const double* p = N_VGetArrayPointer(yy);
  const double* dp = N_VGetArrayPointer(yp);
  double* r = N_VGetArrayPointer(rr);
  model.rhs(p, r);
  const int n = model.size();
  for (int i = 0; i < n; ++i) r[i] = dp[i] - r[i];
  return 0;
}

// IDA Jacobian dF/dp + cj dF/dp' = cj I - df/dp, pattern and values refilled on every call
// because IDA zeroes the whole sparse matrix before calling it.
template <class Model>
int jacobianFn(sunrealtype, sunrealtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix jac,
               void* data, N_Vector, N_Vector, N_Vector) {
  const Model& model = *static_cast<const Model*>(data);
  model.jacobian(N_VGetArrayPointer(yy), cj, SUNSparseMatrix_IndexPointers(jac),
                 SUNSparseMatrix_IndexValues(jac), SUNSparseMatrix_Data(jac));
  return 0;
}

// Integrates the model with IDA + KLU, writes the CSV and prints the one-line summary.
template <class Model>
void simulate(const Model& model, const SolverOptions& opt) {
  if (opt.output.empty()) throw std::runtime_error("no output file given (-o FILE)");
  if (!(opt.interval > 0.0) || !(opt.stop > 0.0)) {
    throw std::runtime_error("--stop and --interval must be positive");
  }
  // Output file, opened outside the timed setup (truncating an old file is file-system work).
  FilePtr out(std::fopen(opt.output.c_str(), "w"));
  if (!out) throw std::runtime_error("cannot open " + opt.output);

  const auto setupStart = std::chrono::steady_clock::now();
  const int n = model.size();

  // Context and vectors: state, derivative, absolute tolerances, differential ids.
  SUNContext rawCtx = nullptr;
  check(SUNContext_Create(nullptr, &rawCtx), "SUNContext_Create");
  ContextPtr ctx(rawCtx);
  VectorPtr yy(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  VectorPtr yp(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  VectorPtr atol(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  VectorPtr id(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  if (opt.pneumoKernels) {
    for (N_Vector v : {yy.get(), yp.get(), atol.get(), id.get()}) {
      pneumo::sim::useOptimizedSerialKernels(v);
    }
  }

  // Consistent initial values: p(0) given, p'(0) = f(p(0)), so no IDACalcIC.
  const std::vector<double> p0 = model.initialState();
  double* y = N_VGetArrayPointer(yy.get());
  std::copy(p0.begin(), p0.end(), y);
  model.rhs(y, N_VGetArrayPointer(yp.get()));
  N_VConst(opt.atol * opt.nominal, atol.get());
  N_VConst(1.0, id.get());

  // Sparse Jacobian matrix and KLU, created before IDA so they outlive it.
  MatrixPtr jac(
      checkPtr(SUNSparseMatrix(n, n, model.nonZeros(), CSC_MAT, ctx.get()), "SUNSparseMatrix"));
  LinearSolverPtr ls(checkPtr(SUNLinSol_KLU(yy.get(), jac.get(), ctx.get()), "SUNLinSol_KLU"));

  // IDA with the analytic sparse Jacobian and KLU.
  IdaPtr mem(checkPtr(IDACreate(ctx.get()), "IDACreate"));
  check(IDAInit(mem.get(), residualFn<Model>, 0.0, yy.get(), yp.get()), "IDAInit");
  check(IDASVtolerances(mem.get(), opt.rtol, atol.get()), "IDASVtolerances");
  // The callbacks only read the model back through a const pointer.
  check(IDASetUserData(mem.get(), const_cast<Model*>(&model)), "IDASetUserData");
  check(IDASetId(mem.get(), id.get()), "IDASetId");
  check(IDASetLinearSolver(mem.get(), ls.get(), jac.get()), "IDASetLinearSolver");
  check(IDASetJacFn(mem.get(), jacobianFn<Model>), "IDASetJacFn");

  // CSV header.
  std::string line = "time";
  for (const std::string& name : model.names()) line += "," + name;
  line += '\n';
  const double setupMs = msSince(setupStart);

  // Integration and output loop: one row at t = 0 and at every output time; IDA never steps
  // past the stop time, either the end time or, with tstopEachOutput, the next output time.
  const auto simStart = std::chrono::steady_clock::now();
  // Of the simulation time, the time spent formatting and writing rows (as pneumo's write_ms).
  double writeMs = 0.0;
  const auto writeRow = [&](double t) {
    const auto written = std::chrono::steady_clock::now();
    line.clear();
    appendNumber(line, t);
    for (int i = 0; i < n; ++i) {
      line += ',';
      appendNumber(line, y[i]);
    }
    line += '\n';
    if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
      throw std::runtime_error("write to " + opt.output + " failed");
    }
    writeMs += msSince(written);
  };
  if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
    throw std::runtime_error("write to " + opt.output + " failed");
  }
  writeRow(0.0);
  const long outputs = std::lround(opt.stop / opt.interval);
  for (long k = 1; k <= outputs; ++k) {
    const double tout = std::min(static_cast<double>(k) * opt.interval, opt.stop);
    check(IDASetStopTime(mem.get(), opt.tstopEachOutput ? tout : opt.stop), "IDASetStopTime");
    sunrealtype tret = 0.0;
    check(IDASolve(mem.get(), tout, &tret, yy.get(), yp.get(), IDA_NORMAL), "IDASolve");
    writeRow(tout);
  }
  if (std::fflush(out.get()) != 0) throw std::runtime_error("write to " + opt.output + " failed");
  const double simulateMs = msSince(simStart);

  // Counters of the run.
  long steps = 0;
  long residuals = 0;
  long jacobians = 0;
  check(IDAGetNumSteps(mem.get(), &steps), "IDAGetNumSteps");
  check(IDAGetNumResEvals(mem.get(), &residuals), "IDAGetNumResEvals");
  check(IDAGetNumJacEvals(mem.get(), &jacobians), "IDAGetNumJacEvals");
  std::printf(
      "handwritten: setup_ms=%.3f simulate_ms=%.3f write_ms=%.3f steps=%ld residuals=%ld "
      "jacobians=%ld\n",
      setupMs, simulateMs, writeMs, steps, residuals, jacobians);
}

// Larger of two errors, NaN winning so that a NaN fails the check.
inline double worse(double a, double b) { return a >= b || std::isnan(a) ? a : b; }

// Largest relative error of the analytic Jacobian cj I - df/dp (cj = 0) against central
// differences of f, checked densely so entries missing from the pattern are caught too.
template <class Model>
double jacobianError(const Model& model, const std::vector<double>& p) {
  const int n = model.size();
  std::vector<sunindextype> colPtr(n + 1);
  std::vector<sunindextype> rowIdx(model.nonZeros());
  std::vector<double> values(model.nonZeros());
  model.jacobian(p.data(), 0.0, colPtr.data(), rowIdx.data(), values.data());
  // Analytic matrix of df/dp, dense column-major.
  std::vector<double> analytic(static_cast<size_t>(n) * n, 0.0);
  for (int j = 0; j < n; ++j) {
    for (sunindextype k = colPtr[j]; k < colPtr[j + 1]; ++k) {
      analytic[static_cast<size_t>(j) * n + rowIdx[k]] -= values[k];
    }
  }
  // Central differences column by column; errors relative to the column's largest entry.
  double worst = 0.0;
  std::vector<double> x = p;
  std::vector<double> fPlus(n);
  std::vector<double> fMinus(n);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(std::abs(p[j]), 1.0);
    x[j] = p[j] + h;
    model.rhs(x.data(), fPlus.data());
    x[j] = p[j] - h;
    model.rhs(x.data(), fMinus.data());
    x[j] = p[j];
    double scale = 0.0;
    for (int i = 0; i < n; ++i) {
      scale = std::max(scale, std::abs(analytic[static_cast<size_t>(j) * n + i]));
    }
    for (int i = 0; i < n; ++i) {
      const double fd = (fPlus[i] - fMinus[i]) / (2.0 * h);
      const double err = std::abs(fd - analytic[static_cast<size_t>(j) * n + i]);
      worst = worse(worst, err / std::max(scale, 1e-300));
    }
  }
  return worst;
}

// Checks dm/dpa and dm/dpb of one orifice in every regime and both flow directions.
inline double orificeDerivativeError(const OrificeIso6358& orifice) {
  const OrificeParams& prm = orifice.params();
  const double ratios[] = {0.5 * prm.b, prm.b + 0.25 * (prm.prLam - prm.b),
                           prm.b + 0.75 * (prm.prLam - prm.b), prm.prLam + 0.5 * (1.0 - prm.prLam),
                           1.0};
  const double pUp = 5e5;
  double worst = 0.0;
  for (const double pr : ratios) {
    for (const bool forward : {true, false}) {
      const double pa = forward ? pUp : pr * pUp;
      const double pb = forward ? pr * pUp : pUp;
      const OrificeFlow an = orifice.flowAndDerivatives(pa, pb);
      const double h = 1e-6 * pUp;
      const double dPa = (orifice.massFlow(pa + h, pb) - orifice.massFlow(pa - h, pb)) / (2 * h);
      const double dPb = (orifice.massFlow(pa, pb + h) - orifice.massFlow(pa, pb - h)) / (2 * h);
      const double scale = std::max({std::abs(an.dPa), std::abs(an.dPb), 1e-300});
      worst = worse(worst, std::abs(an.mFlow - orifice.massFlow(pa, pb)) / scale / pUp);
      worst = worse(worst, std::abs(an.dPa - dPa) / scale);
      worst = worse(worst, std::abs(an.dPb - dPb) / scale);
    }
  }
  return worst;
}

// Runs both checks; prints the errors and returns the process exit code.
template <class Model>
int runJacobianCheck(const Model& model, const OrificeIso6358& orifice,
                     const std::vector<std::vector<double>>& states) {
  constexpr double kTolerance = 1e-5;
  const double orificeErr = orificeDerivativeError(orifice);
  double systemErr = 0.0;
  for (const std::vector<double>& p : states) {
    systemErr = worse(systemErr, jacobianError(model, p));
  }
  const bool ok = orificeErr <= kTolerance && systemErr <= kTolerance;
  std::printf("check-jacobian: orifice_rel_err=%.3g system_rel_err=%.3g states=%zu tol=%.0e %s\n",
              orificeErr, systemErr, states.size(), kTolerance, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

}  // namespace pneumo::bench
