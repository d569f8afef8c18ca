// pneumo fit on samples at uneven times (a rig log's jitter and dropped samples): a
// first-order lag's k and T recovered from its closed-form response at jittered times, the
// fitted trajectory equal to the closed form at exactly those times, equally spaced data
// giving the rows of a uniform output grid (the earlier path) to rounding, and the residual
// Jacobian against central differences at uneven times.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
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
using testing::Rows;

// The lag's response to u = min(t, 1) from y(0) = 0, in closed form.
double lagResponse(double k, double T, double t) {
  if (t <= 1) return k * (t - T + T * std::exp(-t / T));
  const double y1 = k * (1 - T + T * std::exp(-1 / T));
  return k + (y1 - k) * std::exp(-(t - 1) / T);
}

// Samples near i h (h = 0.1 s, 0 <= i <= 40) with uniform jitter of +-0.4 h, about one in six
// dropped; t = 0, 1 (the input's corner, so that the replayed input is exact) and 4 are kept
// as they are. y is the closed form for k = 2, T = 0.5 plus noise of deviation sigma.
control::Measurement jitteredLag(unsigned seed, double sigma) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> jitter(-0.04, 0.04), drop(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma);
  control::Measurement m;
  m.path = "jittered" + std::to_string(seed) + ".csv";
  m.columns = {"u", "y"};
  m.values.assign(2, {});
  for (int i = 0; i <= 40; ++i) {
    const bool kept = i == 0 || i == 10 || i == 40;
    const double t = kept ? 0.1 * i : 0.1 * i + jitter(random);
    if (!kept && drop(random) < 1.0 / 6) continue;
    m.time.push_back(t);
    m.values[0].push_back(std::min(t, 1.0));
    m.values[1].push_back(lagResponse(2.0, 0.5, t) + noise(random));
  }
  return m;
}

control::FitOptions lagOptions() {
  control::FitOptions o;
  o.params = {"k", "T"};
  o.rtol = 1e-9;
  o.method = "shooting";
  return o;
}

TEST(FitUneven, SamplesAreAtJitteredTimesWithSomeDropped) {
  const control::Measurement m = jitteredLag(11, 0.0);
  EXPECT_LT(m.time.size(), 39u);
  EXPECT_GT(m.time.size(), 25u);
  double smallest = 1, largest = 0;
  for (std::size_t i = 1; i < m.time.size(); ++i) {
    smallest = std::min(smallest, m.time[i] - m.time[i - 1]);
    largest = std::max(largest, m.time[i] - m.time[i - 1]);
  }
  EXPECT_LT(smallest, 0.06);
  EXPECT_GT(largest, 0.16);
}

TEST(FitUneven, FittedTrajectoryIsTheClosedFormAtTheMeasuredTimes) {
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "lag.mo", kLag, LoadOptions{});
  const control::Measurement m = jitteredLag(11, 0.0);
  control::FitOptions o = lagOptions();
  o.overrides = {{"k", 1.7}, {"T", 0.6}};
  o.maxIterations = 0;
  o.rtol = 1e-11;
  const control::FitResult r = control::fitParameters(model, {{m, {}}}, o);
  ASSERT_EQ(r.series.size(), 1u);
  ASSERT_EQ(r.series[0].time, m.time);
  for (std::size_t i = 0; i < m.time.size(); ++i) {
    EXPECT_NEAR(r.series[0].fitted[i], lagResponse(1.7, 0.6, m.time[i]), 1e-8)
        << "t = " << m.time[i];
  }
}

TEST(FitUneven, RecoversTheLagFromJitteredSamplesWithinTwoStandardErrors) {
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "lag.mo", kLag, LoadOptions{});
  for (unsigned seed : {1u, 2u, 3u}) {
    const control::Measurement m = jitteredLag(seed, 0.02);
    const control::FitResult r = control::fitParameters(model, {{m, {}}}, lagOptions());
    ASSERT_TRUE(r.converged) << seed;
    EXPECT_EQ(r.points, static_cast<int>(m.time.size()));
    EXPECT_LT(std::abs(r.value(0) - 2.0), 2 * r.stderrs(0))
        << seed << ": " << r.value(0) << " +- " << r.stderrs(0);
    EXPECT_LT(std::abs(r.value(1) - 0.5), 2 * r.stderrs(1))
        << seed << ": " << r.value(1) << " +- " << r.stderrs(1);
    EXPECT_GT(r.stderrs(0), 0.0);
  }
  // Without noise the fit is exact: the simulation writes its rows at the measured times.
  const control::FitResult exact =
      control::fitParameters(model, {{jitteredLag(1, 0.0), {}}}, lagOptions());
  EXPECT_NEAR(exact.value(0), 2.0, 1e-6);
  EXPECT_NEAR(exact.value(1), 0.5, 1e-6);
}

TEST(FitUneven, TwoExperimentsEachWithItsOwnTimes) {
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "lag.mo", kLag, LoadOptions{});
  control::Measurement a = jitteredLag(4, 0.0), b = jitteredLag(5, 0.0);
  b.path = "other.csv";
  ASSERT_NE(a.time, b.time);
  const control::FitResult r = control::fitParameters(model, {{a, {}}, {b, {}}}, lagOptions());
  EXPECT_EQ(r.points, static_cast<int>(a.time.size() + b.time.size()));
  EXPECT_NEAR(r.value(0), 2.0, 1e-6);
  EXPECT_NEAR(r.value(1), 0.5, 1e-6);
  ASSERT_EQ(r.series.size(), 2u);
  EXPECT_EQ(r.series[0].time, a.time);
  EXPECT_EQ(r.series[1].time, b.time);
}

TEST(FitUneven, EquallySpacedSamplesGiveTheRowsOfAUniformGrid) {
  // Before samples could be uneven, the fit simulated on the grid of interval spacing /
  // substeps; equally spaced data must give that run's rows (to rounding).
  const char* internalInput = R"(
model LagRamp
  parameter Real k = 1;
  parameter Real T = 1;
  Real y(start = 0, fixed = true);
equation
  T*der(y) + y = k*noEvent(min(time, 1));
end LagRamp;
)";
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "ramp.mo", internalInput, LoadOptions{});
  control::Measurement m;
  m.path = "even.csv";
  m.columns = {"y"};
  m.values.assign(1, {});
  for (int i = 0; i <= 40; ++i) {
    m.time.push_back(0.1 * i);
    m.values[0].push_back(lagResponse(2.0, 0.5, 0.1 * i));
  }
  control::FitOptions o = lagOptions();
  o.overrides = {{"k", 1.7}, {"T", 0.6}};
  o.maxIterations = 0;
  const control::FitResult r = control::fitParameters(model, {{m, {}}}, o);
  structure::CompiledModel compiled = testing::compileText(sources, internalInput, "ramp2.mo");
  sim::SimulationOptions s;
  s.start = 0;
  s.stop = 4;
  s.interval = 0.1 / o.substeps;
  s.rtol = o.rtol;
  s.overrides = o.overrides;
  s.vars = {"y"};
  Rows rows;
  sim::simulate(compiled, s, rows);
  ASSERT_EQ(rows.time.size(), 161u);
  for (std::size_t i = 0; i < m.time.size(); ++i) {
    EXPECT_NEAR(r.series[0].fitted[i], rows.values[4 * i][0], 1e-12) << "t = " << m.time[i];
  }
}

TEST(FitUneven, SensitivitiesAtUnevenTimesAgreeWithCentralDifferences) {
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
  const control::Measurement data = jitteredLag(21, 0.02);
  auto at = [&](double k, double t) {
    control::FitOptions o = lagOptions();
    o.overrides = {{"k", k}, {"T", t}};
    o.maxIterations = 0;
    o.substeps = 16;
    o.rtol = 1e-11;
    return control::fitParameters(model, {{data, {}}}, o);
  };
  const control::FitResult base = at(1.7, 0.6);
  ASSERT_EQ(base.jacobian.rows(), static_cast<Eigen::Index>(data.time.size()));
  const double h = 1e-4;
  const Eigen::VectorXd dk = (at(1.7 + h, 0.6).residual - at(1.7 - h, 0.6).residual) / (2 * h);
  const Eigen::VectorXd dt = (at(1.7, 0.6 + h).residual - at(1.7, 0.6 - h).residual) / (2 * h);
  EXPECT_LT((base.jacobian.col(0) - dk).cwiseAbs().maxCoeff(), 2e-4 * dk.cwiseAbs().maxCoeff());
  EXPECT_LT((base.jacobian.col(1) - dt).cwiseAbs().maxCoeff(), 2e-4 * dt.cwiseAbs().maxCoeff());
  EXPECT_NEAR(base.jacobian(0, 0), 0.1, 1e-6) << "y(0) = 0.1 k";
}

TEST(FitUneven, TimesNotIncreasingAreAnErrorAtTheirRow) {
  lang::SourceManager sources;
  flat::Model model = flattenText(sources, "lag.mo", kLag, LoadOptions{});
  const lang::SourceFile* file = sources.add("made.csv", "time,u,y\n");
  control::Measurement m = jitteredLag(11, 0.0);
  for (std::size_t i = 0; i < m.time.size(); ++i)
    m.rowLoc.push_back({file, 2 + static_cast<std::uint32_t>(i), 1});
  m.time[5] = m.time[4];
  std::string message;
  try {
    control::fitParameters(model, {{m, {}}}, lagOptions());
  } catch (const lang::ModelError& e) {
    message = e.loc().str() + ": " + e.message();
  }
  EXPECT_NE(message.find("made.csv:7:1: time is not increasing"), std::string::npos) << message;
}

TEST(FitUneven, CommandFitsAJitteredLog) {
  const std::string dir = ::testing::TempDir() + "/fit_uneven_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  {
    std::ofstream model(dir + "/Lag.mo");
    model << kLag;
    const control::Measurement m = jitteredLag(6, 0.02);
    std::ofstream csv(dir + "/log.csv");
    csv << "time,u,y\n";
    char line[128];
    for (std::size_t i = 0; i < m.time.size(); ++i) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g\n", m.time[i], m.values[0][i],
                    m.values[1][i]);
      csv << line;
    }
    std::ofstream repeated(dir + "/repeated.csv");
    repeated << "time,u,y\n0,0,0\n0.13,0.13,0.03\n0.21,0.21,0.07\n0.21,0.21,0.07\n";
  }
  testing::CommandResult r =
      testing::runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                         "/log.csv' --params k,T --no-plot -o '" + dir + "/fit.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream json(dir + "/fit.json");
  std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\"value\": ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NEAR(std::strtod(text.c_str() + at + 9, nullptr), 2.0, 0.05) << text;
  r = testing::runPneumo("fit '" + dir + "/Lag.mo' --data '" + dir +
                         "/repeated.csv' --params k,T --no-plot -o '" + dir + "/fit2.json'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("repeated.csv:5:1: error: time is not increasing: 0.21 after 0.21"),
            std::string::npos)
      << r.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pneumo
