// Arrays, scalarised at flattening: declarations with parameter dimensions, arrays of
// components, subscripts, slices and 'end', array equations, the matrix meaning of + - * /,
// element-wise operators, constructors, comprehensions, reductions, the array built-ins,
// 'each' and array modifiers, for-equations (with connect), when-equations over arrays, and
// the errors for indices out of range and mismatched sizes. Values are hand-computed or
// closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

struct Run {
  testing::TableSink sink;
  // The value of a column at the first output row (t = start).
  double first(const std::string& name) const { return sink.column(name).front(); }
};

std::unique_ptr<Run> simulateText(const std::string& text, double stop = 1.0,
                                  double interval = 0.01, std::vector<std::string> vars = {},
                                  double rtol = 1e-8) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "arrays.mo", text, {}));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = interval;
  options.rtol = rtol;
  options.atol = rtol;
  options.vars = std::move(vars);
  auto run = std::make_unique<Run>();
  sim::simulate(model, options, run->sink);
  return run;
}

// The message and location of the error flattening text gives (fails the test if none).
struct Failure {
  std::string message;
  std::uint32_t line = 0, col = 0;
};
Failure errorOf(const std::string& text) {
  lang::SourceManager sources;
  try {
    structure::compileStructure(flattenText(sources, "bad.mo", text, {}));
  } catch (const lang::ModelError& e) {
    return {e.format(), e.loc().line, e.loc().col};
  }
  ADD_FAILURE() << "expected an error, but the model compiled:\n" << text;
  return {};
}

void expectError(const std::string& text, std::uint32_t line, std::uint32_t col,
                 const std::string& phrase) {
  Failure f = errorOf(text);
  SCOPED_TRACE("the error was: " + f.message);
  EXPECT_EQ(f.line, line);
  EXPECT_EQ(f.col, col);
  EXPECT_NE(f.message.find(phrase), std::string::npos);
}

// ---------------------------------------------------------------- operators

TEST(ArrayOperators, MatrixVectorAndMatrixMatrixProducts) {
  auto run = simulateText(R"(model M
  parameter Real A[2, 3] = [1, 2, 3; 4, 5, 6];
  parameter Real B[3, 2] = {{1, 0}, {0, 1}, {1, 1}};
  Real y[2] = A*{1, 2, 3};
  Real C[2, 2] = A*B;
  Real r[3] = {1, 2}*A;
  Real d = {1, 2, 3}*{4, 5, 6};
  Real t[3] = transpose(A)*{1, 1};
  Real s[2, 3] = 2*A - A/2;
  Real p[2, 2] = [1, 1; 0, 1]^3;
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
end M;
)",
                          0.1);
  // A*{1,2,3} = {1+4+9, 4+10+18}.
  EXPECT_EQ(run->first("y[1]"), 14);
  EXPECT_EQ(run->first("y[2]"), 32);
  // A*B = [1+3, 2+3; 4+6, 5+6].
  EXPECT_EQ(run->first("C[1,1]"), 4);
  EXPECT_EQ(run->first("C[1,2]"), 5);
  EXPECT_EQ(run->first("C[2,1]"), 10);
  EXPECT_EQ(run->first("C[2,2]"), 11);
  // {1,2}*A = {1+8, 2+10, 3+12}.
  EXPECT_EQ(run->first("r[1]"), 9);
  EXPECT_EQ(run->first("r[3]"), 15);
  EXPECT_EQ(run->first("d"), 32);
  EXPECT_EQ(run->first("t[1]"), 5);
  EXPECT_EQ(run->first("t[3]"), 9);
  EXPECT_EQ(run->first("s[2,3]"), 9);
  // [1,1;0,1]^3 = [1,3;0,1].
  EXPECT_EQ(run->first("p[1,2]"), 3);
  EXPECT_EQ(run->first("p[2,1]"), 0);
}

TEST(ArrayOperators, ElementwiseOperators) {
  auto run = simulateText(R"(model M
  parameter Real a[3] = {1, 2, 3};
  Real m[3] = a .* {2, 3, 4};
  Real q[3] = a ./ {2, 4, 6};
  Real w[3] = a .^ 2;
  Real u[3] = a .+ 1;
  Real v[3] = 10 .- a;
  Real n[3] = -a;
  Real e[3] = exp(a - a);
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
end M;
)",
                          0.1);
  EXPECT_EQ(run->first("m[3]"), 12);
  EXPECT_EQ(run->first("q[2]"), 0.5);
  EXPECT_EQ(run->first("w[3]"), 9);
  EXPECT_EQ(run->first("u[1]"), 2);
  EXPECT_EQ(run->first("v[3]"), 7);
  EXPECT_EQ(run->first("n[2]"), -2);
  EXPECT_EQ(run->first("e[2]"), 1);
}

// ---------------------------------------------------------------- constructors and reductions

TEST(ArrayReductions, SumProductMinMaxAndComprehensions) {
  auto run = simulateText(R"(model M
  parameter Integer n = 4;
  Real s = sum(i^2 for i in 1:n);
  Real p = product({1, 2, 3, 4});
  Real lo = min({3, 1, 2});
  Real hi = max(10*i - i^2 for i in 1:8);
  Real c[3] = {10*i for i in 1:3};
  Real t[3, 2] = {i - j for i in 1:2, j in 1:3};
  Real total = sum([1, 2; 3, 4]);
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
end M;
)",
                          0.1);
  EXPECT_EQ(run->first("s"), 30);
  EXPECT_EQ(run->first("p"), 24);
  EXPECT_EQ(run->first("lo"), 1);
  EXPECT_EQ(run->first("hi"), 25);  // i = 5
  EXPECT_EQ(run->first("c[2]"), 20);
  // The last iterator is the first dimension: t[j, i] = i - j.
  EXPECT_EQ(run->first("t[1,2]"), 1);
  EXPECT_EQ(run->first("t[3,1]"), -2);
  EXPECT_EQ(run->first("total"), 10);
}

TEST(ArrayBuiltins, ConstructionAndShapeFunctions) {
  auto run = simulateText(R"(model M
  parameter Real x[3] = {1, 2, 3};
  Integer nx = size(x, 1);
  Integer nd = ndims([1, 2; 3, 4]);
  Real f[2, 2] = fill(7, 2, 2);
  Real zo[2] = zeros(2) + ones(2);
  Real id[3] = identity(3)*x;
  Real dg[2, 2] = diagonal({5, 6});
  Real ls[5] = linspace(0, 1, 5);
  Real ct[5] = cat(1, x, {8, 9});
  Real sc = scalar({{4}});
  Real ve[3] = vector([1; 2; 3]);
  Real ma[3, 1] = matrix(x);
  Real cr[3] = cross({1, 0, 0}, {0, 1, 0});
  Real sk[3] = skew({1, 2, 3})*{4, 5, 6};
  Real op[2, 3] = outerProduct({1, 2}, x);
  Real sy[2, 2] = symmetric([1, 2; 3, 4]);
  Real sz[2] = size([1, 2, 3; 4, 5, 6]);
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
end M;
)",
                          0.1);
  EXPECT_EQ(run->first("nx"), 3);
  EXPECT_EQ(run->first("nd"), 2);
  EXPECT_EQ(run->first("f[2,1]"), 7);
  EXPECT_EQ(run->first("zo[2]"), 1);
  EXPECT_EQ(run->first("id[3]"), 3);
  EXPECT_EQ(run->first("dg[1,2]"), 0);
  EXPECT_EQ(run->first("dg[2,2]"), 6);
  EXPECT_EQ(run->first("ls[2]"), 0.25);
  EXPECT_EQ(run->first("ct[4]"), 8);
  EXPECT_EQ(run->first("sc"), 4);
  EXPECT_EQ(run->first("ve[3]"), 3);
  EXPECT_EQ(run->first("ma[2,1]"), 2);
  EXPECT_EQ(run->first("cr[3]"), 1);
  // skew(a)*b = cross(a, b) = {2*6 - 3*5, 3*4 - 1*6, 1*5 - 2*4}.
  EXPECT_EQ(run->first("sk[1]"), -3);
  EXPECT_EQ(run->first("sk[2]"), 6);
  EXPECT_EQ(run->first("sk[3]"), -3);
  EXPECT_EQ(run->first("op[2,3]"), 6);
  EXPECT_EQ(run->first("sy[2,1]"), 2);
  EXPECT_EQ(run->first("sz[1]"), 2);
  EXPECT_EQ(run->first("sz[2]"), 3);
}

// ---------------------------------------------------------------- subscripts

TEST(ArraySubscripts, SlicesRangesAndEnd) {
  auto run = simulateText(R"(model M
  parameter Integer n = 5;
  parameter Real x[n] = {10, 20, 30, 40, 50};
  parameter Real A[3, 2] = [1, 2; 3, 4; 5, 6];
  Real tail[n - 1] = x[2:end];
  Real odd[3] = x[1:2:end];
  Real pick[2] = x[{4, 1}];
  Real last = x[end];
  Real row[2] = A[2, :];
  Real col[3] = A[:, 1];
  Real corner = A[end, end - 1];
  Real sub[2, 2] = A[2:3, :];
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
end M;
)",
                          0.1);
  EXPECT_EQ(run->first("tail[1]"), 20);
  EXPECT_EQ(run->first("tail[4]"), 50);
  EXPECT_EQ(run->first("odd[3]"), 50);
  EXPECT_EQ(run->first("pick[1]"), 40);
  EXPECT_EQ(run->first("last"), 50);
  EXPECT_EQ(run->first("row[2]"), 4);
  EXPECT_EQ(run->first("col[3]"), 5);
  EXPECT_EQ(run->first("corner"), 5);
  EXPECT_EQ(run->first("sub[2,1]"), 5);
}

// ---------------------------------------------------------------- dynamics

// n first-order lags in series, each T der(x[i]) = x[i-1] - x[i], driven by a unit step:
// x[n](t) = 1 - exp(-t/T) * sum_{k<n} (t/T)^k / k!.
TEST(ArrayDynamics, ChainOfFirstOrderLagsHasTheKnownStepResponse) {
  auto run = simulateText(R"(model Lags
  parameter Integer n = 4;
  parameter Real T = 0.5;
  Real x[n](each start = 0, each fixed = true);
equation
  T*der(x[1]) = 1 - x[1];
  for i in 2:n loop
    T*der(x[i]) = x[i - 1] - x[i];
  end for;
end Lags;
)",
                          5.0, 0.05);
  const std::vector<double>& t = run->sink.times();
  for (int n = 1; n <= 4; ++n) {
    const std::vector<double>& x = run->sink.column("x[" + std::to_string(n) + "]");
    double worst = 0;
    for (std::size_t r = 0; r < t.size(); ++r) {
      double s = t[r] / 0.5, term = 1, series = 0;
      for (int k = 0; k < n; ++k) {
        series += term;
        term *= s / (k + 1);
      }
      worst = std::max(worst, std::abs(x[r] - (1 - std::exp(-s) * series)));
    }
    EXPECT_LT(worst, 1e-6) << "x[" << n << "]";
  }
}

TEST(ArrayDynamics, NestedForEquationsWithIfOnTheIterators) {
  auto run = simulateText(R"(model M
  parameter Integer n = 3;
  Real A[n, n];
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
  for i in 1:n loop
    for j in {1, 2, 3} loop
      if i == j then
        A[i, j] = 1;
      else
        A[i, j] = i + 10*j;
      end if;
    end for;
  end for;
end M;
)",
                          0.1);
  EXPECT_EQ(run->first("A[2,2]"), 1);
  EXPECT_EQ(run->first("A[2,3]"), 32);
  EXPECT_EQ(run->first("A[3,1]"), 13);
}

// A chain of volumes joined by resistances, written with arrays and for-connect and written
// out in scalars: the same equations, so the same numbers bit for bit.
std::string volumeChainPackage() {
  return R"(
connector Port
  Real p;
  flow Real m;
end Port;
model Volume
  parameter Real V = 1;
  parameter Real p0 = 1;
  Port a, b;
  Real p(start = p0, fixed = true);
equation
  V*der(p) = a.m + b.m;
  a.p = p;
  b.p = p;
end Volume;
model Resistance
  parameter Real R = 1;
  Port a, b;
equation
  a.m = (a.p - b.p)/R;
  a.m + b.m = 0;
end Resistance;
)";
}

TEST(ArrayDynamics, ForConnectChainMatchesItsScalarTwinBitForBit) {
  const int n = 5;
  std::string arrays = volumeChainPackage() + R"(model Chain
  parameter Integer n = 5;
  Volume v[n](V = {1, 2, 3, 4, 5}, p0 = {5, 1, 1, 1, 1});
  Resistance r[n - 1](each R = 0.5);
equation
  for i in 1:n - 1 loop
    connect(v[i].b, r[i].a);
    connect(r[i].b, v[i + 1].a);
  end for;
end Chain;
)";
  std::string scalars = volumeChainPackage() + "model Chain\n";
  for (int i = 1; i <= n; ++i) {
    scalars += "  Volume v" + std::to_string(i) + "(V = " + std::to_string(i) +
               ", p0 = " + (i == 1 ? "5" : "1") + ");\n";
  }
  for (int i = 1; i < n; ++i) scalars += "  Resistance r" + std::to_string(i) + "(R = 0.5);\n";
  scalars += "equation\n";
  for (int i = 1; i < n; ++i) {
    std::string s = std::to_string(i), s1 = std::to_string(i + 1);
    scalars += "  connect(v" + s + ".b, r" + s + ".a);\n  connect(r" + s + ".b, v" + s1 + ".a);\n";
  }
  scalars += "end Chain;\n";
  auto a = simulateText(arrays, 3.0, 0.01, {}, 1e-6);
  auto b = simulateText(scalars, 3.0, 0.01, {}, 1e-6);
  ASSERT_EQ(a->sink.times(), b->sink.times());
  for (int i = 1; i <= n; ++i) {
    std::string s = std::to_string(i);
    EXPECT_EQ(a->sink.column("v[" + s + "].p"), b->sink.column("v" + s + ".p")) << "volume " << i;
  }
  // Mass is conserved: sum V p stays 5*1 + (2+3+4+5)*1 = 19.
  double mass = 0;
  for (int i = 1; i <= n; ++i) mass += i * a->sink.last("v[" + std::to_string(i) + "].p");
  EXPECT_NEAR(mass, 19, 1e-9);
}

TEST(ArrayModifiers, EachAndPerElementValuesReachTheElements) {
  auto run = simulateText(R"(
model Pair
  parameter Real k[2] = {0, 0};
  parameter Real g = 0;
  Real y = k[1] + 10*k[2] + 100*g;
end Pair;
model M
  Pair q[2](k = {{1, 2}, {3, 4}}, each g = 1);
  Pair w[3](each k = {5, 6}, g = {1, 2, 3});
  Real x[3](start = {1, 2, 3}, each fixed = true);
equation
  der(x) = -x;
end M;
)",
                          1.0, 0.5);
  EXPECT_EQ(run->first("q[1].y"), 1 + 20 + 100);
  EXPECT_EQ(run->first("q[2].y"), 3 + 40 + 100);
  EXPECT_EQ(run->first("w[3].y"), 5 + 60 + 300);
  EXPECT_NEAR(run->sink.last("x[3]"), 3 * std::exp(-1.0), 1e-6);
}

TEST(ArrayOutputs, VarsSelectsAWholeArray) {
  auto run = simulateText(R"(model M
  Real x[3](each start = 1, each fixed = true);
  Real y;
equation
  der(x) = {-1, -2, -3} .* x;
  y = sum(x);
end M;
)",
                          1.0, 0.5, {"x"});
  EXPECT_NO_THROW(run->sink.column("x[1]"));
  EXPECT_NO_THROW(run->sink.column("x[3]"));
  EXPECT_THROW(run->sink.column("y"), std::out_of_range);
  EXPECT_NEAR(run->sink.last("x[2]"), std::exp(-2.0), 1e-6);
}

// when over arrays: an array assigned from pre() of itself, and sample() with an array of
// intervals (fires when any element fires).
TEST(ArrayEvents, WhenAssignsArraysAndSampleTakesArrays) {
  auto run = simulateText(R"(model M
  discrete Real c[2](each start = 0, each fixed = true);
  discrete Real k(start = 0, fixed = true);
  Real z(start = 0, fixed = true);
equation
  der(z) = 1;
  when sample(0.05, 0.1) then
    c = pre(c) + {1, 2};
  end when;
  when sample(0.05, {0.3, 0.5}) then
    k = pre(k) + 1;
  end when;
end M;
)",
                          1.0, 0.01);
  // Ticks at 0.05, 0.15, ..., 0.95: ten of them.
  EXPECT_EQ(run->sink.last("c[1]"), 10);
  EXPECT_EQ(run->sink.last("c[2]"), 20);
  // 0.05, 0.35, 0.65, 0.95 and 0.55: five instants (0.05 is shared).
  EXPECT_EQ(run->sink.last("k"), 5);
}

// reinit() of an array: der(x) = -x from {1, 1}; at t = 0.5 x becomes {2, 3}.
TEST(ArrayEvents, ReinitOfAnArray) {
  auto run = simulateText(R"(model M
  Real x[2](each start = 1, each fixed = true);
equation
  der(x) = -x;
  when time >= 0.5 then
    reinit(x, {2, 3});
  end when;
end M;
)",
                          1.0, 0.25);
  EXPECT_NEAR(run->sink.last("x[1]"), 2 * std::exp(-0.5), 1e-6);
  EXPECT_NEAR(run->sink.last("x[2]"), 3 * std::exp(-0.5), 1e-6);
}

// ---------------------------------------------------------------- errors

TEST(ArrayErrors, ConstantIndexOutOfRange) {
  expectError(R"(model M
  Real x[3];
equation
  x[4] = 1;
  x[1:2] = {1, 2};
end M;
)",
              4, 5, "index 4 is out of range for 'x', whose dimension has size 3");
}

TEST(ArrayErrors, IndexOutOfRangeInAForEquationNamesThePath) {
  expectError(R"(model Lag
  parameter Integer n = 2;
  Real x[n];
equation
  for i in 1:n + 1 loop
    der(x[i]) = -x[i];
  end for;
end Lag;
model M
  Lag lag;
end M;
)",
              6, 11, "index 3 is out of range for 'lag.x', whose dimension has size 2 (in 'lag')");
}

TEST(ArrayErrors, EquationSizesMismatch) {
  expectError(R"(model M
  Real x[3];
equation
  x = {1, 2};
end M;
)",
              4, 3, "the left side is size {3} and the right side size {2}");
}

TEST(ArrayErrors, MatrixProductSizesMismatch) {
  expectError(
      R"(model M
  parameter Real A[2, 3] = fill(1, 2, 3);
  Real y[2] = A*{1, 2};
end M;
)",
      3, 16,
      "dimension mismatch in '*': the left operand is size {2, 3} and the right operand size {2}");
}

TEST(ArrayErrors, ModifierSizeMismatchAndMissingEach) {
  const char* base = R"(model C
  parameter Real V = 1;
  Real x = V;
end C;
)";
  expectError(std::string(base) + "model M\n  C c[3](V = {1, 2});\nend M;\n", 6, 14,
              "is given a value of size {2} for an array of size {3}");
  expectError(std::string(base) + "model M\n  C c[3](V = 2);\nend M;\n", 6, 14,
              "write 'each' before the modifier");
}

TEST(ArrayErrors, SliceThatVariesIsRefused) {
  // A scalar subscript that varies picks its element at run time; a slice that varies cannot.
  expectError(R"(model M
  Real x[3] = {1, 2, 3};
  Integer k(start = 1, fixed = true);
  Real y = sum(x[k:3]);
equation
  when time > 0.5 then
    k = 2;
  end when;
end M;
)",
              4, 18, "the bounds of a range must be a parameter expression");
}

TEST(ArrayErrors, ScalarAndArrayNeedElementwiseAdd) {
  expectError(R"(model M
  Real x[2] = {1, 2} + 1;
end M;
)",
              2, 22, "use '.+' to apply a scalar to every element");
}

TEST(ArrayErrors, ConnectOfArraysWithDifferentSizes) {
  expectError(R"(connector P
  Real e;
  flow Real f;
end P;
model M
  P a[2], b[3];
equation
  connect(a, b);
end M;
)",
              8, 3, "'a' is size {2} and 'b' size {3}");
}

TEST(Arrays, DimensionsFromParameterFunctionsWithWhileLoopsAndCeil) {
  // ns is computed by a function with a while loop when the model is translated (the MSL's
  // realFFTsamplePoints): the smallest power of two >= 5 * 10 / 1 = 50, so 64; nf uses ceil():
  // ceil(14.5) + 1 = 16 (floor would give 15). total() sizes its input by a protected constant
  // declared after it: y = (1*1 + 2*2 + 3*3) t = 14 t.
  auto run = simulateText(R"mo(model Sized
  function samples
    input Real fMax;
    input Real fRes;
    input Integer factor = 2;
    output Integer n;
  algorithm
    n := 1;
    while n < factor * fMax / fRes loop
      n := 2 * n;
    end while;
  end samples;
  function total
    input Real v[m];
    output Real s;
  protected
    constant Integer m = 3;
  algorithm
    s := 0;
    for k in 1:m loop
      s := s + k * v[k];
    end for;
  end total;
  parameter Real fMax = 10;
  parameter Real fRes = 1;
  final parameter Integer ns = samples(fMax, fRes, factor = 5);
  final parameter Integer nf = max(1, min(integer(ceil(1.45 * fMax / fRes)) + 1, div(ns, 2)));
  Real buf[ns](each start = 1, each fixed = true);
  Real w[nf] = fill(2, nf);
  Real y = total({1, 2, 3} * time);
equation
  der(buf) = fill(1, ns);
end Sized;
)mo");
  EXPECT_NEAR(run->sink.last("buf[64]"), 2.0, 1e-9);
  EXPECT_THROW(run->sink.column("buf[65]"), std::out_of_range);
  EXPECT_DOUBLE_EQ(run->sink.last("w[16]"), 2.0);
  EXPECT_THROW(run->sink.column("w[17]"), std::out_of_range);
  EXPECT_NEAR(run->sink.last("y"), 14.0, 1e-9);
}

}  // namespace
}  // namespace pneumo
