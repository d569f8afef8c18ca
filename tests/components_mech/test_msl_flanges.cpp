// Pneumo's flanges are the Modelica Standard Library's: examples/mechanics/MuscleOnMSL.mo, a Pneumo
// muscle and cable on MSL masses, inertias and springs, run with the real MSL and checked against
// the closed form of its rest point. The MSL is not part of the project: the test runs when the
// environment variable MSL_DIR names a folder holding it (the folder with Modelica/package.mo),
// and is skipped otherwise. The stored answer of the example (tests/answers) runs it without the
// MSL, against a stand-in.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

class LastRow : public sim::RowSink {
 public:
  void header(const std::vector<std::string>& names) override { names_ = names; }
  void row(double, const std::vector<double>& v) override {
    for (std::size_t i = 0; i < v.size(); ++i) last[names_[i]] = v[i];
  }
  std::map<std::string, double> last;

 private:
  std::vector<std::string> names_;
};

TEST(MslFlanges, MuscleOnMslMassAndInertiaRestsAtTheClosedForm) {
  const char* msl = std::getenv("MSL_DIR");
  if (!msl || !*msl)
    GTEST_SKIP() << "MSL_DIR is not set: set it to the MSL's folder to run this test";
  ASSERT_TRUE(std::filesystem::exists(std::filesystem::path(msl) / "Modelica" / "package.mo"))
      << "MSL_DIR=" << msl << " holds no Modelica/package.mo";
  lang::SourceManager sources;
  LoadOptions load;
  load.libraryPaths = {msl};
  structure::CompiledModel model = structure::compileStructure(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/examples/mechanics/MuscleOnMSL.mo", load));
  LastRow sink;
  sim::SimulationOptions o;
  o.stop = 3;
  o.interval = 0.1;
  o.rtol = 1e-8;
  o.vars = {"muscle.eps", "muscle.tension", "pulley.phi", "pulley.w", "fitting.v"};
  sim::simulate(model, o, sink);
  // Rest point: eps L0 = T (1/k + r^2/c) with the Tondu-Lopez tension T(eps) at 6 bar gauge,
  // a quadratic A a kTL^2 eps^2 - (2 A a kTL + L0/C) eps + A (a - b) = 0
  const double alpha0 = 25.3 * std::numbers::pi / 180, r0 = 0.010, kTL = 1.446, L0 = 0.2;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  const double A = std::numbers::pi * r0 * r0 * 6e5, C = 1 / 2e6 + 0.03 * 0.03 / 30;
  const double qa = A * a * kTL * kTL, qb = -(2 * A * a * kTL + L0 / C), qc = A * (a - b);
  const double eps = (-qb - std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  const double T = eps * L0 / C;
  EXPECT_LT(std::abs(sink.last.at("pulley.w")), 1e-6) << "not at rest";
  EXPECT_NEAR(sink.last.at("muscle.eps"), eps, 1e-7);
  EXPECT_NEAR(sink.last.at("muscle.tension"), T, 1e-4 * T);
  EXPECT_NEAR(sink.last.at("pulley.phi"), 0.03 * T / 30, 1e-6);
}

// Without the MSL on the library path the example stops at its first MSL class and says what
// it needs.
TEST(MslFlanges, MuscleOnMslWithoutTheMslSaysItNeedsIt) {
  lang::SourceManager sources;
  try {
    flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/examples/mechanics/MuscleOnMSL.mo",
                LoadOptions{});
    FAIL() << "MuscleOnMSL flattened without the MSL";
  } catch (const lang::ModelError& e) {
    const std::string what = e.message();
    EXPECT_NE(what.find("unknown class 'Modelica.Mechanics.Translational.Components.Mass'"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("needs the Modelica Standard Library"), std::string::npos) << what;
    EXPECT_NE(what.find("-L DIR"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pneumo
