// The open-loop knee rig of models/KneeRig/KneeRigOpenLoop.mo written by hand against IDA + KLU:
// the same equations (two MPYE-5 spools, four ISO 6358 valve paths, two isothermal DMSP-20
// muscles with the Chou-Hannaford volume and the Tondu-Lopez force, two end fittings on
// elastic cables, the shank) reduced to 12 states with an analytic sparse Jacobian. The flexor
// valve is at 7 V from 0.5 s to 1.5 s, otherwise both at 5 V; IDA restarts at both switches.
// Writes time, rig.shank.phi, rig.flexor.p and rig.extensor.p with the rows pneumo writes
// (both sides of each switch), and prints one summary line.
//
// The branches that do not switch in this run (cables going slack, end stops, braid lock)
// are kept as plain conditionals without events, as in pneumo they are events that never fire.
#include <array>

#include "ida_support.h"

namespace pneumo::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Air, supply and exhaust.
constexpr double kRgas = 287.05, kTgas = 293.15, kPsupply = 7e5, kPexhaust = 101325;
// MPYE-5-M5-010-B path (Pneumo.Valves.PartialProportionalValve defaults).
constexpr double kQn = 100.0 / 60000.0, kB = 0.3, kM = 0.5, kLeak = 0.002, kOverlap = 0.02;
constexpr double kWspool = 2 * kPi * 125, kZeta = 0.7;
// DMSP-20-200N (Pneumo.Actuators.Data.DMSP20_200N; its alpha0 uses this value of pi).
constexpr double kAlpha0 = 25.3 * 3.14159265358979 / 180, kR0 = 0.010, kL0 = 0.2, kKtl = 1.446;
constexpr double kVdead = 5e-6, kEpsMax = 0.25, kPamb = 101325, kKstop = 1e6, kDstop = 1e3;
// Cables, fittings, pulley and shank (KneeRig.mo, Pneumo.Mechanics).
constexpr double kKcable = 2e6, kDcable = 200, kMend = 0.05, kRpulley = 0.03;
constexpr double kMshank = 0.061 * 75, kLshank = 0.246 * 1.8, kDjoint = 0.1, kG = 9.80665;

// State layout: per side (0 flexor, 1 extensor) spool x, v, pressure, fitting s, u; then phi, w.
constexpr int kSide = 5, kPhi = 10, kW = 11, kN = 12;
constexpr int X = 0, V = 1, P = 2, S = 3, U = 4;

struct Side {
  double sense, sTaut;
};

class KneeRig {
 public:
  KneeRig() : orifice_(orificeParams()) {
    const double c2 = std::cos(kAlpha0) * std::cos(kAlpha0),
                 s2 = std::sin(kAlpha0) * std::sin(kAlpha0);
    c2_ = c2;
    s2_ = s2;
    aTL_ = 3 / (std::tan(kAlpha0) * std::tan(kAlpha0));
    bTL_ = 1 / s2;
    v0_ = kPi * kR0 * kR0 * kL0;
    epsLock_ = 1 - 1 / std::cos(kAlpha0);
    jShank_ = kMshank * std::pow(0.735 * kLshank, 2);
    mgl_ = kMshank * 0.606 * kLshank * kG;
    side_[0] = {1.0, 0.03 * kL0};    // flexor: -eps_flexor0 L0
    side_[1] = {-1.0, -0.15 * kL0};  // extensor: -eps_extensor0 L0
    buildPattern();
  }

  int size() const { return kN; }
  int nonZeros() const { return static_cast<int>(rowIdx_.size()); }
  void setCommands(double uFlexor, double uExtensor) {
    xCmd_[0] = std::clamp((uFlexor - 5) / 5, -1.0, 1.0);
    xCmd_[1] = std::clamp((uExtensor - 5) / 5, -1.0, 1.0);
  }

  // Released from rest at theta0, both muscles at p0, each fitting where its cable carries the
  // muscle's pull (Newton on the fitting's force balance).
  std::vector<double> initialState(double theta0, double p0) const {
    std::vector<double> y(kN, 0.0);
    y[kPhi] = theta0;
    for (int i = 0; i < 2; ++i) {
      double* q = &y[i * kSide];
      q[X] = xCmd_[i];
      q[P] = p0;
      q[S] = side_[i].sTaut - side_[i].sense * kRpulley * theta0 - 1e-4;
      for (int it = 0; it < 50; ++it) {
        const Forces f = forces(i, y.data());
        const double g = f.cable - f.muscle, dg = f.cableDs - f.muscleDs;
        q[S] -= g / dg;
      }
    }
    return y;
  }

  // dy/dt = f(y), and the Jacobian df/dy densely (row-major) when jac is given.
  void rhs(const double* y, double* dy, double* jac) const {
    if (jac) std::fill(jac, jac + kN * kN, 0.0);
    const auto J = [&](int r, int c) -> double& { return jac[r * kN + c]; };
    double torque = 0, dTorque[kN] = {};
    for (int i = 0; i < 2; ++i) {
      const int o = i * kSide;
      const double* q = y + o;
      double* dq = dy + o;
      // Spool: second order towards its command.
      dq[X] = q[V];
      dq[V] = kWspool * kWspool * (xCmd_[i] - q[X]) - 2 * kZeta * kWspool * q[V];
      // Valve paths: supply to A scaled by a+, A to exhaust by a-.
      double dAplus = 0, dAminus = 0;
      const double aPlus = opening(q[X], &dAplus), aMinus = opening(-q[X], &dAminus);
      dAminus = -dAminus;
      const OrificeFlow in = orifice_.flowAndDerivatives(kPsupply, q[P]);
      const OrificeFlow out = orifice_.flowAndDerivatives(q[P], kPexhaust);
      const double mdot = aPlus * in.mFlow - aMinus * out.mFlow;
      const double dMdotDx = dAplus * in.mFlow - dAminus * out.mFlow;
      const double dMdotDp = aPlus * in.dPb - aMinus * out.dPa;
      // Chamber: V dp/dt = R T mdot - p dV/dt, with V and dV/dt from the contraction.
      const double eps = -q[S] / kL0, epsDot = -q[U] / kL0;
      double g = 0, g1 = 0, g2 = 0;
      volumeLaw(eps, &g, &g1, &g2);
      const double vol = kVdead + v0_ * g, dVdt = v0_ * g1 * epsDot;
      dq[P] = (kRgas * kTgas * mdot - q[P] * dVdt) / vol;
      // Fitting: m du/dt = cable tension - muscle force.
      const Forces f = forces(i, y);
      dq[S] = q[U];
      dq[U] = (f.cable - f.muscle) / kMend;
      torque += side_[i].sense * kRpulley * f.cable;
      if (jac) {
        J(o + X, o + V) = 1;
        J(o + V, o + X) = -kWspool * kWspool;
        J(o + V, o + V) = -2 * kZeta * kWspool;
        // d(dp/dt): eps = -s/L0, eps_dot = -u/L0; dV/ds = -V0 g'/L0.
        const double dVol = -v0_ * g1 / kL0;
        const double dDVdtDs = -v0_ * g2 / kL0 * epsDot, dDVdtDu = -v0_ * g1 / kL0;
        J(o + P, o + X) = kRgas * kTgas * dMdotDx / vol;
        J(o + P, o + P) = (kRgas * kTgas * dMdotDp - dVdt) / vol;
        J(o + P, o + S) = -q[P] * dDVdtDs / vol - dq[P] * dVol / vol;
        J(o + P, o + U) = -q[P] * dDVdtDu / vol;
        J(o + S, o + U) = 1;
        J(o + U, o + P) = -f.muscleDp / kMend;
        J(o + U, o + S) = (f.cableDs - f.muscleDs) / kMend;
        J(o + U, o + U) = (f.cableDu - f.muscleDu) / kMend;
        J(o + U, kPhi) = f.cableDphi / kMend;
        J(o + U, kW) = f.cableDw / kMend;
        const double lever = side_[i].sense * kRpulley;
        dTorque[o + S] += lever * f.cableDs;
        dTorque[o + U] += lever * f.cableDu;
        dTorque[kPhi] += lever * f.cableDphi;
        dTorque[kW] += lever * f.cableDw;
      }
    }
    // Shank: J dw/dt = torque of the cables - gravity - friction.
    dy[kPhi] = y[kW];
    dy[kW] = (torque - mgl_ * std::sin(y[kPhi]) - kDjoint * y[kW]) / jShank_;
    if (jac) {
      J(kPhi, kW) = 1;
      for (int c = 0; c < kN; ++c) J(kW, c) = dTorque[c] / jShank_;
      J(kW, kPhi) -= mgl_ * std::cos(y[kPhi]) / jShank_;
      J(kW, kW) -= kDjoint / jShank_;
    }
  }

  void rhs(const double* y, double* dy) const { rhs(y, dy, nullptr); }

  // CSC of cj I - df/dy on the fixed pattern.
  void jacobian(const double* y, double cj, sunindextype* colPtr, sunindextype* rowIdx,
                double* values) const {
    std::array<double, kN> dy{};
    std::array<double, kN * kN> dense{};
    rhs(y, dy.data(), dense.data());
    for (int c = 0; c <= kN; ++c) colPtr[c] = colPtr_[c];
    for (std::size_t k = 0; k < rowIdx_.size(); ++k) {
      const int r = rowIdx_[k], c = colOf_[k];
      rowIdx[k] = r;
      values[k] = (r == c ? cj : 0.0) - dense[r * kN + c];
    }
  }

 private:
  struct Forces {
    double muscle, muscleDp, muscleDs, muscleDu;
    double cable, cableDs, cableDu, cableDphi, cableDw;
  };

  static OrificeParams orificeParams() {
    OrificeParams p;
    p.C = kQn / (7e5 * std::pow(1 - std::pow((6.0 / 7.0 - kB) / (1 - kB), 2), kM));
    p.b = kB;
    p.m = kM;
    p.prLam = 0.999;
    p.T = kTgas;
    return p;
  }

  // Relative opening leak + (1 - leak) clamp((x - overlap)/(1 - overlap), 0, 1) and d/dx.
  static double opening(double x, double* d) {
    const double z = (x - kOverlap) / (1 - kOverlap);
    *d = z > 0 && z < 1 ? (1 - kLeak) / (1 - kOverlap) : 0.0;
    return kLeak + (1 - kLeak) * std::clamp(z, 0.0, 1.0);
  }

  // Chou-Hannaford volume factor (1 - e)(1 - c^2 (1 - e)^2)/s^2 and its first two derivatives,
  // zero beyond the braid lock.
  void volumeLaw(double eps, double* g, double* g1, double* g2) const {
    if (eps <= epsLock_) {
      *g = *g1 = *g2 = 0;
      return;
    }
    const double a = 1 - eps;
    *g = a * (1 - c2_ * a * a) / s2_;
    *g1 = (3 * c2_ * a * a - 1) / s2_;
    *g2 = -6 * c2_ * a / s2_;
  }

  // Muscle force pulling its fitting back and cable tension pulling it on, with derivatives.
  Forces forces(int i, const double* y) const {
    const double* q = y + i * kSide;
    Forces f{};
    const double eps = -q[S] / kL0, xDot = -q[U];
    // Tondu-Lopez force on the gauge pressure, never pushing.
    const double gauge = std::max(q[P] - kPamb, 0.0);
    const double shape = aTL_ * std::pow(1 - kKtl * eps, 2) - bTL_;
    const double area = kPi * kR0 * kR0;
    const double model = area * gauge * shape;
    if (model > 0) {
      f.muscle = model;
      f.muscleDp = q[P] > kPamb ? area * shape : 0.0;
      f.muscleDs = area * gauge * aTL_ * 2 * (1 - kKtl * eps) * (-kKtl) * (-1 / kL0);
    }
    // End stops: beyond the stroke (pushing) and beyond the braid lock (pulling).
    if (eps > kEpsMax) {
      const double stop = kKstop * kL0 * (eps - kEpsMax) + kDstop * xDot;
      if (stop > 0) {
        f.muscle -= stop;
        f.muscleDs -= -kKstop;
        f.muscleDu -= -kDstop;
      }
    } else if (eps < epsLock_) {
      const double stop = kKstop * kL0 * (eps - epsLock_) + kDstop * xDot;
      if (stop < 0) {
        f.muscle -= stop;
        f.muscleDs -= -kKstop;
        f.muscleDu -= -kDstop;
      }
    }
    // Elastic, damped cable that only pulls.
    const double sense = side_[i].sense;
    const double stretch = side_[i].sTaut - q[S] - sense * kRpulley * y[kPhi];
    const double rate = -q[U] - sense * kRpulley * y[kW];
    const double pull = kKcable * stretch + kDcable * rate;
    if (stretch >= 0 && pull > 0) {
      f.cable = pull;
      f.cableDs = -kKcable;
      f.cableDu = -kDcable;
      f.cableDphi = -kKcable * sense * kRpulley;
      f.cableDw = -kDcable * sense * kRpulley;
    }
    return f;
  }

  // Structural nonzeros of cj I - df/dy, column by column.
  void buildPattern() {
    bool nz[kN][kN] = {};
    for (int i = 0; i < kN; ++i) nz[i][i] = true;
    for (int s = 0; s < 2; ++s) {
      const int o = s * kSide;
      const auto set = [&](int r, int c) { nz[r][c] = true; };
      set(o + X, o + V);
      set(o + V, o + X);
      for (int c : {o + X, o + P, o + S, o + U}) set(o + P, c);
      set(o + S, o + U);
      for (int c : {o + P, o + S, o + U, kPhi, kW}) set(o + U, c);
      set(kW, o + S);
      set(kW, o + U);
    }
    nz[kPhi][kW] = true;
    nz[kW][kPhi] = true;
    colPtr_.assign(kN + 1, 0);
    for (int c = 0; c < kN; ++c) {
      for (int r = 0; r < kN; ++r) {
        if (!nz[r][c]) continue;
        rowIdx_.push_back(r);
        colOf_.push_back(c);
      }
      colPtr_[c + 1] = static_cast<int>(rowIdx_.size());
    }
  }

  OrificeIso6358 orifice_;
  std::array<Side, 2> side_{};
  std::array<double, 2> xCmd_{};
  double c2_ = 0, s2_ = 0, aTL_ = 0, bTL_ = 0, v0_ = 0, epsLock_ = 0, jShank_ = 0, mgl_ = 0;
  std::vector<int> colPtr_, rowIdx_, colOf_;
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
  bool checkJac = false;
  OptionParser parser("bench_knee_openloop_handwritten");
  parser.add("--stop", &stop, "stop time, s");
  parser.add("--interval", &interval, "output interval, s");
  parser.add("--rtol", &rtol, "relative tolerance");
  parser.add("--atol", &atol, "absolute tolerance per unit nominal");
  parser.add("-o", &output, "output CSV file");
  parser.addFlag("--check-jacobian", &checkJac,
                 "compare the analytic Jacobian to finite differences, exit 0/1");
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
  const auto writeRow = [&](double t) {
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
      "handwritten: setup_ms=%.3f simulate_ms=%.3f steps=%ld residuals=%ld jacobians=%ld "
      "err_test_fails=%ld conv_fails=%ld\n",
      setupMs, simulateMs, steps, residuals, jacobians, errTestFails, convFails);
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
