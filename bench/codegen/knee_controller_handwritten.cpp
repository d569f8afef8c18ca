// The knee controller of bench/models/KneeController.mo written by hand (bench/run_codegen.sh):
// the offset-sine reference, EPSMC sampled every 1 ms step (Pneumo.Control.SampledEPSMC) and
// the antagonistic allocation (Pneumo.Control.AntagonisticAllocation), timed per step like
// step_timing.cpp with the same synthetic measurement. Prints the same line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

class KneeController {
 public:
  // Device channels: angle, velocity, flexor and extensor pressure in; two valve voltages out.
  double theta = 10.0 * kPi / 180.0, w = 0.0, pFlexor = 2.5e5, pExtensor = 2.5e5;
  double uFlexor = 5.0, uExtensor = 5.0;

  void init() {
    n_ = 0;
    p_ = (40.0 - 30.0) * deg_;
    dp_ = 0.0;
    ip_ = 0.0;
    sample();
  }
  // One 1 ms step: the controller samples at every step.
  void step() {
    ++n_;
    sample();
  }

 private:
  void sample() {
    const double t = static_cast<double>(n_) * ts_;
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
    ip_ += ts_ * (r - p);
    dp_ = dp;
    p_ = p;
    const double u = std::min(
        std::max(j_ * (kKp * (p - theta) + ddr + kH * (dr - w) + kI * (r - theta)) - tauModel,
                 -kUMax),
        kUMax);
    // Allocation: pressure set points around the mean, inner pressure loops.
    const double dpSet = u / (0.03 * 1.8e-3);
    const double setF = std::min(std::max(4e5 + dpSet / 2.0, 1.2e5), 7e5);
    const double setE = std::min(std::max(4e5 - dpSet / 2.0, 1.2e5), 7e5);
    uFlexor = std::min(std::max(5.0 + 5e-5 * (setF - pFlexor), 0.0), 10.0);
    uExtensor = std::min(std::max(5.0 + 5e-5 * (setE - pExtensor), 0.0), 10.0);
  }

  static constexpr double kKp = 400, kH = 20, kI = 50, kGamma = 50, kPhi = 0.05, kUMax = 40;
  const double ts_ = 1e-3, deg_ = kPi / 180.0, wr_ = 2.0 * kPi * 0.25;
  const double m_ = 0.061 * 75, l_ = 0.246 * 1.8;
  const double j_ = m_ * (0.735 * l_) * (0.735 * l_);
  const double mgl_ = m_ * 0.606 * l_ * 9.80665;
  long n_ = 0;
  double p_ = 0.0, dp_ = 0.0, ip_ = 0.0;
};

KneeController controller;

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000000;
  controller.init();
  std::vector<long> ns(static_cast<std::size_t>(steps));
  double checksum = 0.0;
  const double h = 1e-3;
  for (long n = 1; n <= steps; ++n) {
    const auto start = std::chrono::steady_clock::now();
    const double t = static_cast<double>(n) * h;
    const double deg = kPi / 180.0, wr = 2.0 * kPi * 0.25;
    controller.theta = (40.0 - 30.0 * std::cos(wr * (t - 0.02))) * deg;
    controller.w = 30.0 * wr * std::sin(wr * (t - 0.02)) * deg;
    controller.pFlexor = 4e5 + 2e3 * std::sin(wr * t);
    controller.pExtensor = 4e5 - 2e3 * std::sin(wr * t);
    controller.step();
    const auto stop = std::chrono::steady_clock::now();
    ns[static_cast<std::size_t>(n - 1)] =
        std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count();
    checksum += controller.uFlexor + 2.0 * controller.uExtensor;
  }
  std::vector<long> sorted = ns;
  std::nth_element(sorted.begin(), sorted.begin() + steps / 2, sorted.end());
  std::printf("median_ns=%ld max_ns=%ld steps=%ld checksum=%.17g unconverged=0\n",
              sorted[static_cast<std::size_t>(steps / 2)], *std::max_element(ns.begin(), ns.end()),
              steps, checksum);
  return 0;
}
