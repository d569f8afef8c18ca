// Rig variants written as a user writes them (redeclared muscle data sets, a two-joint leg), each
// against an independent reference: the FESTO datasheet's largest force, the closed-form rest
// angles of a double pendulum under given torques, and the hand-solved balance of the hip and
// knee rig with every muscle at the supply pressure.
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

const std::string kRigDir = std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig";

std::map<std::string, double> runText(const std::string& text, double stop,
                                      const std::vector<std::string>& vars, double rtol = 1e-8) {
  lang::SourceManager sources;
  LoadOptions load;
  load.libraryPaths = {kRigDir};
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "variant.mo", text, load));
  LastRow sink;
  sim::SimulationOptions o;
  o.stop = stop;
  o.interval = stop / 10;
  o.rtol = rtol;
  o.vars = vars;
  sim::simulate(model, o, sink);
  return sink.last;
}

// A muscle of the given data set held at zero contraction and its largest gauge pressure.
std::string heldMuscle(const std::string& data, double pGauge, double eps) {
  return "model Held\n"
         "  Pneumo.Sources.FixedPressure supply(p = " +
         std::to_string(101325 + pGauge) +
         ");\n"
         "  Pneumo.Restrictions.OrificeISO6358 line(C = 1e-7);\n"
         "  Pneumo.Actuators.Muscle muscle(data = Pneumo.Actuators.Data." +
         data + "(), p_start = " + std::to_string(101325 + pGauge) +
         ");\n"
         "  Pneumo.Mechanics.Translational.Fixed a(s0 = 0), b(s0 = " +
         std::to_string(-eps * 0.2) +
         ");\n"
         "equation\n"
         "  connect(supply.port, line.port_a);\n  connect(line.port_b, muscle.port);\n"
         "  connect(a.flange, muscle.flange_a);\n  connect(muscle.flange_b, b.flange);\n"
         "end Held;\n";
}

// FESTO's theoretical maximum force (zero contraction, largest pressure) and the end of the
// stroke (25 %), where the Tondu-Lopez fit puts the force's zero, for each data set.
TEST(RigVariants, MuscleDataSetsGiveTheDatasheetForces) {
  struct Sheet {
    const char* data;
    double pGaugeMax, fMax, r0;
  };
  for (const Sheet& s :
       {Sheet{"DMSP10_200N", 8e5, 630, 0.005}, Sheet{"DMSP20_200N", 6e5, 1500, 0.010},
        Sheet{"DMSP40_200N", 6e5, 6000, 0.020}}) {
    auto full = runText(heldMuscle(s.data, s.pGaugeMax, 0), 0.1, {"muscle.f", "muscle.data.r0"});
    EXPECT_DOUBLE_EQ(full.at("muscle.data.r0"), s.r0) << s.data << ": the data set was not applied";
    EXPECT_NEAR(full.at("muscle.f"), s.fMax, 0.01 * s.fMax) << s.data;
    auto end = runText(heldMuscle(s.data, s.pGaugeMax, 0.25), 0.1, {"muscle.f"});
    EXPECT_NEAR(end.at("muscle.f"), 0, 0.002 * s.fMax) << s.data;
  }
}

// The bundled muscle variants use their data set in both muscles.
TEST(RigVariants, MuscleVariantsRedeclareBothMuscles) {
  for (auto [model, r0] : std::vector<std::pair<std::string, double>>{{"KneeRigDMSP10", 0.005},
                                                                      {"KneeRigDMSP40", 0.020}}) {
    auto last = runText("model V = " + model + ";\n", 0.05,
                        {"rig.flexor.data.r0", "rig.extensor.data.r0", "rig.flexor.V0"}, 1e-6);
    EXPECT_DOUBLE_EQ(last.at("rig.flexor.data.r0"), r0) << model;
    EXPECT_DOUBLE_EQ(last.at("rig.extensor.data.r0"), r0) << model;
    EXPECT_NEAR(last.at("rig.flexor.V0"), std::numbers::pi * r0 * r0 * 0.2, 1e-12) << model;
  }
}

// Winter's segment data as Pneumo.Mechanics.Leg computes them, for a 1.8 m, 75 kg wearer.
struct Segments {
  double m1 = 0.100 * 75, L1 = 0.245 * 1.8, l1c = 0.433 * L1;
  double m2 = 0.061 * 75, L2 = 0.246 * 1.8, l2c = 0.606 * L2;
  double g = 9.80665;
  double hipLoad() const { return (m1 * l1c + m2 * L1) * g; }
  double kneeLoad() const { return m2 * l2c * g; }
};

// At rest under constant torques: (m1 l1c + m2 L1) g sin(th1) = tau_h + tau_k and
// m2 l2c g sin(th1 - th2) = -tau_k, solved in closed form.
TEST(RigVariants, LegUnderConstantTorquesRestsAtTheClosedFormAngles) {
  const Segments s;
  for (auto [tauHip, tauKnee] : std::vector<std::pair<double, double>>{{10, 3}, {20, -2}, {5, 6}}) {
    std::string text =
        "model L\n"
        "  Pneumo.Mechanics.Leg leg(d_hip = 5, d_knee = 2, hip_start = 0.3, knee_start = 0.5);\n"
        "  Pneumo.Mechanics.Rotational.Torque th, tk;\n"
        "equation\n"
        "  th.tau = " +
        std::to_string(tauHip) + ";\n  tk.tau = " + std::to_string(tauKnee) +
        ";\n"
        "  connect(th.flange, leg.hip);\n  connect(tk.flange, leg.knee);\n"
        "end L;\n";
    auto last = runText(text, 30, {"leg.theta_hip", "leg.theta_knee", "leg.w_hip"});
    double th1 = std::asin((tauHip + tauKnee) / s.hipLoad());
    double th2 = th1 + std::asin(tauKnee / s.kneeLoad());
    EXPECT_NEAR(last.at("leg.theta_hip"), th1, 1e-7) << tauHip << ", " << tauKnee;
    EXPECT_NEAR(last.at("leg.theta_knee"), th2, 1e-7) << tauHip << ", " << tauKnee;
  }
}

// Without friction or torques the double pendulum keeps its energy.
TEST(RigVariants, FrictionlessLegConservesEnergy) {
  const Segments s;
  const double J1 = s.m1 * std::pow(0.540 * s.L1, 2), J2 = s.m2 * std::pow(0.735 * s.L2, 2);
  std::string text =
      "model L\n"
      "  Pneumo.Mechanics.Leg leg(d_hip = 0, d_knee = 0, hip_start = 1.0, knee_start = 0.5);\n"
      "  Pneumo.Mechanics.Rotational.Torque th, tk;\n"
      "equation\n  th.tau = 0;\n  tk.tau = 0;\n"
      "  connect(th.flange, leg.hip);\n  connect(tk.flange, leg.knee);\n"
      "end L;\n";
  auto energy = [&](double a1, double a2, double w1, double w2) {
    double kinetic = 0.5 * (J1 + s.m2 * s.L1 * s.L1) * w1 * w1 +
                     s.m2 * s.L1 * s.l2c * std::cos(a1 - a2) * w1 * w2 + 0.5 * J2 * w2 * w2;
    double potential = -s.hipLoad() * std::cos(a1) - s.kneeLoad() * std::cos(a2);
    return kinetic + potential;
  };
  auto last = runText(text, 3, {"leg.a_thigh", "leg.a_shank", "leg.w_hip", "leg.w_shank"}, 1e-10);
  double e0 = energy(1.0, 0.5, 0, 0);
  double e1 = energy(last.at("leg.a_thigh"), last.at("leg.a_shank"), last.at("leg.w_hip"),
                     last.at("leg.w_shank"));
  EXPECT_GT(std::abs(last.at("leg.w_hip")), 0.1) << "the leg should still swing";
  EXPECT_NEAR(e1, e0, 1e-5 * std::abs(e0));
}

// Tondu-Lopez tension of the DMSP-20 fit at gauge pressure P, with the contraction made
// consistent with the elastic cable's stretch T/k beyond the geometric contraction epsGeo.
double cableTension(double P, double epsGeo) {
  const double alpha0 = 25.3 * std::numbers::pi / 180, r0 = 0.010, k = 1.446, L0 = 0.2, kc = 2e6;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  double T = 0;
  for (int i = 0; i < 60; ++i) {
    double eps = epsGeo + T / (kc * L0);
    T = std::max(0.0, std::numbers::pi * r0 * r0 * P * (a * std::pow(1 - k * eps, 2) - b));
  }
  return T;
}

// LegRig with every valve open: all four muscles at the supply pressure; its rest angles against
// the two balances of its header, solved here by Newton's method.
TEST(RigVariants, LegRigRestsWhereTheMuscleTorquesBalanceGravity) {
  const Segments s;
  const double r = 0.03, L0 = 0.2, P = 7e5 - 101325;
  auto jointTorque = [&](double theta) {
    return r * (cableTension(P, -0.03 + r * theta / L0) - cableTension(P, 0.15 - r * theta / L0));
  };
  auto residual = [&](double t1, double t2) {
    return std::pair{s.hipLoad() * std::sin(t1) - jointTorque(t1) - jointTorque(t2),
                     s.kneeLoad() * std::sin(t1 - t2) + jointTorque(t2)};
  };
  double t1 = 0.4, t2 = 0.5;
  for (int it = 0; it < 40; ++it) {
    auto [f1, f2] = residual(t1, t2);
    const double h = 1e-7;
    auto [a1, a2] = residual(t1 + h, t2);
    auto [b1, b2] = residual(t1, t2 + h);
    double j11 = (a1 - f1) / h, j21 = (a2 - f2) / h, j12 = (b1 - f1) / h, j22 = (b2 - f2) / h;
    double det = j11 * j22 - j12 * j21;
    t1 -= (j22 * f1 - j12 * f2) / det;
    t2 -= (-j21 * f1 + j11 * f2) / det;
  }
  // The open valves' exhaust paths leak 0.2 % of their conductance: the muscles stay a few
  // tens of Pa below the supply, which moves the rest angles by about 1e-5 rad
  auto last = runText("model V = LegRig;\n", 10,
                      {"leg.theta_hip", "leg.theta_knee", "leg.w_hip", "drives[1].flexor.p"}, 1e-6);
  EXPECT_NEAR(last.at("drives[1].flexor.p"), 7e5, 100);
  EXPECT_LT(std::abs(last.at("leg.w_hip")), 1e-4) << "not at rest";
  EXPECT_NEAR(last.at("leg.theta_hip"), t1, 1e-4);
  EXPECT_NEAR(last.at("leg.theta_knee"), t2, 1e-4);
  EXPECT_GT(t1, 0.2);
  EXPECT_GT(t2, 0.3);
}

// The drive's hoses (useHoses): the flexor valve opened fully at t = 0 reaches the muscle only
// after the pressure wave has run the hose (t_wave = L/c, about 14.6 ms for 5 m at 20 degC),
// while without hoses the muscle fills at once; the hose's bore holds pi d^2/4 L; the rig
// without the option has no hose at all.
TEST(RigVariants, HosesDelayTheValvesPressureAtTheMuscles) {
  auto rigText = [](const std::string& option) {
    return "model V\n  KneeRig rig(" + option +
           ");\nequation\n  rig.u_flexor = 10;\n  rig.u_extensor = 5;\nend V;\n";
  };
  const double L = 5, d = 4e-3, pStart = 2.5e5;
  const double tWave = L / std::sqrt(1.4 * 287.05 * 293.15);
  const std::string hoses = "useHoses = true, L_hose = 5";
  auto early = runText(rigText(hoses), 0.5 * tWave,
                       {"rig.flexor.p", "rig.valveF.port_A.p", "rig.hoseF.t_wave"});
  EXPECT_NEAR(early.at("rig.hoseF.t_wave"), tWave, 1e-3 * tWave);
  EXPECT_NEAR(early.at("rig.flexor.p"), pStart, 1e-3 * pStart) << "the wave is still in the hose";
  EXPECT_GT(early.at("rig.valveF.port_A.p"), pStart + 5e4) << "the valve's end of the hose fills";
  auto late =
      runText(rigText(hoses), 2 * tWave, {"rig.flexor.p", "rig.hoseF.V_seg", "rig.hoseE.N"});
  EXPECT_GT(late.at("rig.flexor.p"), pStart + 1e4) << "the wave has reached the muscle";
  EXPECT_NEAR(late.at("rig.hoseF.V_seg") * late.at("rig.hoseE.N"), std::numbers::pi * d * d / 4 * L,
              1e-12);
  auto direct = runText(rigText("useHoses = false"), 0.5 * tWave, {});
  EXPECT_GT(direct.at("rig.flexor.p"), pStart + 1e4) << "without hoses the muscle fills at once";
  EXPECT_EQ(direct.count("rig.hoseF.V_seg"), 0u);
  EXPECT_EQ(direct.count("rig.hoseE.port_a.p"), 0u);
}

}  // namespace
}  // namespace pneumo
