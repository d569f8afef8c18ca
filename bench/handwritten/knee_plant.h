// The plant of the knee rig (models/KneeRig/KneeRig.mo: two MPYE-5 spools, four ISO 6358 valve
// paths, two isothermal DMSP-20 muscles with the Chou-Hannaford volume and the Tondu-Lopez force,
// two end fittings on elastic cables, the shank) reduced by hand to 12 states with its analytic
// Jacobian: shared by the IDA program of the open loop (knee_openloop_handwritten.cpp) and the
// fixed-step rig step (bench/codegen/knee_rig_handwritten_step.cpp). The spool commands are a
// policy: Command(side, chamber pressure, &d/dp) gives side's command in [-1, 1], and
// Command::kFollowsPressure says whether it depends on the pressure (a Jacobian entry).
//
// The branches that switch (cables going slack, end stops, braid lock) are plain conditionals.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "orifice_iso6358.h"

namespace pneumo::bench::knee {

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

template <class Command>
class KneePlant {
 public:
  explicit KneePlant(Command command = {}) : command_(command), orifice_(orificeParams()) {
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

  // The spool commands (a policy: operator()(side, chamber pressure, &d/dp)).
  Command& command() { return command_; }
  const Command& command() const { return command_; }
  // CSC pattern of cj I - df/dy (colOf: the column of each entry).
  const std::vector<int>& colPtr() const { return colPtr_; }
  const std::vector<int>& rowIdx() const { return rowIdx_; }
  const std::vector<int>& colOf() const { return colOf_; }

  // At rest at theta0, both muscles at p0, each spool at its command, each fitting where its
  // cable carries the muscle's pull (Newton on the fitting's force balance).
  void initialState(double theta0, double p0, double* y) const {
    std::fill(y, y + kN, 0.0);
    y[kPhi] = theta0;
    for (int i = 0; i < 2; ++i) {
      double* q = &y[i * kSide];
      double dCmd = 0.0;
      q[X] = command_(i, p0, &dCmd);
      q[P] = p0;
      q[S] = side_[i].sTaut - side_[i].sense * kRpulley * theta0 - 1e-4;
      for (int it = 0; it < 50; ++it) {
        const Forces f = forces(i, y);
        q[S] -= (f.cable - f.muscle) / (f.cableDs - f.muscleDs);
      }
    }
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
      double dCmd = 0.0;
      const double xCmd = command_(i, q[P], &dCmd);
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
      if (Command::kFollowsPressure) set(o + V, o + P);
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

  Command command_;
  OrificeIso6358 orifice_;
  std::array<Side, 2> side_{};
  double c2_ = 0, s2_ = 0, aTL_ = 0, bTL_ = 0, v0_ = 0, epsLock_ = 0, jShank_ = 0, mgl_ = 0;
  std::vector<int> colPtr_, rowIdx_, colOf_;
};

}  // namespace pneumo::bench::knee
