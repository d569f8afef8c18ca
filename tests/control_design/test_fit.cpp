// pneumo fit: parameters of a first-order lag recovered from data its own model generated
// with seeded noise (within two standard errors; the standard errors against the scatter of
// 50 repeated fits), the sensitivities against central differences, several experiments, and
// the errors (a column naming no variable, time not increasing, a structural parameter, an
// unidentifiable pair).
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

using testing::runPneumo;

// 41 samples over 4 s of u and y, with y's noise of standard deviation sigma from seed.
control::Measurement lagData(unsigned seed, double sigma) {
  lang::SourceManager sources;
  structure::CompiledModel truth = testing::compileText(sources, kLagTruth, "truth.mo");
  sim::SimulationOptions o;
  o.start = 0;
  o.stop = 4;
  o.interval = 0.1;
  o.rtol = 1e-10;
  o.vars = {"u", "y"};
  Rows rows;
  sim::simulate(truth, o, rows);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  control::Measurement m;
  m.path = "lag" + std::to_string(seed) + ".csv";
  m.columns = {"u", "y"};
  m.values.assign(2, {});
  for (std::size_t r = 0; r < rows.time.size(); ++r) {
    m.time.push_back(rows.time[r]);
    m.values[0].push_back(rows.values[r][0]);
    m.values[1].push_back(rows.values[r][1] + noise(random));
  }
  return m;
}

flat::Model lagModel(lang::SourceManager& sources) {
  return flattenText(sources, "lag.mo", kLag, LoadOptions{});
}

control::FitOptions lagOptions() {
  control::FitOptions o;
  o.params = {"k", "T"};
  o.rtol = 1e-9;
  o.method = "shooting";
  return o;
}

TEST(Fit, RecoversTheLagsParametersWithinTwoStandardErrors) {
  lang::SourceManager sources;
  flat::Model model = lagModel(sources);
  control::FitResult r = control::fitParameters(model, {{lagData(1, 0.02), {}}}, lagOptions());
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.points, 41);
  EXPECT_LT(std::abs(r.value(0) - 2.0), 2 * r.stderrs(0)) << r.value(0) << " +- " << r.stderrs(0);
  EXPECT_LT(std::abs(r.value(1) - 0.5), 2 * r.stderrs(1)) << r.value(1) << " +- " << r.stderrs(1);
  // The noise level comes back as the residual RMS (41 values, 2 parameters).
  ASSERT_EQ(r.rms.size(), 1u);
  EXPECT_NEAR(r.rms[0].second, 0.02, 0.006);
  EXPECT_DOUBLE_EQ(r.correlation(0, 0), 1.0);
  EXPECT_NEAR(r.correlation(0, 1), r.correlation(1, 0), 1e-12);
  // Without noise the fit is exact.
  control::FitResult exact = control::fitParameters(model, {{lagData(1, 0.0), {}}}, lagOptions());
  EXPECT_NEAR(exact.value(0), 2.0, 1e-6);
  EXPECT_NEAR(exact.value(1), 0.5, 1e-6);
}

TEST(Fit, StandardErrorsAgreeWithTheScatterOfFiftyFits) {
  lang::SourceManager sources;
  flat::Model model = lagModel(sources);
  const int fits = 50;
  std::vector<double> k, t, seK, seT;
  for (int seed = 100; seed < 100 + fits; ++seed) {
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
  EXPECT_NEAR(deviation(k) / mean(seK), 1.0, 0.3) << deviation(k) << " against " << mean(seK);
  EXPECT_NEAR(deviation(t) / mean(seT), 1.0, 0.3) << deviation(t) << " against " << mean(seT);
  EXPECT_NEAR(mean(k), 2.0, 3 * deviation(k) / std::sqrt(fits));
  EXPECT_NEAR(mean(t), 0.5, 3 * deviation(t) / std::sqrt(fits));
}

TEST(Fit, SensitivitiesAgreeWithCentralDifferencesOfTheResiduals) {
  // Away from the optimum (k = 1.7, T = 0.6), with an initial state that depends on k too.
  const char* lagFromK = R"(
model LagFromK
  parameter Real k(min = 0) = 1;
  parameter Real T(min = 0.01, max = 10) = 1;
  input Real u(start = 0);
  Real y(start = 0.1*k, fixed = true);
equation
  T*der(y) + y = k*u;
end LagFromK;
)";
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "lagk.mo", lagFromK, LoadOptions{});
  const control::Measurement data = lagData(1, 0.02);
  auto at = [&](double k, double t) {
    control::FitOptions o = lagOptions();
    o.overrides = {{"k", k}, {"T", t}};
    o.maxIterations = 0;
    o.substeps = 16;
    o.rtol = 1e-11;
    return control::fitParameters(model, {{data, {}}}, o);
  };
  const control::FitResult base = at(1.7, 0.6);
  ASSERT_EQ(base.jacobian.rows(), 41);
  const double h = 1e-4;
  const Eigen::VectorXd dk = (at(1.7 + h, 0.6).residual - at(1.7 - h, 0.6).residual) / (2 * h);
  const Eigen::VectorXd dt = (at(1.7, 0.6 + h).residual - at(1.7, 0.6 - h).residual) / (2 * h);
  // The trapezoidal rule on the sensitivity equations: second order in the row spacing.
  EXPECT_LT((base.jacobian.col(0) - dk).cwiseAbs().maxCoeff(), 2e-4 * dk.cwiseAbs().maxCoeff());
  EXPECT_LT((base.jacobian.col(1) - dt).cwiseAbs().maxCoeff(), 2e-4 * dt.cwiseAbs().maxCoeff());
  EXPECT_NEAR(base.jacobian(0, 0), 0.1, 1e-6) << "y(0) = 0.1 k";
}

TEST(Fit, TwoExperimentsWithTheirOwnInputs) {
  // The second experiment's input is twice the first's: both fit one k and T.
  lang::SourceManager sources;
  flat::Model model = lagModel(sources);
  control::Measurement a = lagData(7, 0.0), b = lagData(8, 0.0);
  for (std::size_t i = 0; i < b.time.size(); ++i) {
    b.values[0][i] *= 2;
    b.values[1][i] *= 2;
  }
  b.path = "double.csv";
  control::FitResult r = control::fitParameters(model, {{a, {}}, {b, {}}}, lagOptions());
  EXPECT_EQ(r.points, 82);
  EXPECT_NEAR(r.value(0), 2.0, 1e-6);
  EXPECT_NEAR(r.value(1), 0.5, 1e-6);
  ASSERT_EQ(r.series.size(), 2u);
  EXPECT_EQ(r.series[1].experiment, "double.csv");
}

std::string fitError(const char* modelText, const control::Measurement& data,
                     const control::FitOptions& options) {
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "m.mo", modelText, LoadOptions{});
  try {
    control::fitParameters(model, {{data, {}}}, options);
  } catch (const lang::ModelError& e) {
    return (e.loc().valid() ? e.loc().str() + ": " : std::string()) + e.message();
  }
  return "no error";
}

TEST(Fit, UnidentifiableParametersNameTheirCombination) {
  // Only the product a*b enters: a and b cannot be told apart.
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
  o.method = "shooting";
  std::string message = fitError(product, lagData(1, 0.02), o);
  EXPECT_NE(message.find("m.mo:3:18: the data cannot determine the parameters (a singular fit): "
                         "changing them along "),
            std::string::npos)
      << message;
  // a/a0 and b/b0 in opposite directions (either sign of the pair).
  EXPECT_TRUE(message.find("0.707 a/1 - 0.707 b/1 leaves") != std::string::npos ||
              message.find("-0.707 a/1 + 0.707 b/1 leaves") != std::string::npos)
      << message;
}

TEST(Fit, BadColumnsAndParameters) {
  control::Measurement data = lagData(1, 0.0);
  data.columns[1] = "yy";
  EXPECT_NE(
      fitError(kLag, data, lagOptions()).find("the column 'yy' names no variable of model 'Lag'"),
      std::string::npos)
      << fitError(kLag, data, lagOptions());
  const char* structural = R"(
model S
  parameter Boolean fast = true;
  parameter Real k = 1;
  input Real u(start = 0);
  Real y(start = 0, fixed = true);
equation
  if fast then
    0.5*der(y) + y = k*u;
  else
    der(y) + y = k*u;
  end if;
end S;
)";
  control::FitOptions o;
  o.params = {"fast"};
  EXPECT_NE(fitError(structural, lagData(1, 0.0), o)
                .find("m.mo:3:21: --params fast: 'fast' selects equations"),
            std::string::npos)
      << fitError(structural, lagData(1, 0.0), o);
  o.params = {"u"};
  EXPECT_NE(
      fitError(structural, lagData(1, 0.0), o).find("'u' is a top-level input, not a parameter"),
      std::string::npos)
      << fitError(structural, lagData(1, 0.0), o);
  const char* initial = R"(
model I
  parameter Real k = 1;
  parameter Real y0(fixed = false, start = 0.5);
  input Real u(start = 0);
  Real y(start = 0);
initial equation
  y = 0.3;
  y0 = 2*y;
equation
  der(y) = -y + k*u;
end I;
)";
  o.params = {"y0"};
  EXPECT_NE(fitError(initial, lagData(1, 0.0), o)
                .find("m.mo:4:18: --params y0: 'y0' is solved by the initialisation"),
            std::string::npos)
      << fitError(initial, lagData(1, 0.0), o);
  o.params = {"y"};
  EXPECT_NE(fitError(structural, lagData(1, 0.0), o).find("'y' is a variable the model computes"),
            std::string::npos)
      << fitError(structural, lagData(1, 0.0), o);
}

TEST(FitCommand, FitsAFileAndReportsBadData) {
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
    // The same experiment as two files: the input, and the measurement.
    std::ofstream in(dir + "/lag_u.csv"), out(dir + "/lag_y.csv");
    in << "time,u\n";
    out << "time,y\n";
    for (std::size_t i = 0; i < m.time.size(); ++i) {
      std::snprintf(line, sizeof line, "%.17g,%.17g\n", m.time[i], m.values[0][i]);
      in << line;
      std::snprintf(line, sizeof line, "%.17g,%.17g\n", m.time[i], m.values[1][i]);
      out << line;
    }
    std::ofstream column(dir + "/column.csv");
    column << "time,u,yy\n0,0,0\n0.1,0.1,0.05\n0.2,0.2,0.1\n";
    std::ofstream bad(dir + "/bad.csv");
    bad << "time,u,y\n0,0,0\n0.2,0.2,0.1\n0.1,0.1,0.05\n";
  }
  testing::CommandResult r = runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                                       "/lag.csv' --params k,T -o '" + dir + "/fit.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("converged"), std::string::npos) << r.output;
  std::ifstream json(dir + "/fit.json");
  std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"parameters\": {\n    \"k\": {\n      \"value\": "), std::string::npos)
      << text;
  EXPECT_NE(text.find("\"correlation\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"residual_rms\""), std::string::npos) << text;
  if (std::system("command -v gnuplot > /dev/null") == 0) {
    std::ifstream png(dir + "/fit.png", std::ios::binary);
    EXPECT_TRUE(png.good()) << r.output;
  }
  std::string value = text.substr(text.find("\"value\": ") + 9, 12);
  r = runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir + "/lag_y.csv' --inputs-from '" + dir +
                "/lag_u.csv' --params k,T --no-plot -o '" + dir + "/fit_split.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream split(dir + "/fit_split.json");
  std::string splitText((std::istreambuf_iterator<char>(split)), std::istreambuf_iterator<char>());
  EXPECT_EQ(splitText.substr(splitText.find("\"value\": ") + 9, 12), value) << splitText;
  r = runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir + "/bad.csv' --params k,T -o '" + dir +
                "/fit2.json'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("bad.csv:4:1: error: time is not increasing: 0.1 after 0.2"),
            std::string::npos)
      << r.output;
  std::ifstream absent(dir + "/fit2.json");
  EXPECT_FALSE(absent.good());
  r = runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir + "/column.csv' --params k,T -o '" + dir +
                "/fit2.json'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(
      r.output.find("column.csv:1:8: error: the column 'yy' names no variable of model 'Lag'"),
      std::string::npos)
      << r.output;
  r = runPneumo("fit '" + dir + "/Lag.mo' --params k -o '" + dir + "/fit3.json'");
  EXPECT_EQ(r.status, 2) << r.output;
  // Numbers on the command line are finite, as for every other command.
  r = runPneumo("linearize '" + dir + "/Lag.mo' --at inf -o '" + dir + "/lin.json'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--at needs a finite number, got 'inf'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace pneumo
