// The optimisation stage against independent references: closed-form optima of the double
// integrator (minimum energy, minimum time), the Bryson-Denham benchmark with its published
// objective, mesh convergence, the exact NLP derivatives against finite differences, the
// messages for bad problems, the flat text of an optimization and the mesh settings in the model.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/optim/collocation.h"
#include "engine/optim/optimize.h"
#include "engine/optim/problem.h"
#include "engine/optim/transcription.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/command_test.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// Messages point into the sources, so they live as long as the tests.
lang::SourceManager& sources() {
  static lang::SourceManager s;
  return s;
}

std::string example(const std::string& name) {
  return std::string(PNEUMO_SOURCE_DIR) + "/examples/optim/" + name;
}

// The double integrator x'' = u from rest at 0 to rest at 1 in 1 s with the integral of u^2 as
// objective; u's attributes and the class annotation vary.
std::string doubleIntegrator(const std::string& name, const std::string& uAttributes,
                             const std::string& annotation = "") {
  return "optimization " + name +
         "(objectiveIntegrand = u^2, startTime = 0, finalTime = 1)\n"
         "  input Real u(" +
         uAttributes +
         ");\n"
         "  Real x(start = 0, fixed = true);\n"
         "  Real v(start = 0, fixed = true);\n"
         "equation\n"
         "  der(x) = v;\n"
         "  der(v) = u;\n"
         "constraint\n"
         "  x(finalTime) = 1;\n"
         "  v(finalTime) = 0;\n" +
         (annotation.empty() ? "" : "  annotation(" + annotation + ");\n") + "end " + name + ";\n";
}

optim::Problem problemFromFile(const std::string& path) {
  return optim::buildProblem(structure::compileStructure(flattenFile(sources(), path, {})));
}

optim::Problem problemFromText(const std::string& name, const std::string& text) {
  return optim::buildProblem(structure::compileStructure(flattenText(sources(), name, text, {})));
}

optim::OptimizeOptions quiet(int intervals, const std::string& scheme = "radau", int order = 3) {
  optim::OptimizeOptions o;
  o.intervals = intervals;
  o.scheme = scheme;
  o.order = order;
  o.printLevel = 0;
  return o;
}

// The message of the ModelError that f throws ("" when it throws none).
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const lang::ModelError& e) {
    return e.format();
  }
  return "";
}

// --- Collocation coefficients ------------------------------------------------

TEST(Collocation, RadauPointsAndWeightsMatchTheTables) {
  // Hairer and Wanner, Solving ODEs II, table 5.6: Radau IIA of order 3 and 5.
  optim::CollocationScheme r2 = optim::radauScheme(2);
  EXPECT_NEAR(r2.c[1], 1.0 / 3.0, 1e-14);
  EXPECT_NEAR(r2.A[1][1], 5.0 / 12.0, 1e-14);
  EXPECT_NEAR(r2.A[1][2], -1.0 / 12.0, 1e-14);
  EXPECT_NEAR(r2.b[1], 3.0 / 4.0, 1e-14);
  EXPECT_NEAR(r2.b[2], 1.0 / 4.0, 1e-14);
  optim::CollocationScheme r3 = optim::radauScheme(3);
  EXPECT_NEAR(r3.c[1], (4.0 - std::sqrt(6.0)) / 10.0, 1e-14);
  EXPECT_NEAR(r3.c[2], (4.0 + std::sqrt(6.0)) / 10.0, 1e-14);
  EXPECT_NEAR(r3.b[3], 1.0 / 9.0, 1e-14);
  EXPECT_NEAR(r3.b[1], (16.0 - std::sqrt(6.0)) / 36.0, 1e-14);
  // K points integrate polynomials up to degree 2K - 2 exactly (the quadrature has order 2K - 1).
  for (int k = 1; k <= 5; ++k) {
    optim::CollocationScheme s = optim::radauScheme(k);
    for (int degree = 0; degree <= 2 * k - 2; ++degree) {
      double sum = 0.0;
      for (int j = 1; j <= k; ++j) sum += s.b[j] * std::pow(s.c[j], degree);
      EXPECT_NEAR(sum, 1.0 / (degree + 1), 1e-13) << "K = " << k << ", degree " << degree;
    }
  }
}

// --- Problems with known optima -------------------------------------------------

// Minimum-energy transfer: u(t) = 6 - 12 t, x(t) = 3 t^2 - 2 t^3, J = 12.
TEST(KnownOptima, DoubleIntegratorMinimumEnergyMatchesTheClosedForm) {
  optim::Problem p = problemFromFile(example("DoubleIntegrator.mo"));
  optim::OptimizeResult r = optim::optimize(p, quiet(20));
  EXPECT_NEAR(r.objective, 12.0, 1e-8);
  const optim::Trajectory& t = r.trajectory;
  int u = t.column("u"), x = t.column("x"), v = t.column("v");
  ASSERT_GE(u, 0);
  ASSERT_GE(x, 0);
  ASSERT_GE(v, 0);
  double uError = 0.0, xError = 0.0, vError = 0.0;
  // Row 0 is the start, where Radau has no collocation point (it takes the first point's input).
  for (std::size_t i = 1; i < t.time.size(); ++i) {
    double s = t.time[i];
    uError = std::max(uError, std::fabs(t.rows[i][u] - (6.0 - 12.0 * s)));
    xError = std::max(xError, std::fabs(t.rows[i][x] - (3.0 * s * s - 2.0 * s * s * s)));
    vError = std::max(vError, std::fabs(t.rows[i][v] - (6.0 * s - 6.0 * s * s)));
  }
  // The exact solution is a polynomial that Radau IIA with three points reproduces.
  EXPECT_LT(uError, 1e-7);
  EXPECT_LT(xError, 1e-8);
  EXPECT_LT(vError, 1e-8);
  EXPECT_LT(r.maxCollocationDefect, 1e-9);
}

// The trapezoidal rule converges with order 2: the error in J falls by about 4 per halving.
TEST(KnownOptima, TrapezoidalDoubleIntegratorConvergesWithMeshRefinement) {
  optim::Problem p = problemFromFile(example("DoubleIntegrator.mo"));
  double e1 = std::fabs(optim::optimize(p, quiet(10, "trapezoidal")).objective - 12.0);
  double e2 = std::fabs(optim::optimize(p, quiet(20, "trapezoidal")).objective - 12.0);
  double e3 = std::fabs(optim::optimize(p, quiet(40, "trapezoidal")).objective - 12.0);
  EXPECT_LT(e3, e2);
  EXPECT_LT(e2, e1);
  EXPECT_LT(e3, 5e-2);
  if (e3 > 1e-12) {
    EXPECT_GT(e2 / e3, 3.0);
    EXPECT_LT(e2 / e3, 5.0);
  }
}

// Bang-bang minimum time over a unit distance with |u| <= 1: T = 2, u = +1 then -1.
TEST(KnownOptima, MinimumTimeDoubleIntegratorTakesTwoSeconds) {
  optim::Problem p = problemFromFile(example("MinimumTime.mo"));
  optim::OptimizeResult r = optim::optimize(p, quiet(40));
  EXPECT_NEAR(r.finalTime, 2.0, 1e-4);
  EXPECT_NEAR(r.objective, 2.0, 1e-4);
  const optim::Trajectory& t = r.trajectory;
  int u = t.column("u");
  ASSERT_GE(u, 0);
  // Away from the switch at T/2 the input sits on its bounds.
  for (std::size_t i = 1; i < t.time.size(); ++i) {
    if (std::fabs(t.time[i] - 1.0) < 0.1) continue;
    EXPECT_NEAR(t.rows[i][u], t.time[i] < 1.0 ? 1.0 : -1.0, 1e-3) << "t = " << t.time[i];
  }
}

// Bryson, Denham and Dreyfus (1963): x <= l = 1/9 gives J = 4 / (9 l) = 4.
TEST(KnownOptima, BrysonDenhamReachesThePublishedObjective) {
  optim::Problem p = problemFromFile(example("BrysonDenham.mo"));
  optim::OptimizeResult r50 = optim::optimize(p, quiet(50));
  optim::OptimizeResult r100 = optim::optimize(p, quiet(100));
  EXPECT_NEAR(r100.objective, 4.0, 1e-4);
  // Convergence: halving the mesh changes the objective by less than 1e-4.
  EXPECT_LT(std::fabs(r100.objective - r50.objective), 1e-4);
  // Collocation defects within Ipopt's convergence tolerance (tol = 1e-8, with rounding).
  EXPECT_LT(r100.maxCollocationDefect, 1.1e-8);
  int x = r100.trajectory.column("x");
  double xMax = 0.0;
  for (const std::vector<double>& row : r100.trajectory.rows) xMax = std::max(xMax, row[x]);
  EXPECT_LT(xMax, 1.0 / 9.0 + 1e-7);
  EXPECT_GT(xMax, 1.0 / 9.0 - 1e-4);  // the constraint is active
}

// --- Exact derivatives against finite differences --------------------------------

// Nonlinear dynamics with an implicit algebraic variable, a parameter computed from a free
// one, a free final time, Mayer and Lagrange terms, path and point constraints.
const char* kNonlinear = R"(
optimization Nonlinear(objective = x(finalTime)^2 + k*finalTime, objectiveIntegrand = u^2 + sin(x)*z,
                       startTime = 0, finalTime(free = true, min = 0.5, max = 3, initialGuess = 1.3))
  parameter Real k(free = true, min = 0, max = 5, initialGuess = 0.7) = 1;
  parameter Real c = 2*k;
  input Real u(min = -2, max = 2);
  Real x(start = 0.1, fixed = true);
  Real v(start = 0, fixed = true);
  Real z;
equation
  der(x) = v*exp(-0.1*x) + 0.1*time*u;
  der(v) = -c*sin(x) + u*z - 0.2*v^2;
  z + 0.1*z^3 = v + u*x;
constraint
  x*v <= 2;
  x(finalTime) + v(finalTime) >= 0.5;
end Nonlinear;
)";

void checkDerivatives(const std::string& scheme, int order) {
  optim::Problem p = problemFromText("Nonlinear.mo", kNonlinear);
  ASSERT_EQ(p.nd, 2);
  ASSERT_GE(p.n, 3);  // z stays an unknown: it has no explicit solution
  optim::CollocationScheme s =
      scheme == "radau" ? optim::radauScheme(order) : optim::trapezoidalScheme();
  optim::Transcription nlp(p, s, 3);
  const int n = nlp.numVariables(), m = nlp.numConstraints();
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> x(n), lambda(m);
  for (double& xi : x) xi = 0.5 * uni(rng);
  x[nlp.tfIndex()] = 1.7;
  x[nlp.pIndex(0)] = 0.9;
  for (double& l : lambda) l = uni(rng);
  const double sigma = 0.8;

  // Objective gradient and constraint Jacobian.
  std::vector<double> grad(n), jac(nlp.jacobianRows().size());
  nlp.gradient(x.data(), grad.data());
  nlp.jacobian(x.data(), jac.data());
  std::vector<double> dense(static_cast<std::size_t>(m) * n, 0.0);
  for (std::size_t k = 0; k < jac.size(); ++k)
    dense[nlp.jacobianRows()[k] * n + nlp.jacobianCols()[k]] += jac[k];
  // Gradient of the Lagrangian, for the Hessian.
  auto lagrangianGradient = [&](const std::vector<double>& at) {
    std::vector<double> gf(n), jv(nlp.jacobianRows().size());
    nlp.gradient(at.data(), gf.data());
    nlp.jacobian(at.data(), jv.data());
    for (double& v : gf) v *= sigma;
    for (std::size_t k = 0; k < jv.size(); ++k)
      gf[nlp.jacobianCols()[k]] += lambda[nlp.jacobianRows()[k]] * jv[k];
    return gf;
  };
  std::vector<double> hv(nlp.hessianRows().size());
  nlp.hessian(x.data(), sigma, lambda.data(), hv.data());
  std::vector<double> hess(static_cast<std::size_t>(n) * n, 0.0);
  for (std::size_t k = 0; k < hv.size(); ++k) {
    int r = nlp.hessianRows()[k], c = nlp.hessianCols()[k];
    ASSERT_GE(r, c);
    hess[r * n + c] += hv[k];
    if (r != c) hess[c * n + r] += hv[k];
  }

  double worstJ = 0.0, worstH = 0.0, worstG = 0.0;
  std::vector<double> gp(m), gm(m);
  for (int j = 0; j < n; ++j) {
    double h = 1e-6 * std::max(1.0, std::fabs(x[j]));
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    double fd = (nlp.objective(xp.data()) - nlp.objective(xm.data())) / (2 * h);
    worstG = std::max(worstG, std::fabs(fd - grad[j]) / std::max(1.0, std::fabs(fd)));
    nlp.constraints(xp.data(), gp.data());
    nlp.constraints(xm.data(), gm.data());
    for (int i = 0; i < m; ++i) {
      double d = (gp[i] - gm[i]) / (2 * h);
      worstJ = std::max(worstJ, std::fabs(d - dense[i * n + j]) / std::max(1.0, std::fabs(d)));
    }
    std::vector<double> lp = lagrangianGradient(xp), lm = lagrangianGradient(xm);
    for (int i = 0; i < n; ++i) {
      double d = (lp[i] - lm[i]) / (2 * h);
      worstH = std::max(worstH, std::fabs(d - hess[i * n + j]) / std::max(1.0, std::fabs(d)));
    }
  }
  EXPECT_LT(worstG, 1e-7) << scheme;
  EXPECT_LT(worstJ, 1e-7) << scheme;
  EXPECT_LT(worstH, 1e-7) << scheme;
}

TEST(Derivatives, RadauJacobianAndHessianMatchFiniteDifferences) { checkDerivatives("radau", 2); }
TEST(Derivatives, TrapezoidalJacobianAndHessianMatchFiniteDifferences) {
  checkDerivatives("trapezoidal", 1);
}

// --- Bad problems ----------------------------------------------------------------

TEST(BadProblems, NothingToOptimise) {
  std::string msg = errorOf([] {
    problemFromText("NoInputs.mo",
                    "optimization NoInputs(objective = x, finalTime = 1)\n"
                    "  Real x(start = 1, fixed = true);\n"
                    "equation\n"
                    "  der(x) = -x;\n"
                    "end NoInputs;\n");
  });
  EXPECT_EQ(
      msg.substr(0, msg.find('\n')),
      "NoInputs.mo:1:14: error: optimization 'NoInputs' has nothing to optimise: declare an input "
      "with bounds "
      "(input Real u(min = -1, max = 1);), a parameter with free = true, or a free final time");
}

TEST(BadProblems, FreeFinalTimeWithoutBounds) {
  std::string msg = errorOf([] {
    problemFromText(
        "Unbounded.mo",
        "optimization Unbounded(objective = finalTime, finalTime(free = true, initialGuess = 1))\n"
        "  input Real u(min = -1, max = 1);\n"
        "  Real x(start = 0, fixed = true);\n"
        "equation\n"
        "  der(x) = u;\n"
        "constraint\n"
        "  x(finalTime) = 1;\n"
        "end Unbounded;\n");
  });
  EXPECT_EQ(msg.substr(0, msg.find('\n')),
            "Unbounded.mo:1:47: error: finalTime is free but has no bounds: give both, e.g. "
            "finalTime(free = true, "
            "min = 0.1, max = 10, initialGuess = 1)");
}

TEST(BadProblems, ObjectiveNamingAnUnknownVariable) {
  std::string msg = errorOf([] {
    problemFromText("Unknown.mo",
                    "optimization Unknown(objective = y(finalTime), finalTime = 1)\n"
                    "  input Real u;\n"
                    "  Real x(start = 0, fixed = true);\n"
                    "equation\n"
                    "  der(x) = u;\n"
                    "end Unknown;\n");
  });
  EXPECT_NE(msg.find("Unknown.mo:1:34: error: unknown function 'y'"), std::string::npos) << msg;
  std::string msg2 = errorOf([] {
    problemFromText("Unknown2.mo",
                    "optimization Unknown2(objectiveIntegrand = w^2, finalTime = 1)\n"
                    "  input Real u;\n"
                    "  Real x(start = 0, fixed = true);\n"
                    "equation\n"
                    "  der(x) = u;\n"
                    "end Unknown2;\n");
  });
  EXPECT_EQ(
      msg2.substr(0, msg2.find('\n')),
      "Unknown2.mo:1:44: error: unknown variable 'w' in 'Unknown2'; visible components are: u, x");
}

TEST(BadProblems, ConstraintSectionInAModel) {
  std::string msg = errorOf([] {
    flattenText(sources(), "Plain.mo",
                "model Plain\n  Real x(start = 0, fixed = true);\nequation\n  der(x) = "
                "1;\nconstraint\n  x <= 1;\nend Plain;\n",
                {});
  });
  EXPECT_EQ(msg.substr(0, msg.find('\n')),
            "Plain.mo:6:3: error: 'constraint' sections belong to optimization problems (pneumo "
            "optimize), not to "
            "simulation models");
}

TEST(BadProblems, OptimizingAPlainModel) {
  std::string msg = errorOf([] {
    problemFromText(
        "Model.mo",
        "model M\n  Real x(start = 0, fixed = true);\nequation\n  der(x) = 1;\nend M;\n");
  });
  EXPECT_NE(msg.find("Model.mo:1:7: error: 'M' is a model, not an optimization problem"),
            std::string::npos)
      << msg;
}

// --- The command ----------------------------------------------------------------

class OptimizeCommand : public testing::CommandTest {};

TEST_F(OptimizeCommand, PrintsTheObjectiveLastAndWritesTheTrajectoryAndInputs) {
  ASSERT_EQ(run("optimize '" + example("DoubleIntegrator.mo") +
                "' --intervals 10 --ipopt print_level=0 -o di.csv"),
            0)
      << err_;
  std::string last = out_.substr(out_.rfind("objective = "));
  EXPECT_EQ(last.substr(0, 14), "objective = 12") << out_;
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << "the objective line must come last";
  std::string traj = slurp(dir_ / "di.csv");
  EXPECT_EQ(traj.substr(0, traj.find('\n')), "time,u,x,v");
  // 10 intervals of 3 Radau points, plus the start.
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 31);
  std::string inputs = slurp(dir_ / "di_inputs.csv");
  EXPECT_EQ(inputs.substr(0, inputs.find('\n')), "time,u");
}

TEST_F(OptimizeCommand, AnEarlierTrajectoryIsAStartingGuess) {
  const std::string model = example("BrysonDenham.mo");
  ASSERT_EQ(run("optimize '" + model + "' --intervals 10 --ipopt print_level=0 -o coarse.csv"), 0)
      << err_;
  ASSERT_EQ(
      run("optimize '" + model +
          "' --intervals 20 --guess coarse.csv --ipopt print_level=0 --interval 0.1 -o fine.csv"),
      0)
      << err_;
  EXPECT_NE(out_.find("starting trajectory from coarse.csv"), std::string::npos) << out_;
  double objective = std::stod(out_.substr(out_.rfind("objective = ") + 12));
  EXPECT_NEAR(objective, 4.0, 2e-3);
  // Resampled every 0.1 s: 11 rows and the header.
  std::string fine = slurp(dir_ / "fine.csv");
  EXPECT_EQ(std::count(fine.begin(), fine.end(), '\n'), 12);
}

TEST_F(OptimizeCommand, InfeasibleProblemNamesTheConstraintAndExitsWithOne) {
  std::ofstream(dir_ / "Infeasible.mo") << doubleIntegrator("Infeasible", "min = -1, max = 1");
  EXPECT_EQ(run("optimize Infeasible.mo --intervals 10 --ipopt print_level=0"), 1);
  // |u| <= 1 moves the mass at most 1/4 in 1 s from rest to rest.
  EXPECT_NE(err_.find("Infeasible.mo:9:3: error: optimization failed after"), std::string::npos)
      << err_;
  EXPECT_NE(err_.find("the constraints cannot be satisfied"), std::string::npos) << err_;
  EXPECT_NE(err_.find("most violated: constraint 'x(finalTime) = 1' is violated by"),
            std::string::npos)
      << err_;
}

TEST_F(OptimizeCommand, IterationLimitIsReported) {
  EXPECT_EQ(run("optimize '" + example("BrysonDenham.mo") +
                "' --intervals 10 --ipopt print_level=0 --ipopt max_iter=2"),
            1);
  EXPECT_NE(err_.find("stopped at the iteration limit before converging; raise the limit with "
                      "--ipopt max_iter=N"),
            std::string::npos)
      << err_;
}

TEST_F(OptimizeCommand, BadOptionsAreUsageErrors) {
  EXPECT_EQ(run("optimize '" + example("DoubleIntegrator.mo") + "' --order 7"), 2);
  EXPECT_NE(err_.find("--order takes 1 to 5 collocation points per interval"), std::string::npos)
      << err_;
  EXPECT_EQ(run("optimize '" + example("DoubleIntegrator.mo") + "' --scheme euler"), 2);
  EXPECT_NE(err_.find("--scheme must be 'radau' or 'trapezoidal' for optimize"), std::string::npos)
      << err_;
  EXPECT_EQ(run("optimize '" + example("DoubleIntegrator.mo") +
                "' --ipopt no_such_option=1 --ipopt print_level=0"),
            1);
  EXPECT_NE(err_.find("Ipopt has no option 'no_such_option'"), std::string::npos) << err_;
}

// --- The flat text of an optimization (pneumo flatten) ----------------------------

// A problem with every part of the statement: both objective terms, a free final time, a free
// parameter, path and point constraints (one stated in a base class) and the mesh annotation.
const char* kEveryPart =
    "partial optimization Plant\n"
    "  input Real u(start = 0, min = -2, max = 2);\n"
    "  Real x(start = 0, fixed = true);\n"
    "  Real v(start = 0, fixed = true);\n"
    "equation\n"
    "  der(x) = v;\n"
    "  der(v) = k*u;\n"
    "constraint\n"
    "  v >= -0.5;\n"
    "end Plant;\n"
    "optimization Every(objective = finalTime + (x(finalTime) - 1)^2, objectiveIntegrand = "
    "0.01*u^2,\n"
    "    startTime = 0, finalTime(free = true, min = 0.5, max = 4, initialGuess = 2))\n"
    "  extends Plant;\n"
    "  parameter Real k(free = true, min = 0.5, max = 2, initialGuess = 1) = 1;\n"
    "constraint\n"
    "  x(finalTime) >= 0.9;\n"
    "  v(finalTime) = 0;\n"
    "  x <= 1.2;\n"
    "  annotation(__pneumo(intervals = 12, scheme = \"radau\", order = 2),\n"
    "             experiment(Interval = 0.1));\n"
    "end Every;\n";

TEST(FlatText, AnOptimizationPrintsItsWholeProblemStatement) {
  const std::string text = flattenText(sources(), "Every.mo", kEveryPart, {}).toText();
  for (const char* line :
       {"optimization Every(objective = finalTime + (x(finalTime) - 1)^2, objectiveIntegrand = "
        "0.01*u^2, startTime = 0, finalTime(free = true, min = 0.5, max = 4, initialGuess = "
        "2))\n",
        "  parameter Real k(min = 0.5, max = 2, free = true, initialGuess = 1) = 1;\n",
        "  input Real u(start = 0, min = -2, max = 2);\n", "equation\n", "  der(v) = k*u;\n",
        "constraint\n  v >= -0.5;  // Plant\n  x(finalTime) >= 0.9;\n  v(finalTime) = 0;\n  x <= "
        "1.2;\n",
        "  annotation(experiment(Interval = 0.1), __pneumo(intervals = 12, scheme = \"radau\", "
        "order = 2));\nend Every;\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << "missing:\n" << line << "in:\n" << text;
  }
  // The constraint section follows the equations.
  EXPECT_LT(text.find("equation\n"), text.find("constraint\n"));
  // A fixed final time is written as a value.
  const std::string fixed = flattenFile(sources(), example("BrysonDenham.mo"), {}).toText();
  EXPECT_EQ(fixed.substr(0, fixed.find('\n')),
            "optimization BrysonDenham(objectiveIntegrand = 0.5*u^2, startTime = 0, finalTime = "
            "1)");
}

// The flat text, read back as a model file, states the same problem: the same optimum, the same
// mesh, the same final time and free parameter.
TEST(FlatText, TheFlatTextOfAProblemIsTheSameProblem) {
  auto solve = [](const flat::Model& m) {
    optim::OptimizeOptions o;
    o.printLevel = 0;
    return optim::optimize(structure::compileStructure(m), o);
  };
  std::vector<std::pair<std::string, flat::Model>> cases;
  cases.emplace_back("Every", flattenText(sources(), "Every.mo", kEveryPart, {}));
  for (const char* name : {"MinimumTime", "BrysonDenham"})
    cases.emplace_back(name, flattenFile(sources(), example(std::string(name) + ".mo"), {}));
  for (auto& [name, original] : cases) {
    const std::string text = original.toText();
    flat::Model again = flattenText(sources(), name + "_flat.mo", text, {});
    // The same text but for the comments that say where a line came from.
    auto uncommented = [](const std::string& t) {
      std::string r;
      std::istringstream in(t);
      for (std::string line; std::getline(in, line);) r += line.substr(0, line.find("  //")) + "\n";
      return r;
    };
    EXPECT_EQ(uncommented(again.toText()), uncommented(text)) << name;
    optim::OptimizeResult a = solve(original), b = solve(again);
    EXPECT_EQ(a.intervals, b.intervals) << name;
    EXPECT_EQ(a.scheme, b.scheme) << name;
    EXPECT_NEAR(a.objective, b.objective, 1e-9 * std::max(1.0, std::abs(a.objective))) << name;
    EXPECT_NEAR(a.finalTime, b.finalTime, 1e-9) << name;
    ASSERT_EQ(a.freeParameters.size(), b.freeParameters.size()) << name;
    for (std::size_t j = 0; j < a.freeParameters.size(); ++j)
      EXPECT_NEAR(a.freeParameters[j].second, b.freeParameters[j].second, 1e-9) << name;
  }
}

// --- Mesh settings in the model: annotation(__pneumo(...)) ------------------------

std::string annotated(const std::string& annotation) {
  return doubleIntegrator("DI", "start = 0", annotation);
}

TEST(ModelSettings, TheAnnotationChoosesTheMeshAndTheCallerOverridesIt) {
  optim::Problem p = problemFromText(
      "DI.mo", annotated("__pneumo(intervals = 7, order = 2), experiment(Interval = 0.25)"));
  EXPECT_EQ(p.settings.intervals, 7);
  EXPECT_EQ(p.settings.order, 2);
  EXPECT_FALSE(p.settings.scheme);
  EXPECT_EQ(p.settings.interval, 0.25);
  optim::OptimizeOptions o;
  o.printLevel = 0;
  optim::OptimizeResult r = optim::optimize(p, o);
  EXPECT_EQ(r.intervals, 7);
  EXPECT_EQ(r.scheme, "radau 2");
  EXPECT_EQ(r.points, 7 * 2 + 1);
  // u = 6 - 12 t is linear: Radau with 2 points integrates u^2 exactly (closed form J = 12).
  EXPECT_NEAR(r.objective, 12.0, 1e-6);
  // The caller's choices win, one by one.
  o.intervals = 4;
  r = optim::optimize(p, o);
  EXPECT_EQ(r.intervals, 4);
  EXPECT_EQ(r.scheme, "radau 2");
  o.scheme = "trapezoidal";
  r = optim::optimize(p, o);
  EXPECT_EQ(r.scheme, "trapezoidal");
  EXPECT_EQ(r.points, 4 + 1);
  // The trapezoidal annotation, and no annotation: the defaults, Radau 3 on 50 intervals.
  r = optim::optimize(problemFromText("DI2.mo", annotated("__pneumo(scheme = \"trapezoidal\")")),
                      quiet(0, "", 0));
  EXPECT_EQ(r.scheme, "trapezoidal");
  EXPECT_EQ(r.intervals, optim::OptimizeOptions::kDefaultIntervals);
  r = optim::optimize(problemFromFile(example("DoubleIntegrator.mo")), quiet(0, "", 0));
  EXPECT_EQ(r.scheme, "radau 3");
  EXPECT_EQ(r.intervals, 50);
}

TEST(ModelSettings, BadSettingsPointAtTheirText) {
  // The annotation is on line 11, after "  annotation(" (column 14 is the first setting).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"__pneumo(intervls = 7)",
       "DI.mo:11:23: error: annotation __pneumo has no setting 'intervls'; the settings are "
       "intervals, scheme and order, e.g. __pneumo(intervals = 100, scheme = \"radau\", order = "
       "3)"},
      {"__pneumo(intervals = 2.5)",
       "DI.mo:11:35: error: __pneumo(intervals = ...) takes a whole number of mesh intervals from "
       "1 to 1000000, e.g. intervals = 100"},
      {"__pneumo(intervals = -3)",
       "DI.mo:11:35: error: __pneumo(intervals = ...) takes a whole number of mesh intervals from "
       "1 to 1000000, e.g. intervals = 100"},
      {"__pneumo(intervals = n)",
       "DI.mo:11:35: error: __pneumo(intervals = ...) takes a whole number of mesh intervals from "
       "1 to 1000000, e.g. intervals = 100"},
      {"__pneumo(scheme = radau)",
       "DI.mo:11:32: error: __pneumo(scheme = ...) takes \"radau\" or \"trapezoidal\", in quotes"},
      {"__pneumo(scheme = \"euler\")",
       "DI.mo:11:32: error: __pneumo(scheme = ...) takes \"radau\" or \"trapezoidal\", in quotes"},
      {"__pneumo(order = 6)",
       "DI.mo:11:31: error: __pneumo(order = ...) takes 1 to 5 Radau collocation points per "
       "interval, e.g. order = 3"},
      {"__pneumo(scheme = \"trapezoidal\", order = 2)",
       "DI.mo:11:47: error: __pneumo(order = ...) counts Radau points; the trapezoidal scheme has "
       "none: remove order or write scheme = \"radau\""},
      {"__pneumo(intervals = 4, intervals = 5)",
       "DI.mo:11:38: error: __pneumo(intervals = ...) is given twice; keep one"},
      {"__pneumo(intervals)",
       "DI.mo:11:23: error: __pneumo(intervals) needs a value: intervals = ..."},
  };
  for (const auto& [annotation, expected] : cases) {
    std::string msg = errorOf([&] { problemFromText("DI.mo", annotated(annotation)); });
    EXPECT_EQ(msg.substr(0, msg.find('\n')), expected) << annotation;
  }
}

TEST_F(OptimizeCommand, TheModelsMeshSettingsAndTheCommandLineOverThem) {
  write(
      "DI.mo",
      annotated("__pneumo(intervals = 7, scheme = \"trapezoidal\"), experiment(Interval = 0.25)"));
  ASSERT_EQ(run("optimize DI.mo --ipopt print_level=0 -o di.csv"), 0) << err_;
  EXPECT_NE(out_.find("optimize: DI, trapezoidal collocation, 7 intervals\n"), std::string::npos)
      << out_;
  // Resampled at the experiment's Interval: t = 0, 0.25, ..., 1 and the header.
  std::string traj = slurp(dir_ / "di.csv");
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 5);
  ASSERT_EQ(
      run("optimize DI.mo --scheme radau --intervals 4 --interval 0.5 --ipopt print_level=0 -o "
          "di.csv"),
      0)
      << err_;
  EXPECT_NE(out_.find("optimize: DI, Radau IIA with 3 points per interval collocation, 4 "
                      "intervals\n"),
            std::string::npos)
      << out_;
  traj = slurp(dir_ / "di.csv");
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 3);
  // pneumo flatten shows the settings
  ASSERT_EQ(run("flatten DI.mo"), 0) << err_;
  EXPECT_NE(out_.find("  annotation(experiment(Interval = 0.25), __pneumo(intervals = 7, scheme = "
                      "\"trapezoidal\"));\n"),
            std::string::npos)
      << out_;
  // A bad setting is a model error (exit 1) at its place; a bad option a usage error (exit 2).
  write("Bad.mo", annotated("__pneumo(intervals = 0)"));
  EXPECT_EQ(run("optimize Bad.mo --ipopt print_level=0"), 1);
  EXPECT_NE(err_.find("Bad.mo:11:35: error: __pneumo(intervals = ...) takes a whole number"),
            std::string::npos)
      << err_;
  EXPECT_EQ(run("optimize DI.mo --intervals 0"), 2);
  EXPECT_NE(err_.find("--intervals needs a positive number of mesh intervals"), std::string::npos)
      << err_;
  EXPECT_EQ(run("optimize DI.mo --order 0"), 2);
  EXPECT_NE(err_.find("--order takes 1 to 5 collocation points per interval"), std::string::npos)
      << err_;
}

}  // namespace
}  // namespace pneumo
