// Fixed-step integration of a DaeSystem with the integrator of the generated runtime
// (runtime/fixed_step.h: SDIRK2/3, BDF2, implicit Euler, the same Newton iterations and the
// same dense LU), so that `simulate --solver SCHEME --step DT` steps as the deployed code does.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "engine/sim/dae_system.h"
#include "runtime/fixed_step.h"

namespace pneumo::sim {

// The most unknowns the fixed-step solver takes: the generated code's dense LU limit
// (codegen --dense-max default); larger models are for IDA or codegen's sparse LU.
inline constexpr int kMaxFixedStepUnknowns = 32;

// The scheme's name on the command line (sdirk2, sdirk3, bdf2, euler), for messages.
const char* fixedStepSchemeName(rt::Scheme scheme);

// One fixed-step integration: step() advances y and y' by the step h from t to t + h.
class FixedStepSolver {
 public:
  // Throws std::invalid_argument for a system of no or more than kMaxFixedStepUnknowns unknowns.
  FixedStepSolver(DaeSystem& system, const rt::StepOptions& options, std::span<const double> y0,
                  std::span<const double> yp0);
  ~FixedStepSolver();
  FixedStepSolver(const FixedStepSolver&) = delete;
  FixedStepSolver& operator=(const FixedStepSolver&) = delete;

  // From tNext - h to tNext; false when the Newton iterations did not converge (the step stands,
  // as in the generated code, and counts in stats().unconverged).
  bool step(double tNext, double h);
  // After an event: new y, y' (reinit(), new discrete values) and the scheme starts afresh, as
  // the generated code's stepper_.restart(false).
  void restart(std::span<const double> y, std::span<const double> yp);

  const double* y() const;
  const double* yp() const;
  const rt::StepStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pneumo::sim
