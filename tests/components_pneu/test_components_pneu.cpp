// Pneumatic components of the Pneumo library (Media, Sources, Restrictions, Valves, Chambers,
// Actuators), simulated through the whole pipeline (flattenText, compile, simulate) from small
// models written inline, and compared with independent references: the formulas of
// ISO 6358-1 and of the force models evaluated here, closed-form solutions, and ODEs
// integrated here with a fixed-step RK4 (never pneumo's own earlier output).
//
// Physical constants of the references are the standard's and the textbook's numbers, written
// here (ISO 6358-1: T0 = 293.15 K, rho0 = 1.185 kg/m3; air: R = 287.05 J/(kg K),
// kappa = 1.4); a probe model checks that the library uses the same numbers. Parameters of
// the models under test (C, b, volumes, muscle geometry, spool frequency) are read back from
// the compiled model, so that a changed default cannot make a reference disagree silently.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/components_pneu/loaded_model.h"
#include "tests/golden/tank_reference.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// Reference constants (ISO 6358-1:2013 reference state; dry air).
constexpr double kT0 = 293.15;
constexpr double kRho0 = 1.185;
constexpr double kR = 287.05;
constexpr double kKappa = 1.4;
constexpr double kCp = kKappa * kR / (kKappa - 1);
constexpr double kCv = kR / (kKappa - 1);
constexpr double kPi = 3.14159265358979323846;

using testing::TableSink;

using testing::Loaded;
using testing::loadText;

TableSink run(const Loaded& loaded, double stop, double interval, std::vector<std::string> vars,
              double rtol = 1e-8) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = stop;
  options.interval = interval;
  options.rtol = rtol;
  options.vars = std::move(vars);
  TableSink sink;
  sim::simulate(loaded.model, options, sink);
  return sink;
}

void report(const std::string& what, double error) {
  std::printf("[components_pneu] %-64s %.3e\n", what.c_str(), error);
}

// ISO 6358-1 flow function with pneumo's laminar linearisation above pr_lam.
double isoPhi(double r, double b, double m, double prLam) {
  if (r <= b) return 1.0;
  if (r <= prLam) return std::pow(1.0 - std::pow((r - b) / (1.0 - b), 2), m);
  double phiLam = std::pow(1.0 - std::pow((prLam - b) / (1.0 - b), 2), m);
  return phiLam * (1.0 - r) / (1.0 - prLam);
}

// ISO 6358-1 mass flow from p1 (at T1) to p2, signed, for any order of p1 and p2.
double isoMassFlow(double C, double b, double m, double prLam, double p1, double p2, double T1) {
  double up = std::max(p1, p2), dn = std::min(p1, p2);
  double mag = C * kRho0 * up * std::sqrt(kT0 / T1) * isoPhi(dn / up, b, m, prLam);
  return p1 >= p2 ? mag : -mag;
}

// The same with the arriving-gas temperatures of both sides, blended as the library does
// inside the laminar band |dp| < (1 - pr_lam) p_up (a C1 step; upstream's alone outside it).
double isoMassFlow2(double C, double b, double m, double prLam, double p1, double p2, double T1,
                    double T2) {
  double up = std::max(p1, p2), z = (p1 - p2) / ((1 - prLam) * up);
  double s = z >= 1 ? 1.0 : z <= -1 ? 0.0 : 0.5 + z * (0.75 - 0.25 * z * z);
  return isoMassFlow(C, b, m, prLam, p1, p2, s * T1 + (1 - s) * T2);
}

// Classic fixed-step RK4 for y' = f(t, y); returns y at each requested time.
using State = std::vector<double>;
using Rhs = std::function<State(double, const State&)>;
State rk4(const Rhs& f, State y, double t0, double t1, int steps) {
  double h = (t1 - t0) / steps;
  double t = t0;
  for (int i = 0; i < steps; ++i) {
    State k1 = f(t, y), y2 = y;
    for (std::size_t j = 0; j < y.size(); ++j) y2[j] = y[j] + 0.5 * h * k1[j];
    State k2 = f(t + 0.5 * h, y2), y3 = y;
    for (std::size_t j = 0; j < y.size(); ++j) y3[j] = y[j] + 0.5 * h * k2[j];
    State k3 = f(t + 0.5 * h, y3), y4 = y;
    for (std::size_t j = 0; j < y.size(); ++j) y4[j] = y[j] + h * k3[j];
    State k4 = f(t + h, y4);
    for (std::size_t j = 0; j < y.size(); ++j)
      y[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    t += h;
  }
  return y;
}

// Bisection for a root of a continuous f on [lo, hi] with a sign change.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  double flo = f(lo);
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi), fm = f(mid);
    if ((fm > 0) == (flo > 0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------
// Media

TEST(PneuMedia, LibraryUsesTheReferenceConstants) {
  auto loaded = loadText("AirProbe.mo",
                         "model AirProbe\n"
                         "  parameter Real R = Pneumo.Media.Air.R;\n"
                         "  parameter Real kappa = Pneumo.Media.Air.kappa;\n"
                         "  parameter Real cp = Pneumo.Media.Air.cp;\n"
                         "  parameter Real rho0 = Pneumo.Media.Air.rho0;\n"
                         "  parameter Real T0 = Pneumo.Media.Air.T0;\n"
                         "  Real x(start = 0, fixed = true);\n"
                         "equation\n"
                         "  der(x) = 0;\n"
                         "end AirProbe;\n");
  EXPECT_DOUBLE_EQ(loaded->parameter("R"), kR);
  EXPECT_DOUBLE_EQ(loaded->parameter("kappa"), kKappa);
  EXPECT_NEAR(loaded->parameter("cp"), kCp, 1e-9);
  EXPECT_DOUBLE_EQ(loaded->parameter("rho0"), kRho0);
  EXPECT_DOUBLE_EQ(loaded->parameter("T0"), kT0);
}

// ---------------------------------------------------------------------------------------
// ISO 6358-1 orifice

// One orifice between two fixed pressures per case; the upstream source is at T1 != T0 so
// that the temperature factor sqrt(T0/T1), taken from the arriving gas's enthalpy, is tested.
struct OrificeCase {
  double p1, p2;
};

std::string orificeBench(const std::vector<OrificeCase>& cases, double C, double b, double m,
                         double T1, double T2) {
  std::ostringstream s;
  s.precision(17);
  s << "model OrificeBench\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    s << "  Pneumo.Sources.FixedPressure a" << i << "(p = " << cases[i].p1 << ", T = " << T1
      << ");\n";
    s << "  Pneumo.Sources.FixedPressure b" << i << "(p = " << cases[i].p2 << ", T = " << T2
      << ");\n";
    s << "  Pneumo.Restrictions.OrificeISO6358 o" << i << "(C = " << C << ", b = " << b
      << ", subsonicIndex = " << m << ");\n";
  }
  s << "  Real dummy(start = 0, fixed = true);\nequation\n  der(dummy) = 0;\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    s << "  connect(a" << i << ".port, o" << i << ".port_a);\n";
    s << "  connect(o" << i << ".port_b, b" << i << ".port);\n";
  }
  s << "end OrificeBench;\n";
  return s.str();
}

TEST(PneuOrifice, SteadyMassFlowMatchesISO6358AtSeveralPressureRatios) {
  const double C = 3e-9, b = 0.42, m = 0.55, T1 = 330.0, T2 = 280.0, p1 = 5e5;
  const std::vector<double> ratios = {0.0, 0.05, 0.2, 0.42, 0.43, 0.6, 0.8, 0.9, 0.95, 0.99, 0.999};
  std::vector<OrificeCase> cases;
  for (double r : ratios) cases.push_back({p1, r * p1});
  // The same cases reversed: port_b at the higher pressure
  for (double r : ratios) cases.push_back({r * p1 > 0 ? r * p1 : 1.0, p1});
  auto loaded = loadText("OrificeBench.mo", orificeBench(cases, C, b, m, T1, T2));
  const double prLam = loaded->parameter("o0.pr_lam");
  std::vector<std::string> vars;
  for (std::size_t i = 0; i < cases.size(); ++i)
    vars.push_back("o" + std::to_string(i) + ".m_flow");
  TableSink table = run(*loaded, 1e-3, 1e-3, vars);
  double worst = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    double Tup = cases[i].p1 >= cases[i].p2 ? T1 : T2;
    double ref = isoMassFlow(C, b, m, prLam, cases[i].p1, cases[i].p2, Tup);
    double sim = table.last("o" + std::to_string(i) + ".m_flow");
    double scale = C * kRho0 * std::max(cases[i].p1, cases[i].p2);
    worst = std::max(worst, std::abs(sim - ref) / scale);
    EXPECT_NEAR(sim, ref, 1e-12 * scale)
        << "case " << i << ": p1 = " << cases[i].p1 << ", p2 = " << cases[i].p2;
  }
  report("ISO 6358 steady flow, 22 cases, max |error| / (C rho0 p_up)", worst);
  // Choked flow is C rho0 p1 sqrt(T0/T1) independently of p2 (first four cases, r <= b)
  double choked = C * kRho0 * p1 * std::sqrt(kT0 / T1);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(table.last("o" + std::to_string(i) + ".m_flow"), choked, 1e-12 * choked);
}

TEST(PneuOrifice, ReverseFlowIsSymmetric) {
  const double C = 4e-9, b = 0.3, m = 0.5, T = 293.15;
  std::vector<OrificeCase> cases = {{6e5, 1e5},   {1e5, 6e5},      {3e5, 2.5e5},
                                    {2.5e5, 3e5}, {2e5, 1.9999e5}, {1.9999e5, 2e5}};
  auto loaded = loadText("OrificeBench.mo", orificeBench(cases, C, b, m, T, T));
  TableSink table =
      run(*loaded, 1e-3, 1e-3,
          {"o0.m_flow", "o1.m_flow", "o2.m_flow", "o3.m_flow", "o4.m_flow", "o5.m_flow"});
  double worst = 0.0;
  for (int i = 0; i < 6; i += 2) {
    double fwd = table.last("o" + std::to_string(i) + ".m_flow");
    double rev = table.last("o" + std::to_string(i + 1) + ".m_flow");
    EXPECT_GT(fwd, 0.0);
    EXPECT_LT(rev, 0.0);
    worst = std::max(worst, std::abs(fwd + rev) / std::abs(fwd));
  }
  report("ISO 6358 reverse flow, |m(a->b) + m(b->a)| / |m|", worst);
  EXPECT_LT(worst, 1e-14);
}

TEST(PneuOrifice, ContinuousWithFiniteSlopeAtTheLaminarSwitch) {
  const double C = 4e-9, b = 0.3, m = 0.5, T = 293.15, p1 = 4e5;
  // Probe the law around the switch pr = pr_lam and near zero pressure drop.
  const double prLam = 0.999;
  const double d = 1e-9;
  std::vector<OrificeCase> cases = {{p1, (prLam - d) * p1},
                                    {p1, (prLam + d) * p1},  // across the switch
                                    {p1, (prLam - 2 * d) * p1},
                                    {p1, (prLam + 2 * d) * p1},  // one-sided slopes
                                    {p1, p1 - 1.0},
                                    {p1, p1 - 0.01},
                                    {1e5 + 1.0, 1e5},  // laminar branch, two levels
                                    {p1, p1}};         // zero drop
  auto loaded = loadText("OrificeBench.mo", orificeBench(cases, C, b, m, T, T));
  ASSERT_DOUBLE_EQ(loaded->parameter("o0.pr_lam"), prLam);
  std::vector<std::string> vars;
  for (std::size_t i = 0; i < cases.size(); ++i)
    vars.push_back("o" + std::to_string(i) + ".m_flow");
  TableSink table = run(*loaded, 1e-3, 1e-3, vars);
  auto flow = [&](int i) { return table.last("o" + std::to_string(i) + ".m_flow"); };
  // Continuity: the jump across the switch vanishes with the probe distance
  double atSwitch = isoMassFlow(C, b, m, prLam, p1, prLam * p1, T);
  double jump = std::abs(flow(1) - flow(0)) / atSwitch;
  report("laminar switch: |m(pr_lam + 1e-9) - m(pr_lam - 1e-9)| / m", jump);
  EXPECT_LT(jump, 1e-5);
  // Finite one-sided slopes dm/dp2 on both sides (in kg/(s Pa))
  double slopeBelow = (flow(0) - flow(2)) / (d * p1);
  double slopeAbove = (flow(3) - flow(1)) / (d * p1);
  double G = C * kRho0 * std::sqrt(kT0 / T) * isoPhi(prLam, b, m, prLam) / (1 - prLam);
  report("laminar coefficient G (kg/(s Pa))", G);
  report("slope below the switch / G", std::abs(slopeBelow) / G);
  report("slope above the switch / G", std::abs(slopeAbove) / G);
  EXPECT_TRUE(std::isfinite(slopeBelow));
  EXPECT_NEAR(-slopeAbove, G, 1e-4 * G);
  EXPECT_LT(std::abs(slopeBelow), 5 * G);
  // Laminar branch: m = G dp, the same coefficient at any pressure level, zero at dp = 0
  double worst = 0.0;
  worst = std::max(worst, std::abs(flow(4) / 1.0 - G) / G);
  worst = std::max(worst, std::abs(flow(5) / 0.01 - G) / G);
  worst = std::max(worst, std::abs(flow(6) / 1.0 - G) / G);
  report("laminar branch m/dp vs G (relative)", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(flow(7), 0.0);
}

TEST(PneuOrifice, ConversionsFromQnKvAndCv) {
  // Nominal-flow point: 7 bar to 6 bar absolute, 20 degC
  auto loaded = loadText("Conversions.mo",
                         "model Conversions\n"
                         "  Pneumo.Sources.FixedPressure s1(p = 7e5), s2(p = 7e5), s3(p = 7e5);\n"
                         "  Pneumo.Sources.FixedPressure d1(p = 6e5), d2(p = 6e5), d3(p = 6e5);\n"
                         "  Pneumo.Restrictions.OrificeNominalFlow qn(Qn = 150/60000, b = 0.35);\n"
                         "  Pneumo.Restrictions.OrificeKv kv(Kv = 0.2);\n"
                         "  Pneumo.Restrictions.OrificeCv cv(Cv = 0.2);\n"
                         "  Real dummy(start = 0, fixed = true);\n"
                         "equation\n"
                         "  der(dummy) = 0;\n"
                         "  connect(s1.port, qn.port_a); connect(qn.port_b, d1.port);\n"
                         "  connect(s2.port, kv.port_a); connect(kv.port_b, d2.port);\n"
                         "  connect(s3.port, cv.port_a); connect(cv.port_b, d3.port);\n"
                         "end Conversions;\n");
  TableSink table =
      run(*loaded, 1e-3, 1e-3, {"qn.m_flow", "kv.m_flow", "cv.m_flow", "qn.C", "kv.C"});
  // Qn is ANR volume flow: mass flow rho0 Qn at the nominal point
  double qnRef = kRho0 * 150.0 / 60000.0;
  double eQn = std::abs(table.last("qn.m_flow") - qnRef) / qnRef;
  // Kv: the VDI/VDE 2173 gas formula (subcritical), Q_N = 514 Kv sqrt(dp p2 / (rho_N T1)) in
  // m3/h at 0 degC and 1.01325 bar, with dp and p2 in bar and rho_N = 1.293 kg/m3
  auto vdi = [](double Kv) {
    return 514.0 * Kv * std::sqrt(1.0 * 6.0 / (1.293 * 293.15)) * 1.293 / 3600.0;
  };
  double eKv = std::abs(table.last("kv.m_flow") - vdi(0.2)) / vdi(0.2);
  double eCv = std::abs(table.last("cv.m_flow") - vdi(0.865 * 0.2)) / vdi(0.865 * 0.2);
  report("Qn conversion: flow at the nominal point (relative)", eQn);
  report("Kv conversion: flow vs VDI 2173 at the nominal point", eKv);
  report("Cv conversion: flow vs VDI 2173 with Kv = 0.865 Cv", eCv);
  EXPECT_LT(eQn, 1e-12);
  EXPECT_LT(eKv, 1e-12);
  EXPECT_LT(eCv, 1e-12);
  // The rule of thumb C [dm3/(s bar)] = 4 Cv follows from the match (b = 0.3)
  double cPerKv = loaded->parameter("kv.C") / 0.2 * 1e8;  // dm3/(s bar) per (m3/h)
  report("C per Kv, dm3/(s bar) per (m3/h)", cPerKv);
  EXPECT_NEAR(cPerKv * 0.865, 4.0, 0.01);
}

TEST(PneuOrifice, TubeSteadyFlowIsTheSeriesOfItsTwoHalves) {
  auto loaded = loadText("TubeBench.mo",
                         "model TubeBench\n"
                         "  Pneumo.Sources.FixedPressure supply(p = 7e5);\n"
                         "  Pneumo.Sources.FixedPressure sink(p = 1e5);\n"
                         "  Pneumo.Restrictions.Tube tube(L = 2, d = 4e-3, p_start = 1e5);\n"
                         "equation\n"
                         "  connect(supply.port, tube.port_a);\n"
                         "  connect(tube.port_b, sink.port);\n"
                         "end TubeBench;\n");
  const double C = loaded->parameter("tube.C"), b = loaded->parameter("tube.b");
  const double L = 2, d = 4e-3;
  // Default conductance: ideal nozzle of the bore, reduced by friction
  EXPECT_NEAR(C, 1.992e-3 * kPi * d * d / 4 / std::sqrt(1 + 0.03 * L / d), 1e-15);
  TableSink table =
      run(*loaded, 1.0, 0.01, {"tube.m_flow_a", "tube.m_flow_b", "tube.volume.p", "tube.volume.m"});
  // Steady state: equal flows through both halves (sqrt(2) C each) at the middle pressure
  double Ch = std::sqrt(2.0) * C;
  double pm = bisect(
      [&](double p) {
        return isoMassFlow(Ch, b, 0.5, 0.999, 7e5, p, kT0) -
               isoMassFlow(Ch, b, 0.5, 0.999, p, 1e5, kT0);
      },
      1e5, 7e5);
  double mRef = isoMassFlow(Ch, b, 0.5, 0.999, 7e5, pm, kT0);
  double eFlow = std::abs(table.last("tube.m_flow_a") - mRef) / mRef;
  double eOut = std::abs(table.last("tube.m_flow_b") + mRef) / mRef;
  double eP = std::abs(table.last("tube.volume.p") - pm) / pm;
  double mass = pm * kPi * d * d / 4 * L / (kR * kT0);
  double eM = std::abs(table.last("tube.volume.m") - mass) / mass;
  report("Tube steady flow vs series of two ISO restrictions", eFlow);
  report("Tube middle pressure", eP);
  report("Tube gas mass pV/(RT)", eM);
  EXPECT_LT(eFlow, 1e-6);
  EXPECT_LT(eOut, 1e-6);
  EXPECT_LT(eP, 1e-6);
  EXPECT_LT(eM, 1e-6);
}

// ---------------------------------------------------------------------------------------
// Chambers

std::string tankModel(const std::string& thermo, double V, double pStart, double TStart, double C,
                      double b, double pBoundary, double TBoundary, bool charge,
                      const std::string& extra = "", bool twoPort = false) {
  // A two-port volume is used through ports[1], with ports[2] left unconnected (closed).
  const std::string port = "tank.ports[1]";
  std::ostringstream s;
  s.precision(17);
  s << "model TankBench\n"
    << "  Pneumo.Chambers.Volume tank(" << (twoPort ? "nPorts = 2, " : "") << "V = " << V
    << ", p_start = " << pStart << ", T_start = " << TStart << ", thermo = Pneumo.Types.Thermo."
    << thermo << extra << ");\n"
    << "  Pneumo.Restrictions.OrificeISO6358 orifice(C = " << C << ", b = " << b << ");\n"
    << "  Pneumo.Sources.FixedPressure boundary(p = " << pBoundary << ", T = " << TBoundary
    << ");\n"
    << "equation\n";
  if (charge) {
    s << "  connect(boundary.port, orifice.port_a);\n  connect(orifice.port_b, " << port << ");\n";
  } else {
    s << "  connect(" << port << ", orifice.port_a);\n  connect(orifice.port_b, boundary.port);\n";
  }
  s << "end TankBench;\n";
  return s.str();
}

TEST(PneuChamber, IsothermalChargeAndDischargeMatchClosedForms) {
  for (bool charge : {false, true}) {
    testref::TankParams q;
    q.V = 2e-4;
    q.C = 3e-9;
    q.b = 0.35;
    q.p_start = charge ? 1.2e5 : 7e5;
    q.p_downstream_or_supply = charge ? 7e5 : 1.2e5;
    auto loaded = loadText("TankBench.mo", tankModel("Isothermal", q.V, q.p_start, q.T, q.C, q.b,
                                                     q.p_downstream_or_supply, q.T, charge));
    TableSink table = run(*loaded, 2.0, 0.002, {"tank.p"});
    double worst = 0.0;
    for (std::size_t i = 0; i < table.times().size(); ++i) {
      double t = table.times()[i];
      double ref = charge ? testref::chargePressure(q, t) : testref::dischargePressure(q, t);
      worst = std::max(worst, std::abs(table.column("tank.p")[i] - ref) / ref);
    }
    report(std::string("isothermal ") + (charge ? "charge" : "discharge") +
               ": max |p - p_ref| / p_ref",
           worst);
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(PneuChamber, AdiabaticDischargeIsIsentropicWithClosedFormChokedPhase) {
  const double V = 1e-4, ps = 6e5, Ts = 293.15, C = 4e-9, b = 0.3, pa = 101325;
  auto loaded =
      loadText("TankBench.mo", tankModel("Adiabatic", V, ps, Ts, C, b, pa, 293.15, false));
  TableSink table = run(*loaded, 1.0, 0.001, {"tank.p", "tank.T", "tank.m", "orifice.m_flow"});
  const double k = kKappa;
  // Choked phase: dp/dt = -k R C rho0 sqrt(T0) p sqrt(T)/V with T = Ts (p/ps)^((k-1)/k)
  //   => p = ps (1 + q a sqrt(Ts) t)^(-1/q), q = (k-1)/(2k), a = k R C rho0 sqrt(T0)/V
  const double q = (k - 1) / (2 * k), a = k * kR * C * kRho0 * std::sqrt(kT0) / V;
  auto pChoked = [&](double t) { return ps * std::pow(1 + q * a * std::sqrt(Ts) * t, -1 / q); };
  const double tChokedEnd = (std::pow(pa / b / ps, -q) - 1) / (q * a * std::sqrt(Ts));
  // The whole run: the ODE in p with the isentropic T(p), integrated here
  auto Tof = [&](double p) { return Ts * std::pow(p / ps, (k - 1) / k); };
  Rhs f = [&](double, const State& y) {
    double T = Tof(y[0]);
    return State{-k * kR * T * isoMassFlow2(C, b, 0.5, 0.999, y[0], pa, T, 293.15) / V};
  };
  double eChoked = 0, eRk = 0, eIsentropic = 0, eMass = 0;
  State y = {ps};
  double tPrev = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    double t = table.times()[i];
    y = rk4(f, y, tPrev, t, 200);
    tPrev = t;
    double p = table.column("tank.p")[i], T = table.column("tank.T")[i];
    if (t <= tChokedEnd) eChoked = std::max(eChoked, std::abs(p - pChoked(t)) / pChoked(t));
    eRk = std::max(eRk, std::abs(p - y[0]) / y[0]);
    eIsentropic =
        std::max(eIsentropic, std::abs(p / ps - std::pow(T / Ts, k / (k - 1))) / (p / ps));
    eMass = std::max(eMass,
                     std::abs(table.column("tank.m")[i] - p * V / (kR * T)) / (p * V / (kR * T)));
  }
  report(
      "adiabatic discharge, choked phase vs closed form (t < " + std::to_string(tChokedEnd) + " s)",
      eChoked);
  report("adiabatic discharge, p vs RK4 of the isentropic ODE", eRk);
  report("adiabatic discharge, p/p0 vs (T/T0)^(k/(k-1))", eIsentropic);
  EXPECT_GT(tChokedEnd, 0.05);
  EXPECT_LT(eChoked, 1e-6);
  EXPECT_LT(eRk, 1e-6);
  EXPECT_LT(eIsentropic, 1e-5);
  EXPECT_LT(eMass, 1e-12);
  // Final temperature: isentropic expansion to the ambient pressure
  double Tend = Ts * std::pow(pa / ps, (k - 1) / k);
  EXPECT_NEAR(table.last("tank.T"), Tend, 1e-5 * Tend);
}

// The same for the one-port Volume and for a Volume with nPorts = 2 filled through ports[1].
TEST(PneuChamber, AdiabaticChargeMatchesEnergyBalance) {
  for (bool twoPort : {false, true}) {
    SCOPED_TRACE(twoPort ? "Volume nPorts = 2" : "Volume");
    const double V = 1e-4, p0 = 1e5, T0c = 293.15, ps = 6e5, Ts = 320.0, C = 4e-9, b = 0.3;
    auto loaded = loadText("TankBench.mo",
                           tankModel("Adiabatic", V, p0, T0c, C, b, ps, Ts, true, "", twoPort));
    TableSink table = run(*loaded, 1.0, 0.001, {"tank.p", "tank.T", "tank.m"});
    const double k = kKappa;
    // dU/dt = cp Ts mdot with U = p V/(k - 1): dp/dt = k R Ts mdot / V; dm/dt = mdot
    const double mdotChoked = C * kRho0 * ps * std::sqrt(kT0 / Ts);
    const double m0 = p0 * V / (kR * T0c);
    const double tChokedEnd = (b * ps - p0) / (k * kR * Ts * mdotChoked / V);
    Rhs f = [&](double, const State& y) {
      // Arriving gas: the supply's when filling; the blend of the laminar band also uses the tank's
      double mdot = isoMassFlow2(C, b, 0.5, 0.999, ps, y[0], Ts, y[0] * V / (kR * y[1]));
      return State{k * kR * Ts * mdot / V, mdot};
    };
    double eChoked = 0, eRk = 0, eT = 0;
    State y = {p0, m0};
    double tPrev = 0;
    for (std::size_t i = 0; i < table.times().size(); ++i) {
      double t = table.times()[i];
      y = rk4(f, y, tPrev, t, 200);
      tPrev = t;
      double p = table.column("tank.p")[i], T = table.column("tank.T")[i];
      if (t <= tChokedEnd) {
        double pc = p0 + k * kR * Ts * mdotChoked / V * t;
        double Tc = pc * V / (kR * (m0 + mdotChoked * t));
        eChoked = std::max({eChoked, std::abs(p - pc) / pc, std::abs(T - Tc) / Tc});
      }
      eRk = std::max(eRk, std::abs(p - y[0]) / y[0]);
      double Tref = y[0] * V / (kR * y[1]);
      eT = std::max(eT, std::abs(T - Tref) / Tref);
    }
    // Final state closed form: p = ps, m = m0 + (ps - p0) V/(k R Ts)
    double Tfinal = ps / (p0 / T0c + (ps - p0) / (k * Ts));
    double eFinal = std::abs(table.last("tank.T") - Tfinal) / Tfinal;
    report("adiabatic charge, choked phase p and T vs closed form", eChoked);
    report("adiabatic charge, p vs RK4 of the energy balance", eRk);
    report("adiabatic charge, T vs RK4", eT);
    report("adiabatic charge, final T vs ps/(p0/T0 + (ps-p0)/(k Ts)) (" + std::to_string(Tfinal) +
               " K)",
           eFinal);
    EXPECT_GT(tChokedEnd, 0.01);
    EXPECT_LT(eChoked, 1e-6);
    EXPECT_LT(eRk, 1e-6);
    EXPECT_LT(eT, 1e-6);
    EXPECT_LT(eFinal, 1e-5);
  }
}

// Gas through an adiabatic two-port volume, from a supply at 6 bar and 320 K to the exhaust:
// the volume's mass changes by what its ports pass, and it settles where both orifices pass
// the same flow, at the supply's temperature (steady, rigid and adiabatic: cp Ts m_in = cp T
// m_out with m_in = m_out; the temperature settles with a time constant of about 0.35 s).
TEST(PneuChamber, FlowThroughTwoPortVolumeConservesMassAndSettlesAtSupplyTemperature) {
  const double ps = 6e5, Ts = 320.0, pe = 1e5, C1 = 4e-9, C2 = 3e-9, b = 0.3;
  auto loaded = loadText("FlowThrough.mo",
                         "model FlowThrough\n"
                         "  Pneumo.Sources.FixedPressure supply(p = 6e5, T = 320);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 inlet(C = 4e-9, b = 0.3);\n"
                         "  Pneumo.Chambers.Volume v(nPorts = 2, V = 1e-4, p_start = 1e5, thermo = "
                         "Pneumo.Types.Thermo.Adiabatic);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 outlet(C = 3e-9, b = 0.3);\n"
                         "  Pneumo.Sources.FixedPressure exhaust(p = 1e5);\n"
                         "equation\n"
                         "  connect(supply.port, inlet.port_a);\n"
                         "  connect(inlet.port_b, v.ports[1]);\n"
                         "  connect(v.ports[2], outlet.port_a);\n"
                         "  connect(outlet.port_b, exhaust.port);\n"
                         "end FlowThrough;\n");
  TableSink table =
      run(*loaded, 8.0, 5e-4,
          {"v.m", "v.ports[1].m_flow", "v.ports[2].m_flow", "v.p", "v.T", "inlet.m_flow"});
  // Mass: m(t) - m(0) against the trapezoidal integral of the port flows
  const std::vector<double>& t = table.times();
  const std::vector<double>& m = table.column("v.m");
  const std::vector<double>& inflow = table.column("v.ports[1].m_flow");
  const std::vector<double>& outflow = table.column("v.ports[2].m_flow");
  double integral = 0, eMass = 0, eFlow = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    integral += 0.5 * (t[i] - t[i - 1]) * (inflow[i] + outflow[i] + inflow[i - 1] + outflow[i - 1]);
    eMass = std::max(eMass, std::abs(m[i] - m[0] - integral));
    eFlow = std::max(eFlow, std::abs(inflow[i] - table.column("inlet.m_flow")[i]));
  }
  const double gain = *std::max_element(m.begin(), m.end()) - m[0];
  // Steady state: the pressure where the two ISO 6358 flows at Ts are equal
  const double pSteady = bisect(
      [&](double p) {
        return isoMassFlow(C1, b, 0.5, 0.999, ps, p, Ts) -
               isoMassFlow(C2, b, 0.5, 0.999, p, pe, Ts);
      },
      pe, ps);
  const double ePressure = std::abs(table.last("v.p") - pSteady) / pSteady;
  const double eTemperature = std::abs(table.last("v.T") - Ts) / Ts;
  report("two-port volume: max |m - m0 - integral of the port flows| / mass gain", eMass / gain);
  report("two-port volume: steady p vs equal ISO 6358 flows at Ts", ePressure);
  report("two-port volume: steady T vs the supply's 320 K", eTemperature);
  EXPECT_GT(gain, 1e-4);
  EXPECT_LT(eMass / gain, 1e-4);
  EXPECT_EQ(eFlow, 0.0);
  EXPECT_LT(ePressure, 1e-6);
  EXPECT_LT(eTemperature, 1e-6);
  EXPECT_NEAR(inflow.back(), -outflow.back(), 1e-9 * inflow.back());
}

TEST(PneuChamber, PolytropicDischargeChokedPhaseClosedForm) {
  const double V = 1e-4, ps = 6e5, Ts = 293.15, C = 4e-9, b = 0.3, pa = 101325;
  auto loaded = loadText("TankBench.mo",
                         tankModel("Polytropic", V, ps, Ts, C, b, pa, 293.15, false, ", n = 1.25"));
  const double n = loaded->parameter("tank.n");
  ASSERT_DOUBLE_EQ(n, 1.25);
  TableSink table = run(*loaded, 0.2, 0.001, {"tank.p", "tank.T"});
  const double q = (n - 1) / (2 * n), a = n * kR * C * kRho0 * std::sqrt(kT0) / V;
  const double tChokedEnd = (std::pow(pa / b / ps, -q) - 1) / (q * a * std::sqrt(Ts));
  double e = 0, eT = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    double t = table.times()[i];
    double p = table.column("tank.p")[i], T = table.column("tank.T")[i];
    if (t <= tChokedEnd) {
      double pc = ps * std::pow(1 + q * a * std::sqrt(Ts) * t, -1 / q);
      e = std::max(e, std::abs(p - pc) / pc);
    }
    eT = std::max(eT, std::abs(T - Ts * std::pow(p / ps, (n - 1) / n)) / T);
  }
  report("polytropic (n = 1.25) discharge, choked phase vs closed form", e);
  EXPECT_LT(e, 1e-6);
  EXPECT_LT(eT, 1e-12);
}

TEST(PneuChamber, WallHeatTransferRelaxesExponentially) {
  // A closed chamber (port unconnected) hotter than its wall: m cv dT/dt = h A (T_wall - T)
  auto loaded = loadText(
      "HeatBench.mo",
      "model HeatBench\n"
      "  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 5e5, T_start = 350, T_wall = 293.15,\n"
      "    thermo = Pneumo.Types.Thermo.HeatTransfer);\n"
      "end HeatBench;\n");
  const double hA = loaded->parameter("tank.heatTransfer.h") * loaded->parameter("tank.A_wall");
  const double m = 5e5 * 1e-4 / (kR * 350.0);
  const double tau = m * kCv / hA;
  TableSink table = run(*loaded, 3 * tau, tau / 100, {"tank.T", "tank.p", "tank.m"});
  double e = 0, eM = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    double t = table.times()[i];
    double ref = 293.15 + (350.0 - 293.15) * std::exp(-t / tau);
    e = std::max(e, std::abs(table.column("tank.T")[i] - ref) / ref);
    eM = std::max(eM, std::abs(table.column("tank.m")[i] - m) / m);
  }
  report("wall heat transfer: T vs exponential (tau = " + std::to_string(tau) + " s)", e);
  EXPECT_LT(e, 1e-6);
  EXPECT_LT(eM, 1e-6);
}

TEST(PneuChamber, TwoClosedVolumesConserveMassAndEnergy) {
  auto loaded = loadText("TwoVolumes.mo",
                         "model TwoVolumes\n"
                         "  Pneumo.Chambers.Volume v1(V = 1e-4, p_start = 6e5, T_start = 350, "
                         "thermo = Pneumo.Types.Thermo.Adiabatic);\n"
                         "  Pneumo.Chambers.Volume v2(V = 2e-4, p_start = 1e5, T_start = 280, "
                         "thermo = Pneumo.Types.Thermo.Adiabatic);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 orifice(C = 2e-9);\n"
                         "equation\n"
                         "  connect(v1.ports[1], orifice.port_a);\n"
                         "  connect(orifice.port_b, v2.ports[1]);\n"
                         "end TwoVolumes;\n");
  TableSink table =
      run(*loaded, 2.0, 0.002, {"v1.m", "v2.m", "v1.U", "v2.U", "v1.p", "v2.p", "v1.T", "v2.T"});
  const double M0 = 6e5 * 1e-4 / (kR * 350) + 1e5 * 2e-4 / (kR * 280);
  const double U0 = (6e5 * 1e-4 + 1e5 * 2e-4) / (kKappa - 1);
  double eM = 0, eU = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    eM = std::max(eM, std::abs(table.column("v1.m")[i] + table.column("v2.m")[i] - M0) / M0);
    eU = std::max(eU, std::abs(table.column("v1.U")[i] + table.column("v2.U")[i] - U0) / U0);
  }
  // Equilibrium: p = (k - 1) U0 / (V1 + V2)
  double pf = (kKappa - 1) * U0 / 3e-4;
  double eP = std::max(std::abs(table.last("v1.p") - pf), std::abs(table.last("v2.p") - pf)) / pf;
  report("two adiabatic volumes: max |m1 + m2 - M0| / M0", eM);
  report("two adiabatic volumes: max |U1 + U2 - U0| / U0", eU);
  report("two adiabatic volumes: final p vs (k-1) U0/V", eP);
  EXPECT_LT(eM, 1e-6);
  EXPECT_LT(eU, 1e-6);
  EXPECT_LT(eP, 1e-5);
  // The gas left behind in v1 has expanded and cooled, the gas in v2 was heated
  EXPECT_LT(table.last("v1.T"), 350.0);
}

// ---------------------------------------------------------------------------------------
// Muscle

struct MusclePoint {
  double pGauge, eps;
};

std::string isometricBench(const std::vector<MusclePoint>& points, const std::string& model) {
  std::ostringstream s;
  s.precision(17);
  s << "model Isometric\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    // An empty law name leaves ForceLaw at the library's default
    s << "  Pneumo.Actuators.Muscle m" << i << "(p_start = " << 101325 + points[i].pGauge
      << (model.empty() ? "" : ", redeclare model ForceLaw = Pneumo.Actuators.ForceLaws." + model)
      << ");\n";
    s << "  Pneumo.Mechanics.Translational.Fixed a" << i << "(s0 = 0);\n";
    s << "  Pneumo.Mechanics.Translational.Fixed b" << i << "(s0 = " << -points[i].eps * 0.2
      << ");\n";
  }
  s << "equation\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    s << "  connect(a" << i << ".flange, m" << i << ".flange_a);\n";
    s << "  connect(m" << i << ".flange_b, b" << i << ".flange);\n";
  }
  s << "end Isometric;\n";
  return s.str();
}

std::vector<MusclePoint> musclePoints() {
  std::vector<MusclePoint> points;
  for (double P : {1e5, 3e5, 4.5e5, 6e5}) {
    for (double eps : {0.0, 0.05, 0.1, 0.15, 0.2}) points.push_back({P, eps});
  }
  return points;
}

TEST(PneuMuscle, IsometricForceMatchesTonduLopez) {
  std::vector<MusclePoint> points = musclePoints();
  auto loaded = loadText("Isometric.mo", isometricBench(points, "TonduLopez"));
  const double r0 = loaded->parameter("m0.data.r0"), alpha0 = loaded->parameter("m0.data.alpha0");
  const double k = loaded->parameter("m0.data.k_TL"), L0 = loaded->parameter("m0.L0");
  ASSERT_DOUBLE_EQ(L0, 0.2);
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  std::vector<std::string> vars;
  for (std::size_t i = 0; i < points.size(); ++i) {
    vars.push_back("m" + std::to_string(i) + ".f");
    vars.push_back("m" + std::to_string(i) + ".p");
  }
  TableSink table = run(*loaded, 0.01, 0.01, vars);
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double ref = kPi * r0 * r0 * points[i].pGauge * (a * std::pow(1 - k * points[i].eps, 2) - b);
    double sim = table.last("m" + std::to_string(i) + ".f");
    worst = std::max(worst, std::abs(sim - ref) / 1500.0);
    EXPECT_NEAR(sim, ref, 1e-9 * 1500)
        << "P = " << points[i].pGauge << " Pa, eps = " << points[i].eps;
    // Isometric and closed: the pressure stays put
    EXPECT_NEAR(table.last("m" + std::to_string(i) + ".p"), 101325 + points[i].pGauge, 1e-6);
  }
  report("muscle isometric force vs Tondu-Lopez, 20 points, max |F - F_ref| / 1500 N", worst);
  // The fit of docs/physics.md (Muscle force models): 1500 N at eps = 0 and 6 bar gauge, zero force
  // at 25 %
  double F0 = kPi * r0 * r0 * 6e5 * (a - b);
  EXPECT_NEAR(F0, 1500, 2.0);
  EXPECT_NEAR(a * std::pow(1 - k * 0.25, 2) - b, 0.0, 0.01);
}

TEST(PneuMuscle, DefaultForceModelIsTonduLopezNotTheSeedSet) {
  // The seed paper's set (32) is non-physical: a muscle that names no force model must get the
  // Tondu-Lopez law, whose force is zero at zero gauge pressure (the seed set's is 194.8 N)
  std::vector<MusclePoint> points = {{0.0, 0.1}, {3e5, 0.1}};
  auto loaded = loadText("Isometric.mo", isometricBench(points, ""));
  const double r0 = loaded->parameter("m0.data.r0"), alpha0 = loaded->parameter("m0.data.alpha0");
  const double k = loaded->parameter("m0.data.k_TL");
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  TableSink table = run(*loaded, 0.01, 0.01, {"m0.f", "m1.f"});
  EXPECT_NEAR(table.last("m0.f"), 0.0, 1e-9);
  EXPECT_NEAR(table.last("m1.f"), kPi * r0 * r0 * 3e5 * (a * std::pow(1 - k * 0.1, 2) - b),
              1e-9 * 1500);
}

TEST(PneuMuscle, IsometricForceOfThreeElementAndSeedModels) {
  std::vector<MusclePoint> points = musclePoints();
  const double r0 = 0.01, alpha0 = 25.3 * kPi / 180;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  // Serres et al. 2009, N/mm with P in kPa
  auto KSerres = [](double PkPa) {
    return (PkPa <= 314 ? 32.7 - 0.0321 * PkPa : 17 + 0.0179 * PkPa) * 1e3;
  };
  // The seed's set (32), P in bar, x in m
  auto KSeed = [](double Pbar) {
    return Pbar <= 2 ? -63382 + 25085 * Pbar : -16352 - 787.9 * Pbar;
  };
  for (const std::string model : {"ThreeElement", "ThreeElementSeedSet32"}) {
    auto loaded = loadText("Isometric.mo", isometricBench(points, model));
    std::vector<std::string> vars;
    for (std::size_t i = 0; i < points.size(); ++i)
      vars.push_back("m" + std::to_string(i) + ".tension");
    TableSink table = run(*loaded, 0.01, 0.01, vars);
    double worst = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      double P = points[i].pGauge, x = points[i].eps * 0.2, ref;
      if (model == "ThreeElement")
        ref = kPi * r0 * r0 * P * (a - b) - KSerres(P / 1e3) * x;
      else
        ref = 194.8 + 204.0 * P / 1e5 - KSeed(P / 1e5) * x;
      ref = std::max(ref, 0.0);
      worst = std::max(worst,
                       std::abs(table.last("m" + std::to_string(i) + ".tension") - ref) / 1500.0);
    }
    report("muscle isometric force, " + model + " vs its formula, max |error| / 1500 N", worst);
    EXPECT_LT(worst, 1e-9);
  }
  // Serres coefficients: continuous at the branch points and positive over 0-6 bar
  EXPECT_NEAR(32.7 - 0.0321 * 314, 17 + 0.0179 * 314, 1e-3);
  for (double P = 0; P <= 600; P += 10) EXPECT_GT(KSerres(P), 0.0);
}

TEST(PneuMuscle, TabulatedForceMatchesTheTondulopezItWasComputedFrom) {
  std::vector<MusclePoint> points = {{1e5, 0.0},    {2.5e5, 0.06}, {4e5, 0.1},
                                     {5.5e5, 0.13}, {6e5, 0.2},    {3e5, 0.24}};
  auto loaded = loadText("Isometric.mo", isometricBench(points, "Table"));
  std::vector<std::string> vars;
  for (std::size_t i = 0; i < points.size(); ++i)
    vars.push_back("m" + std::to_string(i) + ".tension");
  TableSink table = run(*loaded, 0.01, 0.01, vars);
  // The shipped table samples the Tondu-Lopez fit with a = 13.44, b = 5.48 on a grid of
  // 1 bar x 2.5 % contraction: bilinear interpolation of a law linear in P and quadratic in
  // eps errs by at most h^2/8 |d2F/deps2| = 0.84 N at 6 bar.
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double ref = std::max(0.0, kPi * 1e-4 * points[i].pGauge *
                                   (13.44 * std::pow(1 - 1.446 * points[i].eps, 2) - 5.48));
    worst = std::max(worst, std::abs(table.last("m" + std::to_string(i) + ".tension") - ref));
  }
  report("muscle tabulated force vs Tondu-Lopez, max |error| in N", worst);
  EXPECT_LT(worst, 0.85);
}

// A muscle pulling a free mass from rest, in a closed chamber at 6 bar gauge.
std::string freeMuscle(const std::string& options, double mass) {
  std::ostringstream s;
  s << "model FreeMuscle\n"
    << "  Pneumo.Actuators.Muscle muscle(p_start = 701325" << options << ");\n"
    << "  Pneumo.Mechanics.Translational.Fixed fixed(s0 = 0);\n"
    << "  Pneumo.Mechanics.Translational.Mass load(m = " << mass << ", s_start = 0);\n"
    << "equation\n"
    << "  connect(fixed.flange, muscle.flange_a);\n"
    << "  connect(muscle.flange_b, load.flange_a);\n"
    << "end FreeMuscle;\n";
  return s.str();
}

TEST(PneuMuscle, ContractionStaysWithinTheStroke) {
  const double mass = 2.0;
  auto loaded = loadText("FreeMuscle.mo", freeMuscle("", mass));
  const double epsMax = loaded->parameter("muscle.data.eps_max");
  const double kStop = loaded->parameter("muscle.k_stop");
  const double L0 = loaded->parameter("muscle.L0");
  TableSink table =
      run(*loaded, 0.5, 1e-4, {"muscle.eps", "muscle.x_dot", "muscle.f_stop", "muscle.tension"});
  const std::vector<double>& eps = table.column("muscle.eps");
  double epsPeak = *std::max_element(eps.begin(), eps.end());
  double vPeak = 0, stopPeak = 0;
  for (double v : table.column("muscle.x_dot")) vPeak = std::max(vPeak, std::abs(v));
  for (double f : table.column("muscle.f_stop")) stopPeak = std::max(stopPeak, f);
  // An elastic stop of stiffness k stops a mass m arriving at v within v sqrt(m/k); damping only
  // shortens it
  double bound = epsMax + vPeak * std::sqrt(mass / kStop) / L0;
  report("free muscle: peak contraction (stroke " + std::to_string(epsMax) + ")", epsPeak);
  report("free muscle: elastic penetration bound", bound);
  EXPECT_GT(epsPeak, epsMax);  // the stop is reached ...
  EXPECT_LE(epsPeak, bound);   // ... and holds
  EXPECT_GT(stopPeak, 0.0);
  // Settled at the end of the stroke, where the Tondu-Lopez force vanishes
  EXPECT_NEAR(eps.back(), epsMax, 0.01);
  for (double t : table.column("muscle.tension")) EXPECT_GE(t, 0.0);
}

TEST(PneuMuscle, TensionIsNeverNegative) {
  // The muscle driven by a prescribed motion that contracts it beyond its stroke and back,
  // fast enough for the damper of the dynamic models to exceed the contractile force.
  for (const std::string model : {"TonduLopez", "ThreeElement", "ThreeElementSeedSet32"}) {
    std::ostringstream s;
    s << "model Drive \"Prescribed motion: contraction 0 to 30 % and back, twice a second\"\n"
      << "  Pneumo.Interfaces.Flange_b flange;\n"
      << "equation\n"
      << "  flange.s = -0.03*(1 - cos(4*3.14159265358979*time));\n"
      << "end Drive;\n"
      << "model Driven\n"
      << "  Pneumo.Actuators.Muscle muscle(p_start = 301325, thermo = "
         "Pneumo.Types.Thermo.Adiabatic,\n"
      << "    redeclare model ForceLaw = Pneumo.Actuators.ForceLaws." << model << ");\n"
      << "  Pneumo.Mechanics.Translational.Fixed fixed(s0 = 0);\n"
      << "  Drive drive;\n"
      << "equation\n"
      << "  connect(fixed.flange, muscle.flange_a);\n"
      << "  connect(muscle.flange_b, drive.flange);\n"
      << "end Driven;\n";
    auto loaded = loadText("Driven.mo", s.str());
    TableSink table =
        run(*loaded, 1.0, 1e-3, {"muscle.tension", "muscle.F_model", "muscle.eps", "muscle.p"});
    const auto& tension = table.column("muscle.tension");
    const auto& raw = table.column("muscle.F_model");
    double minTension = *std::min_element(tension.begin(), tension.end());
    double minRaw = *std::min_element(raw.begin(), raw.end());
    double clampError = 0;
    for (std::size_t i = 0; i < raw.size(); ++i)
      clampError = std::max(clampError, std::abs(tension[i] - std::max(raw[i], 0.0)));
    report("driven muscle (" + model + "): min tension, N", minTension);
    report("driven muscle (" + model + "): min unclamped model force, N", minRaw);
    EXPECT_GE(minTension, 0.0);
    // Beyond the stroke the static and three-element laws fall below zero (the seed's set
    // stays positive here: its negative stiffness and damping raise the force)
    if (model != "ThreeElementSeedSet32") {
      EXPECT_LT(minRaw, 0.0) << "the drive should push the model force below zero";
    }
    EXPECT_EQ(clampError, 0.0);
  }
}

// ---------------------------------------------------------------------------------------
// Valve

std::string valveBench(const std::string& command, double pStart, const std::string& valveMods,
                       double V = 1e-4) {
  std::ostringstream s;
  s.precision(17);
  s << "model ValveBench\n"
    << "  Pneumo.Sources.FixedPressure supply(p = 7e5);\n"
    << "  Pneumo.Sources.Atmosphere exhaust;\n"
    << "  Pneumo.Valves.ProportionalValve53As33 valve(" << valveMods << ");\n"
    << "  Pneumo.Chambers.Volume chamber(V = " << V << ", p_start = " << pStart << ");\n"
    << "equation\n"
    << "  connect(supply.port, valve.port_P);\n"
    << "  connect(valve.port_R, exhaust.port);\n"
    << "  connect(valve.port_A, chamber.ports[1]);\n"
    << "  valve.u = " << command << ";\n"
    << "end ValveBench;\n";
  return s.str();
}

TEST(PneuValve, ClosedAtFiveVoltsUpToLeakage) {
  // Without leakage nothing flows
  {
    auto loaded = loadText("ValveBench.mo", valveBench("5", 3e5, "leakage = 0"));
    TableSink table = run(*loaded, 1.0, 0.01, {"chamber.p", "chamber.m_flow"});
    double worst = 0;
    for (double m : table.column("chamber.m_flow")) worst = std::max(worst, std::abs(m));
    report("valve at 5 V, no leakage: max |m_flow|, kg/s", worst);
    EXPECT_EQ(worst, 0.0);
    EXPECT_EQ(table.last("chamber.p"), 3e5);
  }
  // With leakage the chamber drifts to where the two leak flows balance
  auto loaded = loadText("ValveBench.mo", valveBench("5", 3e5, "", 1e-6));
  const double C = loaded->parameter("valve.C"), b = loaded->parameter("valve.b");
  const double leak = loaded->parameter("valve.leakage");
  ASSERT_GT(leak, 0.0);
  const double Cl = leak * C;
  TableSink table = run(*loaded, 60.0, 0.1, {"chamber.p", "chamber.m_flow"});
  double bound = Cl * kRho0 * 7e5;  // choked flow through one leak path from the supply
  double worst = 0;
  for (double m : table.column("chamber.m_flow")) worst = std::max(worst, std::abs(m));
  double pEq = bisect(
      [&](double p) {
        return isoMassFlow(Cl, b, 0.5, 0.999, 7e5, p, kT0) -
               isoMassFlow(Cl, b, 0.5, 0.999, p, 101325, kT0);
      },
      101325, 7e5);
  double eEq = std::abs(table.last("chamber.p") - pEq) / pEq;
  report("valve at 5 V: max |m_flow| / choked leak flow", worst / bound);
  report("valve at 5 V: final p vs leak balance (" + std::to_string(pEq) + " Pa)", eEq);
  EXPECT_LE(worst, bound);
  EXPECT_LT(eEq, 1e-5);
}

TEST(PneuValve, TenVoltsFillsAndZeroVoltsVents) {
  for (bool fill : {true, false}) {
    auto loaded =
        loadText("ValveBench.mo", valveBench(fill ? "10" : "0", fill ? 1e5 : 7e5, "leakage = 0"));
    // At full command the spool starts (at rest) fully open: one ISO path of conductance C,
    // the other closed, so the chamber follows the isothermal tank closed form
    testref::TankParams q;
    q.V = 1e-4;
    q.C = loaded->parameter("valve.C");
    q.b = loaded->parameter("valve.b");
    q.pr_lam = loaded->parameter("valve.pathPA.pr_lam");
    q.p_start = fill ? 1e5 : 7e5;
    q.p_downstream_or_supply = fill ? 7e5 : 101325;
    TableSink table = run(*loaded, 1.0, 0.002, {"chamber.p", "valve.x"});
    double worst = 0;
    for (std::size_t i = 0; i < table.times().size(); ++i) {
      double t = table.times()[i];
      double ref = fill ? testref::chargePressure(q, t) : testref::dischargePressure(q, t);
      worst = std::max(worst, std::abs(table.column("chamber.p")[i] - ref) / ref);
    }
    report(std::string("valve at ") + (fill ? "10 V fills" : "0 V vents") +
               ": p vs isothermal closed form",
           worst);
    EXPECT_LT(worst, 1e-6);
    EXPECT_NEAR(table.last("chamber.p"), q.p_downstream_or_supply, 1.0);
    EXPECT_NEAR(table.last("valve.x"), fill ? 1.0 : -1.0, 1e-12);
  }
}

TEST(PneuValve, SpoolVelocityToleranceScalesWithTheSpoolFrequency) {
  // The spool velocity's nominal is 2 pi f_spool (a full stroke per 1/w), evaluated from the
  // parameters: IDA's absolute tolerance of v is atol * w, of x (unit 1) atol * 1
  for (double f : {125.0, 40.0}) {
    auto loaded =
        loadText("ValveBench.mo", valveBench("7.5", 3e5, "f_spool = " + std::to_string(f)));
    sim::DaeRun dae(loaded->model, sim::parameterValues(loaded->model, {}));
    const std::vector<double> tol = dae.absoluteTolerances(1e-5);
    int found = 0;
    for (int i = 0; i < dae.size(); ++i) {
      if (dae.variableName(i) == "valve.v") {
        EXPECT_NEAR(tol[static_cast<std::size_t>(i)], 1e-5 * 2 * kPi * f, 1e-12 * f);
        ++found;
      } else if (dae.variableName(i) == "valve.x") {
        EXPECT_DOUBLE_EQ(tol[static_cast<std::size_t>(i)], 1e-5);
        ++found;
      }
    }
    EXPECT_EQ(found, 2) << "valve.x and valve.v should be unknowns of the DAE";
  }
}

TEST(PneuValve, SpoolStepResponseMatchesSecondOrder) {
  // The spool starts at rest in the centre and the command is 7.5 V from t = 0
  const double t0 = 0.0, step = 0.5;
  auto loaded =
      loadText("ValveBench.mo", valveBench("7.5", 3e5, "steadyStart = false, x_start = 0"));
  const double w = 2 * kPi * loaded->parameter("valve.f_spool");
  const double zeta = loaded->parameter("valve.zeta");
  ASSERT_GT(zeta, 0.0);
  ASSERT_LT(zeta, 1.0);
  const double wd = w * std::sqrt(1 - zeta * zeta);
  auto xRef = [&](double t) {
    if (t < t0) return 0.0;
    double s = t - t0;
    return step *
           (1 - std::exp(-zeta * w * s) *
                    (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s)));
  };
  TableSink table = run(*loaded, 0.04, 1e-6, {"valve.x"}, 1e-10);
  const auto& x = table.column("valve.x");
  double e = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    e = std::max(e, std::abs(x[i] - xRef(table.times()[i])) / step);
  double peak = *std::max_element(x.begin(), x.end());
  double overshoot = (peak - step) / step;
  double overshootRef = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
  // 10-90 % rise time, from the output rows and from the closed form
  auto crossing = [&](double level) {
    for (std::size_t i = 1; i < x.size(); ++i) {
      if (x[i - 1] < level && x[i] >= level) {
        double f = (level - x[i - 1]) / (x[i] - x[i - 1]);
        return table.times()[i - 1] + f * (table.times()[i] - table.times()[i - 1]);
      }
    }
    return std::nan("");
  };
  double rise = crossing(0.9 * step) - crossing(0.1 * step);
  double tp = kPi / wd;  // the first peak, before which xRef rises monotonically
  auto refCross = [&](double level) {
    return bisect([&](double t) { return xRef(t) - level; }, t0, t0 + tp);
  };
  double riseRef = refCross(0.9 * step) - refCross(0.1 * step);
  report("spool step: max |x - x_ref| / step", e);
  report("spool step: overshoot, simulated", overshoot);
  report("spool step: overshoot, exp(-zeta pi / sqrt(1 - zeta^2))", overshootRef);
  report("spool step: 10-90 % rise time, simulated (s)", rise);
  report("spool step: 10-90 % rise time, second order (s)", riseRef);
  EXPECT_LT(e, 1e-6);
  EXPECT_NEAR(overshoot, overshootRef, 1e-4);
  EXPECT_NEAR(rise, riseRef, 1e-6);
}

// ---------------------------------------------------------------------------------------
// Supply

TEST(PneuSupply, CompressorTankHoldsItsPressureRange) {
  auto loaded = loadText("Supply.mo",
                         "model Supply\n"
                         "  Pneumo.Sources.CompressorTank supply(V = 0.002);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 consumer(C = 1e-9);\n"
                         "  Pneumo.Sources.Atmosphere atmosphere;\n"
                         "equation\n"
                         "  connect(supply.port, consumer.port_a);\n"
                         "  connect(consumer.port_b, atmosphere.port);\n"
                         "end Supply;\n");
  const double V = 0.002, pOn = loaded->parameter("supply.p_on"),
               pOff = loaded->parameter("supply.p_off");
  TableSink table = run(*loaded, 40.0, 0.01, {"supply.p", "supply.running"});
  const auto& p = table.column("supply.p");
  const auto& running = table.column("supply.running");
  double pMin = *std::min_element(p.begin(), p.end()), pMax = *std::max_element(p.begin(), p.end());
  int starts = 0;
  double firstStart = std::nan("");
  for (std::size_t i = 1; i < running.size(); ++i) {
    if (running[i] > 0.5 && running[i - 1] < 0.5) {
      if (starts == 0) firstStart = table.times()[i];
      ++starts;
    }
  }
  // First phase: the consumer alone drains the tank, choked: p = p_off exp(-t/tau)
  double tau = V / (kR * kT0 * 1e-9 * kRho0);
  double firstStartRef = tau * std::log(pOff / pOn);
  report("compressor tank: pressure range seen, bar", (pMax - pMin) / 1e5);
  report("compressor tank: first start time vs tau ln(p_off/p_on) (relative)",
         std::abs(firstStart - firstStartRef) / firstStartRef);
  EXPECT_GE(starts, 2);
  EXPECT_GT(pMin, pOn * (1 - 1e-6));
  EXPECT_LT(pMax, pOff * (1 + 1e-6));
  EXPECT_NEAR(firstStart, firstStartRef, 1e-5 * firstStartRef);
}

TEST(PneuSupply, ReliefValveLimitsThePressure) {
  // The pressure switch never stops the compressor: the relief valve must pass its delivery
  auto loaded = loadText("Relief.mo",
                         "model Relief\n"
                         "  Pneumo.Sources.CompressorTank supply(V = 0.001, p_off = 2e6, p_start = "
                         "9e5, running_start = true);\n"
                         "end Relief;\n");
  const double pr = loaded->parameter("supply.p_relief"),
               dpr = loaded->parameter("supply.dp_relief");
  const double Cr = loaded->parameter("supply.C_relief"),
               mdot = loaded->parameter("supply.m_flow_compressor");
  TableSink table = run(*loaded, 60.0, 0.1, {"supply.p", "supply.relief.m_flow"});
  // Steady state: the relief valve, choked, passes the delivery: u Cr rho0 p = mdot with u = (p -
  // pr)/dpr
  double pEq =
      bisect([&](double p) { return (p - pr) / dpr * Cr * kRho0 * p - mdot; }, pr, pr + dpr);
  double e = std::abs(table.last("supply.p") - pEq) / pEq;
  report("relief valve: steady pressure vs balance (" + std::to_string(pEq) + " Pa)", e);
  EXPECT_LT(e, 1e-6);
  EXPECT_NEAR(table.last("supply.relief.m_flow"), mdot, 1e-6 * mdot);
}

}  // namespace
}  // namespace pneumo
