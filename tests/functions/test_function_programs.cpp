// Functions run at simulation time (engine/sym/function.h, engine/flatten/function_programs.cpp):
// loops and recursion that end on time-varying values, simulated through the whole pipeline and
// compared with closed forms; the Jacobian of such a function against central differences;
// functions that still inline (recursion on a parameter) stay expressions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/sim/dae_run.h"
#include "engine/sim/parameters.h"
#include "engine/sym/function.h"
#include "tests/functions/function_test_support.h"
#include "tests/support/jacobian_check.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

std::unique_ptr<testing::CompiledText> compileText(const std::string& text) {
  return testing::compileModelText(text, "M", "programs.mo");
}

// The number of call nodes (functions run at simulation time) the model's outputs reach.
std::size_t callNodes(const structure::CompiledModel& m) {
  std::size_t n = 0;
  for (sym::Ex e : m.flat.graph.topoOrder(m.outputExpr)) {
    if (m.flat.graph.node(e).op == sym::Op::Call) ++n;
  }
  return n;
}

// Functions written for these tests.
const char* kFunctions = R"mo(package P
  function newtonSqrt "sqrt(a) by Newton's iteration, while the residual is large"
    input Real a;
    output Real x;
  algorithm
    x := max(a, 1);
    while abs(x*x - a) > 1e-13*a loop
      x := 0.5*(x + a/x);
    end while;
  end newtonSqrt;
  function interp "linear interpolation in (xs, ys) with a search from the first interval"
    input Real xs[:];
    input Real ys[size(xs, 1)];
    input Real xi;
    output Real yi;
  protected
    Integer i = 1;
    Integer n = size(xs, 1);
  algorithm
    while i < n - 1 and xi >= xs[i + 1] loop
      i := i + 1;
    end while;
    yi := ys[i] + (ys[i + 1] - ys[i])*(xi - xs[i])/(xs[i + 1] - xs[i]);
  end interp;
  function firstAbove "the least k >= 1 with k^2 > u, ended by break"
    input Real u;
    output Integer k;
  algorithm
    k := 1;
    while true loop
      if k*k > u then
        break;
      end if;
      k := k + 1;
    end while;
  end firstAbove;
  function rootOrZero "sqrt(u) for u > 0, else 0 (by return)"
    input Real u;
    output Real x;
  algorithm
    x := 0;
    if u <= 0 then
      return;
    end if;
    x := u + 1;
    while true loop
      if abs(x*x - u) <= 1e-14*(1 + u) then
        return;
      end if;
      x := 0.5*(x + u/x);
    end while;
  end rootOrZero;
  function fact "n! by recursion"
    input Integer n;
    output Integer f;
  algorithm
    if n <= 1 then
      f := 1;
    else
      f := n*fact(n - 1);
    end if;
  end fact;
  function sumTo "1 + 2 + ... + n by recursion on a Real"
    input Real n;
    output Real s;
  algorithm
    if n < 1 then
      s := 0;
    else
      s := n + sumTo(n - 1);
    end if;
  end sumTo;
end P;
)mo";

TEST(FunctionPrograms, NewtonIterationOnATimeVaryingValueGivesTheSquareRoot) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real y = P.newtonSqrt(2 + 3*time);
end M;
)mo");
  EXPECT_GE(callNodes(c->model), 1u);
  TableSink t = testing::runModel(c->model, 1.0, 0.05);
  ASSERT_GT(t.times().size(), 10u);
  for (std::size_t i = 0; i < t.times().size(); ++i)
    EXPECT_NEAR(t.column("y")[i], std::sqrt(2 + 3 * t.times()[i]), 1e-12);
}

TEST(FunctionPrograms, JacobianThroughTheProgramMatchesCentralDifferences) {
  // z + sqrt(z + x) = 3 with der(x) = -x: the loop's unknown z enters the program, whose
  // derivative is its tangent program.
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real x(start = 1, fixed = true);
  Real z(start = 1);
equation
  der(x) = -x*P.newtonSqrt(1 + z*z);
  z + P.newtonSqrt(z + x) = 3;
end M;
)mo");
  sim::DaeRun dae(c->model, sim::parameterValues(c->model, {}));
  ASSERT_GE(dae.size(), 2);
  std::vector<double> y(dae.size()), yp(dae.size());
  for (int i = 0; i < dae.size(); ++i) {
    y[i] = 0.7 + 0.4 * i;
    yp[i] = -0.3 + 0.2 * i;
  }
  for (double cj : {0.0, 1.0, 1e3})
    EXPECT_LT(testing::checkJacobian(dae, 0.1, y, yp, cj).maxError, 1e-6);
  TableSink t = testing::runModel(c->model, 1.0, 0.1);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double x = t.column("x")[i], z = t.column("z")[i];
    EXPECT_NEAR(z + std::sqrt(z + x), 3.0, 1e-8);
  }
}

TEST(FunctionPrograms, JacobianColumnsOfOneVaryingArgumentShareOneTangentCall) {
  // newtonSqrt(x1 - 2*x2) in two equations: dF/dx1 and dF/dx2 are the tangent along the
  // argument (one call) times 1 and -2, so the Jacobian tape calls the tangent program once.
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real x1(start = 9, fixed = true);
  Real x2(start = 1, fixed = true);
equation
  der(x1) = -P.newtonSqrt(x1 - 2*x2);
  der(x2) = P.newtonSqrt(x1 - 2*x2) - x2;
end M;
)mo");
  std::size_t tangentCalls = 0;
  for (const sym::TapeCall& call : c->model.jacobianTape.calls())
    tangentCalls += call.fn->name.rfind("der(", 0) == 0 ? 1 : 0;
  EXPECT_EQ(tangentCalls, 1u);
  sim::DaeRun dae(c->model, sim::parameterValues(c->model, {}));
  const std::vector<double> y = {9.0, 1.5}, yp = {0.2, -0.1};
  for (double cj : {0.0, 1.0, 1e3})
    EXPECT_LT(testing::checkJacobian(dae, 0.0, y, yp, cj).maxError, 1e-6);
}

TEST(FunctionPrograms, TangentProgramIsTheDerivative) {
  // d sqrt(a)/da = 1/(2 sqrt(a)) from the program's tangent, evaluated directly.
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real y = P.newtonSqrt(2 + 3*time);
end M;
)mo");
  const sym::Graph& g = c->model.flat.graph;
  std::shared_ptr<const sym::FunctionProgram> f;
  for (sym::Ex e : g.topoOrder(c->model.outputExpr)) {
    if (g.node(e).op == sym::Op::Call) f = g.callTarget(g.node(e).symbol).fn;
  }
  ASSERT_TRUE(f);
  ASSERT_EQ(f->numInputs(), 1u);
  for (double a : {0.5, 2.0, 7.0}) {
    const double args[2] = {a, 1.0};
    EXPECT_NEAR(f->evaluate(args, 0), std::sqrt(a), 1e-12);
    EXPECT_NEAR(f->tangent()->evaluate(args, 0), 0.5 / std::sqrt(a), 1e-10);
    // The tangent's tangent: d2/da2 = -1/(4 a^1.5).
    const double args2[4] = {a, 1.0, 1.0, 0.0};
    EXPECT_NEAR(f->tangent()->tangent()->evaluate(args2, 0), -0.25 / std::pow(a, 1.5), 1e-8);
  }
}

TEST(FunctionPrograms, InterpolationOnATimeVaryingAbscissa) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  parameter Real xs[4] = {0, 1, 2, 4};
  parameter Real ys[4] = {0, 10, 15, 35};
  Real y = P.interp(xs, ys, 4*time);
end M;
)mo");
  EXPECT_GE(callNodes(c->model), 1u);
  TableSink t = testing::runModel(c->model, 1.0, 0.05);
  // By hand: 10 s on [0, 1], 10 + 5 (s - 1) on [1, 2], 15 + 10 (s - 2) on [2, 4].
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = 4 * t.times()[i];
    const double want = s < 1 ? 10 * s : s < 2 ? 10 + 5 * (s - 1) : 15 + 10 * (s - 2);
    EXPECT_NEAR(t.column("y")[i], want, 1e-9) << "at xi = " << s;
  }
}

TEST(FunctionPrograms, BreakAndReturnEndTheLoopAtRunTime) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real k = P.firstAbove(10*time);
  Real r = P.rootOrZero(time - 0.5);
end M;
)mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.05);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double tt = t.times()[i];
    // The least k with k^2 > 10 t: floor(sqrt(10 t)) + 1 (away from the squares).
    EXPECT_DOUBLE_EQ(t.column("k")[i], std::floor(std::sqrt(10 * tt)) + 1) << "at t = " << tt;
    EXPECT_NEAR(t.column("r")[i], tt > 0.5 ? std::sqrt(tt - 0.5) : 0.0, 1e-12) << "at t = " << tt;
  }
}

TEST(FunctionPrograms, RecursionOnATimeVaryingValueRunsAndOnAParameterInlines) {
  // sumTo(n) = n (n + 1)/2 for an integer n, counted by recursion on a time-varying value;
  // fact(p) of a parameter is unrolled into a constant as before.
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  parameter Integer p = 5;
  Real s = P.sumTo(floor(10*time));
  Real f = P.fact(p);
end M;
)mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.05);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double n = std::floor(10 * t.times()[i]);
    EXPECT_DOUBLE_EQ(t.column("s")[i], n * (n + 1) / 2) << "at t = " << t.times()[i];
    EXPECT_DOUBLE_EQ(t.column("f")[i], 120.0);
  }
  auto inlined = compileText(std::string(kFunctions) + R"mo(model M
  parameter Integer p = 5;
  Real f = P.fact(p)*time;
end M;
)mo");
  EXPECT_EQ(callNodes(inlined->model), 0u);
}

TEST(FunctionPrograms, ALoopOverATimeVaryingRangeIsRefusedWithTheReason) {
  testing::expectModelError(R"mo(function count
  input Real u;
  output Real y = 0;
algorithm
  while y < u loop
    y := y + 1;
  end while;
  for i in 1:integer(y) loop
    y := y + i;
  end for;
end count;
model M
  Real x = count(3*time);
end M;
)mo",
                            "M", 8, 14, "a for-loop whose range depends on time-varying values");
}

// A discrete index cycling 1, 2, 3, 1, ... at t = 0.25, 0.5, ...: i(t) = 1 + floor(4 t) mod 3.
double cycledIndex(double t) { return 1 + std::fmod(std::floor(4 * t + 1e-9), 3.0); }

TEST(RuntimeSubscripts, AnEquationReadsTheElementTheIndexPicks) {
  // y = c[i] t and z = x[i] of a state vector x (der(x) = -x, so x[k] = k e^-t), picked at run
  // time; in a function, the element at a run-time index is read and assigned; a subscript out
  // of range in an if-branch not taken stops nothing.
  auto c = compileText(R"mo(model M
  function pickTwice
    input Real v[3];
    input Integer k;
    output Real y;
  protected
    Real w[3] = v;
  algorithm
    w[k] := 2*v[k];
    y := w[k];
  end pickTwice;
  parameter Real c[3] = {10, 20, 30};
  Real x[3](start = {1, 2, 3}, each fixed = true);
  Integer i(start = 1, fixed = true);
  Real y, z, w, u;
equation
  der(x) = -x;
  // c[i + 1] is out of range when i = 3, where its branch is not taken.
  u = if i < 3 then c[i + 1] else -1;
  when sample(0.25, 0.25) then
    i = if pre(i) < 3 then pre(i) + 1 else 1;
  end when;
  y = c[i]*time;
  z = x[i];
  w = pickTwice(c, i);
end M;
)mo");
  TableSink t = testing::runModel(c->model, 1.4, 0.1);
  ASSERT_GT(t.times().size(), 10u);
  for (std::size_t r = 0; r < t.times().size(); ++r) {
    const double tt = t.times()[r];
    if (std::fabs(4 * tt - std::round(4 * tt)) < 1e-6) continue;  // (at an event instant)
    const double k = cycledIndex(tt);
    EXPECT_DOUBLE_EQ(t.column("i")[r], k) << "at t = " << tt;
    EXPECT_NEAR(t.column("y")[r], 10 * k * tt, 1e-9) << "at t = " << tt;
    EXPECT_NEAR(t.column("z")[r], k * std::exp(-tt), 1e-6) << "at t = " << tt;
    EXPECT_NEAR(t.column("w")[r], 20 * k, 1e-12) << "at t = " << tt;
    EXPECT_DOUBLE_EQ(t.column("u")[r], k < 3 ? 10 * (k + 1) : -1) << "at t = " << tt;
  }
}

TEST(RuntimeSubscripts, AnIndexOutOfRangeStopsTheRunAtItsSubscript) {
  auto c = compileText(R"mo(model M
  parameter Real c[3] = {10, 20, 30};
  Integer i(start = 1, fixed = true);
  Real y;
equation
  when sample(0.25, 0.25) then
    i = pre(i) + 1;
  end when;
  y = c[i]*time;
end M;
)mo");
  try {
    testing::runModel(c->model, 1.0, 0.1);
    ADD_FAILURE() << "expected the run to stop when i becomes 4";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("assertion failed at t = 0.75"), std::string::npos) << e.format();
    EXPECT_NE(e.message().find("the subscript of 'c[...]' is out of range 1..3"), std::string::npos)
        << e.format();
    EXPECT_EQ(e.loc().line, 9u);
    EXPECT_EQ(e.loc().col, 9u);
  }
}

TEST(RuntimeSubscripts, AWhenStatementAssignsTheElementTheIndexPicks) {
  // buf[i] := 10 i + time at the k-th sample (t = 0.1 k) while i = k <= 4: buf[j] = 10.1 j once
  // sampled, 0 before; the elements not picked keep their values; after the fourth sample the
  // if-statement skips the assignment, so the index never leaves 1..4.
  auto c = compileText(R"mo(model M
  parameter Integer n = 4;
  Real buf[n](start = zeros(n), each fixed = true);
  Integer i(start = 0, fixed = true);
  Real last;
algorithm
  when sample(0.1, 0.1) then
    i := pre(i) + 1;
    if i <= n then
      buf[i] := 10*i + time;
    end if;
  end when;
equation
  last = buf[max(1, min(i, n))];
end M;
)mo");
  TableSink t = testing::runModel(c->model, 0.75, 0.02);
  ASSERT_GT(t.times().size(), 20u);
  for (std::size_t r = 0; r < t.times().size(); ++r) {
    const double tt = t.times()[r];
    if (std::fabs(10 * tt - std::round(10 * tt)) < 1e-6) continue;  // (at an event instant)
    const int k = static_cast<int>(std::floor(10 * tt + 1e-9));
    EXPECT_DOUBLE_EQ(t.column("i")[r], k) << "at t = " << tt;
    for (int j = 1; j <= 4; ++j) {
      const double expected = j <= k ? 10.1 * j : 0.0;
      EXPECT_NEAR(t.column("buf[" + std::to_string(j) + "]")[r], expected, 1e-12)
          << "j = " << j << " at t = " << tt;
    }
    const int picked = std::max(1, std::min(k, 4));
    EXPECT_NEAR(t.column("last")[r], picked <= k ? 10.1 * picked : 0.0, 1e-12) << "at t = " << tt;
  }
}

TEST(RuntimeSubscripts, AnAssignedIndexOutOfRangeStopsTheRunAtItsSubscript) {
  auto c = compileText(R"mo(model M
  Real buf[4](start = zeros(4), each fixed = true);
  Integer i(start = 0, fixed = true);
algorithm
  when sample(0.1, 0.1) then
    i := pre(i) + 1;
    buf[i] := time;
  end when;
end M;
)mo");
  try {
    testing::runModel(c->model, 1.0, 0.1);
    ADD_FAILURE() << "expected the run to stop when i becomes 5";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("assertion failed at t = 0.5"), std::string::npos) << e.format();
    EXPECT_NE(e.message().find("the subscript of 'buf[...]' is out of range 1..4"),
              std::string::npos)
        << e.format();
    EXPECT_EQ(e.loc().line, 7u);
    EXPECT_EQ(e.loc().col, 9u);
  }
}

TEST(RuntimeSubscripts, AContinuousElementAssignedByARunTimeIndexIsRefused) {
  try {
    compileText(R"mo(model M
  Real x[3];
  Integer i(start = 1, fixed = true);
algorithm
  x[i] := time;
equation
  when sample(0.5, 0.5) then
    i = pre(i) + 1;
  end when;
end M;
)mo");
    ADD_FAILURE() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("continuous-time variable 'x[1]'"), std::string::npos) << e.format();
    EXPECT_EQ(e.loc().line, 5u);
  }
}

TEST(WhenStatements, AnAssertInABranchIsCheckedWhenTheBranchFires) {
  // Before t = 0.6 the branch has not fired: its assert(false) must not stop the run.
  const char* text = R"mo(model M
  Integer k(start = 0, fixed = true);
algorithm
  when time > 0.6 then
    k := pre(k) + 1;
    if k > 0 then
      assert(false, "the branch fired");
    end if;
  end when;
end M;
)mo";
  auto early = compileText(text);
  TableSink t = testing::runModel(early->model, 0.5, 0.1);
  EXPECT_DOUBLE_EQ(t.column("k").back(), 0.0);
  auto late = compileText(text);
  try {
    testing::runModel(late->model, 1.0, 0.1);
    ADD_FAILURE() << "expected the assert to stop the run at t = 0.6";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("assertion failed at t = 0.6"), std::string::npos) << e.format();
    EXPECT_NE(e.message().find("the branch fired"), std::string::npos) << e.format();
  }
}

TEST(Connections, ConnectedParametersOfConnectorsBecomeAnAssertion) {
  // A plug carries its number of phases m (a parameter): connect() gives no equation for it.
  auto c = compileText(R"mo(model M
  connector Plug
    parameter Integer m = 2;
    Real v[m];
    flow Real i[m];
  end Plug;
  model Source
    Plug p;
  equation
    p.v = {1, 2}*time;
  end Source;
  model Load
    Plug p;
  equation
    p.i = p.v/2;
  end Load;
  Source s;
  Load l;
equation
  connect(s.p, l.p);
end M;
)mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.25);
  EXPECT_NEAR(t.column("l.p.i[2]").back(), 1.0, 1e-12);
  EXPECT_NEAR(t.column("s.p.i[1]").back(), -0.5, 1e-12);
}

}  // namespace
}  // namespace pneumo
