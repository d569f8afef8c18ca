// User functions (recursion, while- and for-loops, break and return, several outputs, named and
// default arguments, records and record constructors, external "builtin") and algorithm sections
// of models, each simulated through flatten, compile and IDA and compared with closed forms or
// hand-computed values; a function in a DAE residual has its Jacobian checked against central
// differences, and an inlined function carries a constraint through index reduction.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/functions/function_test_support.h"
#include "tests/support/jacobian_check.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

using Compiled = testing::CompiledText;

std::unique_ptr<Compiled> compileText(const std::string& text, const std::string& name) {
  return testing::compileModelText(text, name, "functions.mo");
}

TableSink run(const Compiled& c, double stop, double interval = 0.1) {
  return testing::runModel(c.model, stop, interval);
}

// The functions every test below may call.
const char* kFunctions = R"mo(package F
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
  function newtonSqrt "sqrt(x) by Newton's iteration, ended by break"
    input Real x;
    input Real tol = 1e-15;
    output Real y;
  protected
    Real d;
  algorithm
    y := max(x, 1);
    while true loop
      d := (y*y - x)/(2*y);
      y := y - d;
      if abs(d) <= tol*y then
        break;
      end if;
    end while;
  end newtonSqrt;
  function polar
    input Real x;
    input Real y;
    output Real r;
    output Real phi;
  algorithm
    r := sqrt(x^2 + y^2);
    phi := atan2(y, x);
  end polar;
  function sat "limits u to [lo, hi]; the upper limit returns early"
    input Real u;
    input Real lo = -1;
    input Real hi = 1;
    output Real y;
  algorithm
    y := u;
    if u > hi then
      y := hi;
      return;
    end if;
    if u < lo then
      y := lo;
    end if;
  end sat;
  function powerSum "sum of i^p for i in 1:n"
    input Integer n;
    input Real p = 1;
    output Real s = 0;
  algorithm
    for i in 1:n loop
      s := s + i^p;
    end for;
  end powerSum;
  function horner "c0 + c1 x + c2 x^2 + c3 x^3, a for-loop over a list"
    input Real x;
    output Real y = 0;
  algorithm
    for c in {4, 3, 2, 1} loop
      y := y*x + c;
    end for;
  end horner;
  record Box
    Real w;
    Real h;
  end Box;
  record Square "a field's declaration value is the constructor's default"
    extends Box(h = w);
  end Square;
  function area
    input Box b;
    output Real a;
  algorithm
    a := b.w*b.h;
  end area;
  function scaled
    input Box b;
    input Real k;
    output Box c;
  algorithm
    c := Box(w = k*b.w, h = k*b.h);
  end scaled;
  function mySin
    input Real u;
    output Real y;
  external "builtin" y = sin(u);
  end mySin;
  function exp
    input Real u;
    output Real y;
  external "builtin";
  end exp;
end F;
)mo";

TEST(Functions, RecursionWhileAndForLoopsGiveTheirClosedForms) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  parameter Integer n = 6;
  parameter Real a = 2;
  Real f6 = F.fact(n);
  Real f1 = F.fact(1);
  Real r2 = F.newtonSqrt(a);
  Real r10 = F.newtonSqrt(10);
  Real s = F.powerSum(10);
  Real s2 = F.powerSum(4, p = 2);
  Real h = F.horner(2 + time);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 1.0);
  EXPECT_EQ(t.last("f6"), 720.0);
  EXPECT_EQ(t.last("f1"), 1.0);
  EXPECT_NEAR(t.last("r2"), std::sqrt(2.0), 4e-16);
  EXPECT_NEAR(t.last("r10"), std::sqrt(10.0), 4e-15);
  EXPECT_EQ(t.last("s"), 55.0);
  EXPECT_EQ(t.last("s2"), 30.0);  // 1 + 4 + 9 + 16
  // Horner with coefficients {4, 3, 2, 1} from the highest power: 4x^3 + 3x^2 + 2x + 1.
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double x = 2 + t.times()[i];
    EXPECT_NEAR(t.column("h")[i], 4 * x * x * x + 3 * x * x + 2 * x + 1, 1e-12);
  }
}

TEST(Functions, SeveralOutputsNamedAndDefaultArguments) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real r, phi;
  Real r2, phi2;
  Real s1 = F.sat(3*sin(time));
  Real s2 = F.sat(hi = 2, u = 3*sin(time));
  Real s3 = F.sat(3*sin(time), -0.5, hi = 0.5);
equation
  (r, phi) = F.polar(3, 4);
  (r2, ) = F.polar(time, 1);
  (, phi2) = F.polar(1, time);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 6.0);
  EXPECT_NEAR(t.last("r"), 5.0, 1e-14);
  EXPECT_NEAR(t.last("phi"), std::atan2(4.0, 3.0), 1e-14);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i], u = 3 * std::sin(tm);
    EXPECT_NEAR(t.column("s1")[i], std::min(std::max(u, -1.0), 1.0), 1e-12) << tm;
    EXPECT_NEAR(t.column("s2")[i], std::min(std::max(u, -1.0), 2.0), 1e-12) << tm;
    EXPECT_NEAR(t.column("s3")[i], std::min(std::max(u, -0.5), 0.5), 1e-12) << tm;
    EXPECT_NEAR(t.column("r2")[i], std::sqrt(tm * tm + 1), 1e-12) << tm;
    EXPECT_NEAR(t.column("phi2")[i], std::atan2(tm, 1.0), 1e-12) << tm;
  }
}

TEST(Functions, RecordsInAndOutAndRecordConstructors) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  parameter F.Box p(w = 2, h = 3);
  Real a = F.area(p);
  Real a2 = F.area(F.Square(5));
  Real a3 = F.area(F.Box(h = 4, w = time));
  parameter F.Box p2 = F.Box(h = 4, w = 1) "a record binding: one parameter per field";
  parameter F.Box p3 = p2;
  Real a4 = F.area(p3);
  F.Box q;
  Real aq = F.area(q);
equation
  q = F.scaled(p, 1 + time);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 1.0);
  EXPECT_EQ(t.last("a"), 6.0);
  EXPECT_EQ(t.last("a2"), 25.0);  // h defaults to w
  EXPECT_EQ(t.last("a4"), 4.0);
  // The prefix of a record component applies to its fields: p2.w is a parameter (--set-able).
  const flat::Model& flat = c->model.flat;
  ASSERT_GE(flat.find("p2.w"), 0);
  EXPECT_EQ(flat.variables[flat.find("p2.w")].variability, lang::Variability::Parameter);
  EXPECT_EQ(flat.variables[flat.find("p.h")].variability, lang::Variability::Parameter);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i], k = 1 + tm;
    EXPECT_NEAR(t.column("a3")[i], 4 * tm, 1e-12);
    EXPECT_NEAR(t.column("q.w")[i], 2 * k, 1e-12);
    EXPECT_NEAR(t.column("q.h")[i], 3 * k, 1e-12);
    EXPECT_NEAR(t.column("aq")[i], 6 * k * k, 1e-11);
  }
}

TEST(Functions, ExternalBuiltinFunctionsAreTheCMathFunctions) {
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  Real s = F.mySin(time);
  Real e = F.exp(-time);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 2.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    EXPECT_NEAR(t.column("s")[i], std::sin(t.times()[i]), 1e-14);
    EXPECT_NEAR(t.column("e")[i], std::exp(-t.times()[i]), 1e-14);
  }
}

TEST(Functions, AFunctionInAnOdeIntegratesToTheClosedForm) {
  // der(x) = -k x with k from a function with a branch: x = exp(-2 t) (k = 2 while x > 0).
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  function rate
    input Real x;
    input Real k;
    output Real r;
  algorithm
    if x > 0 then
      r := k*x;
    else
      r := 0;
    end if;
  end rate;
  Real x(start = 1, fixed = true);
equation
  der(x) = -rate(x, k = 2);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 2.0);
  for (std::size_t i = 0; i < t.times().size(); ++i)
    EXPECT_NEAR(t.column("x")[i], std::exp(-2 * t.times()[i]), 1e-6);
}

TEST(Functions, JacobianOfAFunctionInADaeMatchesCentralDifferences) {
  // An algebraic loop through a function with a loop and a branch: z solves z + g(z, x) = x.
  auto c = compileText(std::string(kFunctions) + R"mo(model M
  function g
    input Real z;
    input Real x;
    output Real y = 0;
  algorithm
    for i in 1:3 loop
      y := y + z^i/i;
    end for;
    if x > 0.5 then
      y := y*x;
    end if;
  end g;
  Real x(start = 1, fixed = true);
  Real z(start = 0.3);
equation
  der(x) = -F.sat(z, hi = 2)*x;
  z + g(z, x) = x;
end M;
)mo",
                       "M");
  sim::DaeRun dae(c->model, sim::parameterValues(c->model, {}));
  ASSERT_GE(dae.size(), 1);
  std::vector<double> y(dae.size()), yp(dae.size());
  for (int i = 0; i < dae.size(); ++i) {
    y[i] = 0.4 + 0.3 * i;
    yp[i] = -0.2 + 0.1 * i;
  }
  for (double cj : {0.0, 1.0, 1e3})
    EXPECT_LT(testing::checkJacobian(dae, 0.1, y, yp, cj).maxError, 1e-6);
  TableSink t = run(*c, 1.0);
  // The algebraic equation holds along the solution.
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double x = t.column("x")[i], z = t.column("z")[i];
    double gz = z + z * z / 2 + z * z * z / 3;
    if (x > 0.5) gz *= x;
    EXPECT_NEAR(z + gz, x, 1e-7);
  }
}

TEST(Functions, IndexReductionDifferentiatesThroughAnInlinedFunction) {
  // A lever x1 = 2 x2 written through a function couples two masses (m1 = m2 = 1) pushed by
  // Fext = 1 on mass 2: a2 = Fext/(m2 + 4 m1) = 0.2, so x2 = 0.1 t^2 and x1 = 0.2 t^2.
  auto c = compileText(R"mo(model Lever
  function ratio
    input Real u;
    input Real k = 2;
    output Real y;
  algorithm
    y := k*u;
  end ratio;
  Real x1, v1;
  Real x2(start = 0, fixed = true), v2(start = 0, fixed = true);
  Real F;
equation
  der(x1) = v1;
  der(v1) = F;
  der(x2) = v2;
  der(v2) = 1 - 2*F;
  x1 = ratio(x2);
end Lever;
)mo",
                       "Lever");
  TableSink t = run(*c, 1.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    EXPECT_NEAR(t.column("x2")[i], 0.1 * tm * tm, 1e-7) << tm;
    EXPECT_NEAR(t.column("x1")[i], 0.2 * tm * tm, 1e-7) << tm;
  }
}

TEST(Functions, AlgorithmSectionOfAModel) {
  // y = (1 + 2 + 3) t by a loop; z switches at y = 3 (t = 0.5); w is assigned twice.
  auto c = compileText(R"mo(model M
  Real y, z, w;
algorithm
  y := 0;
  for i in 1:3 loop
    y := y + i*time;
  end for;
  if y > 3 then
    z := 1;
  else
    z := -1;
  end if;
  w := 2*y;
  w := w + z;
end M;
)mo",
                       "M");
  TableSink t = run(*c, 1.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    EXPECT_NEAR(t.column("y")[i], 6 * tm, 1e-12);
    double z = 6 * tm > 3 ? 1 : -1;
    if (std::fabs(tm - 0.5) > 1e-9) {
      EXPECT_EQ(t.column("z")[i], z) << tm;
      EXPECT_NEAR(t.column("w")[i], 12 * tm + z, 1e-12) << tm;
    }
  }
}

}  // namespace
}  // namespace pneumo
