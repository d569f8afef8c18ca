// The open-loop knee rig of models/KneeRig/KneeRigOpenLoop.mo written by hand against IDA + KLU:
// the same equations (knee_plant.h: two MPYE-5 spools, four ISO 6358 valve paths, two isothermal
// DMSP-20 muscles with the Chou-Hannaford volume and the Tondu-Lopez force, two end fittings on
// elastic cables, the shank) reduced to 12 states with an analytic sparse Jacobian. The flexor
// valve is at 7 V from 0.5 s to 1.5 s, otherwise both at 5 V; IDA restarts at both switches.
// Writes time, rig.shank.phi, rig.flexor.p and rig.extensor.p with the rows pneumo writes
// (both sides of each switch), and prints one summary line.
//
// The branches that do not switch in this run (cables going slack, end stops, braid lock)
// are kept as plain conditionals without events, as in pneumo they are events that never fire.
#include <array>

#include "ida_support.h"
#include "knee_plant.h"

namespace pneumo::bench {
namespace {

using namespace knee;

// The spool commands held between the valve switches (no dependence on the pressure).
struct HeldCommands {
  static constexpr bool kFollowsPressure = false;
  std::array<double, 2> x{};
  double operator()(int side, double, double* d) const {
    *d = 0.0;
    return x[side];
  }
};

// The plant for IDA: its residual and CSC Jacobian (ida_support.h), valve voltages as commands.
class KneeRig : public KneePlant<HeldCommands> {
 public:
  int size() const { return kN; }
  int nonZeros() const { return static_cast<int>(rowIdx().size()); }
  void setCommands(double uFlexor, double uExtensor) {
    command().x[0] = std::clamp((uFlexor - 5) / 5, -1.0, 1.0);
    command().x[1] = std::clamp((uExtensor - 5) / 5, -1.0, 1.0);
  }

  // Released from rest at theta0, both muscles at p0.
  std::vector<double> initialState(double theta0, double p0) const {
    std::vector<double> y(kN, 0.0);
    KneePlant::initialState(theta0, p0, y.data());
    return y;
  }

  using KneePlant::rhs;
  void rhs(const double* y, double* dy) const { rhs(y, dy, nullptr); }

  // CSC of cj I - df/dy on the fixed pattern.
  void jacobian(const double* y, double cj, sunindextype* colPtrOut, sunindextype* rowIdxOut,
                double* values) const {
    std::array<double, kN> dy{};
    std::array<double, kN * kN> dense{};
    rhs(y, dy.data(), dense.data());
    for (int c = 0; c <= kN; ++c) colPtrOut[c] = colPtr()[c];
    for (std::size_t k = 0; k < rowIdx().size(); ++k) {
      const int r = rowIdx()[k], c = colOf()[k];
      rowIdxOut[k] = r;
      values[k] = (r == c ? cj : 0.0) - dense[r * kN + c];
    }
  }
};

// Nominal values as pneumo scales its absolute tolerances (spool 1, pressure 1e5 Pa,
// fitting 0.1 m and 0.1 m/s, angle 1 rad and 1 rad/s).
std::vector<double> nominals() {
  std::vector<double> n(kN, 1.0);
  for (int i = 0; i < 2; ++i) {
    n[i * kSide + P] = 1e5;
    n[i * kSide + S] = 0.1;
    n[i * kSide + U] = 0.1;
  }
  return n;
}

int run(int argc, char** argv) {
  double stop = 20, interval = 0.005, rtol = 1e-6, atol = 1e-6;
  std::string output;
  bool checkJac = false, pneumoKernels = false;
  OptionParser parser("bench_knee_openloop_handwritten");
  parser.add("--stop", &stop, "stop time, s");
  parser.add("--interval", &interval, "output interval, s");
  parser.add("--rtol", &rtol, "relative tolerance");
  parser.add("--atol", &atol, "absolute tolerance per unit nominal");
  parser.add("-o", &output, "output CSV file");
  parser.addFlag("--check-jacobian", &checkJac,
                 "compare the analytic Jacobian to finite differences, exit 0/1");
  parser.addFlag("--pneumo-kernels", &pneumoKernels,
                 "vector arithmetic by pneumo's kernels (engine/sim/serial_kernels.h), not SUNDIALS'");
  if (!parser.parse(argc, argv)) return 2;

  KneeRig rig;
  rig.setCommands(5, 5);
  const std::vector<double> y0 = rig.initialState(10 * kPi / 180, 2.5e5);
  if (checkJac) {
    double worst = jacobianError(rig, y0);
    std::vector<double> y = y0;
    y[0] = 0.4;  // spool open: the metered branch
    y[P] = 4e5;
    y[kSide + P] = 1.5e5;
    worst = std::max(worst, jacobianError(rig, y));
    std::printf("jacobian: max relative error %.3e\n", worst);
    return worst < 1e-5 ? 0 : 1;
  }
  if (output.empty()) throw std::runtime_error("no output file given (-o FILE)");
  FilePtr out(std::fopen(output.c_str(), "w"));
  if (!out) throw std::runtime_error("cannot open " + output);

  const auto setupStart = std::chrono::steady_clock::now();
  SUNContext rawCtx = nullptr;
  check(SUNContext_Create(nullptr, &rawCtx), "SUNContext_Create");
  ContextPtr ctx(rawCtx);
  VectorPtr yy(checkPtr(N_VNew_Serial(kN, ctx.get()), "N_VNew_Serial"));
  VectorPtr yp(checkPtr(N_VNew_Serial(kN, ctx.get()), "N_VNew_Serial"));
  VectorPtr atolv(checkPtr(N_VNew_Serial(kN, ctx.get()), "N_VNew_Serial"));
  VectorPtr id(checkPtr(N_VNew_Serial(kN, ctx.get()), "N_VNew_Serial"));
  if (pneumoKernels) {
    for (N_Vector v : {yy.get(), yp.get(), atolv.get(), id.get()}) {
      pneumo::sim::useOptimizedSerialKernels(v);
    }
  }
  double* y = N_VGetArrayPointer(yy.get());
  std::copy(y0.begin(), y0.end(), y);
  rig.rhs(y, N_VGetArrayPointer(yp.get()));
  const std::vector<double> nominal = nominals();
  for (int i = 0; i < kN; ++i) N_VGetArrayPointer(atolv.get())[i] = atol * nominal[i];
  N_VConst(1.0, id.get());
  MatrixPtr jac(
      checkPtr(SUNSparseMatrix(kN, kN, rig.nonZeros(), CSC_MAT, ctx.get()), "SUNSparseMatrix"));
  LinearSolverPtr ls(checkPtr(SUNLinSol_KLU(yy.get(), jac.get(), ctx.get()), "SUNLinSol_KLU"));
  IdaPtr mem(checkPtr(IDACreate(ctx.get()), "IDACreate"));
  check(IDAInit(mem.get(), residualFn<KneeRig>, 0.0, yy.get(), yp.get()), "IDAInit");
  check(IDASVtolerances(mem.get(), rtol, atolv.get()), "IDASVtolerances");
  check(IDASetUserData(mem.get(), &rig), "IDASetUserData");
  check(IDASetId(mem.get(), id.get()), "IDASetId");
  check(IDASetLinearSolver(mem.get(), ls.get(), jac.get()), "IDASetLinearSolver");
  check(IDASetJacFn(mem.get(), jacobianFn<KneeRig>), "IDASetJacFn");
  const double setupMs = msSince(setupStart);

  // Output rows as pneumo writes them: every interval, and both sides of each switch.
  std::string line = "time,rig.shank.phi,rig.flexor.p,rig.extensor.p\n";
  // Of the simulation time, the time spent formatting and writing rows (as pneumo's write_ms).
  double writeMs = 0.0;
  const auto writeRow = [&](double t) {
    const auto written = std::chrono::steady_clock::now();
    line.clear();
    appendNumber(line, t);
    for (int k : {kPhi, P, kSide + P}) {
      line += ',';
      appendNumber(line, y[k]);
    }
    line += '\n';
    if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
      throw std::runtime_error("write to " + output + " failed");
    }
    writeMs += msSince(written);
  };
  const auto simStart = std::chrono::steady_clock::now();
  if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) {
    throw std::runtime_error("write to " + output + " failed");
  }
  writeRow(0.0);
  // IDA's counters start again at every IDAReInit: the totals add up each segment's.
  long steps = 0, residuals = 0, jacobians = 0, errTestFails = 0, convFails = 0;
  auto addCounters = [&] {
    long v = 0;
    check(IDAGetNumSteps(mem.get(), &v), "IDAGetNumSteps");
    steps += v;
    check(IDAGetNumResEvals(mem.get(), &v), "IDAGetNumResEvals");
    residuals += v;
    check(IDAGetNumJacEvals(mem.get(), &v), "IDAGetNumJacEvals");
    jacobians += v;
    check(IDAGetNumErrTestFails(mem.get(), &v), "IDAGetNumErrTestFails");
    errTestFails += v;
    check(IDAGetNumNonlinSolvConvFails(mem.get(), &v), "IDAGetNumNonlinSolvConvFails");
    convFails += v;
  };
  const std::array<double, 2> switches = {0.5, 1.5};
  std::size_t next = 0;
  const long outputs = std::lround(stop / interval);
  for (long k = 1; k <= outputs; ++k) {
    const double tout = std::min(static_cast<double>(k) * interval, stop);
    const double segmentEnd = next < switches.size() ? std::min(switches[next], stop) : stop;
    check(IDASetStopTime(mem.get(), segmentEnd), "IDASetStopTime");
    sunrealtype tret = 0.0;
    check(IDASolve(mem.get(), std::min(tout, segmentEnd), &tret, yy.get(), yp.get(), IDA_NORMAL),
          "IDASolve");
    if (next < switches.size() && std::abs(tret - switches[next]) < 1e-12) {
      // The command switches: left-limit row, new command, restart, right-limit row.
      writeRow(tret);
      rig.setCommands(tret >= 0.5 && tret < 1.5 ? 7 : 5, 5);
      rig.rhs(y, N_VGetArrayPointer(yp.get()));
      addCounters();
      check(IDAReInit(mem.get(), tret, yy.get(), yp.get()), "IDAReInit");
      ++next;
      writeRow(tret);
      // Off the output grid, the output time still lies ahead.
      if (std::abs(tout - tret) > 1e-12) --k;
      continue;
    }
    writeRow(tout);
  }
  if (std::fflush(out.get()) != 0) throw std::runtime_error("write to " + output + " failed");
  const double simulateMs = msSince(simStart);
  addCounters();
  std::printf(
      "handwritten: setup_ms=%.3f simulate_ms=%.3f write_ms=%.3f steps=%ld residuals=%ld "
      "jacobians=%ld err_test_fails=%ld conv_fails=%ld\n",
      setupMs, simulateMs, writeMs, steps, residuals, jacobians, errTestFails, convFails);
  return 0;
}

}  // namespace
}  // namespace pneumo::bench

int main(int argc, char** argv) {
  try {
    return pneumo::bench::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_knee_openloop_handwritten: %s\n", e.what());
    return 1;
  }
}
