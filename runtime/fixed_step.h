// A fixed-step implicit integrator for F(t, y, y') = 0 with a fixed number of
// Newton iterations per step, for generated models on a real-time computer.
//
// Schemes (both L-stable): implicit Euler, and BDF2 with constant step,
// started (and restarted after every event) by one implicit Euler step.
// Each step solves F(t + h, y, cj y + b) = 0 for y with exactly
// `newtonIterations` Newton iterations on dF/dy + cj dF/dy'. The Newton
// matrix is factorised by an LU (linear_solve.h) on the known pattern.
// Nothing allocates, throws or locks; every loop is bounded by N or by the
// iteration count.
#pragma once

#include <cmath>

namespace pneumo::rt {

// ExplicitEuler (y_{n+1} = y_n + h y'_n, the algebraic unknowns and y' then made consistent at
// t_{n+1}) is not for the rig: it is there to show what a stiff model does without an implicit
// scheme. The generated Model runs it; FixedStepDae::step() takes the two implicit ones.
enum class Scheme : int { ImplicitEuler = 1, Bdf2 = 2, ExplicitEuler = 3 };

// Counters over a run, and the verdict on the last step.
struct StepStats {
  long steps = 0;
  long newtonIterations = 0;
  long unconverged = 0;  // steps whose last Newton update was above the tolerance
  long singular = 0;     // steps whose Newton matrix had a zero pivot
  long nonFinite = 0;    // steps that produced NaN or infinity
  long redone = 0;       // steps taken again from a checkpoint (a mode switch inside the step)
  bool lastConverged = true;
  double lastUpdateNorm = 0.0;  // weighted max norm of the last Newton update
};

struct StepOptions {
  Scheme scheme = Scheme::Bdf2;
  int newtonIterations = 3;
  // Evaluate and factorise the Newton matrix at every iteration (true), or at the first only.
  bool refreshJacobian = true;
  // A step converged when every last update |dy_i| <= rtol |y_i| + atol scale_i.
  double rtol = 1e-6;
  double atol = 1e-6;
};

// The most Newton iterations a step may be configured with.
inline constexpr int kMaxNewtonIterations = 50;

// N unknowns, NNZ Jacobian entries (CSC), Lu a DenseLu or SparseLu.
template <int N, int NNZ, class Lu>
class FixedStepDae {
 public:
  static constexpr int kSize = N > 0 ? N : 1;
  static constexpr int kNnz = NNZ > 0 ? NNZ : 1;

  // differential[i]: y'_i appears in F; scale[i]: the nominal size of y_i.
  FixedStepDae(Lu& lu, const bool* differential, const double* scale)
      : lu_(lu), differential_(differential), scale_(scale) {}
  FixedStepDae(const FixedStepDae&) = delete;
  // Copies the integrator's state (history, options, counters) from another integrator of the
  // same model; each keeps its own LU and model tables (saving and restoring a model's state).
  FixedStepDae& operator=(const FixedStepDae& other) {
    if (this == &other) return *this;
    options = other.options;
    stats = other.stats;
    history_ = other.history_;
    ypValid_ = other.ypValid_;
    savedHistory_ = other.savedHistory_;
    savedYpValid_ = other.savedYpValid_;
    for (int i = 0; i < kSize; ++i) {
      yPrev_[i] = other.yPrev_[i];
      savedY_[i] = other.savedY_[i];
      savedYp_[i] = other.savedYp_[i];
      savedYPrev_[i] = other.savedYPrev_[i];
    }
    return *this;
  }

  StepOptions options;
  StepStats stats;

  // The next step starts the scheme afresh (at the start and after events).
  void restart(bool derivativesValid) {
    history_ = 0;
    ypValid_ = derivativesValid;
  }

  // Saves what step() changes (y, y' and the scheme's history), so a step can be taken again
  // from the same point, e.g. with the mode a state relation takes at the step's end.
  void checkpoint(const double* y, const double* yp) {
    for (int i = 0; i < N; ++i) {
      savedY_[i] = y[i];
      savedYp_[i] = yp[i];
      savedYPrev_[i] = yPrev_[i];
    }
    savedHistory_ = history_;
    savedYpValid_ = ypValid_;
  }
  // Back to the last checkpoint; the next step() repeats the step taken from it.
  void rollback(double* y, double* yp) {
    for (int i = 0; i < N; ++i) {
      y[i] = savedY_[i];
      yp[i] = savedYp_[i];
      yPrev_[i] = savedYPrev_[i];
    }
    history_ = savedHistory_;
    ypValid_ = savedYpValid_;
    ++stats.redone;
  }

  // Advances y (and y') from tNext - h to tNext. sys provides
  // residual(t, y, yp, r) and jacobian(t, y, yp, cj, values). False when the
  // step did not converge (the result is still the last Newton iterate).
  template <class Sys>
  bool step(Sys& sys, double tNext, double h, double* y, double* yp) {
    // The BDF formula: y' = cj y + b.
    const bool second = options.scheme == Scheme::Bdf2 && history_ > 0;
    const double cj = second ? 1.5 / h : 1.0 / h;
    for (int i = 0; i < N; ++i) {
      b_[i] = second ? (-4.0 * y[i] + yPrev_[i]) / (2.0 * h) : -y[i] / h;
      // Predictor: along the last derivative for states, held for algebraic unknowns.
      z_[i] = y[i] + (differential_[i] && ypValid_ ? h * yp[i] : 0.0);
    }
    int iterations = options.newtonIterations;
    if (iterations < 1) iterations = 1;
    if (iterations > kMaxNewtonIterations) iterations = kMaxNewtonIterations;
    bool factored = false, singular = false;
    double norm = 0.0;
    for (int it = 0; it < iterations; ++it) {
      for (int i = 0; i < N; ++i) zp_[i] = differential_[i] ? cj * z_[i] + b_[i] : 0.0;
      sys.residual(tNext, z_, zp_, r_);
      if (options.refreshJacobian || !factored) {
        sys.jacobian(tNext, z_, zp_, cj, jac_);
        factored = lu_.factor(jac_);
        if (!factored) {
          singular = true;
          break;
        }
      }
      lu_.solve(r_);
      norm = 0.0;
      for (int i = 0; i < N; ++i) {
        z_[i] -= r_[i];
        const double w = options.rtol * std::fabs(z_[i]) + options.atol * scale_[i];
        const double e = std::fabs(r_[i]) / w;
        norm = (e > norm || e != e) ? e : norm;
      }
      ++stats.newtonIterations;
    }
    bool finite = true;
    for (int i = 0; i < N; ++i) {
      finite = finite && std::isfinite(z_[i]);
      yPrev_[i] = y[i];
      y[i] = z_[i];
      yp[i] = differential_[i] ? cj * z_[i] + b_[i] : 0.0;
    }
    history_ = 1;
    ypValid_ = true;
    ++stats.steps;
    stats.lastUpdateNorm = norm;
    stats.lastConverged = !singular && finite && norm <= 1.0;
    if (singular) ++stats.singular;
    if (!finite) ++stats.nonFinite;
    if (!stats.lastConverged) ++stats.unconverged;
    return stats.lastConverged;
  }

 private:
  Lu& lu_;
  const bool* differential_;
  const double* scale_;
  int history_ = 0;
  bool ypValid_ = false;
  double yPrev_[kSize] = {};
  double b_[kSize] = {};
  double z_[kSize] = {};
  double zp_[kSize] = {};
  double r_[kSize] = {};
  double jac_[kNnz] = {};
  double savedY_[kSize] = {};
  double savedYp_[kSize] = {};
  double savedYPrev_[kSize] = {};
  int savedHistory_ = 0;
  bool savedYpValid_ = false;
};

}  // namespace pneumo::rt
