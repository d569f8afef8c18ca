// pneumo bode: a first-order lag at its corner frequency, the phase unwrapped through -180
// degrees, and the command's CSV, plot and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "engine/control/frequency_response.h"
#include "tests/control_design/test_support.h"

namespace pneumo {
namespace {

using testing::compileText;
using testing::linearizeModel;
using testing::runPneumo;

const char* kLag = R"(
model Lag
  parameter Real T = 0.25;
  parameter Real k = 3;
  input Real u(start = 0);
  output Real y(start = 0, fixed = true);
equation
  T*der(y) + y = k*u;
end Lag;
)";

TEST(Bode, FirstOrderLagIsThreeDecibelsDownAndFortyFiveDegreesBehindAtItsCorner) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, kLag);
  control::LinearModel lin = linearizeModel(model, {}, {"u"}, {"y"});
  const double corner = 1 / (2 * std::numbers::pi * 0.25);
  std::vector<control::BodePoint> p =
      control::frequencyResponse(lin, 0, 0, corner, 100 * corner, 3);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p[0].hz, corner);
  // |k / (1 + j)| = k / sqrt(2): 20 log10(3) - 3.0103 dB.
  EXPECT_NEAR(p[0].magnitudeDb, 20 * std::log10(3.0) - 10 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(p[0].phaseDeg, -45.0, 1e-12);
  // Ten times the corner: k / sqrt(101), -atan(10).
  EXPECT_NEAR(p[1].magnitudeDb, 20 * std::log10(3 / std::sqrt(101.0)), 1e-12);
  EXPECT_NEAR(p[1].phaseDeg, -std::atan(10.0) * 180 / std::numbers::pi, 1e-12);
}

TEST(Bode, PhaseOfThreeLagsInSeriesIsUnwrappedTowardsMinus270) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, R"(
model ThreeLags
  input Real u(start = 0);
  Real a(start = 0, fixed = true);
  Real b(start = 0, fixed = true);
  output Real c(start = 0, fixed = true);
equation
  der(a) = u - a;
  der(b) = a - b;
  der(c) = b - c;
end ThreeLags;
)");
  control::LinearModel lin = testing::linearizeDefaults(model, {});
  std::vector<control::BodePoint> p = control::frequencyResponse(lin, 0, 0, 1e-3, 1e3, 200);
  for (std::size_t k = 1; k < p.size(); ++k) EXPECT_LT(p[k].phaseDeg, p[k - 1].phaseDeg);
  // -3 atan(w): at w = 1 (1/(2 pi) Hz) -135 degrees, at 1 kHz nearly -270.
  EXPECT_NEAR(p.back().phaseDeg,
              -3 * std::atan(2 * std::numbers::pi * 1e3) * 180 / std::numbers::pi, 1e-9);
  EXPECT_LT(p.back().phaseDeg, -269.9);
  std::vector<control::BodePoint> w1 =
      control::frequencyResponse(lin, 0, 0, 1 / (2 * std::numbers::pi), 1, 2);
  EXPECT_NEAR(w1[0].phaseDeg, -135.0, 1e-12);
  EXPECT_NEAR(w1[0].magnitudeDb, -3 * 10 * std::log10(2.0), 1e-12);
}

TEST(BodeCommand, WritesTheCsvAndThePlot) {
  const std::string dir = testing::scratchDir();
  testing::CommandResult r =
      runPneumo("linearize examples/control/FirstOrderLag.mo --inputs lag.u --outputs lag.y -o '" +
                dir + "/lag.json'");
  // lag.u is connected to the step, so it is not an input: the command says so.
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("'lag.u' is a variable the model computes"), std::string::npos)
      << r.output;
  {
    std::ofstream model(dir + "/Lag.mo");
    model << kLag;
  }
  r = runPneumo("linearize '" + dir + "/Lag.mo' -o '" + dir + "/lag.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  r = runPneumo("bode '" + dir + "/lag.json' --from 0.01 --to 100 --points 41 -o '" + dir +
                "/lag_bode.csv'");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(dir + "/lag_bode.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frequency_Hz,magnitude_dB,phase_deg");
  int rows = 0;
  double hz = 0, db = 0, deg = 0;
  while (std::getline(csv, line)) {
    ++rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &hz, &db, &deg), 3) << line;
  }
  EXPECT_EQ(rows, 41);
  EXPECT_NEAR(hz, 100.0, 1e-9);
  const double w = 2 * std::numbers::pi * 100 * 0.25;
  EXPECT_NEAR(db, 20 * std::log10(3 / std::sqrt(1 + w * w)), 1e-8);
  EXPECT_NEAR(deg, -std::atan(w) * 180 / std::numbers::pi, 1e-8);
  if (std::system("command -v gnuplot > /dev/null") == 0) {
    std::ifstream png(dir + "/lag_bode.png", std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << r.output;
  }
  // Names that the linear model does not have.
  r = runPneumo("bode '" + dir + "/lag.json' --input w -o '" + dir + "/x.csv'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no input 'w' (its inputs: u)"), std::string::npos) << r.output;
  r = runPneumo("bode '" + dir + "/missing.json' -o '" + dir + "/x.csv'");
  EXPECT_EQ(r.status, 1) << r.output;
  std::ifstream absent(dir + "/x.csv");
  EXPECT_FALSE(absent.good());
}

TEST(BodeCommand, NoPathBetweenInputAndOutputIsAnError) {
  // The knee rig's centred valves are inside their overlap: no command reaches the angle.
  const std::string dir = testing::scratchDir();
  testing::CommandResult r =
      runPneumo("linearize models/KneeRig/KneeRigAt40.mo -o '" + dir + "/knee40.json'");
  ASSERT_EQ(r.status, 0) << r.output;
  r = runPneumo("bode '" + dir + "/knee40.json' --input u_flexor --output theta -o '" + dir +
                "/knee_bode.csv'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("the response from u_flexor to theta is zero at every frequency"),
            std::string::npos)
      << r.output;
  std::ifstream absent(dir + "/knee_bode.csv");
  EXPECT_FALSE(absent.good());
}

}  // namespace
}  // namespace pneumo
