// The knee rig under EPSMC of models/KneeRig/KneeRigEPSMC.mo written by hand as a fixed-step
// program (bench/run_codegen.sh): the plant's equations of bench/handwritten/
// knee_openloop_handwritten.cpp (two MPYE-5 spools, four ISO 6358 valve paths, two isothermal
// DMSP-20 muscles, two end fittings on elastic cables, the shank) as an ODE of 12 states with its
// analytic Jacobian, the spool commands from the allocation's inner pressure loops (continuous in
// the chamber pressures), and the controller of knee_epsmc_handwritten.h sampled every 1 ms.
//
// The integration is the generated code's: runtime/fixed_step.h's FixedStepDae on
// F = y' - f(y) with the options the generated Model sets (STEP_OPTIONS_FILE: its
// `options.X = V;` lines, extracted by the script; without it the runtime's defaults), a dense LU
// (runtime/linear_solve.h), the step split into SUBSTEPS; after each sample y' = f(y) (the
// exact consistent restart of an ODE) and the scheme restarted, as the generated code projects
// and restarts after its events. The branches that switch (slack cable, end stops, braid lock)
// are plain conditionals, as in the open-loop program.
//
// usage: knee_rig_handwritten_step [STEPS] [SUBSTEPS] [--record FILE]
//   --record FILE   no timing: run STEPS steps and write the knee angle after each to FILE
// Prints the line of step_clock.h (checksum: the sum of the knee angles over the timed steps).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "knee_epsmc_handwritten.h"
#include "orifice_iso6358.h"
#include "runtime/fixed_step.h"
#include "runtime/linear_solve.h"
#include "step_clock.h"

namespace pneumo::bench {
namespace {

constexpr double kPi = kKneePi;
// Air, supply and exhaust.
constexpr double kRgas = 287.05, kTgas = 293.15, kPsupply = 7e5, kPexhaust = 101325;
// MPYE-5-M5-010-B path (Pneumo.Valves.PartialProportionalValve defaults).
constexpr double kQn = 100.0 / 60000.0, kB = 0.3, kM = 0.5, kLeak = 0.002, kOverlap = 0.02;
constexpr double kWspool = 2 * kPi * 125, kZeta = 0.7, kUclosed = 5, kUspan = 5;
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

// The plant with the pressure set points of the allocation held between samples.
class KneeRigPlant {
 public:
  KneeRigPlant() : orifice_(orificeParams()) {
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

  const int* colPtr() const { return colPtr_.data(); }
  const int* rowIdx() const { return rowIdx_.data(); }
  void setSetPoints(double flexor, double extensor) {
    pSet_[0] = flexor;
    pSet_[1] = extensor;
  }

  // At rest at theta0, both muscles at p0, each spool at its command, each fitting where its
  // cable carries the muscle's pull (KneeRig.mo's initial equations).
  void initialState(double theta0, double p0, double* y) const {
    std::fill(y, y + kN, 0.0);
    y[kPhi] = theta0;
    for (int i = 0; i < 2; ++i) {
      double* q = &y[i * kSide];
      q[P] = p0;
      double dCmd = 0.0;
      q[X] = command(i, p0, &dCmd);
      q[S] = side_[i].sTaut - side_[i].sense * kRpulley * theta0 - 1e-4;
      for (int it = 0; it < 50; ++it) {
        const Forces f = forces(i, y);
        q[S] -= (f.cable - f.muscle) / (f.cableDs - f.muscleDs);
      }
    }
  }

  // dy/dt = f(y), and df/dy densely (row-major) when jac is given.
  void rhs(const double* y, double* dy, double* jac) const {
    if (jac) std::fill(jac, jac + kN * kN, 0.0);
    const auto J = [&](int r, int c) -> double& { return jac[r * kN + c]; };
    double torque = 0, dTorque[kN] = {};
    for (int i = 0; i < 2; ++i) {
      const int o = i * kSide;
      const double* q = y + o;
      double* dq = dy + o;
      // Spool: second order towards its command from the inner pressure loop.
      double dCmd = 0.0;
      const double xCmd = command(i, q[P], &dCmd);
      dq[X] = q[V];
      dq[V] = kWspool * kWspool * (xCmd - q[X]) - 2 * kZeta * kWspool * q[V];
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
        J(o + V, o + P) = kWspool * kWspool * dCmd;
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

  // F(t, y, y') = y' - f(y) and dF/dy + cj dF/dy' = cj I - df/dy on the CSC pattern, for
  // FixedStepDae.
  void residual(double, const double* y, const double* yp, double* r) {
    rhs(y, r, nullptr);
    for (int i = 0; i < kN; ++i) r[i] = yp[i] - r[i];
  }
  void jacobian(double, const double* y, const double*, double cj, double* values) {
    rhs(y, dy_.data(), dense_.data());
    for (std::size_t k = 0; k < rowIdx_.size(); ++k) {
      const int r = rowIdx_[k], c = colOf_[k];
      values[k] = (r == c ? cj : 0.0) - dense_[static_cast<std::size_t>(r * kN + c)];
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

  // Spool command of side i at chamber pressure p: the inner loop's voltage
  // clamp(5 + kv (p_set - p), 0, 10) as clamp((u - 5)/5, -1, 1); d/dp in *d.
  double command(int i, double p, double* d) const {
    const double voltage = KneeEpsmc::valveVoltage(pSet_[i], p);
    const double unclamped = kUclosed + KneeEpsmc::kKv * (pSet_[i] - p);
    const double x = std::min(1.0, std::max(-1.0, (voltage - kUclosed) / kUspan));
    *d =
        unclamped > 0.0 && unclamped < 10.0 && x > -1.0 && x < 1.0 ? -KneeEpsmc::kKv / kUspan : 0.0;
    return x;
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
      set(o + V, o + P);
      for (int c : {o + X, o + P, o + S, o + U}) set(o + P, c);
      set(o + S, o + U);
      for (int c : {o + P, o + S, o + U, kPhi, kW}) set(o + U, c);
      set(kW, o + S);
      set(kW, o + U);
    }
    nz[kPhi][kW] = true;
    nz[kW][kPhi] = true;
    colPtr_.fill(0);
    for (int c = 0; c < kN; ++c) {
      for (int r = 0; r < kN; ++r) {
        if (!nz[r][c]) continue;
        rowIdx_.push_back(r);
        colOf_.push_back(c);
      }
      colPtr_[static_cast<std::size_t>(c + 1)] = static_cast<int>(rowIdx_.size());
    }
  }

  OrificeIso6358 orifice_;
  std::array<Side, 2> side_{};
  std::array<double, 2> pSet_{};
  double c2_ = 0, s2_ = 0, aTL_ = 0, bTL_ = 0, v0_ = 0, epsLock_ = 0, jShank_ = 0, mgl_ = 0;
  std::array<int, kN + 1> colPtr_{};
  std::vector<int> rowIdx_, colOf_;
  std::array<double, kN> dy_{};
  std::array<double, kN * kN> dense_{};
};

// The generated Model's integrator options.
void generatedOptions(pneumo::rt::StepOptions& options) {
  (void)options;
#ifdef STEP_OPTIONS_FILE
#include STEP_OPTIONS_FILE
#endif
}

// Upper bound of the pattern's entries (diagonal plus the couplings of buildPattern).
constexpr int kMaxNonZeros = kN * kN;
constexpr std::array<bool, kN> kDifferential = {true, true, true, true, true, true,
                                                true, true, true, true, true, true};
// Nominal sizes for the convergence check: spool 1, pressure 1e5 Pa, fitting 0.1 m and
// 0.1 m/s, angle 1 rad and 1 rad/s.
constexpr std::array<double, kN> kScale = {1, 1, 1e5, 0.1, 0.1, 1, 1, 1e5, 0.1, 0.1, 1, 1};

// Controller and plant stepped as the generated Model steps: substeps per step, the controller's
// sample at the end of every step.
class KneeRigStep {
 public:
  explicit KneeRigStep(int substeps)
      : substeps_(std::clamp(substeps, 1, 64)),
        lu_(plant_.colPtr(), plant_.rowIdx()),
        stepper_(lu_, kDifferential.data(), kScale.data()) {
    generatedOptions(stepper_.options);
  }

  void init() {
    h_ = 1e-3 / substeps_;
    n_ = 0;
    // The initialisation sees the held torque at its start (zero); the initial event then
    // samples at t = 0 without restarting the derivatives (as the generated init()).
    epsmc_.reset();
    applySetPoints();
    plant_.initialState(10 * kPi / 180, 2.5e5, y_.data());
    plant_.rhs(y_.data(), yp_.data(), nullptr);
    epsmc_.sample(0.0, y_[kPhi], y_[kW]);
    applySetPoints();
    stepper_.reset(true);
  }

  bool step() {
    bool ok = true;
    for (int s = 0; s < substeps_; ++s) ok = substep() && ok;
    return ok;
  }

  double angle() const { return y_[kPhi]; }
  const pneumo::rt::StepStats& stats() const { return stepper_.stats; }

 private:
  bool substep() {
    const double tNext = static_cast<double>(n_ + 1) * h_;
    const bool converged = stepper_.step(plant_, tNext, h_, y_.data(), yp_.data());
    ++n_;
    if (n_ % substeps_ == 0 && epsmc_.sample(tNext, y_[kPhi], y_[kW])) {
      applySetPoints();
      if (stepper_.options.projectionIterations > 0) plant_.rhs(y_.data(), yp_.data(), nullptr);
      stepper_.restart(false);
    }
    return converged;
  }

  void applySetPoints() {
    double flexor = 0.0, extensor = 0.0;
    epsmc_.setPoints(&flexor, &extensor);
    plant_.setSetPoints(flexor, extensor);
  }

  KneeRigPlant plant_;
  KneeEpsmc epsmc_;
  int substeps_;
  pneumo::rt::DenseLu<kN> lu_;
  pneumo::rt::FixedStepDae<kN, kMaxNonZeros, pneumo::rt::DenseLu<kN>> stepper_;
  std::array<double, kN> y_{}, yp_{};
  double h_ = 1e-3;
  long n_ = 0;
};

int run(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int substeps = argc > 2 ? std::atoi(argv[2]) : 1;
  std::string recordPath;
  for (int a = 3; a < argc; ++a) {
    if (std::strcmp(argv[a], "--record") == 0 && a + 1 < argc) {
      recordPath = argv[++a];
    } else {
      std::printf("unknown argument '%s'\n", argv[a]);
      return 1;
    }
  }
  static KneeRigStep rig(substeps);
  rig.init();
  if (!recordPath.empty()) {
    std::FILE* out = std::fopen(recordPath.c_str(), "w");
    if (!out) {
      std::printf("cannot write '%s'\n", recordPath.c_str());
      return 1;
    }
    for (long n = 1; n <= steps; ++n) {
      rig.step();
      std::fprintf(out, "%.17g\n", rig.angle());
    }
    return std::fclose(out) == 0 ? 0 : 1;
  }
  double checksum = 0.0;
  const auto period = [&](long n) {
    rig.step();
    if (n <= steps) checksum += rig.angle();
  };
  const StepTimes times = timeSteps(steps, std::min(steps, 200000L), period);
  printTimes(times, steps, checksum, rig.stats().unconverged);
  return 0;
}

}  // namespace
}  // namespace pneumo::bench

int main(int argc, char** argv) { return pneumo::bench::run(argc, argv); }
