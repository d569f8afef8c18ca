// Tests of the IDA driver on hand-written DAE systems with known solutions.
#include "engine/sim/ida_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/jacobian_check.h"

namespace pneumo::sim {
namespace {

using testing::checkJacobian;
using testing::JacobianCheck;
using testing::maxJacobianError;

// Compressed column pattern from (row, column) entries.
SparsePattern patternFrom(int n, std::vector<std::pair<int, int>> entries) {
  std::sort(entries.begin(), entries.end(), [](auto a, auto b) {
    return std::pair(a.second, a.first) < std::pair(b.second, b.first);
  });
  SparsePattern p;
  p.n = n;
  p.colPtr.assign(n + 1, 0);
  for (auto [row, col] : entries) {
    ++p.colPtr[col + 1];
    p.rowIdx.push_back(row);
  }
  for (int j = 0; j < n; ++j) p.colPtr[j + 1] += p.colPtr[j];
  return p;
}

// A DAE from lambdas: the Jacobian lambda fills a dense row-major n x n matrix of
// dF/dy + cj dF/dy', from which the pattern's entries are taken.
class LambdaDae : public DaeSystem {
 public:
  using Residual = std::function<void(double t, const double* y, const double* yp, double* r)>;
  using Jacobian = std::function<void(double t, const double* y, const double* yp, double cj,
                                      std::vector<double>& dense)>;

  LambdaDae(std::vector<std::string> names, std::vector<bool> differential, SparsePattern pattern,
            Residual residual, Jacobian jacobian)
      : names_(std::move(names)),
        differential_(std::move(differential)),
        pattern_(std::move(pattern)),
        residual_(std::move(residual)),
        jacobian_(std::move(jacobian)) {}

  int size() const override { return static_cast<int>(names_.size()); }
  const SparsePattern& jacobianPattern() const override { return pattern_; }
  void residual(double t, const double* y, const double* yp, double* r) override {
    maxTime = std::max(maxTime, t);
    residual_(t, y, yp, r);
  }
  void jacobian(double t, const double* y, const double* yp, double cj, double* values) override {
    const int n = size();
    std::vector<double> dense(n * n, 0.0);
    jacobian_(t, y, yp, cj, dense);
    for (int j = 0; j < n; ++j) {
      for (int k = pattern_.colPtr[j]; k < pattern_.colPtr[j + 1]; ++k) {
        values[k] = dense[pattern_.rowIdx[k] * n + j];
      }
    }
  }
  bool isDifferential(int i) const override { return differential_[i]; }
  std::string variableName(int i) const override { return names_[i]; }

  // Latest time the residual was evaluated at.
  double maxTime = -1e300;

 private:
  std::vector<std::string> names_;
  std::vector<bool> differential_;
  SparsePattern pattern_;
  Residual residual_;
  Jacobian jacobian_;
};

// y' = -k y.
LambdaDae decay(double k) {
  return LambdaDae(
      {"tank.m"}, {true}, patternFrom(1, {{0, 0}}),
      [k](double, const double* y, const double* yp, double* r) { r[0] = yp[0] + k * y[0]; },
      [k](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = k + cj;
      });
}

// x' = -x + z, 0 = z - 2 x, so x = x0 e^t and z = 2 x.
LambdaDae semiExplicit() {
  return LambdaDae(
      {"x", "z"}, {true, false}, patternFrom(2, {{0, 0}, {0, 1}, {1, 0}, {1, 1}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0] - y[1];
        r[1] = y[1] - 2.0 * y[0];
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;  // dr0/dx
        d[1] = -1.0;      // dr0/dz
        d[2] = -2.0;      // dr1/dx
        d[3] = 1.0;       // dr1/dz
      });
}

// Robertson's chemical kinetics as an index-1 DAE with the conservation law.
LambdaDae robertson() {
  return LambdaDae(
      {"y1", "y2", "y3"}, {true, true, false},
      patternFrom(3, {{0, 0}, {0, 1}, {0, 2}, {1, 0}, {1, 1}, {1, 2}, {2, 0}, {2, 1}, {2, 2}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + 0.04 * y[0] - 1e4 * y[1] * y[2];
        r[1] = yp[1] - 0.04 * y[0] + 1e4 * y[1] * y[2] + 3e7 * y[1] * y[1];
        r[2] = y[0] + y[1] + y[2] - 1.0;
      },
      [](double, const double* y, const double*, double cj, std::vector<double>& d) {
        d[0] = 0.04 + cj;
        d[1] = -1e4 * y[2];
        d[2] = -1e4 * y[1];
        d[3] = -0.04;
        d[4] = 1e4 * y[2] + 6e7 * y[1] + cj;
        d[5] = 1e4 * y[1];
        d[6] = 1.0;
        d[7] = 1.0;
        d[8] = 1.0;
      });
}

TEST(IdaSolver, ScalarDecayMatchesExponential) {
  const double k = 2.0;
  LambdaDae dae = decay(k);
  IdaOptions options;
  options.rtol = 1e-6;
  options.atol = 1e-12;
  const std::vector<double> y0{1.0}, yp0{-k};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  for (double t : {0.1, 0.25, 0.5, 1.0, 1.5, 2.0}) {
    solver.advanceTo(t);
    const double exact = std::exp(-k * t);
    EXPECT_LT(std::abs(solver.y()[0] - exact) / exact, 10 * options.rtol) << "t = " << t;
    EXPECT_NEAR(solver.yp()[0], -k * exact, 1e-4 * k * exact) << "t = " << t;
  }
}

// IDA's vectors run on pneumo's kernels unless told otherwise, with the same solution bit for bit.
TEST(IdaSolver, VectorKernelsArePneumosByDefaultAndGiveTheSameSolution) {
  LambdaDae dae = decay(2.0);
  const std::vector<double> y0{1.0}, yp0{-2.0};
  IdaOptions library;
  library.optimizedVectorKernels = false;
  IdaSolver ours(dae, 0.0, y0, yp0, IdaOptions{});
  IdaSolver theirs(dae, 0.0, y0, yp0, library);
  EXPECT_TRUE(ours.usesOptimizedVectorKernels());
  EXPECT_FALSE(theirs.usesOptimizedVectorKernels());
  for (double t : {0.5, 1.0, 2.0}) {
    ours.advanceTo(t);
    theirs.advanceTo(t);
    EXPECT_EQ(ours.y()[0], theirs.y()[0]) << "t = " << t;
    EXPECT_EQ(ours.stats().steps, theirs.stats().steps) << "t = " << t;
  }
}

TEST(IdaSolver, ConsistentInitialConditionsFixAlgebraicAndDerivatives) {
  LambdaDae dae = semiExplicit();
  IdaOptions options;
  options.rtol = 1e-7;
  options.atol = 1e-10;
  // z and both derivatives are wrong; x is kept.
  const std::vector<double> y0{1.0, 5.0}, yp0{0.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  solver.calcConsistentInitialConditions(0.1);
  EXPECT_DOUBLE_EQ(solver.time(), 0.0);
  EXPECT_NEAR(solver.y()[0], 1.0, 1e-12);
  EXPECT_NEAR(solver.y()[1], 2.0, 1e-8);
  EXPECT_NEAR(solver.yp()[0], 1.0, 1e-8);
  for (double t : {0.5, 1.0}) {
    solver.advanceTo(t);
    const double x = std::exp(t);
    EXPECT_NEAR(solver.y()[0] / x, 1.0, 1e-5) << "t = " << t;
    EXPECT_NEAR(solver.y()[1] / (2 * x), 1.0, 1e-5) << "t = " << t;
  }
}

TEST(IdaSolver, RobertsonMatchesReference) {
  LambdaDae dae = robertson();
  IdaOptions options;
  options.rtol = 1e-6;
  options.atolPerVariable = {1e-10, 1e-14, 1e-10};
  const std::vector<double> y0{1.0, 0.0, 0.0}, yp0{-0.04, 0.04, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  solver.calcConsistentInitialConditions(0.4);
  solver.advanceTo(0.4);
  const auto y = solver.y();
  EXPECT_NEAR(y[0], 0.98517, 1e-5);
  EXPECT_NEAR(y[1] / 3.3864e-5, 1.0, 1e-4);
  EXPECT_NEAR(y[2] / 1.4794e-2, 1.0, 1e-4);
  EXPECT_NEAR(y[0] + y[1] + y[2], 1.0, 1e-12);
  // Far along the stiff transient, where the conservation law must still hold.
  for (double t : {4.0, 40.0}) {
    solver.advanceTo(t);
    const auto yt = solver.y();
    EXPECT_NEAR(yt[0] + yt[1] + yt[2], 1.0, 1e-12) << "t = " << t;
  }
  // Reference at t = 40 from the SUNDIALS Robertson examples.
  EXPECT_NEAR(solver.y()[0] / 0.71580, 1.0, 1e-3);
  EXPECT_NEAR(solver.y()[1] / 9.1850e-6, 1.0, 1e-3);
  for (double t : {4e3, 4e5, 4e7}) {
    solver.advanceTo(t);
    const auto yt = solver.y();
    EXPECT_NEAR(yt[0] + yt[1] + yt[2], 1.0, 1e-12) << "t = " << t;
    EXPECT_GT(yt[1], 0.0) << "t = " << t;
  }
}

TEST(IdaSolver, JacobianMatchesFiniteDifferences) {
  LambdaDae dae = robertson();
  const std::vector<double> y{0.9, 2e-5, 0.1 - 2e-5}, yp{-0.01, 1e-3, 0.0};
  EXPECT_LT(maxJacobianError(dae, 0.0, y, yp, 10.0), 1e-6);
  LambdaDae semi = semiExplicit();
  const std::vector<double> y2{1.0, 2.0}, yp2{1.0, 0.0};
  EXPECT_LT(maxJacobianError(semi, 0.0, y2, yp2, 100.0), 1e-6);
}

TEST(IdaSolver, JacobianCheckFindsWrongAndMissingEntries) {
  // dr0/dz is wrong (should be -1).
  LambdaDae wrong(
      {"x", "z"}, {true, false}, patternFrom(2, {{0, 0}, {0, 1}, {1, 0}, {1, 1}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0] - y[1];
        r[1] = y[1] - 2.0 * y[0];
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[1] = -3.0;
        d[2] = -2.0;
        d[3] = 1.0;
      });
  const std::vector<double> y{1.0, 2.0}, yp{1.0, 0.0};
  const JacobianCheck wrongCheck = checkJacobian(wrong, 0.0, y, yp, 5.0);
  EXPECT_NEAR(wrongCheck.maxError, 2.0 / 3.0, 1e-6);
  EXPECT_EQ(wrongCheck.row, 0);
  EXPECT_EQ(wrongCheck.column, 1);
  EXPECT_NEAR(wrongCheck.finiteDifference, -1.0, 1e-8);

  // dr1/dx is missing from the pattern.
  LambdaDae missing(
      {"x", "z"}, {true, false}, patternFrom(2, {{0, 0}, {0, 1}, {1, 1}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0] - y[1];
        r[1] = y[1] - 2.0 * y[0];
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[1] = -1.0;
        d[3] = 1.0;
      });
  const JacobianCheck missingCheck = checkJacobian(missing, 0.0, y, yp, 5.0);
  EXPECT_NEAR(missingCheck.maxError, 1.0, 1e-6);
  EXPECT_EQ(missingCheck.row, 1);
  EXPECT_EQ(missingCheck.column, 0);
}

TEST(IdaSolver, NonFiniteResidualIsReportedWithEquationAndTime) {
  // pipe.x' = -sqrt(1 - t) is NaN beyond t = 1.
  LambdaDae dae(
      {"pipe.x"}, {true}, patternFrom(1, {{0, 0}}),
      [](double t, const double*, const double* yp, double* r) { r[0] = yp[0] + std::sqrt(1 - t); },
      [](double, const double*, const double*, double cj, std::vector<double>& d) { d[0] = cj; });
  IdaOptions options;
  const std::vector<double> y0{0.0}, yp0{-1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  try {
    solver.advanceTo(2.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NEAR(e.time(), 1.0, 1e-3) << msg;
    EXPECT_NE(msg.find("IDA failed at t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("NaN or Inf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("equation 0 (involving pipe.x)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("likely cause"), std::string::npos) << msg;
    EXPECT_NEAR(solver.time(), e.time(), 0.0);
  }
}

TEST(IdaSolver, NonFiniteStartResidualFailsInitialization) {
  // log of a negative start value.
  LambdaDae dae(
      {"gas.p"}, {true}, patternFrom(1, {{0, 0}}),
      [](double, const double* y, const double* yp, double* r) { r[0] = yp[0] + std::log(y[0]); },
      [](double, const double* y, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 / y[0] + cj;
      });
  const std::vector<double> y0{-1.0}, yp0{0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  try {
    solver.calcConsistentInitialConditions(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("could not find consistent initial values at t = 0"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("equation 0 (involving gas.p)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("NaN or Inf"), std::string::npos) << msg;
  }
}

// x' + x = 0 twice over; z appears in no equation.
LambdaDae structurallySingular() {
  return LambdaDae(
      {"x", "valve.z"}, {true, false}, patternFrom(2, {{0, 0}, {1, 0}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0];
        r[1] = 2.0 * (yp[0] + y[0]);
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[2] = 2.0 * (1.0 + cj);
      });
}

TEST(IdaSolver, StructurallySingularSystemFailsInitialization) {
  LambdaDae dae = structurallySingular();
  const std::vector<double> y0{1.0, 0.0}, yp0{-1.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  try {
    solver.calcConsistentInitialConditions(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("could not find consistent initial values"), std::string::npos) << msg;
    EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("valve.z"), std::string::npos) << msg;
    EXPECT_DOUBLE_EQ(e.time(), 0.0);
  }
}

TEST(IdaSolver, StructurallySingularSystemFailsIntegration) {
  LambdaDae dae = structurallySingular();
  const std::vector<double> y0{1.0, 0.0}, yp0{-1.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  try {
    solver.advanceTo(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("IDA failed at t = 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the Jacobian is singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("valve.z"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, NumericallySingularSystemNamesTheUnknown) {
  // The pattern has dr1/dz but its value is 0: 0 = x - 1 + 0 * z determines nothing new.
  LambdaDae dae(
      {"x", "valve.z"}, {true, false}, patternFrom(2, {{0, 0}, {1, 0}, {1, 1}}),
      [](double t, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0];
        r[1] = y[0] - std::exp(-t);
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[2] = 1.0;
        d[3] = 0.0;
      });
  const std::vector<double> y0{1.0, 0.0}, yp0{-1.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  try {
    solver.advanceTo(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("the Jacobian is singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("numerically singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("valve.z"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, JacobianBecomingSingularLaterIsReported) {
  // 0 = g(t) (z - 1) with g = max(0.5 - t, 0): z is determined only before t = 0.5.
  const auto g = [](double t) { return std::max(0.5 - t, 0.0); };
  LambdaDae dae(
      {"x", "valve.z"}, {true, false}, patternFrom(2, {{0, 0}, {0, 1}, {1, 1}}),
      [g](double t, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0] - y[1];
        r[1] = g(t) * (y[1] - 1.0);
      },
      [g](double t, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[1] = -1.0;
        d[3] = g(t);
      });
  const std::vector<double> y0{0.0, 1.0}, yp0{1.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  solver.calcConsistentInitialConditions(1.0);
  try {
    solver.advanceTo(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    // IDA reuses Jacobians, so the singularity shows when the Jacobian is next evaluated.
    EXPECT_GE(e.time(), 0.5) << msg;
    EXPECT_LT(e.time(), 1.0) << msg;
    EXPECT_NE(msg.find("the Jacobian is singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("valve.z"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, UnhandledJumpReportsCollapsedStep) {
  // valve.open jumps from 0 to 1 at t = 1 with no event to restart the integration there.
  LambdaDae dae(
      {"other.v", "valve.open"}, {true, false}, patternFrom(2, {{0, 0}, {1, 1}}),
      [](double t, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0];
        r[1] = y[1] - (t < 1.0 ? 0.0 : 1.0);
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[3] = 1.0;
      });
  IdaOptions options;
  options.maxSteps = 2000;
  const std::vector<double> y0{1.0, 0.0}, yp0{-1.0, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  try {
    solver.advanceTo(2.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NEAR(e.time(), 1.0, 1e-9) << msg;
    EXPECT_NE(msg.find("IDA_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_NE(msg.find("step size collapsed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not handled as an event near t = 1"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, ChatteringReportsLargestLocalErrors) {
  // spring.x' = +-1 switching at spring.x = 1 without an event: it chatters there.
  LambdaDae dae(
      {"other.v", "spring.x"}, {true, true}, patternFrom(2, {{0, 0}, {1, 1}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] + y[0];
        r[1] = yp[1] - (y[1] < 1.0 ? 1.0 : -1.0);
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
        d[3] = cj;
      });
  IdaOptions options;
  options.maxSteps = 2000;
  const std::vector<double> y0{1.0, 0.0}, yp0{-1.0, 1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  try {
    solver.advanceTo(2.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NEAR(e.time(), 1.0, 0.01) << msg;
    EXPECT_NE(msg.find("largest local errors: spring.x (value "), std::string::npos) << msg;
    EXPECT_NE(msg.find("likely cause: more than 2000 steps"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, BlowUpReportsOverflow) {
  // x' = x^2 from x = 1 blows up at t = 1.
  LambdaDae dae(
      {"spring.x", "other.v"}, {true, true}, patternFrom(2, {{0, 0}, {1, 1}}),
      [](double, const double* y, const double* yp, double* r) {
        r[0] = yp[0] - y[0] * y[0];
        r[1] = yp[1] + y[1];
      },
      [](double, const double* y, const double*, double cj, std::vector<double>& d) {
        d[0] = -2.0 * y[0] + cj;
        d[3] = 1.0 + cj;
      });
  const std::vector<double> y0{1.0, 1.0}, yp0{1.0, -1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  try {
    solver.advanceTo(2.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NEAR(e.time(), 1.0, 1e-3) << msg;
    EXPECT_NE(msg.find("NaN or Inf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("equation 0 (involving spring.x)"), std::string::npos) << msg;
  }
}

TEST(IdaSolver, TooMuchWorkSaysSo) {
  LambdaDae dae = decay(1.0);
  IdaOptions options;
  options.maxSteps = 5;
  const std::vector<double> y0{1.0}, yp0{-1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  try {
    solver.advanceTo(100.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("IDA_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_NE(msg.find("more than 5 steps"), std::string::npos) << msg;
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 100.0);
  }
}

TEST(IdaSolver, StatsAreCounted) {
  LambdaDae dae = robertson();
  IdaOptions options;
  options.atolPerVariable = {1e-10, 1e-14, 1e-10};
  const std::vector<double> y0{1.0, 0.0, 0.0}, yp0{-0.04, 0.04, 0.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  solver.advanceTo(40.0);
  const IdaStats s = solver.stats();
  EXPECT_GT(s.steps, 0);
  EXPECT_GT(s.residualEvals, 0);
  EXPECT_GT(s.jacobianEvals, 0);
  EXPECT_GT(s.nonlinIters, 0);
  EXPECT_GE(s.nonlinConvFails, 0);
  EXPECT_GE(s.errTestFails, 0);
  EXPECT_GE(s.lastOrder, 1);
  EXPECT_GT(s.lastStep, 0.0);
}

TEST(IdaSolver, AdvanceToHitsOutputTimesExactlyWithoutOvershoot) {
  LambdaDae dae = decay(0.5);
  const std::vector<double> y0{1.0}, yp0{-0.5};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  for (int i = 1; i <= 10; ++i) {
    const double tout = 0.1 * i;
    solver.advanceTo(tout);
    EXPECT_EQ(solver.time(), tout);
    EXPECT_LE(dae.maxTime, tout);
  }
  // The same time again is a no-op; going back is refused.
  solver.advanceTo(1.0);
  EXPECT_EQ(solver.time(), 1.0);
  EXPECT_THROW(solver.advanceTo(0.5), std::invalid_argument);
}

// y' = -y from y = 1 with root functions of t and of y: t - 0.3 (rising at 0.3), y - 0.5
// (falling at ln 2), y - (0.5 - 1e-9) (falling 2e-9 later, inside the same step), y - 0.25
// (falling at ln 4) and y - 1, which is zero at the start and so never reported.
class DecayWithRoots : public LambdaDae {
 public:
  DecayWithRoots() : LambdaDae(decay(1.0)) {}
  int numRoots() const override { return 5; }
  void roots(double t, const double* y, const double*, double* g) override {
    g[0] = t - 0.3;
    g[1] = y[0] - 0.5;
    g[2] = y[0] - (0.5 - 1e-9);
    g[3] = y[0] - 0.25;
    g[4] = y[0] - 1.0;
  }
};

// Roots come back one at a time, in order, at their closed-form times and with their
// directions, including two in the same step without a restart between them.
TEST(IdaSolver, RootsAreReturnedInOrderAtTheirTimes) {
  DecayWithRoots dae;
  IdaOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const std::vector<double> y0{1.0}, yp0{-1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  // The closed-form time, the function and its direction; at the root the function is zero on
  // the step's interpolant (the root's location), and the time is as accurate as the solution.
  struct Expected {
    double time;
    int function, direction;
    double threshold;
  };
  const std::vector<Expected> expected = {{0.3, 0, 1, 0.0},
                                          {std::log(2.0), 1, -1, 0.5},
                                          {-std::log(0.5 - 1e-9), 2, -1, 0.5 - 1e-9},
                                          {std::log(4.0), 3, -1, 0.25}};
  double previous = 0.0;
  for (const Expected& e : expected) {
    ASSERT_TRUE(solver.advanceTo(2.0)) << "no root near t = " << e.time;
    EXPECT_NEAR(solver.time(), e.time, 1e-9);
    if (e.function > 0) {
      EXPECT_NEAR(solver.y()[0], e.threshold, 1e-14);
    }
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(solver.rootsFound()[i], i == e.function ? e.direction : 0) << i;
    EXPECT_GT(solver.time(), previous);
    previous = solver.time();
  }
  EXPECT_FALSE(solver.advanceTo(2.0));
  EXPECT_EQ(solver.time(), 2.0);
}

TEST(IdaSolver, ReinitRestartsAfterAJumpAndKeepsCounting) {
  const double k = 1.0;
  LambdaDae dae = decay(k);
  IdaOptions options;
  options.atol = 1e-12;
  const std::vector<double> y0{1.0}, yp0{-k};
  IdaSolver solver(dae, 0.0, y0, yp0, options);
  solver.advanceTo(1.0);
  const long stepsBefore = solver.stats().steps;
  // Jump back to 1 at t = 1.
  const std::vector<double> y1{1.0}, yp1{0.0};
  solver.reinit(1.0, y1, yp1);
  solver.calcConsistentInitialConditions(2.0);
  EXPECT_NEAR(solver.yp()[0], -k, 1e-6);
  solver.advanceTo(2.0);
  EXPECT_NEAR(solver.y()[0] / std::exp(-k), 1.0, 1e-5);
  EXPECT_GT(solver.stats().steps, stepsBefore);
}

// x' = -x + z1 with [s 1; 1 s] (z1, z2) = (1, 2): z1 = (s - 2)/(s^2 - 1). The coefficient s
// jumps at restarts (a sampled input), so the Jacobian's values change while its pattern stays.
struct SwitchedCoupling {
  double s = 1e3;
  LambdaDae dae() {
    return LambdaDae(
        {"x", "z1", "z2"}, {true, false, false},
        patternFrom(3, {{0, 0}, {0, 1}, {1, 1}, {1, 2}, {2, 1}, {2, 2}}),
        [this](double, const double* y, const double* yp, double* r) {
          r[0] = yp[0] + y[0] - y[1];
          r[1] = s * y[1] + y[2] - 1.0;
          r[2] = y[1] + s * y[2] - 2.0;
        },
        [this](double, const double*, const double*, double cj, std::vector<double>& d) {
          d[0] = 1.0 + cj;
          d[1] = -1.0;
          d[4] = s;
          d[5] = 1.0;
          d[7] = 1.0;
          d[8] = s;
        });
  }
  double z1() const { return (s - 2.0) / (s * s - 1.0); }
};

// x after a segment of length h from x0 with z1 constant: z1 + (x0 - z1) e^-h.
double coupledX(double x0, double z1, double h) { return z1 + (x0 - z1) * std::exp(-h); }

// The coupling integrated from x = 1 at t = 0, tightly; restart() sets a new s at the current
// time and restarts there from the values reached.
struct SwitchedCouplingRun {
  SwitchedCoupling coupling;
  LambdaDae dae = coupling.dae();
  IdaSolver solver;
  SwitchedCouplingRun()
      : solver(dae, 0.0, std::vector<double>{1.0, coupling.z1(), 0.0}, std::vector<double>(3, 0.0),
               tight()) {
    solver.calcConsistentInitialConditions(0.1);
  }
  static IdaOptions tight() {
    IdaOptions options;
    options.rtol = 1e-8;
    options.atol = 1e-12;
    return options;
  }
  void restart(double s, double next) {
    coupling.s = s;
    const std::vector<double> y(solver.y().begin(), solver.y().end()), yp(y.size(), 0.0);
    solver.reinit(solver.time(), y, yp);
    solver.calcConsistentInitialConditions(next);
  }
};

// Restarts keep KLU's ordering and pivots: one factorization from scratch for twenty segments,
// every later setup a refactorization, and the solution still the closed form.
TEST(IdaSolver, RestartsRefactorWithTheKeptPivotOrder) {
  SwitchedCouplingRun run;
  double x = 1.0;
  for (int segment = 0; segment < 20; ++segment) {
    const double t = 0.1 * (segment + 1);
    run.solver.advanceTo(t);
    x = coupledX(x, run.coupling.z1(), 0.1);
    EXPECT_NEAR(run.solver.y()[0], x, 1e-6) << "t = " << t;
    EXPECT_NEAR(run.solver.y()[1], run.coupling.z1(), 1e-9) << "t = " << t;
    // A new coefficient of the same sign and size: the kept pivots still fit.
    run.restart(segment % 2 == 0 ? 2e3 : 1e3, t + 0.1);
  }
  EXPECT_EQ(run.solver.stats().luFactorizations, 1);
  EXPECT_GT(run.solver.stats().jacobianEvals, 20);
}

// A pivot order kept from s = 1000 (the diagonal) does not fit s = 0 (a zero diagonal): the
// refactorization fails, the matrix is factored afresh, and the run goes on with the closed
// form's z1 = 2.
TEST(IdaSolver, APivotOrderThatNoLongerFitsIsFactoredAfresh) {
  SwitchedCouplingRun run;
  run.solver.advanceTo(0.5);
  const double x = coupledX(1.0, run.coupling.z1(), 0.5);
  run.restart(0.0, 1.0);
  run.solver.advanceTo(1.0);
  EXPECT_NEAR(run.solver.y()[1], 2.0, 1e-9);
  EXPECT_NEAR(run.solver.y()[0], coupledX(x, 2.0, 0.5), 1e-6);
  EXPECT_EQ(run.solver.stats().luFactorizations, 2);
}

TEST(IdaSolver, CallbackExceptionsPropagateUnchanged) {
  LambdaDae dae(
      {"x"}, {true}, patternFrom(1, {{0, 0}}),
      [](double t, const double* y, const double* yp, double* r) {
        if (t > 0.5) throw std::domain_error("assert failed: x > 0.5");
        r[0] = yp[0] + y[0];
      },
      [](double, const double*, const double*, double cj, std::vector<double>& d) {
        d[0] = 1.0 + cj;
      });
  const std::vector<double> y0{1.0}, yp0{-1.0};
  IdaSolver solver(dae, 0.0, y0, yp0, IdaOptions{});
  EXPECT_THROW(solver.advanceTo(1.0), std::domain_error);
}

TEST(IdaSolver, RejectsInconsistentSizes) {
  LambdaDae dae = decay(1.0);
  const std::vector<double> two{1.0, 2.0}, one{1.0};
  EXPECT_THROW(IdaSolver(dae, 0.0, two, one, IdaOptions{}), std::invalid_argument);
  IdaOptions options;
  options.atolPerVariable = {1e-8, 1e-8};
  EXPECT_THROW(IdaSolver(dae, 0.0, one, one, options), std::invalid_argument);
}

}  // namespace
}  // namespace pneumo::sim
