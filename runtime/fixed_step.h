// A fixed-step implicit integrator for F(t, y, y') = 0 with a fixed number of
// Newton iterations per step, for generated models on a real-time computer.
//
// Schemes (all L-stable):
// - SDIRK2 (default): Alexander's 2-stage, order-2, stiffly accurate SDIRK.
// - SDIRK3: Alexander's 3-stage, order-3, stiffly accurate SDIRK.
// - BDF2 with constant step, started (and restarted after every event) by one
//   implicit Euler step.
// - Implicit Euler.
// Every Newton system has the form F(t, z, cj z + b) = 0 for z, solved with
// `newtonIterations` Newton iterations on dF/dy + cj dF/dy' (per stage for the
// SDIRKs, whose stages all share cj = 1 / (gamma h)). The Newton matrix is
// factorised by an LU (linear_solve.h) on the known pattern, once per step
// (simplified Newton, the default) or at every iteration (refreshJacobian).
// Nothing allocates, throws or locks; every loop is bounded by N, the stage
// count or the iteration count.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_FIXED_STEP_H_
#define PNEUMO_RUNTIME_FIXED_STEP_H_

#include <cmath>

namespace pneumo::rt {

// ExplicitEuler (y_{n+1} = y_n + h y'_n, the algebraic unknowns and y' then made consistent at
// t_{n+1}) is not for the rig: it is there to show what a stiff model does without an implicit
// scheme. The generated Model runs it; FixedStepDae::step() takes the implicit ones.
enum class Scheme : int { ImplicitEuler = 1, Bdf2 = 2, ExplicitEuler = 3, Sdirk2 = 4, Sdirk3 = 5 };

// Counters over a run, and the verdict on the last step.
struct StepStats {
  long steps = 0;
  long newtonIterations = 0;
  long jacobians = 0;    // Newton matrices evaluated and factorised
  long unconverged = 0;  // steps whose last Newton update was above the tolerance
  long singular = 0;     // steps whose Newton matrix had a zero pivot
  long nonFinite = 0;    // steps that produced NaN or infinity
  long redone = 0;       // steps taken again from a checkpoint (a mode switch inside the step)
  long rescued = 0;      // Newton systems that needed iterations with a fresh Newton matrix
  bool lastConverged = true;
  double lastUpdateNorm = 0.0;  // weighted max norm of the last Newton update (worst stage)
};

struct StepOptions {
  Scheme scheme = Scheme::Sdirk2;
  // Newton iterations per Newton system (per stage for the SDIRKs).
  int newtonIterations = 2;
  // Evaluate and factorise the Newton matrix at every iteration (true), or once per step at the
  // first iteration of the first stage (false: simplified Newton).
  bool refreshJacobian = false;
  // Newton iterations of the projection after an event (y' and the algebraic unknowns made
  // consistent with the new discrete state; 0: none).
  int projectionIterations = 0;
  // More iterations (each with a fresh Newton matrix) for a Newton system whose last update is
  // still above the tolerance, e.g. after a kink of the model (a clamp, a valve's overlap) that
  // the step's matrix does not see. A step does at most
  // stages x (newtonIterations + rescueIterations) iterations.
  int rescueIterations = 3;
  // A step converged when every last update |dy_i| <= rtol |y_i| + atol scale_i.
  double rtol = 1e-6;
  double atol = 1e-6;
};

// The most Newton iterations a step may be configured with.
inline constexpr int kMaxNewtonIterations = 50;

// Butcher tableau of a stiffly accurate SDIRK (the last row of a is b, c_s = 1).
struct SdirkTableau {
  int stages;
  double gamma;
  double c[3];
  double a[3][3];
};

// Alexander (1977), SIAM J. Numer. Anal. 14(6): gamma = 1 - 1/sqrt(2), order 2, L-stable.
inline constexpr SdirkTableau kSdirk2 = {
    2,
    0.29289321881345247560,
    {0.29289321881345247560, 1.0, 0.0},
    {{0.29289321881345247560, 0.0, 0.0}, {0.70710678118654752440, 0.29289321881345247560, 0.0}}};

// Alexander (1977): gamma the root of 6 g^3 - 18 g^2 + 9 g - 1 = 0 in (1/6, 1/2), order 3,
// L-stable; c_2 = (1 + gamma) / 2, b_1 = -(6 g^2 - 16 g + 1) / 4, b_2 = (6 g^2 - 20 g + 5) / 4.
inline constexpr SdirkTableau kSdirk3 = {
    3,
    0.43586652150845899942,
    {0.43586652150845899942, 0.71793326075422949971, 1.0},
    {{0.43586652150845899942, 0.0, 0.0},
     {0.28206673924577050029, 0.43586652150845899942, 0.0},
     {1.20849664917601007033, -0.64436317068446906975, 0.43586652150845899942}}};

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
    slopeValid_ = other.slopeValid_;
    savedHistory_ = other.savedHistory_;
    savedYpValid_ = other.savedYpValid_;
    savedSlopeValid_ = other.savedSlopeValid_;
    savedStats_ = other.savedStats_;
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

  // Calls f on every value operator= copies, each a trivially copyable object or array: a
  // model's state as bytes (FMI's fmi2SerializeFMUstate). The Newton matrix is not part of it:
  // every step factorises afresh.
  template <class F>
  void visitState(F&& f) {
    f(options), f(stats), f(history_), f(ypValid_), f(slopeValid_), f(yPrev_);
    f(savedY_), f(savedYp_), f(savedYPrev_), f(savedHistory_), f(savedYpValid_);
    f(savedSlopeValid_), f(savedStats_);
  }

  // The start of a run: no history, no previous step to extrapolate from.
  void reset(bool derivativesValid) {
    restart(derivativesValid);
    slopeValid_ = false;
  }

  // The next step starts the scheme afresh (after events): BDF2 forgets its history; the
  // SDIRKs, one-step schemes, only take their predictor from the step before.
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
    savedSlopeValid_ = slopeValid_;
    savedStats_ = stats;
  }
  // Back to the last checkpoint; the next step() repeats the step taken from it. The verdict of
  // the step thrown away is dropped (its iterations still count).
  void rollback(double* y, double* yp) {
    stats.steps = savedStats_.steps;
    stats.unconverged = savedStats_.unconverged;
    stats.singular = savedStats_.singular;
    stats.nonFinite = savedStats_.nonFinite;
    for (int i = 0; i < N; ++i) {
      y[i] = savedY_[i];
      yp[i] = savedYp_[i];
      yPrev_[i] = savedYPrev_[i];
    }
    history_ = savedHistory_;
    ypValid_ = savedYpValid_;
    slopeValid_ = savedSlopeValid_;
    ++stats.redone;
  }

  // Advances y (and y') from tNext - h to tNext. sys provides
  // residual(t, y, yp, r) and jacobian(t, y, yp, cj, values). False when the
  // step did not converge (the result is still the last Newton iterate).
  template <class Sys>
  bool step(Sys& sys, double tNext, double h, double* y, double* yp) {
    factored_ = false;
    singular_ = false;
    worst_ = 0.0;
    if (options.scheme == Scheme::Sdirk2 || options.scheme == Scheme::Sdirk3) {
      sdirkStep(sys, options.scheme == Scheme::Sdirk2 ? kSdirk2 : kSdirk3, tNext, h, y, yp);
    } else {
      bdfStep(sys, tNext, h, y, yp);
    }
    bool finite = true;
    for (int i = 0; i < N; ++i) finite = finite && std::isfinite(y[i]) && std::isfinite(yp[i]);
    ++stats.steps;
    stats.lastUpdateNorm = worst_;
    stats.lastConverged = !singular_ && finite && worst_ <= 1.0;
    if (singular_) ++stats.singular;
    if (!finite) ++stats.nonFinite;
    if (!stats.lastConverged) ++stats.unconverged;
    return stats.lastConverged;
  }

 private:
  // One Newton iteration on F(t, z, cj z + b) = 0 from z_, with a fresh Newton matrix when
  // refresh (or none is factorised yet); the weighted max norm of the update.
  template <class Sys>
  double iterate(Sys& sys, double t, double cj, bool refresh) {
    for (int i = 0; i < N; ++i) zp_[i] = differential_[i] ? cj * z_[i] + b_[i] : 0.0;
    sys.residual(t, z_, zp_, r_);
    if (refresh || !factored_) {
      sys.jacobian(t, z_, zp_, cj, jac_);
      ++stats.jacobians;
      factored_ = lu_.factor(jac_);
      if (!factored_) {
        singular_ = true;
        return 0.0;
      }
    }
    lu_.solve(r_);
    double norm = 0.0;
    for (int i = 0; i < N; ++i) {
      z_[i] -= r_[i];
      const double w = options.rtol * std::fabs(z_[i]) + options.atol * scale_[i];
      const double e = std::fabs(r_[i]) / w;
      norm = (e > norm || e != e) ? e : norm;
    }
    ++stats.newtonIterations;
    return norm;
  }

  // Solves F(t, z, cj z + b) = 0 for z_ from its current value: the fixed iteration count on
  // the Newton matrix already factorised (unless refreshJacobian), then, while the last update
  // is above the tolerance, at most rescueIterations more, each with a fresh matrix.
  template <class Sys>
  void newton(Sys& sys, double t, double cj) {
    int iterations = options.newtonIterations;
    if (iterations < 1) iterations = 1;
    if (iterations > kMaxNewtonIterations) iterations = kMaxNewtonIterations;
    int rescue = options.rescueIterations;
    if (rescue < 0) rescue = 0;
    if (rescue > kMaxNewtonIterations) rescue = kMaxNewtonIterations;
    double norm = 0.0;
    for (int it = 0; it < iterations && !singular_; ++it) {
      norm = iterate(sys, t, cj, options.refreshJacobian);
    }
    if (norm > 1.0 && rescue > 0 && !singular_) ++stats.rescued;
    for (int it = 0; it < rescue && norm > 1.0 && !singular_; ++it) {
      norm = iterate(sys, t, cj, true);
    }
    for (int i = 0; i < N; ++i) zp_[i] = differential_[i] ? cj * z_[i] + b_[i] : 0.0;
    worst_ = (norm > worst_ || norm != norm) ? norm : worst_;
  }

  // The solved step becomes y_{n+1}, y'_{n+1}; y_n is kept for the next predictor.
  void accept(double* y, double* yp) {
    for (int i = 0; i < N; ++i) {
      yPrev_[i] = y[i];
      y[i] = z_[i];
      yp[i] = zp_[i];
    }
    history_ = 1;
    ypValid_ = true;
    slopeValid_ = true;
  }

  // BDF2 or implicit Euler: y' = cj y + b.
  template <class Sys>
  void bdfStep(Sys& sys, double tNext, double h, double* y, double* yp) {
    const bool second = options.scheme == Scheme::Bdf2 && history_ > 0;
    const double cj = second ? 1.5 / h : 1.0 / h;
    for (int i = 0; i < N; ++i) {
      b_[i] = second ? (-4.0 * y[i] + yPrev_[i]) / (2.0 * h) : -y[i] / h;
      // Predictor: along the last derivative for states, held for algebraic unknowns.
      z_[i] = y[i] + (differential_[i] && ypValid_ ? h * yp[i] : 0.0);
    }
    newton(sys, tNext, cj);
    accept(y, yp);
  }

  // A stiffly accurate SDIRK: stage i solves F(t_n + c_i h, Y_i, Y'_i) = 0 with
  // Y_i = y_n + h sum_{j<i} a_ij Y'_j + gamma h Y'_i for the states (all stages share
  // cj = 1 / (gamma h)); the algebraic unknowns are solved at each stage. The last stage is
  // y_{n+1}, y'_{n+1}.
  template <class Sys>
  void sdirkStep(Sys& sys, const SdirkTableau& tab, double tNext, double h, double* y, double* yp) {
    const double t0 = tNext - h;
    const double gh = tab.gamma * h;
    const double cj = 1.0 / gh;
    for (int s = 0; s < tab.stages; ++s) {
      for (int i = 0; i < N; ++i) {
        // base = y_n + h sum_{j<s} a_sj Y'_j, so Y'_s = (Y_s - base) / (gamma h).
        double base = y[i];
        if (differential_[i]) {
          for (int j = 0; j < s; ++j) base += h * tab.a[s][j] * stageYp_[j][i];
        }
        b_[i] = -base * cj;
        // Predictor: Y'_s as the last known derivative (the previous stage's, or the step
        // before's); the algebraic unknowns along the previous step's slope.
        if (differential_[i]) {
          const double slope = s > 0 ? stageYp_[s - 1][i] : (ypValid_ || slopeValid_ ? yp[i] : 0.0);
          z_[i] = base + gh * slope;
        } else {
          const double slope = slopeValid_ ? (y[i] - yPrev_[i]) / h : 0.0;
          z_[i] = s > 0 ? stageY_[s - 1][i] + (tab.c[s] - tab.c[s - 1]) * h * slope
                        : y[i] + tab.c[0] * h * slope;
        }
      }
      newton(sys, t0 + tab.c[s] * h, cj);
      for (int i = 0; i < N; ++i) {
        stageY_[s][i] = z_[i];
        stageYp_[s][i] = zp_[i];
      }
    }
    accept(y, yp);
  }

  Lu& lu_;
  const bool* differential_;
  const double* scale_;
  int history_ = 0;
  bool ypValid_ = false;
  // The previous step's y (yPrev_) and y' may predict this one (false at the start of a run).
  bool slopeValid_ = false;
  bool factored_ = false;
  bool singular_ = false;
  double worst_ = 0.0;
  double yPrev_[kSize] = {};
  double b_[kSize] = {};
  double z_[kSize] = {};
  double zp_[kSize] = {};
  double r_[kSize] = {};
  double jac_[kNnz] = {};
  double stageY_[3][kSize] = {};
  double stageYp_[3][kSize] = {};
  double savedY_[kSize] = {};
  double savedYp_[kSize] = {};
  double savedYPrev_[kSize] = {};
  int savedHistory_ = 0;
  bool savedYpValid_ = false;
  bool savedSlopeValid_ = false;
  StepStats savedStats_;
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_FIXED_STEP_H_
