#include "engine/sim/fixed_step_solver.h"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <vector>

#include "runtime/linear_solve.h"

namespace pneumo::sim {

const char* fixedStepSchemeName(rt::Scheme scheme) {
  switch (scheme) {
    case rt::Scheme::Sdirk2:
      return "sdirk2";
    case rt::Scheme::Sdirk3:
      return "sdirk3";
    case rt::Scheme::Bdf2:
      return "bdf2";
    case rt::Scheme::ImplicitEuler:
      return "euler";
    case rt::Scheme::ExplicitEuler:
      break;
  }
  return "explicit-euler";
}

namespace {

// The runtime's integrator is sized at compile time; one instantiation per size up to the limit.
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual bool step(DaeSystem& system, double tNext, double h, double* y, double* yp) = 0;
  virtual void restart() = 0;
  virtual const rt::StepStats& stats() const = 0;
};

template <int N>
class SizedStepper final : public Stepper {
 public:
  SizedStepper(const SparsePattern& pattern, const bool* differential, const double* scale,
               const rt::StepOptions& options)
      : lu_(pattern.colPtr.data(), pattern.rowIdx.data()), dae_(lu_, differential, scale) {
    dae_.options = options;
    dae_.reset(true);
  }
  bool step(DaeSystem& system, double tNext, double h, double* y, double* yp) override {
    return dae_.step(system, tNext, h, y, yp);
  }
  void restart() override { dae_.restart(false); }
  const rt::StepStats& stats() const override { return dae_.stats; }

 private:
  rt::DenseLu<N> lu_;
  // The Jacobian's values fit in N * N entries (the pattern of an N x N matrix).
  rt::FixedStepDae<N, N * N, rt::DenseLu<N>> dae_;
};

template <int... Sizes>
std::unique_ptr<Stepper> makeStepper(int n, std::integer_sequence<int, Sizes...>,
                                     const SparsePattern& pattern, const bool* differential,
                                     const double* scale, const rt::StepOptions& options) {
  std::unique_ptr<Stepper> stepper;
  ((n == Sizes + 1 ? (stepper = std::make_unique<SizedStepper<Sizes + 1>>(pattern, differential,
                                                                          scale, options),
                      0)
                   : 0),
   ...);
  return stepper;
}

}  // namespace

struct FixedStepSolver::Impl {
  DaeSystem& system;
  std::vector<double> y, yp, scale;
  std::unique_ptr<bool[]> differential;
  std::unique_ptr<Stepper> stepper;
  explicit Impl(DaeSystem& s) : system(s) {}
};

FixedStepSolver::FixedStepSolver(DaeSystem& system, const rt::StepOptions& options,
                                 std::span<const double> y0, std::span<const double> yp0)
    : impl_(std::make_unique<Impl>(system)) {
  const int n = system.size();
  if (n < 1 || n > kMaxFixedStepUnknowns) {
    throw std::invalid_argument("the fixed-step solver takes 1 to " +
                                std::to_string(kMaxFixedStepUnknowns) +
                                " unknowns, the model has " + std::to_string(n));
  }
  if (static_cast<int>(y0.size()) != n || static_cast<int>(yp0.size()) != n) {
    throw std::invalid_argument("FixedStepSolver: y0 and yp0 need one entry per unknown");
  }
  Impl& s = *impl_;
  s.y.assign(y0.begin(), y0.end());
  s.yp.assign(yp0.begin(), yp0.end());
  s.differential = std::make_unique<bool[]>(static_cast<std::size_t>(n));
  s.scale.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    s.differential[static_cast<std::size_t>(i)] = system.isDifferential(i);
    // The generated code's kScale: the nominal value (1 without one).
    s.scale[static_cast<std::size_t>(i)] = system.nominal(i);
  }
  s.stepper = makeStepper(n, std::make_integer_sequence<int, kMaxFixedStepUnknowns>{},
                          system.jacobianPattern(), s.differential.get(), s.scale.data(), options);
}

FixedStepSolver::~FixedStepSolver() = default;

bool FixedStepSolver::step(double tNext, double h) {
  Impl& s = *impl_;
  return s.stepper->step(s.system, tNext, h, s.y.data(), s.yp.data());
}

void FixedStepSolver::restart(std::span<const double> y, std::span<const double> yp) {
  Impl& s = *impl_;
  std::copy(y.begin(), y.end(), s.y.begin());
  std::copy(yp.begin(), yp.end(), s.yp.begin());
  s.stepper->restart();
}

const double* FixedStepSolver::y() const { return impl_->y.data(); }
const double* FixedStepSolver::yp() const { return impl_->yp.data(); }
const rt::StepStats& FixedStepSolver::stats() const { return impl_->stepper->stats(); }

}  // namespace pneumo::sim
