// The knee rig (models/KneeRig/KneeRig.mo) with its muscles sealed, against closed forms and
// conservation laws: the small-oscillation period of the shank on its two gas springs, the gas
// mass and the isothermal or adiabatic p-V law of each sealed muscle over a swing, the energy
// bookkeeping of the mechanics and of an adiabatic muscle's gas, and the state an open-loop fill
// pulse settles to against the hand-solved torque balance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using pneumo::testing::TableSink;

// The rig's numbers, written out independently of the library (docs/physics.md, KneeRig.mo).
constexpr double kPi = std::numbers::pi;
constexpr double r = 0.03, L0 = 0.2, r0 = 0.010, kTL = 1.446, Vdead = 5e-6;
constexpr double alpha0 = 25.3 * kPi / 180;
constexpr double kCable = 2e6, mEnd = 0.05, pAmb = 101325, pSupply = 7e5;
constexpr double epsF0 = -0.03, epsE0 = 0.15;
constexpr double Rair = 287.05, kappa = 1.4, T0 = 293.15, cv = Rair / (kappa - 1);
// Winter's table for a 1.8 m, 75 kg wearer: shank and foot.
constexpr double mShank = 0.061 * 75, Lshank = 0.246 * 1.8;
constexpr double mgl = mShank * 0.606 * Lshank * 9.80665;
const double Jshank = mShank * std::pow(0.735 * Lshank, 2);

// Chou-Hannaford volume of the muscle at contraction eps, plus the dead volume.
double volume(double eps) {
  const double c2 = std::pow(std::cos(alpha0), 2), s2 = std::pow(std::sin(alpha0), 2);
  return Vdead + kPi * r0 * r0 * L0 * (1 - eps) * (1 - c2 * (1 - eps) * (1 - eps)) / s2;
}

// Tondu-Lopez force at gauge pressure P, clamped at zero.
double tonduLopez(double P, double eps) {
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  return std::max(0.0, kPi * r0 * r0 * std::max(P, 0.0) * (a * std::pow(1 - kTL * eps, 2) - b));
}

// A sealed muscle: the pressure follows p V^n = pRef V(epsRef)^n (n = 1 isothermal, kappa
// adiabatic). Its contraction at knee angle theta includes the stretch T/k of its cable.
struct SealedMuscle {
  double eps0, sense, pRef, epsRef, n;
  double pressure(double eps) const { return pRef * std::pow(volume(epsRef) / volume(eps), n); }
  // Tension and contraction at theta, by fixed-point iteration on the cable stretch.
  std::pair<double, double> state(double theta) const {
    double T = 0, eps = eps0;
    for (int i = 0; i < 200; ++i) {
      eps = eps0 + (sense * r * theta + T / kCable) / L0;
      T = tonduLopez(pressure(eps) - pAmb, eps);
    }
    return {T, eps};
  }
};

// Net torque on the shank, towards flexion.
double netTorque(const SealedMuscle& flexor, const SealedMuscle& extensor, double theta) {
  return r * flexor.state(theta).first - r * extensor.state(theta).first - mgl * std::sin(theta);
}

std::string fmt(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

TableSink simulateText(const std::string& text, double stop, double interval, double rtol,
                       const std::vector<std::string>& vars) {
  lang::SourceManager sources;
  LoadOptions options;
  options.libraryPaths = {std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig"};
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "rig.mo", text, options));
  TableSink sink;
  sim::SimulationOptions o;
  o.stop = stop;
  o.interval = interval;
  o.rtol = rtol;
  o.vars = vars;
  sim::simulate(model, o, sink);
  return sink;
}

// Upward crossings of x through level, linearly interpolated.
std::vector<double> upwardCrossings(const std::vector<double>& t, const std::vector<double>& x,
                                    double level) {
  std::vector<double> at;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (x[i - 1] < level && x[i] >= level && t[i] > t[i - 1]) {
      at.push_back(t[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (t[i] - t[i - 1]));
    }
  }
  return at;
}

// The sealed rig released 0.01 rad from a chosen equilibrium: period of the swing against
// 2 pi sqrt(J/K), with K = -d(torque)/d(theta) from the closed forms above (gravity, and each
// gas spring through its volume law and the Tondu-Lopez force) and J the shank's inertia plus
// the two end fittings moving with the pulley.
void expectSmallOscillationPeriod(const std::string& thermo, double n) {
  const double thetaEq = 0.55, pE = 2.5e5;
  SealedMuscle extensor{epsE0, -1, pE, 0, n};
  extensor.epsRef = extensor.state(thetaEq).second;
  // Flexor pressure that balances the joint at thetaEq (bisection).
  SealedMuscle flexor{epsF0, 1, 0, 0, n};
  double lo = pAmb, hi = pSupply;
  for (int i = 0; i < 100; ++i) {
    flexor.pRef = (lo + hi) / 2;
    flexor.epsRef = epsF0 + r * thetaEq / L0;
    for (int k = 0; k < 50; ++k) flexor.epsRef = flexor.state(thetaEq).second;
    (netTorque(flexor, extensor, thetaEq) > 0 ? hi : lo) = flexor.pRef;
  }
  const double h = 1e-5;
  const double K =
      -(netTorque(flexor, extensor, thetaEq + h) - netTorque(flexor, extensor, thetaEq - h)) /
      (2 * h);
  const double J = Jshank + 2 * mEnd * r * r;
  const double expected = 2 * kPi * std::sqrt(J / K);

  // Released at rest from thetaEq + 0.01 with the same gas in each muscle.
  const double theta0 = thetaEq + 0.01;
  const double pF0 = flexor.pressure(flexor.state(theta0).second);
  const double pE0 = extensor.pressure(extensor.state(theta0).second);
  const std::string text =
      "model Swing\n"
      "  KneeRig rig(theta_start = " +
      fmt(theta0) + ", flexor(p_start = " + fmt(pF0) + ", thermo = " + thermo +
      "), extensor(p_start = " + fmt(pE0) + ", thermo = " + thermo +
      "), valveF(leakage = 0), valveE(leakage = 0), shank(d = 0));\n"
      "equation\n  rig.u_flexor = 5;\n  rig.u_extensor = 5;\nend Swing;\n";
  TableSink sink = simulateText(text, 3.0, 5e-4, 1e-8, {"rig.shank.phi"});
  std::vector<double> up = upwardCrossings(sink.times(), sink.column("rig.shank.phi"), thetaEq);
  ASSERT_GE(up.size(), 3u) << "the shank does not swing about " << thetaEq;
  const double period = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  std::printf("[rig] %s: period %.6f s over %zu cycles, closed form %.6f s (K = %.4g N m/rad)\n",
              thermo.c_str(), period, up.size() - 1, expected, K);
  EXPECT_NEAR(period, expected, 1e-3 * expected)
      << thermo << ": K = " << K << " N m/rad, J = " << J << " kg m2";
}

TEST(KneeRigPassive, SmallOscillationPeriodOnIsothermalGasSpringsMatchesTheLinearisedClosedForm) {
  expectSmallOscillationPeriod("Pneumo.Types.Thermo.Isothermal", 1.0);
}

TEST(KneeRigPassive, SmallOscillationPeriodOnAdiabaticGasSpringsMatchesTheLinearisedClosedForm) {
  expectSmallOscillationPeriod("Pneumo.Types.Thermo.Adiabatic", kappa);
}

// models/KneeRig/KneeRigPassive.mo (valves closed, no leakage): each muscle keeps its gas mass,
// and p V (from the output pressure and the volume law evaluated here) stays at its initial
// value; the pressures stay between atmosphere and supply.
TEST(KneeRigPassive, SealedMusclesKeepTheirGasMassAndIsothermalProductPV) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig/KneeRigPassive.mo", {}));
  TableSink sink;
  sim::SimulationOptions o;
  o.rtol = 1e-8;
  o.vars = {"rig.shank.phi",  "m_flexor",       "m_extensor",      "rig.flexor.p",
            "rig.extensor.p", "rig.flexor.eps", "rig.extensor.eps"};
  sim::simulate(model, o, sink);
  const std::vector<double>& phi = sink.column("rig.shank.phi");
  ASSERT_GT(*std::max_element(phi.begin(), phi.end()) - *std::min_element(phi.begin(), phi.end()),
            0.3)
      << "the shank should swing";
  for (const std::string m : {"flexor", "extensor"}) {
    const std::vector<double>& mass = sink.column("m_" + m);
    const std::vector<double>& p = sink.column("rig." + m + ".p");
    const std::vector<double>& eps = sink.column("rig." + m + ".eps");
    const double pV0 = p[0] * volume(eps[0]);
    EXPECT_NEAR(mass[0], pV0 / (Rair * T0), 1e-12 * pV0);
    for (std::size_t i = 0; i < mass.size(); ++i) {
      ASSERT_NEAR(mass[i], mass[0], 1e-6 * mass[0]) << m << " at t = " << sink.times()[i];
      ASSERT_NEAR(p[i] * volume(eps[i]), pV0, 1e-6 * pV0) << m << " at t = " << sink.times()[i];
      ASSERT_GT(p[i], pAmb) << m << " at t = " << sink.times()[i];
      ASSERT_LT(p[i], pSupply) << m << " at t = " << sink.times()[i];
    }
  }
}

// The sealed rig with adiabatic muscles swinging freely: in each muscle p V^kappa and
// T V^(kappa - 1) stay constant (reversible adiabatic change of an ideal gas), and the gas's
// internal energy falls by exactly the work p dV it does. The mechanics keep their books: the
// work of both muscles on the fittings equals the change of kinetic, potential and cable
// energy plus what the joint friction and the cable dampers dissipate.
TEST(KneeRigPassive, AdiabaticSwingKeepsTheGasLawsAndTheEnergyBooks) {
  const std::string text =
      "model AdiabaticSwing\n"
      "  KneeRig rig(theta_start = 0.8, flexor(thermo = Pneumo.Types.Thermo.Adiabatic),\n"
      "    extensor(thermo = Pneumo.Types.Thermo.Adiabatic), valveF(leakage = 0), valveE(leakage = "
      "0));\n"
      "  Real W_gasF(start = 0, fixed = true) \"work done by the flexor's gas, int p dV\";\n"
      "  Real W_muscles(start = 0, fixed = true) \"work of both muscles on their fittings\";\n"
      "  Real W_loss(start = 0, fixed = true) \"energy dissipated by joint friction and cable "
      "dampers\";\n"
      "  Real E_mech \"kinetic + gravity + cable strain energy\";\n"
      "equation\n"
      "  rig.u_flexor = 5;\n  rig.u_extensor = 5;\n"
      "  der(W_gasF) = rig.flexor.p*rig.flexor.dVdt;\n"
      "  der(W_muscles) = -rig.flexor.f*rig.flexor.v_rel - rig.extensor.f*rig.extensor.v_rel;\n"
      "  der(W_loss) = rig.shank.d*rig.shank.w^2\n"
      "    + (rig.cableF.tension - rig.cableF.k*noEvent(max(rig.cableF.stretch, "
      "0)))*rig.cableF.stretch_rate\n"
      "    + (rig.cableE.tension - rig.cableE.k*noEvent(max(rig.cableE.stretch, "
      "0)))*rig.cableE.stretch_rate;\n"
      "  E_mech = rig.shank.J*rig.shank.w^2/2 + rig.shank.mgl*(1 - cos(rig.shank.phi))\n"
      "    + rig.endF.m*rig.endF.v^2/2 + rig.endE.m*rig.endE.v^2/2\n"
      "    + rig.cableF.k*noEvent(max(rig.cableF.stretch, 0))^2/2 + "
      "rig.cableE.k*noEvent(max(rig.cableE.stretch, 0))^2/2;\n"
      "end AdiabaticSwing;\n";
  TableSink sink = simulateText(
      text, 3.0, 1e-3, 1e-9,
      {"rig.shank.phi", "rig.flexor.p", "rig.flexor.T", "rig.flexor.eps", "rig.extensor.p",
       "rig.extensor.eps", "rig.flexor.m", "W_gasF", "W_muscles", "W_loss", "E_mech"});
  const std::vector<double>& phi = sink.column("rig.shank.phi");
  ASSERT_GT(*std::max_element(phi.begin(), phi.end()) - *std::min_element(phi.begin(), phi.end()),
            0.3);
  for (const std::string m : {"flexor", "extensor"}) {
    const std::vector<double>& p = sink.column("rig." + m + ".p");
    const std::vector<double>& eps = sink.column("rig." + m + ".eps");
    const double adiabat = p[0] * std::pow(volume(eps[0]), kappa);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_NEAR(p[i] * std::pow(volume(eps[i]), kappa), adiabat, 1e-6 * adiabat)
          << m << " at t = " << sink.times()[i];
    }
  }
  const std::vector<double>& T = sink.column("rig.flexor.T");
  const std::vector<double>& epsF = sink.column("rig.flexor.eps");
  const std::vector<double>& mF = sink.column("rig.flexor.m");
  const std::vector<double>& Wgas = sink.column("W_gasF");
  const std::vector<double>& Wmus = sink.column("W_muscles");
  const std::vector<double>& Wloss = sink.column("W_loss");
  const std::vector<double>& E = sink.column("E_mech");
  const double TV0 = T[0] * std::pow(volume(epsF[0]), kappa - 1);
  const double U0 = mF[0] * cv * T[0];
  // The scale of the mechanical books: the largest energy that changes hands.
  const double scale =
      *std::max_element(E.begin(), E.end()) - *std::min_element(E.begin(), E.end());
  ASSERT_GT(scale, 0.1);
  double largestGasWork = 0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    ASSERT_NEAR(T[i] * std::pow(volume(epsF[i]), kappa - 1), TV0, 1e-6 * TV0)
        << "t = " << sink.times()[i];
    ASSERT_NEAR(mF[i] * cv * T[i] - U0, -Wgas[i], 1e-6 * U0) << "t = " << sink.times()[i];
    ASSERT_NEAR(E[i] - E[0] + Wloss[i], Wmus[i], 1e-5 * scale) << "t = " << sink.times()[i];
    largestGasWork = std::max(largestGasWork, std::abs(Wgas[i]));
  }
  std::printf(
      "[rig] adiabatic swing: flexor gas work up to %.4g J (U0 = %.4g J), mechanical energy "
      "exchanged %.4g J, dissipated %.4g J\n",
      largestGasWork, U0, scale, Wloss.back());
  EXPECT_GT(largestGasWork, 1e-3 * U0) << "the flexor's volume should change";
  EXPECT_GT(Wloss.back(), 0.0);
}

// models/KneeRig/KneeRigOpenLoop.mo's fill pulse with the valves sealed once closed and extra
// joint damping: the knee settles where the hand-solved balance of the final pressures puts it.
TEST(KneeRigOpenLoop, FillPulseSettlesAtTheHandSolvedBalanceOfItsFinalPressures) {
  const std::string text =
      "model Pulse\n"
      "  KneeRig rig(valveF(leakage = 0), valveE(leakage = 0), shank(d = 5));\n"
      "equation\n"
      "  rig.u_flexor = if time >= 0.5 and time < 1.5 then 7 else 5;\n"
      "  rig.u_extensor = 5;\n"
      "end Pulse;\n";
  TableSink sink = simulateText(text, 15.0, 0.5, 1e-8,
                                {"rig.shank.phi", "rig.shank.w", "rig.flexor.p", "rig.extensor.p"});
  const double pF = sink.last("rig.flexor.p"), pE = sink.last("rig.extensor.p");
  ASSERT_GT(pF, 3e5) << "the pulse should fill the flexor";
  ASSERT_LT(std::abs(sink.last("rig.shank.w")), 1e-7) << "not at rest";
  // Hand-solved balance at fixed pressures (as in test_rig.cpp), by bisection.
  auto tension = [&](double P, double eps0, double sense, double theta) {
    double T = 0;
    for (int i = 0; i < 50; ++i)
      T = tonduLopez(P - pAmb, eps0 + (sense * r * theta + T / kCable) / L0);
    return T;
  };
  auto net = [&](double theta) {
    return r * tension(pF, epsF0, 1, theta) - r * tension(pE, epsE0, -1, theta) -
           mgl * std::sin(theta);
  };
  double lo = 0.0, hi = 1.5;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (net(mid) > 0 ? lo : hi) = mid;
  }
  std::printf("[rig] open-loop pulse settles at %.9f rad, hand-solved balance %.9f rad\n",
              sink.last("rig.shank.phi"), (lo + hi) / 2);
  EXPECT_NEAR(sink.last("rig.shank.phi"), (lo + hi) / 2, 1e-6);
  EXPECT_GT(sink.last("rig.shank.phi"), 0.3) << "the knee should have flexed";
}

}  // namespace
}  // namespace pneumo
