// pneumo fit --method collocation: a first-order lag's gain and time constant recovered from
// noisy data within two standard errors, the standard errors against the shooting method's
// and against the scatter of repeated fits, two experiments with their own inputs, a model
// with an algebraic loop, an index-reduced model, a model whose simulation blows up at the
// starting value (shooting fails, collocation converges), the Hessian options, and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "engine/control/fit.h"
#include "engine/control/measurement.h"
#include "engine/sim/simulate.h"
#include "tests/control_design/lag_fixture.h"
#include "tests/control_design/test_support.h"

namespace pneumo {
namespace {

using testing::kLag;
using testing::kLagTruth;
using testing::Rows;

// Samples every `interval` over [0, stop] of `columns` of a truth model, with seeded noise of
// standard deviation sigma on the columns from `noisyFrom` on.
control::Measurement measure(const char* truthText, const std::vector<std::string>& columns,
                             std::size_t noisyFrom, double stop, double interval, unsigned seed,
                             double sigma) {
  lang::SourceManager sources;
  structure::CompiledModel truth = testing::compileText(sources, truthText, "truth.mo");
  sim::SimulationOptions o;
  o.start = 0;
  o.stop = stop;
  o.interval = interval;
  o.rtol = 1e-10;
  o.vars = columns;
  Rows rows;
  sim::simulate(truth, o, rows);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  control::Measurement m;
  m.path = "data" + std::to_string(seed) + ".csv";
  m.columns = columns;
  m.values.assign(columns.size(), {});
  for (std::size_t r = 0; r < rows.time.size(); ++r) {
    m.time.push_back(rows.time[r]);
    for (std::size_t c = 0; c < columns.size(); ++c)
      m.values[c].push_back(rows.values[r][c] + (c >= noisyFrom ? noise(random) : 0.0));
  }
  return m;
}

control::Measurement lagData(unsigned seed, double sigma) {
  return measure(kLagTruth, {"u", "y"}, 1, 4.0, 0.1, seed, sigma);
}

flat::Model modelOf(lang::SourceManager& sources, const char* text) {
  return flattenText(sources, "m.mo", text, LoadOptions{});
}

control::FitOptions lagOptions(const std::string& method = "collocation") {
  control::FitOptions o;
  o.params = {"k", "T"};
  o.rtol = 1e-9;
  o.method = method;
  return o;
}

TEST(FitCollocation, RecoversTheLagWithinTwoStandardErrors) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  control::FitResult r = control::fitParameters(model, {{lagData(1, 0.02), {}}}, lagOptions());
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_EQ(r.method, "collocation");
  EXPECT_EQ(r.points, 41);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(std::abs(r.value(0) - 2.0), 2 * r.stderrs(0)) << r.value(0) << " +- " << r.stderrs(0);
  EXPECT_LT(std::abs(r.value(1) - 0.5), 2 * r.stderrs(1)) << r.value(1) << " +- " << r.stderrs(1);
  ASSERT_EQ(r.rms.size(), 1u);
  EXPECT_NEAR(r.rms[0].second, 0.02, 0.006);
  // Without noise, the truth to the collocation's discretisation error (Radau IIA, 3 points).
  control::FitResult exact = control::fitParameters(model, {{lagData(1, 0.0), {}}}, lagOptions());
  EXPECT_NEAR(exact.value(0), 2.0, 1e-6);
  EXPECT_NEAR(exact.value(1), 0.5, 1e-6);
}

TEST(FitCollocation, ParametersComeInTheOrderAsked) {
  // T before k, against their order of declaration.
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  control::FitOptions o = lagOptions();
  o.params = {"T", "k"};
  control::FitResult r = control::fitParameters(model, {{lagData(1, 0.0), {}}}, o);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.value(0), 0.5, 1e-6);
  EXPECT_NEAR(r.value(1), 2.0, 1e-6);
  EXPECT_EQ(r.initial(0), 1.0);
}

TEST(FitCollocation, AgreesWithShootingAndItsStandardErrors) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  const control::Measurement data = lagData(2, 0.02);
  control::FitResult c = control::fitParameters(model, {{data, {}}}, lagOptions());
  control::FitResult s = control::fitParameters(model, {{data, {}}}, lagOptions("shooting"));
  ASSERT_TRUE(c.converged);
  ASSERT_TRUE(s.converged);
  // The same least-squares problem: the same minimum to far below the standard errors.
  EXPECT_NEAR(c.value(0), s.value(0), 0.01 * s.stderrs(0));
  EXPECT_NEAR(c.value(1), s.value(1), 0.01 * s.stderrs(1));
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(c.stderrs(j) / s.stderrs(j), 1.0, 0.1) << j;
  // The collocation's own standard errors (its reduced Jacobian through the collocation
  // equations), independent of the shooting pass.
  ASSERT_EQ(c.collocationStderrs.size(), 2);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(c.collocationStderrs(j) / s.stderrs(j), 1.0, 0.1) << j;
  EXPECT_NEAR(c.correlation(0, 1), s.correlation(0, 1), 0.05);
  EXPECT_NEAR(c.cost, s.cost, 1e-3 * s.cost);
}

TEST(FitCollocation, StandardErrorsAgreeWithTheScatterOfRepeatedFits) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  const int fits = 30;
  std::vector<double> k, t, seK, seT;
  for (int seed = 200; seed < 200 + fits; ++seed) {
    control::FitResult r = control::fitParameters(
        model, {{lagData(static_cast<unsigned>(seed), 0.02), {}}}, lagOptions());
    ASSERT_TRUE(r.converged) << seed;
    k.push_back(r.value(0));
    t.push_back(r.value(1));
    seK.push_back(r.stderrs(0));
    seT.push_back(r.stderrs(1));
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  auto deviation = [&](const std::vector<double>& v) {
    double m = mean(v), s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  };
  // 30 fits: the sample deviation's own relative scatter is about 1/sqrt(58) = 13 %.
  EXPECT_NEAR(deviation(k) / mean(seK), 1.0, 0.35) << deviation(k) << " against " << mean(seK);
  EXPECT_NEAR(deviation(t) / mean(seT), 1.0, 0.35) << deviation(t) << " against " << mean(seT);
  EXPECT_NEAR(mean(k), 2.0, 3 * deviation(k) / std::sqrt(fits));
  EXPECT_NEAR(mean(t), 0.5, 3 * deviation(t) / std::sqrt(fits));
}

TEST(FitCollocation, TwoExperimentsShareTheParameters) {
  // The second experiment's input is twice the first's, on other sample times (0.2 s).
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  control::Measurement a = lagData(7, 0.0);
  control::Measurement b = measure(kLagTruth, {"u", "y"}, 1, 3.0, 0.2, 8, 0.0);
  for (std::size_t i = 0; i < b.time.size(); ++i) {
    b.values[0][i] *= 2;
    b.values[1][i] *= 2;
  }
  b.path = "double.csv";
  control::FitResult r = control::fitParameters(model, {{a, {}}, {b, {}}}, lagOptions());
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.points, 41 + 16);
  EXPECT_NEAR(r.value(0), 2.0, 1e-6);
  EXPECT_NEAR(r.value(1), 0.5, 1e-6);
  ASSERT_EQ(r.series.size(), 2u);
  EXPECT_EQ(r.series[1].experiment, "double.csv");
  // One trajectory block per experiment, the two parameters once.
  control::FitResult one = control::fitParameters(model, {{a, {}}}, lagOptions());
  control::FitResult other = control::fitParameters(model, {{b, {}}}, lagOptions());
  EXPECT_EQ(r.nlpVariables, one.nlpVariables + other.nlpVariables - 2);
  EXPECT_EQ(r.nlpConstraints, one.nlpConstraints + other.nlpConstraints);
}

TEST(FitCollocation, AlgebraicLoop) {
  // w is the root of w + c w^3 = k u (an implicit algebraic equation); y lags behind w.
  const char* loop = R"(
model Loop
  parameter Real k = 1;
  parameter Real c(min = 0) = 0.1;
  parameter Real T = 0.5;
  input Real u(start = 0);
  Real w;
  Real y(start = 0, fixed = true);
equation
  w + c*w^3 = k*u;
  T*der(y) + y = w;
end Loop;
)";
  const char* truth = R"(
model LoopTruth
  parameter Real k = 2;
  parameter Real c = 0.3;
  parameter Real T = 0.5;
  Real u;
  Real w;
  Real y(start = 0, fixed = true);
equation
  u = noEvent(min(time, 1)) + noEvent(max(time - 2, 0));
  w + c*w^3 = k*u;
  T*der(y) + y = w;
end LoopTruth;
)";
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, loop);
  control::FitOptions o;
  o.params = {"k", "c"};
  o.rtol = 1e-9;
  control::FitResult r =
      control::fitParameters(model, {{measure(truth, {"u", "y"}, 1, 4.0, 0.1, 3, 0.0), {}}}, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_NEAR(r.value(0), 2.0, 1e-5);
  EXPECT_NEAR(r.value(1), 0.3, 1e-5);
}

TEST(FitCollocation, IndexReducedModel) {
  // Two masses joined rigidly (x1 = x2: index 3, reduced to one state pair); a force pushes the
  // first, the damper d drags the second. Measured: x1.
  const char* joined = R"(
model Joined
  parameter Real m1 = 1;
  parameter Real m2 = 2;
  parameter Real d(min = 0) = 1;
  input Real F(start = 0);
  Real x1(start = 0, fixed = true);
  Real v1(start = 0, fixed = true);
  Real x2;
  Real v2;
  Real f;
equation
  der(x1) = v1;
  der(x2) = v2;
  m1*der(v1) = F - f;
  m2*der(v2) = f - d*v2;
  x1 = x2;
end Joined;
)";
  const char* truth = R"(
model JoinedTruth
  parameter Real m = 3;
  parameter Real d = 4;
  Real F;
  Real x1(start = 0, fixed = true);
  Real v1(start = 0, fixed = true);
equation
  F = noEvent(min(time, 1));
  der(x1) = v1;
  m*der(v1) = F - d*v1;
end JoinedTruth;
)";
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, joined);
  control::FitOptions o;
  o.params = {"d"};
  o.rtol = 1e-9;
  control::FitResult r =
      control::fitParameters(model, {{measure(truth, {"F", "x1"}, 1, 3.0, 0.1, 4, 0.0), {}}}, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_NEAR(r.value(0), 4.0, 1e-5);
}

// der(y) = -p y^2, y(0) = 1: y = 1/(1 + p t) decays for p = 1; at the starting value p = -1
// the solution 1/(1 - t) blows up at t = 1, inside the data's span.
const char* kBlowUp = R"(
model BlowUp
  parameter Real p = -1;
  Real y(start = 1, fixed = true);
equation
  der(y) = -p*y^2;
end BlowUp;
)";
const char* kBlowUpTruth = R"(
model BlowUpTruth
  parameter Real p = 1;
  Real y(start = 1, fixed = true);
equation
  der(y) = -p*y^2;
end BlowUpTruth;
)";

TEST(FitCollocation, ConvergesWhereShootingCannotStart) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kBlowUp);
  const control::Measurement data = measure(kBlowUpTruth, {"y"}, 0, 3.0, 0.1, 5, 0.01);
  control::FitOptions o;
  o.params = {"p"};
  o.method = "shooting";
  // The simulation at the starting value fails (IDA cannot pass t = 1).
  EXPECT_THROW(control::fitParameters(model, {{data, {}}}, o), std::exception);
  o.method = "collocation";
  control::FitResult r = control::fitParameters(model, {{data, {}}}, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LT(std::abs(r.value(0) - 1.0), 2 * r.stderrs(0)) << r.value(0) << " +- " << r.stderrs(0);
  EXPECT_DOUBLE_EQ(r.initial(0), -1.0);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("from the data"), std::string::npos) << r.notes[0];
}

TEST(FitCollocation, HessianOptionsReachTheSameMinimum) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, kLag);
  const control::Measurement data = lagData(9, 0.02);
  control::FitResult gn = control::fitParameters(model, {{data, {}}}, lagOptions());
  for (const char* hessian : {"exact", "gauss-newton-only"}) {
    control::FitOptions o = lagOptions();
    o.hessian = hessian;
    o.maxIterations = 500;
    control::FitResult r = control::fitParameters(model, {{data, {}}}, o);
    ASSERT_TRUE(r.converged) << hessian;
    EXPECT_NEAR(r.value(0), gn.value(0), 1e-6) << hessian;
    EXPECT_NEAR(r.value(1), gn.value(1), 1e-6) << hessian;
  }
}

std::string fitError(const char* modelText, const control::Measurement& data,
                     const control::FitOptions& options) {
  lang::SourceManager sources;
  flat::Model model = modelOf(sources, modelText);
  try {
    control::fitParameters(model, {{data, {}}}, options);
  } catch (const lang::ModelError& e) {
    return (e.loc().valid() ? e.loc().str() + ": " : std::string()) + e.message();
  }
  return "no error";
}

TEST(FitCollocation, Errors) {
  const char* product = R"(
model Product
  parameter Real a = 1;
  parameter Real b = 1;
  input Real u(start = 0);
  Real y(start = 0, fixed = true);
equation
  0.5*der(y) + y = a*b*u;
end Product;
)";
  control::FitOptions o;
  o.params = {"a", "b"};
  const std::string message = fitError(product, lagData(1, 0.02), o);
  EXPECT_NE(message.find("m.mo:3:18: the data cannot determine the parameters (a singular fit): "
                         "changing them along "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find(" a/"), std::string::npos) << message;
  EXPECT_NE(message.find(" b/"), std::string::npos) << message;
  // A column naming no variable, as shooting reports it.
  control::Measurement bad = lagData(1, 0.0);
  bad.columns[1] = "yy";
  o.params = {"k"};
  EXPECT_NE(fitError(kLag, bad, o).find("the column 'yy' names no variable"), std::string::npos)
      << fitError(kLag, bad, o);
  // What the collocation cannot take: a when-clause.
  const char* events = R"(
model Events
  parameter Real k = 1;
  input Real u(start = 0);
  Real y(start = 0, fixed = true);
  discrete Real n(start = 0, fixed = true);
equation
  der(y) = k*u - y;
  when y > 0.5 then
    n = pre(n) + 1;
  end when;
end Events;
)";
  EXPECT_NE(fitError(events, lagData(1, 0.0), o).find("when-equations are not supported"),
            std::string::npos)
      << fitError(events, lagData(1, 0.0), o);
  o.method = "newton";
  EXPECT_NE(fitError(kLag, lagData(1, 0.0), o).find("--method takes collocation or shooting"),
            std::string::npos);
}

TEST(FitCollocation, CommandWritesTheMethodAndTheSolve) {
  const std::string dir = testing::scratchDir();
  {
    std::ofstream model(dir + "/Lag.mo");
    model << kLag;
    control::Measurement m = lagData(3, 0.02);
    std::ofstream csv(dir + "/lag.csv");
    csv << "time,u,y\n";
    char line[128];
    for (std::size_t i = 0; i < m.time.size(); ++i) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g\n", m.time[i], m.values[0][i],
                    m.values[1][i]);
      csv << line;
    }
  }
  testing::CommandResult r =
      testing::runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                         "/lag.csv' --params k,T --no-plot -o '" + dir + "/fit.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("fit (collocation): Lag"), std::string::npos) << r.output;
  std::ifstream json(dir + "/fit.json");
  std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"method\": \"collocation\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"ipopt_status\": \"optimal solution found\""), std::string::npos) << text;
  r = testing::runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                         "/lag.csv' --params k,T --method shooting --no-plot -o '" + dir +
                         "/shoot.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("fit (shooting): Lag"), std::string::npos) << r.output;
  r = testing::runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                         "/lag.csv' --params k,T --method newton -o '" + dir + "/x.json'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--method takes collocation or shooting"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace pneumo
