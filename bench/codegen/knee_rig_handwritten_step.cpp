// The knee rig under EPSMC of models/KneeRig/KneeRigEPSMC.mo written by hand as a fixed-step
// program (bench/cases/codegen-step): the plant's equations of bench/handwritten/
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
#include "knee_plant.h"
#include "runtime/fixed_step.h"
#include "runtime/linear_solve.h"
#include "step_clock.h"

namespace pneumo::bench {
namespace {

using namespace knee;
static_assert(kPi == kKneePi);
// The valve voltage's closed centre and span (Pneumo.Valves.PartialProportionalValve).
constexpr double kUclosed = 5, kUspan = 5;

// The spool commands from the allocation's inner pressure loops, set points held between
// samples: the loop's voltage clamp(5 + kv (p_set - p), 0, 10) as clamp((u - 5)/5, -1, 1).
struct PressureLoopCommands {
  static constexpr bool kFollowsPressure = true;
  std::array<double, 2> pSet{};
  double operator()(int i, double p, double* d) const {
    const double voltage = KneeEpsmc::valveVoltage(pSet[i], p);
    const double unclamped = kUclosed + KneeEpsmc::kKv * (pSet[i] - p);
    const double x = std::min(1.0, std::max(-1.0, (voltage - kUclosed) / kUspan));
    *d =
        unclamped > 0.0 && unclamped < 10.0 && x > -1.0 && x < 1.0 ? -KneeEpsmc::kKv / kUspan : 0.0;
    return x;
  }
};

// The plant with the pressure set points of the allocation held between samples, as
// F(t, y, y') = y' - f(y) for FixedStepDae.
class KneeRigPlant : public KneePlant<PressureLoopCommands> {
 public:
  const int* colPtr() const { return KneePlant::colPtr().data(); }
  const int* rowIdx() const { return KneePlant::rowIdx().data(); }
  void setSetPoints(double flexor, double extensor) {
    command().pSet[0] = flexor;
    command().pSet[1] = extensor;
  }
  // F = y' - f(y), and dF/dy + cj dF/dy' = cj I - df/dy on the CSC pattern.
  void residual(double, const double* y, const double* yp, double* r) {
    rhs(y, r, nullptr);
    for (int i = 0; i < kN; ++i) r[i] = yp[i] - r[i];
  }
  void jacobian(double, const double* y, const double*, double cj, double* values) {
    rhs(y, dy_.data(), dense_.data());
    const std::vector<int>& rows = KneePlant::rowIdx();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const int r = rows[k], c = colOf()[k];
      values[k] = (r == c ? cj : 0.0) - dense_[static_cast<std::size_t>(r * kN + c)];
    }
  }

 private:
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
