// The replaceable parts of the Pneumo library. The medium: Pneumo.Media.Nitrogen's constants and
// functions against their published sources, and tanks whose medium is swapped in by
// `redeclare package Medium = ...` against closed forms that depend on R and kappa (isothermal
// and adiabatic charge by a constant mass flow), so that a medium that did not reach the chamber
// or the source would fail. The muscle's force law: a law written by the user and a library law
// fed another data set, redeclared into Actuators.Muscle, against their formulas evaluated here.
//
// Reference numbers are written here: CODATA 2018 molar gas constant 8.314462618 J/(mol K),
// molar mass of N2 0.0280134 kg/mol (IUPAC), cp of N2 1.040 kJ/(kg K) at 300 K (NIST Chemistry
// WebBook), Sutherland constants of N2 1.663e-5 Pa s at 273 K and S = 107 K (White, Viscous Fluid
// Flow, Table 1-2); air R = 287.05 J/(kg K), kappa = 1.4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/components_pneu/loaded_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

constexpr double kRMolar = 8.314462618;
constexpr double kMolarMassN2 = 0.0280134;
constexpr double kRAir = 287.05;
// The library rounds R_molar/M = 296.804 to 296.80 (checked against CODATA/IUPAC below)
constexpr double kRN2 = 296.80;
constexpr double kKappa = 1.4;

using testing::TableSink;

using testing::Loaded;
using testing::loadText;

TableSink run(const Loaded& loaded, double stop, double interval, std::vector<std::string> vars) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = stop;
  options.interval = interval;
  options.rtol = 1e-8;
  options.vars = std::move(vars);
  TableSink sink;
  sim::simulate(loaded.model, options, sink);
  return sink;
}

TEST(PneuMedia, NitrogenConstantsAndFunctionsMatchTheirSources) {
  auto loaded = loadText("N2Probe.mo",
                         "model N2Probe\n"
                         "  package N2 = Pneumo.Media.Nitrogen;\n"
                         "  parameter Real R = N2.R;\n"
                         "  parameter Real cp = N2.cp;\n"
                         "  parameter Real cv = N2.cv;\n"
                         "  parameter Real rho0 = N2.rho0;\n"
                         "  parameter Real h = N2.specificEnthalpy(300);\n"
                         "  parameter Real T = N2.temperature_h(N2.specificEnthalpy(300));\n"
                         "  parameter Real d = N2.density(6e5, 300);\n"
                         "  parameter Real a = N2.speedOfSound(300);\n"
                         "  parameter Real mu = N2.dynamicViscosity(300);\n"
                         "  parameter Real aAir = Pneumo.Media.Air.speedOfSound(300);\n"
                         "  Real x(start = 0, fixed = true);\n"
                         "equation\n"
                         "  der(x) = 0;\n"
                         "end N2Probe;\n");
  const double R = kRMolar / kMolarMassN2;
  EXPECT_NEAR(loaded->parameter("R"), R, 1e-4 * R);
  // NIST: cp = 1.040 kJ/(kg K) at 300 K; kappa = 1.4 gives 1038.8
  EXPECT_NEAR(loaded->parameter("cp"), 1040.0, 2e-3 * 1040.0);
  EXPECT_NEAR(loaded->parameter("cp") - loaded->parameter("cv"), loaded->parameter("R"), 1e-9);
  EXPECT_NEAR(loaded->parameter("rho0"), 1e5 / (R * 293.15), 1e-4);
  EXPECT_NEAR(loaded->parameter("h"), loaded->parameter("cp") * 300, 1e-6);
  EXPECT_NEAR(loaded->parameter("T"), 300, 1e-9);
  EXPECT_NEAR(loaded->parameter("d"), 6e5 / (R * 300), 1e-3);
  EXPECT_NEAR(loaded->parameter("a"), std::sqrt(kKappa * R * 300), 0.05);
  EXPECT_NEAR(loaded->parameter("aAir"), std::sqrt(kKappa * kRAir * 300), 0.01);
  // Sutherland's law evaluated here; White's table gives 1.78e-5 Pa s for N2 at 300 K
  const double mu = 1.663e-5 * std::pow(300 / 273.15, 1.5) * (273.15 + 107) / (300 + 107);
  EXPECT_NEAR(loaded->parameter("mu"), mu, 1e-9);
  EXPECT_NEAR(loaded->parameter("mu"), 1.78e-5, 0.01e-5);
}

// One rig written once with a replaceable medium that it hands down to its source and its tank
// (Medium = Medium, as the MSL does), instantiated with the default air and with nitrogen.
// A constant mass flow mdot at T_in charges a rigid tank V from p0 at T_in:
//   isothermal  p(t) = p0 + R T_in mdot t / V
//   adiabatic   p(t) = p0 + kappa R T_in mdot t / V  (V dp/dt = (kappa - 1) cp T_in mdot),
//               T(t) = p(t) V / (R m(t)), m(t) = p0 V / (R T_in) + mdot t.
const char* kChargeRigs =
    "model ChargeRig\n"
    "  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium;\n"
    "  parameter Pneumo.Types.Thermo thermo = Pneumo.Types.Thermo.Isothermal;\n"
    "  Pneumo.Sources.MassFlowSource source(redeclare package Medium = Medium, T = 300);\n"
    "  Pneumo.Chambers.Volume tank(redeclare package Medium = Medium, V = 1e-3, p_start = 1e5,\n"
    "    T_start = 300, thermo = thermo);\n"
    "equation\n"
    "  source.m_flow_in = 2e-3;\n"
    "  connect(source.port, tank.ports[1]);\n"
    "end ChargeRig;\n"
    "model Charges\n"
    "  ChargeRig airIso;\n"
    "  ChargeRig n2Iso(redeclare package Medium = Pneumo.Media.Nitrogen);\n"
    "  ChargeRig airAd(thermo = Pneumo.Types.Thermo.Adiabatic);\n"
    "  ChargeRig n2Ad(redeclare package Medium = Pneumo.Media.Nitrogen, thermo = "
    "Pneumo.Types.Thermo.Adiabatic);\n"
    "end Charges;\n";

TEST(PneuMedia, RedeclaredMediumChargesTanksAsItsClosedForms) {
  auto loaded = loadText("Charges.mo", kChargeRigs);
  const std::vector<std::string> rigs = {"airIso", "n2Iso", "airAd", "n2Ad"};
  std::vector<std::string> vars;
  for (const std::string& rig : rigs) {
    vars.push_back(rig + ".tank.p");
    vars.push_back(rig + ".tank.T");
  }
  TableSink table = run(*loaded, 1.0, 0.05, vars);
  const double V = 1e-3, p0 = 1e5, Tin = 300, mdot = 2e-3;
  const double RN2 = kRN2;
  for (const std::string& rig : rigs) {
    SCOPED_TRACE(rig);
    const double R = rig.rfind("n2", 0) == 0 ? RN2 : kRAir;
    const bool adiabatic = rig.find("Ad") != std::string::npos;
    const std::vector<double>& t = table.times();
    const std::vector<double>& p = table.column(rig + ".tank.p");
    const std::vector<double>& T = table.column(rig + ".tank.T");
    double eP = 0, eT = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double pRef = p0 + (adiabatic ? kKappa : 1.0) * R * Tin * mdot * t[i] / V;
      const double TRef = adiabatic ? pRef * V / (R * (p0 * V / (R * Tin) + mdot * t[i])) : Tin;
      eP = std::max(eP, std::abs(p[i] - pRef) / pRef);
      eT = std::max(eT, std::abs(T[i] - TRef) / TRef);
    }
    EXPECT_LT(eP, 1e-6);
    EXPECT_LT(eT, 1e-6);
  }
  // The media give different answers: nitrogen's rise is R_N2/R_air = 1.034 times air's
  EXPECT_NEAR((table.last("n2Iso.tank.p") - p0) / (table.last("airIso.tank.p") - p0), RN2 / kRAir,
              1e-7);
}

TEST(PneuMedia, MediumThatDoesNotFitPartialMediumIsRefused) {
  const std::string text =
      "package Helium\n  constant Real R = 2077.1;\nend Helium;\n"
      "model M\n"
      "  Pneumo.Chambers.Volume tank(redeclare package Medium = Helium);\n"
      "end M;\n";
  lang::SourceManager sources;
  try {
    (void)structure::compileStructure(flattenText(sources, "M.mo", text, LoadOptions{}));
    ADD_FAILURE() << "a medium without kappa, cp, ... was accepted";
  } catch (const lang::ModelError& e) {
    const std::string message = e.format();
    EXPECT_NE(message.find("M.mo:5:"), std::string::npos) << message;
    EXPECT_NE(message.find("does not fit the constraint 'Pneumo.Media.PartialMedium'"),
              std::string::npos)
        << message;
  }
}

// An isometric muscle held at contraction eps with gauge pressure pGauge (a closed chamber);
// law is the redeclaration of its ForceLaw.
std::string isometricMuscle(const std::string& law, double pGauge, double eps) {
  return "model LinearLaw \"A user's law: F = c P, independent of the contraction\"\n"
         "  extends Pneumo.Actuators.ForceLaws.PartialForceLaw;\n"
         "  parameter Real c(unit = \"m2\") = 2e-4;\n"
         "equation\n"
         "  K = 0;\n"
         "  B = 0;\n"
         "  F = c*p_gauge;\n"
         "end LinearLaw;\n"
         "model NoForce \"Not a force law: it has no F\"\n"
         "  input Real p_gauge, eps, x, x_dot;\n"
         "end NoForce;\n"
         "model Isometric\n"
         "  Pneumo.Actuators.Muscle muscle(p_start = " +
         std::to_string(101325 + pGauge) + ", " + law +
         ");\n"
         "  Pneumo.Mechanics.Translational.Fixed a(s0 = 0);\n"
         "  Pneumo.Mechanics.Translational.Fixed b(s0 = " +
         std::to_string(-eps * 0.2) +
         ");\n"
         "equation\n"
         "  connect(a.flange, muscle.flange_a);\n"
         "  connect(muscle.flange_b, b.flange);\n"
         "end Isometric;\n";
}

TEST(PneuForceLaw, UserWrittenLawIsUsedByTheMuscle) {
  auto loaded = loadText(
      "Isometric.mo", isometricMuscle("redeclare model ForceLaw = LinearLaw(c = 3e-4)", 4e5, 0.1));
  TableSink table = run(*loaded, 0.01, 0.01, {"muscle.tension", "muscle.K"});
  EXPECT_NEAR(table.last("muscle.tension"), 3e-4 * 4e5, 1e-9 * 120);
  EXPECT_EQ(table.last("muscle.K"), 0.0);
}

// ThreeElement fed a modified Serres data set: K = K0_low + K1_low P below P_K, and the
// contractile element pi r0^2 P (a - b) of the Tondu-Lopez geometry.
TEST(PneuForceLaw, LibraryLawTakesTheDataSetItIsGiven) {
  const double P = 2e5, eps = 0.05, K0 = 40e3, K1 = -0.0321, r0 = 0.01,
               alpha0 = 25.3 * 3.14159265358979 / 180;
  auto loaded =
      loadText("Isometric.mo",
               isometricMuscle("redeclare model ForceLaw = Pneumo.Actuators.ForceLaws.ThreeElement("
                               "coefficients(K0_low = 40e3))",
                               P, eps));
  TableSink table = run(*loaded, 0.01, 0.01, {"muscle.tension", "muscle.K"});
  const double K = K0 + K1 * P;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  EXPECT_NEAR(table.last("muscle.K"), K, 1e-9 * K);
  EXPECT_NEAR(table.last("muscle.tension"),
              3.14159265358979 * r0 * r0 * P * (a - b) - K * eps * 0.2, 1e-6);
}

TEST(PneuForceLaw, LawThatDoesNotFitPartialForceLawIsRefused) {
  lang::SourceManager sources;
  try {
    (void)structure::compileStructure(flattenText(
        sources, "Isometric.mo", isometricMuscle("redeclare model ForceLaw = NoForce", 3e5, 0.1),
        LoadOptions{}));
    ADD_FAILURE() << "a force law without F was accepted";
  } catch (const lang::ModelError& e) {
    const std::string message = e.format();
    EXPECT_NE(
        message.find("does not fit the constraint 'Pneumo.Actuators.ForceLaws.PartialForceLaw'"),
        std::string::npos)
        << message;
  }
}

// A closed tank (port unconnected) hotter than its wall, with a heat-transfer law written by the
// user, Q_flow = G (T_wall - T): m cv dT/dt = G (T_wall - T) at constant mass, so
// T(t) = T_wall + (T_start - T_wall) exp(-t/tau), tau = m cv/G. The default law (h A = 20 W/(m2 K)
// x 6 V^(2/3) = 0.026 W/K) would give a time constant 20 times as long.
TEST(PneuHeatTransfer, UserWrittenWallLawIsUsedByTheVolume) {
  auto loaded = loadText(
      "HeatBench.mo",
      "model Conductance \"Q_flow = G (T_wall - T)\"\n"
      "  extends Pneumo.Chambers.WallHeatTransfer.PartialHeatTransfer;\n"
      "  parameter Real G(unit = \"W/K\") = 1;\n"
      "equation\n"
      "  Q_flow = G*(T_wall - T);\n"
      "end Conductance;\n"
      "model HeatBench\n"
      "  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 5e5, T_start = 350, T_wall = 293.15,\n"
      "    thermo = Pneumo.Types.Thermo.HeatTransfer, redeclare model HeatTransfer = Conductance(G "
      "= 0.5));\n"
      "end HeatBench;\n");
  const double cv = kRAir / (kKappa - 1), m = 5e5 * 1e-4 / (kRAir * 350.0), tau = m * cv / 0.5;
  TableSink table = run(*loaded, 3 * tau, tau / 100, {"tank.T", "tank.Q_flow"});
  double e = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    const double ref = 293.15 + (350.0 - 293.15) * std::exp(-table.times()[i] / tau);
    e = std::max(e, std::abs(table.column("tank.T")[i] - ref) / ref);
  }
  EXPECT_LT(e, 1e-6);
  EXPECT_NEAR(table.column("tank.Q_flow")[0], 0.5 * (293.15 - 350.0), 1e-9);
}

}  // namespace
}  // namespace pneumo
