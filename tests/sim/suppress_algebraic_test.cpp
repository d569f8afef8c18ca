// Tests of IDA with the algebraic unknowns left out of the local error test: the states keep the
// accuracy of the plain ODE, and outputs between steps solve the algebraic equations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/sim/ida_solver.h"

namespace pneumo::sim {
namespace {

// x' = -k z_1 with m algebraic copies z_j = x (m = 0: x' = -k x), so x = e^(-k t) either way.
class DecayWithCopies : public DaeSystem {
 public:
  DecayWithCopies(double k, int copies) : k_(k), n_(copies + 1) {
    pattern_.n = n_;
    pattern_.colPtr.push_back(0);
    // Column 0 (x): row 0 (x'), and every copy's row; column j (z_j): row 0 if j = 1, row j.
    for (int j = 0; j < n_; ++j) {
      if (j == 0) {
        for (int i = 0; i < n_; ++i) pattern_.rowIdx.push_back(i);
      } else {
        if (j == 1) pattern_.rowIdx.push_back(0);
        pattern_.rowIdx.push_back(j);
      }
      pattern_.colPtr.push_back(static_cast<int>(pattern_.rowIdx.size()));
    }
  }
  int size() const override { return n_; }
  const SparsePattern& jacobianPattern() const override { return pattern_; }
  void residual(double, const double* y, const double* yp, double* r) override {
    r[0] = yp[0] + k_ * (n_ > 1 ? y[1] : y[0]);
    for (int j = 1; j < n_; ++j) r[j] = y[j] - y[0];
  }
  void jacobian(double, const double*, const double*, double cj, double* v) override {
    int k = 0;
    for (int j = 0; j < n_; ++j) {
      for (int e = pattern_.colPtr[j]; e < pattern_.colPtr[j + 1]; ++e, ++k) {
        const int row = pattern_.rowIdx[e];
        if (j == 0)
          v[k] = row == 0 ? cj + (n_ > 1 ? 0.0 : k_) : -1.0;
        else
          v[k] = row == 0 ? k_ : 1.0;
      }
    }
  }
  bool isDifferential(int i) const override { return i == 0; }
  std::string variableName(int i) const override {
    std::string name = i == 0 ? "x" : "z";
    if (i > 0) name += std::to_string(i);
    return name;
  }

 private:
  double k_;
  int n_;
  SparsePattern pattern_;
};

// x' = -x, z = sin(w x): a fast-turning algebraic unknown of a slow state.
class FastAlgebraic : public DaeSystem {
 public:
  explicit FastAlgebraic(double w) : w_(w) {
    pattern_.n = 2;
    pattern_.colPtr = {0, 2, 3};
    pattern_.rowIdx = {0, 1, 1};
  }
  int size() const override { return 2; }
  const SparsePattern& jacobianPattern() const override { return pattern_; }
  void residual(double, const double* y, const double* yp, double* r) override {
    r[0] = yp[0] + y[0];
    r[1] = y[1] - std::sin(w_ * y[0]);
  }
  void jacobian(double, const double* y, const double*, double cj, double* v) override {
    v[0] = cj + 1.0;
    v[1] = -w_ * std::cos(w_ * y[0]);
    v[2] = 1.0;
  }
  bool isDifferential(int i) const override { return i == 0; }
  std::string variableName(int i) const override { return i == 0 ? "x" : "z"; }
  double w() const { return w_; }

 private:
  double w_;
  SparsePattern pattern_;
};

struct DecayRun {
  long steps = 0;
  double maxError = 0.0;
};

// Integrates DecayWithCopies to t = 10 with outputs every 0.5 s; largest |x - e^(-k t)|.
DecayRun runDecay(int copies, bool suppress) {
  const double k = 1.0;
  DecayWithCopies dae(k, copies);
  std::vector<double> y0(dae.size(), 1.0), yp0(dae.size(), 0.0);
  yp0[0] = -k;
  IdaOptions options;
  options.rtol = 1e-6;
  options.atol = 1e-10;
  options.errorTest = (suppress) ? ErrorTest::States : ErrorTest::All;
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  DecayRun run;
  for (int i = 1; i <= 20; ++i) {
    const double t = 0.5 * i;
    solver.advanceTo(t, 10.0);
    run.maxError = std::max(run.maxError, std::abs(solver.y()[0] - std::exp(-k * t)));
  }
  run.steps = solver.stats().steps;
  return run;
}

// IDA's masked norm divides by all n unknowns; the driver's weights make up for it, so nine
// algebraic copies neither loosen nor tighten the test of the one state.
TEST(SuppressAlgebraic, StateIsTestedAsInThePlainOde) {
  const DecayRun ode = runDecay(0, false);
  const DecayRun dae = runDecay(9, true);
  ASSERT_GT(ode.steps, 20);
  EXPECT_NEAR(static_cast<double>(dae.steps), static_cast<double>(ode.steps), 0.1 * ode.steps);
  // The error against the closed form stays that of the ODE (a 3x looser test would be ~2x).
  EXPECT_LT(dae.maxError, 1.3 * ode.maxError);
  EXPECT_GT(dae.maxError, ode.maxError / 1.3);
}

// With the copies in the error test they count like the state (the same values): the run is
// also as accurate as the ODE; the option only matters where the algebraic unknowns differ.
TEST(SuppressAlgebraic, AlgebraicCopiesInTheTestMatchTheOdeToo) {
  const DecayRun ode = runDecay(0, false);
  const DecayRun dae = runDecay(9, false);
  EXPECT_LT(dae.maxError, 1.3 * ode.maxError);
}

// Between steps IDA interpolates; the driver then solves the algebraic equation for z (and the
// differential one for x'), so z = sin(w x) and x' = -x hold at every output time, and
// z matches sin(w e^-t) as closely as x matches e^-t.
TEST(SuppressAlgebraic, OutputsBetweenStepsSolveTheAlgebraicEquations) {
  FastAlgebraic dae(40.0);
  std::vector<double> y0 = {1.0, std::sin(dae.w())}, yp0 = {-1.0, 0.0};
  IdaOptions options;
  options.rtol = 1e-5;
  options.atol = 1e-9;
  options.errorTest = ErrorTest::States;
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  double worstStateError = 0.0, worstAlgebraicError = 0.0, worstResidual = 0.0;
  const int outputs = 400;
  for (int i = 1; i <= outputs; ++i) {
    const double t = 4.0 * i / outputs;
    solver.advanceTo(t, 4.0);
    const double x = solver.y()[0], z = solver.y()[1];
    // The last output is IDA's final step, solved by its corrector to its own tolerance.
    if (i < outputs) {
      worstResidual = std::max(
          {worstResidual, std::abs(z - std::sin(dae.w() * x)), std::abs(solver.yp()[0] + x)});
    }
    worstStateError = std::max(worstStateError, std::abs(x - std::exp(-t)));
    worstAlgebraicError =
        std::max(worstAlgebraicError, std::abs(z - std::sin(dae.w() * std::exp(-t))));
  }
  // Far more outputs than steps: most rows come from the interpolating polynomial.
  ASSERT_LT(solver.stats().steps, outputs / 2);
  EXPECT_LT(worstResidual, 1e-9);
  // |dz/dx| <= w: the algebraic error is bounded by w times the state's.
  EXPECT_LT(worstAlgebraicError, 1.01 * dae.w() * worstStateError + 1e-9);
  EXPECT_LT(worstStateError, 1e-4);
}

// z = sin(t): no states at all.
class AlgebraicOnly : public DaeSystem {
 public:
  AlgebraicOnly() {
    pattern_.n = 1;
    pattern_.colPtr = {0, 1};
    pattern_.rowIdx = {0};
  }
  int size() const override { return 1; }
  const SparsePattern& jacobianPattern() const override { return pattern_; }
  void residual(double t, const double* y, const double*, double* r) override {
    r[0] = y[0] - std::sin(t);
  }
  void jacobian(double, const double*, const double*, double, double* v) override { v[0] = 1.0; }
  bool isDifferential(int) const override { return false; }
  std::string variableName(int) const override { return "z"; }

 private:
  SparsePattern pattern_;
};

// Without states the option is ignored: the algebraic unknown keeps the error test (else
// nothing would limit the step between outputs).
TEST(SuppressAlgebraic, IgnoredWithoutStates) {
  long steps[2] = {0, 0};
  for (int suppress = 0; suppress < 2; ++suppress) {
    AlgebraicOnly dae;
    std::vector<double> y0 = {0.0}, yp0 = {1.0};
    IdaOptions options;
    options.rtol = 1e-6;
    options.atol = 1e-8;
    options.errorTest = (suppress == 1) ? ErrorTest::States : ErrorTest::All;
    IdaSolver solver(dae, 0.0, y0, yp0, options);
    solver.advanceTo(3.0);
    EXPECT_NEAR(solver.y()[0], std::sin(3.0), 1e-6);
    steps[suppress] = solver.stats().steps;
  }
  EXPECT_EQ(steps[0], steps[1]);
}

}  // namespace
}  // namespace pneumo::sim
