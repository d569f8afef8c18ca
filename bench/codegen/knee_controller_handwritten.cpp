// The knee controller of bench/models/KneeController.mo written by hand (bench/cases/codegen-step):
// the offset-sine reference, EPSMC sampled every 1 ms step (Pneumo.Control.SampledEPSMC) and
// the antagonistic allocation (Pneumo.Control.AntagonisticAllocation), in
// knee_epsmc_handwritten.h; timed per step like step_timing.cpp with the same synthetic
// measurement (one period: set the inputs, step, read the two outputs). Prints the same line.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "knee_epsmc_handwritten.h"
#include "step_clock.h"

namespace {

using pneumo::bench::kKneePi;
using pneumo::bench::KneeEpsmc;
constexpr double kPi = kKneePi;

class KneeController {
 public:
  // Device channels: angle, velocity, flexor and extensor pressure in; two valve voltages out.
  double theta = 10.0 * kPi / 180.0, w = 0.0, pFlexor = 2.5e5, pExtensor = 2.5e5;
  double uFlexor = 5.0, uExtensor = 5.0;

  void init() {
    n_ = 0;
    epsmc_.reset();
    sample();
  }
  // One 1 ms step: the controller samples at every step.
  void step() {
    ++n_;
    sample();
  }

 private:
  void sample() {
    epsmc_.sample(static_cast<double>(n_) * 1e-3, theta, w);
    // Allocation: pressure set points around the mean, inner pressure loops.
    double setF = 0.0, setE = 0.0;
    epsmc_.setPoints(&setF, &setE);
    uFlexor = KneeEpsmc::valveVoltage(setF, pFlexor);
    uExtensor = KneeEpsmc::valveVoltage(setE, pExtensor);
  }

  KneeEpsmc epsmc_;
  long n_ = 0;
};

KneeController controller;

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000000;
  controller.init();
  double checksum = 0.0;
  const double h = 1e-3;
  const auto period = [&](long n) {
    const double t = static_cast<double>(n) * h;
    const double deg = kPi / 180.0, wr = 2.0 * kPi * 0.25;
    controller.theta = (40.0 - 30.0 * std::cos(wr * (t - 0.02))) * deg;
    controller.w = 30.0 * wr * std::sin(wr * (t - 0.02)) * deg;
    controller.pFlexor = 4e5 + 2e3 * std::sin(wr * t);
    controller.pExtensor = 4e5 - 2e3 * std::sin(wr * t);
    controller.step();
    const double sum = controller.uFlexor + 2.0 * controller.uExtensor;
    if (n <= steps) checksum += sum;
  };
  const pneumo::bench::StepTimes times =
      pneumo::bench::timeSteps(steps, std::min(steps, 200000L), period);
  pneumo::bench::printTimes(times, steps, checksum, 0);
  return 0;
}
