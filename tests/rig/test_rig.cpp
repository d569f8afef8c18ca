// The knee rig's mechanics against a hand-solved balance: with both muscles held at given
// pressures, the shank settles where the muscle torques balance gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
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

// The rig's muscles, cables and shank (as in models/KneeRig/KneeRig.mo), each muscle fed
// through a wide orifice from a fixed pressure, with extra joint damping to settle fast.
std::string balanceModel(double pF, double pE) {
  return "model Balance\n"
         "  parameter Real r = 0.03;\n"
         "  parameter Real epsF0 = -0.03;\n"
         "  parameter Real epsE0 = 0.15;\n"
         "  parameter Real theta0 = 0.5;\n"
         "  Pneumo.Sources.FixedPressure supF(p = " + std::to_string(pF) + ");\n"
         "  Pneumo.Sources.FixedPressure supE(p = " + std::to_string(pE) + ");\n"
         "  Pneumo.Restrictions.OrificeISO6358 oF(C = 1e-7), oE(C = 1e-7);\n"
         "  Pneumo.Actuators.Muscle flexor(p_start = " + std::to_string(pF) + ");\n"
         "  Pneumo.Actuators.Muscle extensor(p_start = " + std::to_string(pE) + ");\n"
         "  Pneumo.Mechanics.Translational.Fixed thighF, thighE;\n"
         "  Pneumo.Mechanics.Translational.Mass endF(m = 0.05, s_start = -epsF0*flexor.L0 - r*theta0);\n"
         "  Pneumo.Mechanics.Translational.Mass endE(m = 0.05, s_start = -epsE0*extensor.L0 + r*theta0);\n"
         "  Pneumo.Mechanics.CablePulley cableF(r = r, sense = 1, s_taut = -epsF0*flexor.L0);\n"
         "  Pneumo.Mechanics.CablePulley cableE(r = r, sense = -1, s_taut = -epsE0*extensor.L0);\n"
         "  Pneumo.Mechanics.Shank shank(phi_start = theta0, d = 5);\n"
         "equation\n"
         "  connect(supF.port, oF.port_a);\n  connect(oF.port_b, flexor.port);\n"
         "  connect(supE.port, oE.port_a);\n  connect(oE.port_b, extensor.port);\n"
         "  connect(thighF.flange, flexor.flange_a);\n  connect(flexor.flange_b, endF.flange_a);\n"
         "  connect(endF.flange_b, cableF.flange_a);\n  connect(cableF.flange_b, shank.flange);\n"
         "  connect(thighE.flange, extensor.flange_a);\n  connect(extensor.flange_b, endE.flange_a);\n"
         "  connect(endE.flange_b, cableE.flange_a);\n  connect(cableE.flange_b, shank.flange);\n"
         "end Balance;\n";
}

// Tondu-Lopez force of the DMSP-20 fit at gauge pressure P and contraction eps.
double tonduLopez(double P, double eps) {
  const double alpha0 = 25.3 * std::numbers::pi / 180, r0 = 0.010, k = 1.446;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  return std::max(0.0, std::numbers::pi * r0 * r0 * P * (a * std::pow(1 - k * eps, 2) - b));
}

// The balance r T_F - r T_E = m g l sin(theta), with each tension consistent with its
// muscle's contraction (geometry plus the elastic cable's stretch T/k), by bisection.
double handSolvedAngle(double pF, double pE) {
  const double r = 0.03, L0 = 0.2, kc = 2e6, epsF0 = -0.03, epsE0 = 0.15, pAmb = 101325;
  const double m = 0.061 * 75, L = 0.246 * 1.8, mgl = m * 0.606 * L * 9.80665;
  auto tension = [&](double P, double eps0, double sense, double theta) {
    double T = 0;
    for (int i = 0; i < 50; ++i) T = tonduLopez(P - pAmb, eps0 + (sense * r * theta + T / kc) / L0);
    return T;
  };
  auto net = [&](double theta) {
    return r * tension(pF, epsF0, 1, theta) - r * tension(pE, epsE0, -1, theta) - mgl * std::sin(theta);
  };
  double lo = 0.0, hi = 1.5;
  for (int i = 0; i < 200; ++i) {
    double mid = (lo + hi) / 2;
    (net(mid) > 0 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

double simulatedAngle(double pF, double pE) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenText(sources, "balance.mo", balanceModel(pF, pE), {}));
  LastRow sink;
  sim::SimulationOptions o;
  o.stop = 20;
  o.interval = 0.5;
  o.rtol = 1e-8;
  o.vars = {"shank.phi", "shank.w", "flexor.eps", "extensor.eps"};
  sim::simulate(model, o, sink);
  EXPECT_LT(std::abs(sink.last.at("shank.w")), 1e-7) << "not at rest";
  EXPECT_LT(sink.last.at("flexor.eps"), 0.25);
  EXPECT_LT(sink.last.at("extensor.eps"), 0.25);
  return sink.last.at("shank.phi");
}

TEST(KneeRig, StaticEquilibriumForTwoGivenPressuresMatchesTheHandSolvedBalance) {
  for (auto [pF, pE] : std::vector<std::pair<double, double>>{{5e5, 3e5}, {6e5, 2e5}, {4e5, 4e5}}) {
    double expected = handSolvedAngle(pF, pE);
    ASSERT_GT(expected, 0.01);
    ASSERT_LT(expected, 1.49);
    EXPECT_NEAR(simulatedAngle(pF, pE), expected, 1e-6) << "pF = " << pF << ", pE = " << pE;
  }
}

}  // namespace
}  // namespace pneumo
