// Pneumo.Lines.Hose (a line of N finite volumes on a staggered grid) through the whole
// pipeline, against independent references: the wave travel time L/c with the front width
// of the staggered grid's numerical dispersion, the doubling of a pressure step at a closed
// end, the telegraph equation's closed-form step response of a line with laminar friction
// (Heaviside's RL line), the friction laws evaluated here, Pneumo's Volume and the chamber's
// closed-form choked discharge for N = 1, mass and energy balances over a run, and the
// exponential wall heat transfer of a closed hose.
//
// Physical constants of the references are written here (air: R = 287.05 J/(kg K),
// kappa = 1.4); geometry is read back from the compiled model where the model derives it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

constexpr double kR = 287.05;
constexpr double kKappa = 1.4;
constexpr double kCv = kR / (kKappa - 1);
constexpr double kT0 = 293.15;
constexpr double kRho0 = 1.185;
constexpr double kPi = 3.14159265358979323846;
constexpr double kMu = 1.813e-5;  // the hose's default viscosity, checked in FrictionLaws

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

void report(const std::string& what, double value) {
  std::printf("[hose] %-70s %.4e\n", what.c_str(), value);
}

// A closed hose (port_b unconnected) whose port_a is switched at t = 0 to a reservoir dP
// above the hose's initial pressure p0.
std::string closedHoseWithStep(int n, double L, double d, double p0, double dP, bool friction) {
  std::ostringstream s;
  s.precision(17);
  s << "model HoseStep\n"
    << "  Pneumo.Sources.FixedPressure source(p = " << p0 + dP << ");\n"
    << "  Pneumo.Lines.Hose hose(N = " << n << ", L = " << L << ", d = " << d
    << ", useFriction = " << (friction ? "true" : "false") << ", p_start = " << p0 << ");\n"
    << "equation\n  connect(source.port, hose.port_a);\nend HoseStep;\n";
  return s.str();
}

// Front width (s) of a step after travelling x on the staggered grid: its dispersion
// omega = (2c/dx) sin(k dx/2) = c k (1 - (k dx)^2/24 + ...) turns the step into the integral
// of an Airy function of (x - c t)/alpha, alpha = (x dx^2/8)^(1/3); the width in time is
// alpha/c. The Airy step is 1 % at (x - ct)/alpha = 2.2 and 1/2 at -0.47.
double frontWidth(double x, double dx, double c) { return std::cbrt(x * dx * dx / 8) / c; }

// First output time at which column y exceeds level (linear interpolation between rows).
double crossing(const TableSink& t, const std::string& y, double level) {
  const auto& ts = t.times();
  const auto& v = t.column(y);
  for (std::size_t i = 1; i < ts.size(); ++i) {
    if (v[i - 1] < level && v[i] >= level)
      return ts[i - 1] + (ts[i] - ts[i - 1]) * (level - v[i - 1]) / (v[i] - v[i - 1]);
  }
  return NAN;
}

// Mean of column y (minus offset) over output times in [t0, t1].
double windowMean(const TableSink& t, const std::string& y, double t0, double t1,
                  double offset = 0) {
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    if (t.times()[i] >= t0 && t.times()[i] <= t1) {
      sum += t.column(y)[i] - offset;
      ++count;
    }
  }
  return count ? sum / count : NAN;
}

// The lossless hose: the far end stays at p0 until the wave arrives after L/c (up to the
// grid's front width), then jumps to p0 + 2 dP (the step reflected at the closed end) until
// the reflection from the reservoir end, inverted, comes back at 3 L/c.
TEST(PneuHose, FarEndOfAClosedHoseRisesAfterTheWaveTravelTimeAndDoubles) {
  const double L = 20, d = 4e-3, p0 = 1e5, dP = 100;
  const double c = std::sqrt(kKappa * kR * kT0), tWave = L / c;
  for (int n : {20, 50}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    auto loaded = loadText("HoseStep.mo", closedHoseWithStep(n, L, d, p0, dP, false));
    EXPECT_NEAR(loaded->parameter("hose.t_wave"), tWave, 1e-12 * tWave);
    const std::string far = "hose.p[" + std::to_string(n) + "]";
    TableSink table = run(*loaded, 3.5 * tWave, 2e-5, {far, "hose.m_total", "hose.m_flow[1]"});
    const double width = frontWidth(L, L / n, c);
    const double t1 = crossing(table, far, p0 + 0.01 * 2 * dP);
    const double tHalf = crossing(table, far, p0 + dP);
    report("N = " + std::to_string(n) + ": L/c (s)", tWave);
    report("N = " + std::to_string(n) + ": front width (x dx^2/8)^(1/3)/c (s)", width);
    report("N = " + std::to_string(n) + ": far end at 1 % of 2 dP, (t - L/c)/width",
           (t1 - tWave) / width);
    report("N = " + std::to_string(n) + ": far end at dP, (t - L/c)/width",
           (tHalf - tWave) / width);
    // Nothing before the front: the Airy precursor reaches 1 % only 2.2 widths ahead of L/c
    EXPECT_GT(t1, tWave - 3 * width);
    EXPECT_LT(t1, tWave);
    // Half the doubled step just behind L/c (Airy: 0.47 widths)
    EXPECT_GT(tHalf, tWave);
    EXPECT_LT(tHalf, tWave + width);
    EXPECT_LT(width, 0.1 * tWave);
    // Plateau 2 dP between the arrival and the return of the reservoir's inverted reflection
    // (averaged: the dispersive ringing behind the front oscillates about it)
    const double plateau = windowMean(table, far, tWave + 10 * width, 3 * tWave - 3 * width, p0);
    report("N = " + std::to_string(n) + ": plateau / (2 dP)", plateau / (2 * dP));
    EXPECT_NEAR(plateau / (2 * dP), 1.0, 0.01);
    // Mass: what entered at port_a is the gain of the segments' mass (trapezoid of the output)
    double inflow = 0;
    const auto& ts = table.times();
    const auto& mf = table.column("hose.m_flow[1]");
    for (std::size_t i = 1; i < ts.size(); ++i)
      inflow += 0.5 * (mf[i] + mf[i - 1]) * (ts[i] - ts[i - 1]);
    const double gain = table.last("hose.m_total") - table.column("hose.m_total").front();
    report("N = " + std::to_string(n) + ": |mass gain - inflow| / gain",
           std::abs(gain - inflow) / gain);
    EXPECT_NEAR(gain, inflow, 2e-3 * gain);
  }
}

// Step response of a semi-infinite line with linear (Poiseuille) friction: the telegraph
// equation p_tt + r p_t = c^2 p_xx, r = 32 mu/(rho d^2), with p(0, t) = dP H(t) has (Heaviside's
// RL line: the inverse Laplace transform of dP exp(-(x/c) sqrt(s (s + r)))/s)
//   p(x, t) = dP H(t - x/c) [exp(-a x/c) + a x/c int_{x/c}^t exp(-a s) I1(a q)/q ds],
//   q = sqrt(s^2 - (x/c)^2), a = r/2.
double telegraphStep(double x, double t, double c, double r, double dP) {
  const double t0 = x / c, a = r / 2;
  if (t <= t0) return 0;
  // s = t0 cosh(u) removes the square root at the lower end; Simpson's rule
  const int n = 400;
  const double uMax = std::acosh(t / t0), h = uMax / n;
  double integral = 0;
  for (int j = 0; j <= n; ++j) {
    const double u = j * h, s = t0 * std::cosh(u), q = t0 * std::sinh(u);
    const double bessel = q > 0 ? std::cyl_bessel_i(1.0, a * q) / q : a / 2;
    const double f = std::exp(-a * s) * bessel * q;  // ds = t0 sinh(u) du = q du
    integral += (j == 0 || j == n ? 1 : (j % 2 ? 4 : 2)) * f;
  }
  integral *= h / 3;
  return dP * (std::exp(-a * t0) + a * t0 * integral);
}

// The hose with laminar friction (Re < 2000 throughout: lambda Re = 64 is Poiseuille's linear
// law) against the telegraph equation; the closed end doubles the semi-infinite line's response
// (an image source at 2L) until 3 L/c.
TEST(PneuHose, LaminarLossyHoseFollowsTheTelegraphEquation) {
  const double L = 20, d = 4e-3, p0 = 1e5, dP = 100;
  const int n = 50;
  const double c = std::sqrt(kKappa * kR * kT0), tWave = L / c, dx = L / n;
  const double rho = p0 / (kR * kT0), r = 32 * kMu / (rho * d * d);
  auto loaded = loadText("HoseStep.mo", closedHoseWithStep(n, L, d, p0, dP, true));
  TableSink table = run(*loaded, 3 * tWave, 2e-5, {"hose.p[50]", "hose.Re[1]"});
  const double width = frontWidth(L, dx, c);
  double reMax = 0;
  for (double re : table.column("hose.Re[1]")) reMax = std::max(reMax, re);
  report("lossy hose: largest Re at port_a", reMax);
  EXPECT_LT(reMax, 2000);
  // The far node sits dx/2 before the wall: incident at L - dx/2, image at L + dx/2
  auto reference = [&](double t) {
    return telegraphStep(L - dx / 2, t, c, r, dP) + telegraphStep(L + dx / 2, t, c, r, dP);
  };
  // Friction alone takes the jump at the front down to 2 dP exp(-a L/c)
  report("lossy hose: front attenuation exp(-r L/(2c))", std::exp(-r * tWave / 2));
  EXPECT_LT(std::exp(-r * tWave / 2), 0.5);
  // Window means behind the front (the ringing of the dispersed front averages out)
  double worst = 0;
  const double window = 5 * width;
  for (double t0 = tWave + 3 * width; t0 + window <= 3 * tWave - 2 * width; t0 += window) {
    double hose = windowMean(table, "hose.p[50]", t0, t0 + window, p0);
    double sum = 0;
    int count = 0;
    for (double t : table.times()) {
      if (t >= t0 && t <= t0 + window) {
        sum += reference(t);
        ++count;
      }
    }
    worst = std::max(worst, std::abs(hose - sum / count) / (2 * dP));
  }
  report("lossy hose: worst window mean |p - telegraph| / (2 dP)", worst);
  EXPECT_LT(worst, 0.02);
}

// lambda*Re of the hose's friction function against 64 (laminar) and Haaland's formula
// (turbulent) evaluated here, and the blend between them within the two.
TEST(PneuHose, FrictionLaws) {
  auto loaded =
      loadText("FrictionProbe.mo",
               "model FrictionProbe\n"
               "  parameter Real lamRe = Pneumo.Lines.frictionFactorTimesRe(500, 0);\n"
               "  parameter Real zeroRe = Pneumo.Lines.frictionFactorTimesRe(0, 0);\n"
               "  parameter Real smooth1e5 = Pneumo.Lines.frictionFactorTimesRe(1e5, 0)/1e5;\n"
               "  parameter Real rough1e5 = Pneumo.Lines.frictionFactorTimesRe(1e5, 1e-3)/1e5;\n"
               "  parameter Real mid = Pneumo.Lines.frictionFactorTimesRe(3000, 0);\n"
               "  Pneumo.Lines.Hose hose(N = 1);\n"
               "  parameter Real mu = hose.mu;\n"
               "end FrictionProbe;\n");
  auto haaland = [](double re, double rel) {
    double v = -1.8 * std::log10(std::pow(rel / 3.7, 1.11) + 6.9 / re);
    return 1 / (v * v);
  };
  EXPECT_DOUBLE_EQ(loaded->parameter("lamRe"), 64);
  EXPECT_DOUBLE_EQ(loaded->parameter("zeroRe"), 64);
  EXPECT_NEAR(loaded->parameter("smooth1e5"), haaland(1e5, 0), 1e-12);
  EXPECT_NEAR(loaded->parameter("rough1e5"), haaland(1e5, 1e-3), 1e-12);
  // Blasius for a smooth tube at 1e5: 0.316 Re^-0.25 = 0.01777, Haaland within 3 %
  EXPECT_NEAR(loaded->parameter("smooth1e5"), 0.316 * std::pow(1e5, -0.25), 0.03 * 0.01777);
  // Midway through the transition the smoothstep weight is 1/2
  EXPECT_NEAR(loaded->parameter("mid"), 0.5 * 64 + 0.5 * haaland(3000, 0) * 3000, 1e-9);
  EXPECT_DOUBLE_EQ(loaded->parameter("mu"), kMu);
}

// N = 1: one volume pi d^2/4 L; filled through an orifice at port_b (port_a closed) it is
// Pneumo's adiabatic Volume of that size filled through the same orifice.
TEST(PneuHose, SingleSegmentChargesAsTheAdiabaticVolume) {
  auto loaded = loadText("HoseOne.mo",
                         "model HoseOne\n"
                         "  Pneumo.Sources.FixedPressure src(p = 6e5);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 o1(C = 4e-9, b = 0.3);\n"
                         "  Pneumo.Lines.Hose hose(N = 1, L = 1, d = 0.01, p_start = 1e5);\n"
                         "  Pneumo.Sources.FixedPressure src2(p = 6e5);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 o2(C = 4e-9, b = 0.3);\n"
                         "  Pneumo.Chambers.Volume vol(V = 3.14159265358979323846*0.01^2/4*1, "
                         "thermo = Pneumo.Types.Thermo.Adiabatic, p_start = 1e5);\n"
                         "equation\n"
                         "  connect(src.port, o1.port_a);\n"
                         "  connect(o1.port_b, hose.port_b);\n"
                         "  connect(src2.port, o2.port_a);\n"
                         "  connect(o2.port_b, vol.ports[1]);\n"
                         "end HoseOne;\n");
  EXPECT_NEAR(loaded->parameter("hose.V_seg"), kPi * 0.01 * 0.01 / 4, 1e-15);
  TableSink table = run(*loaded, 0.5, 1e-3, {"hose.p[1]", "vol.p", "hose.T[1]", "vol.T"});
  double ep = 0, eT = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    ep = std::max(ep, std::abs(table.column("hose.p[1]")[i] - table.column("vol.p")[i]) /
                          table.column("vol.p")[i]);
    eT = std::max(eT, std::abs(table.column("hose.T[1]")[i] - table.column("vol.T")[i]) /
                          table.column("vol.T")[i]);
  }
  report("N = 1 charge: max |p_hose - p_volume| / p", ep);
  report("N = 1 charge: max |T_hose - T_volume| / T", eT);
  EXPECT_GT(table.last("vol.p"), 5e5);
  EXPECT_LT(ep, 1e-6);
  EXPECT_LT(eT, 1e-6);
}

// N = 1 blown down through a choked orifice at port_b: the chamber's closed form
// p = ps (1 + q a sqrt(Ts) t)^(-1/q), q = (k-1)/(2k), a = k R C rho0 sqrt(T0)/V.
TEST(PneuHose, SingleSegmentDischargeMatchesTheChokedClosedForm) {
  const double L = 1, d = 0.01, ps = 6e5, Ts = 293.15, C = 4e-9, b = 0.3, pa = 101325;
  auto loaded = loadText("HoseBlow.mo",
                         "model HoseBlow\n"
                         "  Pneumo.Lines.Hose hose(N = 1, L = 1, d = 0.01, p_start = 6e5);\n"
                         "  Pneumo.Restrictions.OrificeISO6358 o(C = 4e-9, b = 0.3);\n"
                         "  Pneumo.Sources.Atmosphere atm;\n"
                         "equation\n"
                         "  connect(hose.port_b, o.port_a);\n"
                         "  connect(o.port_b, atm.port);\n"
                         "end HoseBlow;\n");
  const double V = kPi * d * d / 4 * L, k = kKappa;
  const double q = (k - 1) / (2 * k), a = k * kR * C * kRho0 * std::sqrt(kT0) / V;
  const double tChokedEnd = (std::pow(pa / b / ps, -q) - 1) / (q * a * std::sqrt(Ts));
  TableSink table = run(*loaded, tChokedEnd, tChokedEnd / 200, {"hose.p[1]"});
  double e = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    const double pRef = ps * std::pow(1 + q * a * std::sqrt(Ts) * table.times()[i], -1 / q);
    e = std::max(e, std::abs(table.column("hose.p[1]")[i] - pRef) / pRef);
  }
  report("N = 1 choked discharge: max |p - closed form| / p", e);
  EXPECT_GT(tChokedEnd, 0.05);
  EXPECT_LT(e, 1e-6);
}

// A supply at 320 K fills a 0.1 l adiabatic volume through an orifice, the hose (N = 10,
// adiabatic) between them; integrators written in the model add up the mass and the enthalpy
// that cross the hose's ends, from the connectors' own variables.
TEST(PneuHose, MassAndEnergyBalanceOverARun) {
  auto loaded = loadText(
      "HoseBalance.mo",
      "model HoseBalance\n"
      "  Pneumo.Sources.FixedPressure supply(p = 6e5, T = 320);\n"
      "  Pneumo.Restrictions.OrificeISO6358 valve(C = 1e-8, b = 0.3);\n"
      "  Pneumo.Lines.Hose hose(N = 10, L = 2, d = 4e-3, p_start = 1e5);\n"
      "  Pneumo.Chambers.Volume muscle(V = 1e-4, thermo = Pneumo.Types.Thermo.Adiabatic, "
      "p_start = 1e5);\n"
      "  Real M_in(start = 0, fixed = true);\n"
      "  Real E_in(start = 0, fixed = true);\n"
      "equation\n"
      "  connect(supply.port, valve.port_a);\n"
      "  connect(valve.port_b, hose.port_b);\n"
      "  connect(hose.port_a, muscle.ports[1]);\n"
      "  der(M_in) = hose.port_a.m_flow + hose.port_b.m_flow;\n"
      "  der(E_in) = noEvent(if hose.port_a.m_flow > 0 then "
      "hose.port_a.m_flow*muscle.ports[1].h_outflow "
      "else hose.port_a.m_flow*hose.port_a.h_outflow)\n"
      "    + noEvent(if hose.port_b.m_flow > 0 then hose.port_b.m_flow*valve.port_b.h_outflow "
      "else hose.port_b.m_flow*hose.port_b.h_outflow);\n"
      "end HoseBalance;\n");
  TableSink table = run(*loaded, 0.5, 1e-3,
                        {"hose.m_total", "hose.U_total", "M_in", "E_in", "muscle.p", "hose.T[10]"});
  const double m0 = table.column("hose.m_total").front(), U0 = table.column("hose.U_total").front();
  double eM = 0, eE = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    eM =
        std::max(eM, std::abs(table.column("hose.m_total")[i] - m0 - table.column("M_in")[i]) / m0);
    eE =
        std::max(eE, std::abs(table.column("hose.U_total")[i] - U0 - table.column("E_in")[i]) / U0);
  }
  report("hose balance: max |m - m0 - mass in| / m0", eM);
  report("hose balance: max |U - U0 - enthalpy in| / U0", eE);
  EXPECT_GT(table.last("muscle.p"), 4e5);
  EXPECT_LT(eM, 1e-6);
  EXPECT_LT(eE, 1e-6);
  EXPECT_NEAR(U0, m0 * kCv * kT0, 1e-9 * U0);
}

// A closed hose (both ports unconnected) at 350 K in a 293.15 K wall: constant mass and volume
// in every segment, so each relaxes as T_wall + (T_start - T_wall) exp(-t/tau), tau = m cv/(h A).
TEST(PneuHose, WallHeatTransferRelaxesExponentially) {
  auto loaded =
      loadText("HoseHeat.mo",
               "model HoseHeat\n"
               "  Pneumo.Lines.Hose hose(N = 4, L = 1, d = 4e-3, p_start = 3e5, T_start = 350, "
               "T_wall = 293.15, h_wall = 25);\n"
               "end HoseHeat;\n");
  const double d = 4e-3, dx = 0.25, h = 25, Tw = 293.15, Ts = 350, ps = 3e5;
  const double m = ps * kPi * d * d / 4 * dx / (kR * Ts), tau = m * kCv / (h * kPi * d * dx);
  TableSink table = run(*loaded, 3 * tau, tau / 100, {"hose.T[1]", "hose.T[4]", "hose.p[4]"});
  double e = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    const double ref = Tw + (Ts - Tw) * std::exp(-table.times()[i] / tau);
    for (const char* y : {"hose.T[1]", "hose.T[4]"})
      e = std::max(e, std::abs(table.column(y)[i] - ref) / (Ts - Tw));
  }
  report("wall heat transfer: tau (s)", tau);
  report("wall heat transfer: max |T - exponential| / (T_start - T_wall)", e);
  EXPECT_LT(e, 1e-6);
  // Closed and rigid: p/T stays p_start/T_start
  EXPECT_NEAR(table.last("hose.p[4]") / table.last("hose.T[4]"), ps / Ts, 1e-6 * ps / Ts);
}

// The medium is replaceable: with helium's constants (R = 2077.1 J/(kg K), kappa = 1.667) the
// same step arrives after L/c_He, c_He = sqrt(kappa R T) = 1007 m/s, and the mass is p V/(R T).
// The sources take air's cp (they are not Medium-aware yet): the reservoir's T is chosen so that
// its enthalpy cp_air T is helium's at 293.15 K.
TEST(PneuHose, ReplaceableMediumSetsTheWaveSpeed) {
  auto loaded =
      loadText("HeliumStep.mo",
               "model HeliumStep\n"
               "  package Helium \"Air's structure with helium's constants\"\n"
               "    extends Pneumo.Media.Air(R = 2077.1, kappa = 1.667);\n"
               "  end Helium;\n"
               "  Pneumo.Sources.FixedPressure source(p = 1.001e5, T = "
               "293.15*Helium.cp/Pneumo.Media.Air.cp);\n"
               "  Pneumo.Lines.Hose hose(redeclare package Medium = Helium, N = 50, L = 20, "
               "useFriction = false, p_start = 1e5);\n"
               "equation\n"
               "  connect(source.port, hose.port_a);\n"
               "end HeliumStep;\n");
  const double R = 2077.1, kappa = 1.667, L = 20, p0 = 1e5, dP = 100;
  const double c = std::sqrt(kappa * R * kT0), tWave = L / c;
  EXPECT_NEAR(loaded->parameter("hose.t_wave"), tWave, 1e-12 * tWave);
  TableSink table = run(*loaded, 1.5 * tWave, 1e-5, {"hose.p[50]", "hose.m_total"});
  const double width = frontWidth(L, L / 50, c), tHalf = crossing(table, "hose.p[50]", p0 + dP);
  report("helium: far end at dP, (t - L/c)/width", (tHalf - tWave) / width);
  EXPECT_GT(tHalf, tWave);
  EXPECT_LT(tHalf, tWave + width);
  const double mass = p0 * kPi * 4e-3 * 4e-3 / 4 * L / (R * kT0);
  EXPECT_NEAR(table.column("hose.m_total").front(), mass, 1e-12 * mass);
}

}  // namespace
}  // namespace pneumo
