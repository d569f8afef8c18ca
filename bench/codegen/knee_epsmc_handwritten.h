// The knee rig's controller written by hand, shared by knee_controller_handwritten.cpp (the
// controller alone) and knee_rig_handwritten_step.cpp (controller and plant): the offset-sine
// reference, EPSMC sampled every 1 ms (Pneumo.Control.SampledEPSMC with the defaults of
// bench/models/KneeController.mo and models/KneeRig/KneeRigEPSMC.mo) and the pressure set points
// and inner pressure loops of the antagonistic allocation (Pneumo.Control.AntagonisticAllocation).
#pragma once

#include <algorithm>
#include <cmath>

namespace pneumo::bench {

inline constexpr double kKneePi = 3.14159265358979323846;

class KneeEpsmc {
 public:
  // The proxy at its start (p_start = (40 - 30) deg), the held torque at zero.
  void reset() {
    p_ = (40.0 - 30.0) * deg_;
    dp_ = 0.0;
    ip_ = 0.0;
    sigma_ = 0.0;
    u_ = 0.0;
  }

  // One sample at time t from the measured angle and velocity; returns true when a discrete
  // value changed (as a when-clause that fired and assigned new values).
  bool sample(double t, double theta, double w) {
    const double r = (40.0 - 30.0 * std::cos(wr_ * t)) * deg_;
    const double dr = 30.0 * wr_ * std::sin(wr_ * t) * deg_;
    const double ddr = 30.0 * wr_ * wr_ * std::cos(wr_ * t) * deg_;
    const double tauModel = -mgl_ * std::sin(theta) - 0.1 * w;
    // EPSMC: the proxy by semi-implicit Euler, then the torque.
    const double sigma = (dr - dp_) + kH * (r - p_) + kI * ip_;
    const double sat = std::min(std::max(sigma / kPhi, -1.0), 1.0);
    const double dp =
        dp_ + ts_ * (kGamma * sat - kKp * (p_ - theta) + ddr + kH * (dr - dp_) + kI * (r - p_));
    const double p = p_ + ts_ * dp;
    const double ip = ip_ + ts_ * (r - p);
    const double u = std::min(
        std::max(j_ * (kKp * (p - theta) + ddr + kH * (dr - w) + kI * (r - theta)) - tauModel,
                 -kUMax),
        kUMax);
    const bool changed = sigma != sigma_ || dp != dp_ || p != p_ || ip != ip_ || u != u_;
    sigma_ = sigma;
    dp_ = dp;
    p_ = p;
    ip_ = ip;
    u_ = u;
    return changed;
  }

  // The held torque command.
  double torque() const { return u_; }

  // Allocation: the flexor's and the extensor's pressure set points for the held torque.
  void setPoints(double* flexor, double* extensor) const {
    const double dpSet = u_ / (0.03 * 1.8e-3);
    *flexor = std::min(std::max(4e5 + dpSet / 2.0, 1.2e5), 7e5);
    *extensor = std::min(std::max(4e5 - dpSet / 2.0, 1.2e5), 7e5);
  }
  // The inner pressure loop: valve voltage from the set point and the measured pressure.
  static double valveVoltage(double setPoint, double pressure) {
    return std::min(std::max(5.0 + kKv * (setPoint - pressure), 0.0), 10.0);
  }

  static constexpr double kKv = 5e-5;

 private:
  static constexpr double kKp = 575.5, kH = 66.18, kI = 24.54, kGamma = 87.24, kPhi = 0.05, kUMax = 40;
  const double ts_ = 1e-3, deg_ = kKneePi / 180.0, wr_ = 2.0 * kKneePi * 0.25;
  const double m_ = 0.061 * 75, l_ = 0.246 * 1.8;
  const double j_ = m_ * (0.735 * l_) * (0.735 * l_);
  const double mgl_ = m_ * 0.606 * l_ * 9.80665;
  double p_ = 0.0, dp_ = 0.0, ip_ = 0.0, sigma_ = 0.0, u_ = 0.0;
};

}  // namespace pneumo::bench
