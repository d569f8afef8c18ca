// Arrays in user functions: array inputs with ':' sizes and sizes declared from other inputs,
// array outputs and protected arrays sized by size() of others, element and slice assignment,
// 'end', for-loops over elements, whole-array expressions, functions returning vectors and
// matrices used in equations (also for parameters with fixed = false, as the MSL's filters
// compute their coefficients), vectorised calls, arrays in a model's algorithm section; each
// simulated through flatten, compile and IDA against textbook or hand-computed values. The
// errors name the file, line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/functions/function_test_support.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

using Compiled = testing::CompiledText;

std::unique_ptr<Compiled> compileText(const std::string& text, const std::string& name) {
  return testing::compileModelText(text, name, "arrays.mo");
}

TableSink run(const Compiled& c, double stop, double interval = 0.1) {
  return testing::runModel(c.model, stop, interval, 1e-12);
}

// Compile and expect a ModelError at line:col whose message contains phrase, formatted as
// bad.mo:line:col: error:.
void expectError(const std::string& text, const std::string& name, std::uint32_t line,
                 std::uint32_t col, const std::string& phrase) {
  const std::string formatted = testing::expectModelError(text, name, line, col, phrase);
  if (formatted.empty()) return;
  EXPECT_NE(
      formatted.find("bad.mo:" + std::to_string(line) + ":" + std::to_string(col) + ": error:"),
      std::string::npos);
}

// Butterworth low-pass prototypes as the MSL writes them: den2[i, :] = {1, -2 cos(...)} for
// each pole pair, den1 = {1} for the real pole of an odd order, turned into s^2 + c1 s + c0.
const char* kFilters = R"mo(package F
  function toHighestPowerOne
    input Real den1[:] "den1[i]*s + 1";
    input Real den2[:, 2] "den2[i, 1]*s^2 + den2[i, 2]*s + 1";
    output Real cr[size(den1, 1)];
    output Real c0[size(den2, 1)];
    output Real c1[size(den2, 1)];
  algorithm
    for i in 1:size(den1, 1) loop
      cr[i] := 1/den1[i];
    end for;
    for i in 1:size(den2, 1) loop
      c1[i] := den2[i, 2]/den2[i, 1];
      c0[i] := 1/den2[i, 1];
    end for;
  end toHighestPowerOne;
  function butterworth
    input Integer order(min = 1);
    output Real cr[mod(order, 2)];
    output Real c0[integer(order/2)];
    output Real c1[integer(order/2)];
  protected
    constant Real pi = 3.14159265358979323846;
    Real den1[size(cr, 1)];
    Real den2[size(c0, 1), 2];
  algorithm
    for i in 1:size(c0, 1) loop
      den2[i, :] := {1.0, -2*cos(pi*(0.5 + (i - 0.5)/order))};
    end for;
    if size(cr, 1) == 1 then
      den1[1] := 1.0;
    end if;
    (cr, c0, c1) := toHighestPowerOne(den1, den2);
  end butterworth;
  function lowPass "coefficients at the cut-off frequency f_cut"
    input Real cr_in[:];
    input Real c0_in[:];
    input Real c1_in[size(c0_in, 1)];
    input Real f_cut;
    output Real cr[size(cr_in, 1)];
    output Real c0[size(c0_in, 1)];
    output Real c1[size(c0_in, 1)];
  protected
    Real w = 2*3.14159265358979323846*f_cut;
  algorithm
    cr := w*cr_in;
    c1 := w*c1_in;
    c0 := w^2*c0_in;
  end lowPass;
end F;
)mo";

TEST(FunctionArrays, ButterworthCoefficientsAreTheTextbookOnes) {
  // Orders 2 to 5: s^2 + sqrt(2) s + 1; (s + 1)(s^2 + s + 1); (s^2 + 0.7654 s + 1)
  // (s^2 + 1.8478 s + 1) with 2 cos(3 pi/8), 2 cos(pi/8); (s + 1)(s^2 + 0.6180 s + 1)
  // (s^2 + 1.6180 s + 1) with 2 cos(2 pi/5), 2 cos(pi/5).
  auto c = compileText(std::string(kFilters) + R"mo(model M
  parameter Integer n = 5;
  Real a2[1], b2[1], r3[1], a3[1], b3[1], a4[2], b4[2], r5[1], a5[2], b5[2];
equation
  (, b2, a2) = F.butterworth(2);
  (r3, b3, a3) = F.butterworth(3);
  (, b4, a4) = F.butterworth(4);
  (r5, b5, a5) = F.butterworth(n);
end M;
)mo",
                       "M");
  TableSink t = run(*c, 0.1);
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(t.last("a2[1]"), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(t.last("b2[1]"), 1.0, 1e-15);
  EXPECT_NEAR(t.last("r3[1]"), 1.0, 1e-15);
  EXPECT_NEAR(t.last("a3[1]"), 1.0, 1e-15);
  EXPECT_NEAR(t.last("a4[1]"), 2 * std::cos(3 * pi / 8), 1e-15);  // 0.76537
  EXPECT_NEAR(t.last("a4[2]"), 2 * std::cos(pi / 8), 1e-15);      // 1.84776
  EXPECT_NEAR(t.last("a4[1]"), 0.7653668647, 1e-10);
  EXPECT_NEAR(t.last("r5[1]"), 1.0, 1e-15);
  EXPECT_NEAR(t.last("a5[1]"), (std::sqrt(5.0) - 1) / 2, 1e-15);  // 0.61803
  EXPECT_NEAR(t.last("a5[2]"), (std::sqrt(5.0) + 1) / 2, 1e-15);  // 1.61803
  EXPECT_NEAR(t.last("b5[2]"), 1.0, 1e-15);
}

TEST(FunctionArrays, CoefficientsOfParametersWithFixedFalseDriveAFilter) {
  // The MSL's way: parameters with fixed = false computed by array functions in the initial
  // equations. A second-order Butterworth at f_cut = 1/(2 pi) (w = 1) from rest with a unit
  // step: y = 1 - exp(-t/sqrt2) (cos(t/sqrt2) + sin(t/sqrt2)).
  auto c = compileText(std::string(kFilters) + R"mo(model M
  parameter Integer order = 2;
  parameter Real f_cut = 1/(2*3.14159265358979323846);
  parameter Real cr[0](each fixed = false);
  parameter Real c0[1](each fixed = false);
  parameter Real c1[1](each fixed = false);
  parameter Real a[1](each fixed = false);
  parameter Real b[1](each fixed = false);
  parameter Real k[1](each fixed = false);
  Real y(start = 0, fixed = true);
  Real yd(start = 0, fixed = true);
  Real w0 = c0[1];
initial equation
  (cr, a, b) = F.butterworth(order);
  (, c0, c1) = F.lowPass(cr, a, b, f_cut);
  k = c0;
equation
  der(y) = yd;
  der(yd) = k[1]*1 - c1[1]*yd - c0[1]*y;
end M;
)mo",
                       "M");
  TableSink t = run(*c, 6.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i], s = tm / std::sqrt(2.0);
    EXPECT_NEAR(t.column("y")[i], 1 - std::exp(-s) * (std::cos(s) + std::sin(s)), 2e-7) << tm;
  }
  EXPECT_NEAR(t.last("w0"), 1.0, 1e-14);
}

// Vectors through functions in the residual: x_i' = -x_i/tau_i from a function of the whole
// state vector, and a rotation matrix built by a function.
TEST(FunctionArrays, AFunctionOfTheStateVectorGivesTheDerivatives) {
  auto c = compileText(R"mo(package G
  function rates
    input Real x[:];
    input Real tau[size(x, 1)];
    output Real dx[size(x, 1)];
  algorithm
    dx := -x ./ tau;
  end rates;
  function rot
    input Real phi;
    output Real R[2, 2];
  algorithm
    R := [cos(phi), -sin(phi); sin(phi), cos(phi)];
  end rot;
end G;
model M
  parameter Real tau[3] = {0.5, 1, 2};
  Real x[3](each start = 1, each fixed = true);
  Real p[2];
equation
  der(x) = G.rates(x, tau);
  p = G.rot(2*time)*{1, 0};
end M;
)mo",
                       "M");
  TableSink t = run(*c, 2.0);
  const double tau[3] = {0.5, 1, 2};
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    for (int k = 0; k < 3; ++k) {
      std::string name = "x[" + std::to_string(k + 1) + "]";
      EXPECT_NEAR(t.column(name)[i], std::exp(-tm / tau[k]), 1e-7) << name << " at " << tm;
    }
    EXPECT_NEAR(t.column("p[1]")[i], std::cos(2 * tm), 1e-14);
    EXPECT_NEAR(t.column("p[2]")[i], std::sin(2 * tm), 1e-14);
  }
}

TEST(FunctionArrays, LoopsSlicesEndAndDefaultsGiveHandComputedValues) {
  auto c = compileText(R"mo(package H
  function norm "Euclidean norm by a loop over the elements"
    input Real v[:];
    output Real r = 0;
  algorithm
    for e in v loop
      r := r + e^2;
    end for;
    r := sqrt(r);
  end norm;
  function shifted "the last element raised by 1, the first two swapped"
    input Real u[:];
    input Real k = 2;
    output Real y[size(u, 1)];
  protected
    Real t;
  algorithm
    y := k*u;
    y[end] := y[end] + 1;
    t := y[1];
    y[1:2] := {y[2], t};
  end shifted;
  function poly "c[1] + c[2] x + ... by Horner's rule, backwards over the indices"
    input Real c[:];
    input Real x;
    output Real p;
  protected
    Integer n = size(c, 1);
  algorithm
    p := c[n];
    for i in n - 1:-1:1 loop
      p := p*x + c[i];
    end for;
  end poly;
  function mv "a matrix-vector product in a function with a zeros() start"
    input Real A[:, :];
    input Real b[size(A, 2)];
    output Real y[size(A, 1)] = zeros(size(A, 1));
  algorithm
    for i in 1:size(A, 1) loop
      for j in 1:size(A, 2) loop
        y[i] := y[i] + A[i, j]*b[j];
      end for;
    end for;
  end mv;
  function sq
    input Real u;
    output Real y;
  algorithm
    y := u*u;
  end sq;
end H;
model M
  parameter Real c[3] = {1, -2, 3};
  Real n1 = H.norm({3, 4, 12});
  Real s[4] = H.shifted({1, 2, 3, 4}*time);
  Real q = H.poly(c, time);
  Real y[2] = H.mv([1, 2, 3; 4, 5, 6], {1, time, 2});
  Real v[3] = H.sq({1, 2, 3}*time) "a vectorised call";
end M;
)mo",
                       "M");
  TableSink t = run(*c, 1.0);
  EXPECT_NEAR(t.last("n1"), 13.0, 1e-14);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double x = t.times()[i];
    EXPECT_NEAR(t.column("s[1]")[i], 4 * x, 1e-14);
    EXPECT_NEAR(t.column("s[2]")[i], 2 * x, 1e-14);
    EXPECT_NEAR(t.column("s[3]")[i], 6 * x, 1e-14);
    EXPECT_NEAR(t.column("s[4]")[i], 8 * x + 1, 1e-14);
    EXPECT_NEAR(t.column("q")[i], 1 - 2 * x + 3 * x * x, 1e-14);
    EXPECT_NEAR(t.column("y[1]")[i], 1 + 2 * x + 6, 1e-14);
    EXPECT_NEAR(t.column("y[2]")[i], 4 + 5 * x + 12, 1e-14);
    EXPECT_NEAR(t.column("v[3]")[i], 9 * x * x, 1e-14);
  }
}

TEST(FunctionArrays, AModelAlgorithmAssignsAndReadsArrayElements) {
  auto c = compileText(R"mo(model M
  Real y[3];
  Real z[2];
  Real s;
algorithm
  for i in 1:3 loop
    y[i] := i*time;
  end for;
  y[2] := y[2] + y[1];
  z := {y[3], -y[3]};
  s := sum(y) + z[2];
end M;
)mo",
                       "M");
  TableSink t = run(*c, 1.0);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double x = t.times()[i];
    EXPECT_NEAR(t.column("y[2]")[i], 3 * x, 1e-14);
    EXPECT_NEAR(t.column("z[2]")[i], -3 * x, 1e-14);
    EXPECT_NEAR(t.column("s")[i], 4 * x, 1e-14);  // x + 3x + 3x - 3x
  }
}

const char* kSizes = R"mo(package P
  function f
    input Real c0[:];
    input Real c1[size(c0, 1)];
    output Real y[size(c0, 1)];
  algorithm
    y := c0 + c1;
  end f;
  function g
    input Real u[:];
    output Real y[2];
  algorithm
    y[1] := u[1];
  end g;
  function h
    input Real u[:];
    output Real y;
  algorithm
    y := u[4];
  end h;
  function k
    input Real n;
    output Real y[integer(n)];
  algorithm
    y := fill(1, integer(n));
  end k;
end P;
)mo";

TEST(FunctionArrayErrors, AnArgumentOfTheWrongSizeNamesBothSizes) {
  expectError(std::string(kSizes) + R"mo(model M
  Real y[3] = P.f({1, 2, 3}, {1, 2});
end M;
)mo",
              "M", 29, 15,
              "input 'c1' of 'P.f' is declared of size {3}, the argument is of size {2}");
}

TEST(FunctionArrayErrors, AnOutputElementNotAssignedIsNamed) {
  expectError(std::string(kSizes) + R"mo(model M
  Real y[2] = P.g({1, 2});
end M;
)mo",
              "M", 11, 17, "does not assign its output 'y[2]'");
}

TEST(FunctionArrayErrors, AnIndexOutOfRangeInAFunctionNamesTheSize) {
  expectError(std::string(kSizes) + R"mo(model M
  Real y = P.h({1, 2, 3});
end M;
)mo",
              "M", 19, 12, "index 4 is out of range for 'u', whose dimension has size 3");
}

TEST(FunctionArrayErrors, AMatrixForAVectorInputIsRefused) {
  expectError(std::string(kSizes) + R"mo(model M
  Real y = P.h([1, 2; 3, 4]);
end M;
)mo",
              "M", 29, 16,
              "input 'u' of 'P.h' is an array of 1 dimension(s), the argument is size {2, 2}");
}

TEST(FunctionArrayErrors, ASizeThatChangesDuringTheSimulationIsRefused) {
  expectError(std::string(kSizes) + R"mo(model M
  Real y[1] = P.k(1 + time);
end M;
)mo",
              "M", 23, 19, "must be known before simulation");
}

}  // namespace
}  // namespace pneumo
