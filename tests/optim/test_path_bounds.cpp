// Path constraints on one decision variable alone become variable bounds (no constraint row, no
// slack): which rows are converted, the bounds they give, the optimum they lead to (Bryson-Denham's
// published J = 4 with the state limit written three ways), and the message when a constraint
// leaves a variable no room.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/optim/optimize.h"
#include "engine/optim/problem.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

lang::SourceManager& sources() {
  static lang::SourceManager s;
  return s;
}

// Bryson-Denham (examples/optim/BrysonDenham.mo) with the given constraint lines.
std::string brysonDenham(const std::string& constraints) {
  return "optimization BD(objectiveIntegrand = 0.5*u^2, startTime = 0, finalTime = 1)\n"
         "  parameter Real l = 1/9;\n"
         "  input Real u(start = 0);\n"
         "  Real x(start = 0, fixed = true);\n"
         "  Real v(start = 1, fixed = true);\n"
         "equation\n"
         "  der(x) = v;\n"
         "  der(v) = u;\n"
         "constraint\n" +
         constraints +
         "  x(finalTime) = 0;\n"
         "  v(finalTime) = -1;\n"
         "end BD;\n";
}

optim::Problem problem(const std::string& constraints) {
  return optim::buildProblem(
      structure::compileStructure(flattenText(sources(), "BD.mo", brysonDenham(constraints), {})));
}

// Local index of a named decision variable.
int local(const optim::Problem& p, const std::string& name) {
  for (int l = 0; l < p.numLocal(); ++l) {
    if (p.localName[l] == name) return l;
  }
  ADD_FAILURE() << "no decision variable " << name;
  return 0;
}

TEST(PathBounds, AffineConstraintsOnOneVariableBecomeItsBounds) {
  // x <= l, written with a factor and an offset, and the other way round.
  for (const char* c : {"  x <= l;\n", "  3*x - 1/3 <= 0;\n", "  -2*x >= -2*l;\n"}) {
    optim::Problem p = problem(c);
    EXPECT_EQ(p.path.size(), 0u) << c;
    EXPECT_NEAR(p.localUpper[local(p, "x")], 1.0 / 9.0, 1e-15) << c;
    EXPECT_TRUE(std::isinf(p.localLower[local(p, "x")])) << c;
  }
  // Two limits on the input intersect.
  optim::Problem u = problem("  x <= l;\n  u >= -10;\n  2*u <= 16;\n");
  EXPECT_EQ(u.path.size(), 0u);
  EXPECT_EQ(u.localLower[local(u, "u")], -10.0);
  EXPECT_EQ(u.localUpper[local(u, "u")], 8.0);
}

TEST(PathBounds, OtherConstraintsStayRows) {
  // Nonlinear in x, two variables, and time-dependent: three rows.
  optim::Problem p = problem("  x^2 <= l^2;\n  x + v <= 2;\n  x <= l + time;\n");
  EXPECT_EQ(p.path.size(), 3u);
  EXPECT_TRUE(std::isinf(p.localUpper[local(p, "x")]));
}

TEST(PathBounds, TheOptimumIsTheSameAsWithTheConstraintRow) {
  // The state limit as a bound (3x - 1/3 <= 0) and as a row (x^3 <= l^3, the same set).
  optim::OptimizeOptions o;
  o.intervals = 60;
  o.printLevel = 0;
  double asBound = optim::optimize(problem("  3*x - 1/3 <= 0;\n"), o).objective;
  double asRow = optim::optimize(problem("  x^3 <= l^3;\n"), o).objective;
  EXPECT_NEAR(asBound, 4.0, 1e-3);  // 4 / (9 l), Bryson, Denham and Dreyfus 1963
  // The row may be violated within Ipopt's tolerance (x above l by ~3e-7 moves J by 36 dx).
  EXPECT_NEAR(asBound, asRow, 2e-5);
}

TEST(PathBounds, AConstraintThatLeavesNoRoomIsAnError) {
  try {
    problem("  x <= l;\n  x >= 0.5;\n");
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    std::string text = e.format();
    EXPECT_NE(text.find("BD.mo:11:3: error: constraint 'x >= 0.5' leaves no value of x"),
              std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace pneumo
