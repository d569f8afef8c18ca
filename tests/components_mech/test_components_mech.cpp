// The mechanics, sensors and signal sources of the component library (Pneumo.Mechanics,
// Pneumo.Sensors, Pneumo.Blocks), simulated through the whole pipeline and compared with
// independent references: closed forms, elliptic integrals computed here, and hand
// calculations from the published anthropometric numbers (Winter, Table 4.1), never with
// pneumo's own earlier output.
//
// Small models are written inline; the examples under examples/mechanics/ are loaded from
// their files. Tolerances are stated at each check, with the reason for their size.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "tests/support/table_sink.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

constexpr double kPi = std::numbers::pi;
// Standard gravity, the Shank's default (Pneumo.Constants.g_n).
constexpr double kG = 9.80665;

// Winter, Biomechanics and Motor Control of Human Movement, Table 4.1, for a 1.8 m, 75 kg
// person: foot and leg together, segment length of the leg (knee to ankle).
struct Winter {
  double M = 75.0, H = 1.8;
  double m() const { return 0.061 * M; }
  double L() const { return 0.246 * H; }
  double lCom() const { return 0.606 * L(); }
  double J() const { return m() * std::pow(0.735 * L(), 2); }
};

std::string examplePath(const std::string& relative) {
  return std::string(PNEUMO_SOURCE_DIR) + "/examples/" + relative;
}

// Every output row, column by column.
using testing::TableSink;

// A compiled model, the sources its locations point into, and its parameter values.
struct Loaded {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
  std::map<std::string, double> parameters;

  double parameter(const std::string& name) const {
    auto it = parameters.find(name);
    if (it == parameters.end())
      throw std::out_of_range("the model has no parameter '" + name + "'");
    return it->second;
  }
};

void readParameters(Loaded& loaded,
                    const std::vector<std::pair<std::string, double>>& overrides = {}) {
  std::vector<double> values = sim::parameterValues(loaded.model, overrides);
  loaded.parameters.clear();
  for (std::size_t slot = 0; slot < values.size(); ++slot) {
    loaded.parameters[loaded.model.flat.variables[loaded.model.parameterVar[slot]].name] =
        values[slot];
  }
}

std::unique_ptr<Loaded> loadFile(const std::string& path) {
  auto loaded = std::make_unique<Loaded>();
  loaded->model = structure::compileStructure(flattenFile(*loaded->sources, path, LoadOptions{}));
  readParameters(*loaded);
  return loaded;
}

std::unique_ptr<Loaded> loadText(const std::string& name, const std::string& text) {
  auto loaded = std::make_unique<Loaded>();
  loaded->model = structure::compileStructure(flattenText(*loaded->sources, name, text, LoadOptions{}));
  readParameters(*loaded);
  return loaded;
}

struct RunOptions {
  double stop = 1.0, interval = 1e-3, rtol = 1e-9;
  std::vector<std::pair<std::string, double>> overrides;
};

TableSink run(const Loaded& loaded, const RunOptions& o, std::vector<std::string> vars) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = o.stop;
  options.interval = o.interval;
  options.rtol = o.rtol;
  options.overrides = o.overrides;
  options.vars = std::move(vars);
  TableSink sink;
  sim::simulate(loaded.model, options, sink);
  return sink;
}

// Times at which a column crosses zero downwards, by linear interpolation between rows.
std::vector<double> downwardZeroCrossings(const TableSink& t, const std::string& name) {
  const std::vector<double>& x = t.column(name);
  std::vector<double> out;
  for (std::size_t i = 1; i < x.size(); ++i) {
    if (x[i - 1] > 0 && x[i] <= 0 && t.times()[i] > t.times()[i - 1]) {
      out.push_back(t.times()[i - 1] + (t.times()[i] - t.times()[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
    }
  }
  return out;
}

// Mean period from the first to the last downward zero crossing.
double meanPeriod(const std::vector<double>& crossings) {
  if (crossings.size() < 2) return 0.0;
  return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

// Complete elliptic integral of the first kind K(k), by the arithmetic-geometric mean.
double ellipticK(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 60 && std::abs(a - b) > 1e-16 * a; ++i) {
    double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2.0 * a);
}

// Incomplete elliptic integral F(psi, k) = int_0^psi dt / sqrt(1 - k^2 sin^2 t), by composite
// Gauss-Legendre quadrature (5 points on 200 panels: smooth integrand, error far below 1e-14).
double ellipticF(double psi, double k) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                              0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                              0.4786286704993665, 0.2369268850561891};
  const int panels = 200;
  double h = psi / panels, sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    double mid = (p + 0.5) * h;
    for (int q = 0; q < 5; ++q) {
      double s = std::sin(mid + 0.5 * h * x[q]);
      sum += w[q] * 0.5 * h / std::sqrt(1.0 - k * k * s * s);
    }
  }
  return sum;
}

// Value of a column at the last row stamped at or before t (right limit at an event).
double valueAt(const TableSink& table, const std::string& name, double t) {
  const std::vector<double>& c = table.column(name);
  std::size_t best = 0;
  for (std::size_t i = 0; i < table.times().size(); ++i) {
    if (table.times()[i] <= t + 1e-12) best = i;
  }
  return c[best];
}

// ---------------------------------------------------------------------------------------------
// Shank: inertia and gravity from Winter's table, the passive pendulum.

TEST(Shank, ParametersFollowWintersTable) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankPendulum.mo"));
  Winter w;
  // Hand calculation: m = 4.575 kg, L = 0.4428 m, l_com = 0.26834 m, J = 0.48460 kg.m2.
  EXPECT_NEAR(w.m(), 4.575, 1e-12);
  EXPECT_NEAR(w.L(), 0.4428, 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.m"), w.m(), 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.L"), w.L(), 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.l_com"), w.lCom(), 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.J"), w.J(), 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.J"), 0.484597312, 1e-9);
  // Gravity torque of the horizontal shank: about 12 N.m (docs/physics.md, Mechanics of the rig).
  EXPECT_NEAR(loaded->parameter("shank.mgl"), w.m() * w.lCom() * kG, 1e-12);
  EXPECT_NEAR(loaded->parameter("shank.mgl"), 12.039044, 1e-6);
  // The radius of gyration about the knee agrees with the one about the centre of mass
  // (0.416 L) by the parallel-axis theorem, to the table's three digits.
  EXPECT_NEAR(std::sqrt(0.416 * 0.416 + 0.606 * 0.606), 0.735, 5e-4);
}

TEST(Shank, GravityTorqueSignAndMagnitudeAtSeveralAngles) {
  const std::string text =
      "model Probe\n"
      "  Pneumo.Mechanics.Shank shank(m_load = 2);\n"
      "end Probe;\n";
  std::unique_ptr<Loaded> loaded = loadText("Probe.mo", text);
  Winter w;
  const double mLoad = 2.0;
  // Hand calculation: (m l_com + m_load L) g = (1.22764 + 0.8856) kg.m * g = 20.7238 N.m.
  const double mgl = (w.m() * w.lCom() + mLoad * w.L()) * kG;
  const double J = w.J() + mLoad * w.L() * w.L();
  EXPECT_NEAR(mgl, 20.723813, 1e-6);
  EXPECT_NEAR(loaded->parameter("shank.J"), J, 1e-12);
  struct Case {
    double thetaDown, theta, expected;
  };
  const double deg = kPi / 180;
  // Thigh vertical (theta_down = 0): gravity extends the knee, -mgl sin(theta).
  // Seated, thigh horizontal (theta_down = 90 deg): gravity flexes it, +mgl cos(theta).
  const std::vector<Case> cases = {
      {0, 0, 0},
      {0, 30 * deg, -mgl * 0.5},
      {0, 60 * deg, -mgl * std::sqrt(3.0) / 2},
      {0, 90 * deg, -mgl},
      {0, 120 * deg, -mgl * std::sqrt(3.0) / 2},
      {90 * deg, 0, mgl},
      {90 * deg, 45 * deg, mgl * std::sqrt(0.5)},
      {90 * deg, 90 * deg, 0},
  };
  for (const Case& c : cases) {
    RunOptions o;
    o.stop = 1e-3;
    o.interval = 1e-3;
    o.overrides = {{"shank.theta_down", c.thetaDown}, {"shank.phi_start", c.theta}};
    TableSink t = run(*loaded, o, {"shank.tau_gravity", "shank.a"});
    const double tau = t.column("shank.tau_gravity").front();
    EXPECT_NEAR(tau, c.expected, 1e-12 * mgl)
        << "theta_down " << c.thetaDown << ", theta " << c.theta;
    if (c.expected != 0) {
      EXPECT_EQ(std::signbit(tau), std::signbit(c.expected));
    }
    // Released at rest, the shank starts with angular acceleration tau/J.
    EXPECT_NEAR(t.column("shank.a").front(), c.expected / J, 1e-12 * mgl / J);
  }
}

TEST(Shank, SmallAnglePeriodMatchesTheAnalyticValue) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankPendulum.mo"));
  Winter w;
  const double omega = std::sqrt(w.m() * w.lCom() * kG / w.J());
  const double T0 = 2 * kPi / omega;  // 1.26059 s
  EXPECT_NEAR(T0, 1.2605915, 1e-6);
  // 0.01 rad: the exact period exceeds T0 by theta0^2/16 = 6.3e-6 (relative).
  const double theta0 = 0.01;
  RunOptions o;
  o.stop = 10.5;
  o.overrides = {{"shank.phi_start", theta0}};
  TableSink t = run(*loaded, o, {"shank.phi"});
  std::vector<double> crossings = downwardZeroCrossings(t, "shank.phi");
  ASSERT_GE(crossings.size(), 8u);
  const double T = meanPeriod(crossings);
  std::printf("[mech] shank small-angle period %.9f s, analytic %.9f s, relative %.2e\n", T, T0,
              T / T0 - 1);
  // Against the small-angle value: within the amplitude correction plus 1e-6.
  EXPECT_NEAR(T / T0 - 1, 0.0, theta0 * theta0 / 16 + 1e-6);
  // Against the exact period: 1e-6 (integration at rtol 1e-9, crossings interpolated on 1 ms).
  EXPECT_NEAR(T, 4 / omega * ellipticK(std::sin(theta0 / 2)), 1e-6 * T0);
  // The first downward crossing is a quarter period after the release.
  EXPECT_NEAR(crossings.front(), T0 / 4, 1e-5 * T0);
}

TEST(Shank, LargeAmplitudePeriodMatchesTheEllipticIntegral) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankPendulum.mo"));
  Winter w;
  const double mgl = w.m() * w.lCom() * kG, J = w.J();
  const double omega = std::sqrt(mgl / J);
  for (double deg : {30.0, 80.0}) {
    const double theta0 = deg * kPi / 180;
    const double exact = 4 / omega * ellipticK(std::sin(theta0 / 2));
    RunOptions o;
    o.stop = 10.5;
    o.overrides = {{"shank.phi_start", theta0}};
    TableSink t = run(*loaded, o, {"shank.phi", "shank.w"});
    std::vector<double> crossings = downwardZeroCrossings(t, "shank.phi");
    ASSERT_GE(crossings.size(), 7u);
    const double T = meanPeriod(crossings);
    std::printf(
        "[mech] shank period at %.0f deg: %.9f s, elliptic %.9f s (%.4f T0), relative %.2e\n", deg,
        T, exact, exact * omega / (2 * kPi), T / exact - 1);
    EXPECT_NEAR(T / exact - 1, 0.0, 1e-6) << deg << " deg";
    // The small-angle value is measurably wrong here: 1.7 % at 30 deg, 13 % at 80 deg.
    EXPECT_GT(T * omega / (2 * kPi) - 1, 0.01);
    // No friction: the energy J w^2/2 + mgl (1 - cos(theta)) is conserved.
    const std::vector<double>& phi = t.column("shank.phi");
    const std::vector<double>& wv = t.column("shank.w");
    const double E0 = mgl * (1 - std::cos(theta0));
    double drift = 0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      drift = std::max(drift,
                       std::abs(0.5 * J * wv[i] * wv[i] + mgl * (1 - std::cos(phi[i])) - E0) / E0);
    }
    std::printf("[mech] shank energy drift at %.0f deg over 10.5 s: %.2e\n", deg, drift);
    EXPECT_LT(drift, 1e-6) << deg << " deg";
  }
}

TEST(Shank, LoadMassSlowsThePendulumAsTheHandCalculationSays) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankPendulum.mo"));
  Winter w;
  for (double mLoad : {1.0, 4.0}) {
    const double J = w.J() + mLoad * w.L() * w.L();
    const double mgl = (w.m() * w.lCom() + mLoad * w.L()) * kG;
    const double theta0 = 0.3;
    const double exact = 4 * std::sqrt(J / mgl) * ellipticK(std::sin(theta0 / 2));
    RunOptions o;
    o.stop = 8;
    o.overrides = {{"shank.phi_start", theta0}, {"shank.m_load", mLoad}};
    TableSink t = run(*loaded, o, {"shank.phi"});
    const double T = meanPeriod(downwardZeroCrossings(t, "shank.phi"));
    std::printf("[mech] shank period with %.0f kg load: %.9f s, elliptic %.9f s\n", mLoad, T,
                exact);
    EXPECT_NEAR(T / exact - 1, 0.0, 1e-6) << mLoad << " kg";
  }
}

TEST(Shank, ViscousJointFrictionDecaysAsTheLinearisedClosedForm) {
  const std::string text =
      "model Damped\n"
      "  Pneumo.Mechanics.Shank shank(phi_start = 0.005, d = 0.3);\n"
      "end Damped;\n";
  std::unique_ptr<Loaded> loaded = loadText("Damped.mo", text);
  Winter w;
  const double J = w.J(), k = w.m() * w.lCom() * kG, d = 0.3, x0 = 0.005;
  const double w0 = std::sqrt(k / J), zeta = d / (2 * std::sqrt(k * J)),
               wd = w0 * std::sqrt(1 - zeta * zeta);
  auto x = [&](double t) {
    return x0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
  };
  RunOptions o;
  o.stop = 5;
  TableSink t = run(*loaded, o, {"shank.phi", "shank.tau_friction", "shank.w"});
  const std::vector<double>& phi = t.column("shank.phi");
  double worst = 0;
  for (std::size_t i = 0; i < phi.size(); ++i)
    worst = std::max(worst, std::abs(phi[i] - x(t.times()[i])));
  // sin(theta) = theta - theta^3/6: at 5 mrad the nonlinearity is 4e-6 relative, and it
  // accumulates a phase error of the same order per period.
  std::printf("[mech] damped shank vs linear closed form: max error %.2e rad (x0 = %.0e)\n", worst,
              x0);
  EXPECT_LT(worst, 1e-4 * x0);
  // Friction opposes the motion: tau_friction = d w.
  const std::vector<double>& tf = t.column("shank.tau_friction");
  const std::vector<double>& wv = t.column("shank.w");
  for (std::size_t i = 0; i < tf.size(); ++i) EXPECT_NEAR(tf[i], d * wv[i], 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Cable and pulley: pulls only, goes slack, turns the pulley with r T.

TEST(CablePulley, ASlackCableNeverPushes) {
  // The cable end is pushed towards the pulley: the cable goes slack at once and the shank,
  // hanging at rest, must not move at all.
  const std::string text =
      "model Push\n"
      "  Pneumo.Mechanics.Shank shank;\n"
      "  Pneumo.Mechanics.CablePulley cable(s_taut = 0);\n"
      "  Pneumo.Mechanics.Translational.Mass tip(m = 0.1);\n"
      "  Pneumo.Mechanics.Translational.Force push;\n"
      "  Pneumo.Blocks.Constant f(k = 5);\n"
      "equation\n"
      "  connect(f.y, push.f);\n"
      "  connect(push.flange, tip.flange_a);\n"
      "  connect(tip.flange_b, cable.flange_a);\n"
      "  connect(cable.flange_b, shank.flange);\n"
      "end Push;\n";
  std::unique_ptr<Loaded> loaded = loadText("Push.mo", text);
  RunOptions o;
  o.stop = 1;
  TableSink t = run(*loaded, o, {"cable.tension", "cable.stretch", "shank.phi", "tip.s"});
  const std::vector<double>& T = t.column("cable.tension");
  const std::vector<double>& s = t.column("tip.s");
  for (std::size_t i = 0; i < T.size(); ++i) {
    EXPECT_EQ(T[i], 0.0) << "t = " << t.times()[i];
    // Zero up to rounding: index reduction differentiates the cable's stretch relation.
    EXPECT_NEAR(t.column("shank.phi")[i], 0.0, 1e-15) << "t = " << t.times()[i];
    // The end flies freely: s = F t^2 / (2 m).
    EXPECT_NEAR(s[i], 5 * t.times()[i] * t.times()[i] / 0.2, 1e-8);
  }
  EXPECT_LT(t.column("cable.stretch").back(), -1.0);
}

TEST(CablePulley, PullingTurnsThePulleyInItsSenseWithTorqueRTimesTension) {
  // A constant 200 N pull on the cable end holds the shank where r T = mgl sin(theta); heavy
  // joint friction lets it settle. sense = +1 flexes the knee, sense = -1 extends it. The cable
  // starts 1 mm slack, so that it becomes taut at a sign change of its stretch.
  Winter w;
  const double mgl = w.m() * w.lCom() * kG, r = 0.03, F = 200;
  for (double sense : {1.0, -1.0}) {
    const std::string text =
        "model Pull\n"
        "  Pneumo.Mechanics.Shank shank(d = 3);\n"
        "  Pneumo.Mechanics.CablePulley cable(s_taut = -1e-3, sense = " +
        std::to_string(sense) +
        ");\n"
        "  Pneumo.Mechanics.Translational.Mass tip(m = 0.05);\n"
        "  Pneumo.Mechanics.Translational.Damper tipDamping(d = 50);\n"
        "  Pneumo.Mechanics.Translational.Fixed frame;\n"
        "  Pneumo.Mechanics.Translational.Force pull;\n"
        "  Pneumo.Blocks.Constant f(k = -200);\n"
        "equation\n"
        "  connect(f.y, pull.f);\n"
        "  connect(pull.flange, tip.flange_a);\n"
        "  connect(frame.flange, tipDamping.flange_a);\n"
        "  connect(tipDamping.flange_b, tip.flange_a);\n"
        "  connect(tip.flange_b, cable.flange_a);\n"
        "  connect(cable.flange_b, shank.flange);\n"
        "end Pull;\n";
    std::unique_ptr<Loaded> loaded = loadText("Pull.mo", text);
    RunOptions o;
    o.stop = 20;
    o.interval = 0.01;
    TableSink t =
        run(*loaded, o, {"cable.tension", "shank.phi", "shank.flange.tau", "cable.stretch"});
    const double theta = sense * std::asin(r * F / mgl);  // 0.5218 rad
    EXPECT_NEAR(t.column("shank.phi").back(), theta, 1e-6) << "sense " << sense;
    EXPECT_NEAR(t.column("cable.tension").back(), F, 1e-4) << "sense " << sense;
    // Torque on the shank = sense r T at every row; the stretch at rest is F/k.
    const std::vector<double>& T = t.column("cable.tension");
    const std::vector<double>& tau = t.column("shank.flange.tau");
    for (std::size_t i = 0; i < T.size(); ++i)
      EXPECT_NEAR(tau[i], sense * r * T[i], 1e-9 * (1 + T[i]));
    EXPECT_NEAR(t.column("cable.stretch").back(), F / 2e6, 1e-10);
  }
}

TEST(CablePulley, ShankFallsFreelyUntilTheCableCatchesIt) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankOnCable.mo"));
  Winter w;
  const double mgl = w.m() * w.lCom() * kG, J = w.J();
  const double theta0 = loaded->parameter("shank.phi_start");
  const double thetaC = loaded->parameter("cable.s_taut") / loaded->parameter("cable.r");
  ASSERT_NEAR(thetaC, 0.4, 1e-12);
  // Free fall of a pendulum from rest at theta0 to thetaC (no friction):
  // t = sqrt(J/mgl) (K(k) - F(psi, k)), k = sin(theta0/2), sin(psi) = sin(thetaC/2)/k.
  const double k = std::sin(theta0 / 2);
  const double psi = std::asin(std::sin(thetaC / 2) / k);
  const double tContact = std::sqrt(J / mgl) * (ellipticK(k) - ellipticF(psi, k));
  RunOptions o;
  o.stop = 3;
  o.overrides = {{"shank.d", 0.0}};
  TableSink t = run(
      *loaded, o, {"cable.tension", "cable.stretch", "shank.phi", "loadCell.f", "loadCell.f_true"});
  const std::vector<double>& T = t.column("cable.tension");
  const std::vector<double>& stretch = t.column("cable.stretch");
  // The first contact: the state event where the stretch crosses zero upwards.
  double first = -1;
  for (std::size_t i = 1; i < T.size(); ++i) {
    if (t.times()[i] == t.times()[i - 1] && stretch[i - 1] <= 1e-12 && std::abs(stretch[i]) < 1e-9) {
      first = t.times()[i];
      break;
    }
  }
  std::printf("[mech] first cable contact at %.9f s, free-fall reference %.9f s\n", first,
              tContact);
  EXPECT_NEAR(first, tContact, 1e-6);
  int tautRows = 0, slackRows = 0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    // A cable never pushes; while slack it transmits nothing.
    EXPECT_GE(T[i], 0.0) << "t = " << t.times()[i];
    // (At a contact event the right-limit row holds the taut law at a stretch that is zero to
    // the root-finding tolerance.)
    if (stretch[i] < -1e-9) {
      EXPECT_EQ(T[i], 0.0) << "t = " << t.times()[i];
      ++slackRows;
    } else if (stretch[i] > 1e-9) {
      ++tautRows;
    }
    // The load cell reads the tension, clipped to its 0..300 N range.
    EXPECT_NEAR(t.column("loadCell.f_true")[i], T[i], 1e-9 * (1 + T[i]));
    EXPECT_NEAR(t.column("loadCell.f")[i], std::min(300.0, T[i]), 1e-9 * (1 + T[i]));
  }
  // Both phases are visited, and the impacts drive the tension far above the cell's range.
  EXPECT_GT(slackRows, 100);
  EXPECT_GT(tautRows, 10);
  EXPECT_GT(*std::max_element(T.begin(), T.end()), 1000.0);
  // The shank never swings past the cable's reach by more than the undamped elastic
  // penetration: (k r^2/2) delta^2 = mgl (cos(thetaC - delta) - cos(theta0)), solved by bisection.
  const double kr2 = loaded->parameter("cable.k") * std::pow(loaded->parameter("cable.r"), 2);
  double lo = 0, hi = thetaC;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    double excess = 0.5 * kr2 * mid * mid - mgl * (std::cos(thetaC - mid) - std::cos(theta0));
    (excess < 0 ? lo : hi) = mid;
  }
  const std::vector<double>& phi = t.column("shank.phi");
  const double deepest = thetaC - *std::min_element(phi.begin(), phi.end());
  std::printf("[mech] deepest swing past the cable's reach %.4e rad, undamped bound %.4e rad\n",
              deepest, hi);
  EXPECT_GT(deepest, 0.5 * hi);
  EXPECT_LT(deepest, hi);
}

TEST(CablePulley, ShankSettlesWhereGravityBalancesTheCable) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/ShankOnCable.mo"));
  Winter w;
  const double mgl = w.m() * w.lCom() * kG;
  const double r = loaded->parameter("cable.r"), k = loaded->parameter("cable.k");
  const double sTaut = loaded->parameter("cable.s_taut");
  // Hand-solved balance r k (s_taut - r theta) = mgl sin(theta), by Newton's method.
  double theta = sTaut / r;
  for (int i = 0; i < 50; ++i) {
    double f = r * k * (sTaut - r * theta) - mgl * std::sin(theta);
    double df = -r * k * r - mgl * std::cos(theta);
    theta -= f / df;
  }
  EXPECT_NEAR(theta, 0.39741, 1e-5);
  RunOptions o;
  o.stop = 20;
  o.interval = 0.01;
  o.overrides = {{"shank.d", 5.0}};
  TableSink t = run(*loaded, o, {"shank.phi", "cable.tension"});
  EXPECT_NEAR(t.column("shank.phi").back(), theta, 1e-7);
  EXPECT_NEAR(t.column("cable.tension").back(), k * (sTaut - r * theta), 1e-3);
  EXPECT_NEAR(t.column("cable.tension").back(), 155.32, 0.01);
}

// ---------------------------------------------------------------------------------------------
// End stops: joint limits and a translational stop.

TEST(EndStop, RotationalStopLimitsTheMotion) {
  // An inertia driven by a constant torque towards the upper limit at 0.5 rad.
  const std::string text =
      "model Limit\n"
      "  Pneumo.Mechanics.Rotational.Fixed frame;\n"
      "  Pneumo.Mechanics.Rotational.EndStop stop(phi_rel_min = -0.5, phi_rel_max = 0.5, c = 1e4, "
      "d = 5);\n"
      "  Pneumo.Mechanics.Rotational.Inertia body(J = 0.01);\n"
      "  Pneumo.Mechanics.Rotational.Torque drive;\n"
      "  Pneumo.Blocks.Constant tau(k = 1);\n"
      "equation\n"
      "  connect(frame.flange, stop.flange_a);\n"
      "  connect(stop.flange_b, body.flange_a);\n"
      "  connect(tau.y, drive.tau);\n"
      "  connect(drive.flange, body.flange_b);\n"
      "end Limit;\n";
  std::unique_ptr<Loaded> loaded = loadText("Limit.mo", text);
  const double J = 0.01, tau = 1, phiMax = 0.5, c = 1e4;
  RunOptions o;
  o.stop = 3;
  TableSink t = run(*loaded, o, {"body.phi", "stop.tau", "body.w"});
  const std::vector<double>& phi = t.column("body.phi");
  const std::vector<double>& tauStop = t.column("stop.tau");
  // Free acceleration until the contact at t1 = sqrt(2 phi_max J / tau) = 0.1 s.
  double first = -1;
  for (std::size_t i = 1; i < phi.size(); ++i) {
    if (t.times()[i] == t.times()[i - 1]) {
      first = t.times()[i];
      break;
    }
  }
  EXPECT_NEAR(first, std::sqrt(2 * phiMax * J / tau), 1e-8);
  // Never beyond the undamped bound: c delta^2/2 = tau (phi_max + delta) from rest at 0.
  const double bound = (tau + std::sqrt(tau * tau + 2 * c * tau * phiMax)) / c;
  const double deepest = *std::max_element(phi.begin(), phi.end()) - phiMax;
  std::printf("[mech] rotational stop: deepest penetration %.3e rad, undamped bound %.3e rad\n",
              deepest, bound);
  EXPECT_GT(deepest, 0.0);
  EXPECT_LT(deepest, bound);
  // The stop pushes only (tau >= 0 at the upper limit) and nothing acts inside the range.
  for (std::size_t i = 0; i < phi.size(); ++i) {
    EXPECT_GE(tauStop[i], 0.0);
    if (phi[i] < phiMax) {
      EXPECT_EQ(tauStop[i], 0.0);
    }
  }
  // At rest against the stop: penetration tau/c.
  EXPECT_NEAR(phi.back(), phiMax + tau / c, 1e-9);
  EXPECT_NEAR(t.column("body.w").back(), 0.0, 1e-7);
}

TEST(EndStop, TranslationalStopPushesBackAndNeverPulls) {
  // A mass thrown at both stops in turn; the damping is high enough that the clamp (no pull)
  // acts before each separation.
  const std::string text =
      "model Bounce\n"
      "  Pneumo.Mechanics.Translational.Fixed frame;\n"
      "  Pneumo.Mechanics.Translational.EndStop stop(s_rel_min = -0.05, s_rel_max = 0.05, c = 1e6, "
      "d = 300);\n"
      "  Pneumo.Mechanics.Translational.Mass body(m = 1, v_start = 0.5);\n"
      "equation\n"
      "  connect(frame.flange, stop.flange_a);\n"
      "  connect(stop.flange_b, body.flange_a);\n"
      "end Bounce;\n";
  std::unique_ptr<Loaded> loaded = loadText("Bounce.mo", text);
  const double v0 = 0.5, sMax = 0.05, m = 1, c = 1e6;
  RunOptions o;
  o.stop = 0.5;
  o.interval = 1e-4;
  TableSink t = run(*loaded, o, {"body.s", "body.v", "stop.f"});
  const std::vector<double>& s = t.column("body.s");
  const std::vector<double>& v = t.column("body.v");
  const std::vector<double>& f = t.column("stop.f");
  std::vector<double> events;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (t.times()[i] == t.times()[i - 1]) events.push_back(t.times()[i]);
  }
  ASSERT_GE(events.size(), 3u);
  // Contact begins after the free flight sMax/v0 = 0.1 s.
  EXPECT_NEAR(events[0], sMax / v0, 1e-9);
  for (std::size_t i = 0; i < s.size(); ++i) {
    // Upper stop pushes back (f >= 0), lower stop pushes forward (f <= 0), nothing in between.
    if (s[i] > sMax) {
      EXPECT_GE(f[i], 0.0);
    }
    if (s[i] < -sMax) {
      EXPECT_LE(f[i], 0.0);
    }
    if (std::abs(s[i]) < sMax) {
      EXPECT_EQ(f[i], 0.0);
    }
    // Never deeper than the undamped penetration v0 sqrt(m/c).
    EXPECT_LT(std::abs(s[i]) - sMax, v0 * std::sqrt(m / c));
    // Contact only takes energy out.
    EXPECT_LE(std::abs(v[i]), v0 * (1 + 1e-9));
  }
  // The mass leaves the upper stop slower than it came, and moves freely to the lower one.
  const double vBack = valueAt(t, "body.v", 0.15);
  EXPECT_LT(vBack, 0.0);
  EXPECT_GT(vBack, -v0);
  EXPECT_NEAR(valueAt(t, "body.v", 0.2), vBack, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Mass-spring-damper from library parts against the closed form.

// x(t) of m x'' + d x' + c x = 0 from x(0) = x0, x'(0) = 0 (underdamped).
double underdamped(double m, double c, double d, double x0, double t) {
  const double w0 = std::sqrt(c / m), zeta = d / (2 * std::sqrt(c * m)),
               wd = w0 * std::sqrt(1 - zeta * zeta);
  return x0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
}

double worstAgainst(const TableSink& t, const std::string& column,
                    const std::function<double(double)>& ref) {
  const std::vector<double>& x = t.column(column);
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    worst = std::max(worst, std::abs(x[i] - ref(t.times()[i])));
  return worst;
}

TEST(MassSpringDamper, TheExampleMatchesTheClosedForm) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/MassSpringDamper.mo"));
  const double m = loaded->parameter("mass.m"), c = loaded->parameter("spring.c"),
               d = loaded->parameter("damper.d");
  const double sEq = loaded->parameter("fixed.s0") + loaded->parameter("spring.s_rel0");
  const double x0 = loaded->parameter("mass.s_start") - sEq;
  RunOptions o;
  o.stop = 5;
  o.interval = 0.01;
  TableSink t = run(*loaded, o, {"mass.s", "spring.f", "damper.f", "mass.v", "damper.v_rel"});
  const double worst =
      worstAgainst(t, "mass.s", [&](double s) { return sEq + underdamped(m, c, d, x0, s); });
  std::printf("[mech] MassSpringDamper example: max error %.2e m (x0 = %.1f m)\n", worst, x0);
  EXPECT_LT(worst, 1e-7 * x0);
  // Spring and damper laws at every row.
  const std::vector<double>& s = t.column("mass.s");
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(t.column("spring.f")[i], c * (s[i] - sEq), 1e-9);
    EXPECT_NEAR(t.column("damper.f")[i], d * t.column("damper.v_rel")[i], 1e-9);
    // v_rel = der(s_rel) is a dummy derivative of index reduction: the mass's velocity to
    // IDA's tolerance.
    EXPECT_NEAR(t.column("damper.v_rel")[i], t.column("mass.v")[i], 1e-6);
  }
}

TEST(MassSpringDamper, SpringDamperViscousFrictionAndRotationalPartsMatchTheSameClosedForm) {
  // Three builds of m x'' + d x' + c x = 0 with m = 2, c = 50, d = 1.5, x0 = 0.02.
  const std::string text =
      "model Three\n"
      "  Pneumo.Mechanics.Translational.Fixed fixed(s0 = 0.1);\n"
      "  Pneumo.Mechanics.Translational.SpringDamper sd(c = 50, d = 1.5, s_rel0 = 0.3);\n"
      "  Pneumo.Mechanics.Translational.Mass m1(m = 2, s_start = 0.42);\n"
      "  Pneumo.Mechanics.Translational.Spring spring(c = 50, s_rel0 = 0.3);\n"
      "  Pneumo.Mechanics.Translational.ViscousFriction friction(d = 1.5);\n"
      "  Pneumo.Mechanics.Translational.Mass m2(m = 2, s_start = 0.42);\n"
      "  Pneumo.Mechanics.Rotational.Fixed frame(phi0 = 0.1);\n"
      "  Pneumo.Mechanics.Rotational.Spring torsion(c = 50, phi_rel0 = 0.3);\n"
      "  Pneumo.Mechanics.Rotational.Damper damper(d = 1.5);\n"
      "  Pneumo.Mechanics.Rotational.Inertia body(J = 2, phi_start = 0.42);\n"
      "  Pneumo.Mechanics.Rotational.Inertia body2(J = 2, phi_start = 0.02);\n"
      "  Pneumo.Mechanics.Rotational.Spring torsion2(c = 50);\n"
      "  Pneumo.Mechanics.Rotational.ViscousFriction bearing(d = 1.5);\n"
      "  Pneumo.Mechanics.Rotational.Fixed frame2;\n"
      "equation\n"
      "  connect(fixed.flange, sd.flange_a);\n"
      "  connect(sd.flange_b, m1.flange_a);\n"
      "  connect(fixed.flange, spring.flange_a);\n"
      "  connect(spring.flange_b, m2.flange_a);\n"
      "  connect(m2.flange_b, friction.flange);\n"
      "  connect(frame.flange, torsion.flange_a);\n"
      "  connect(frame.flange, damper.flange_a);\n"
      "  connect(torsion.flange_b, body.flange_a);\n"
      "  connect(damper.flange_b, body.flange_b);\n"
      "  connect(frame2.flange, torsion2.flange_a);\n"
      "  connect(torsion2.flange_b, body2.flange_a);\n"
      "  connect(body2.flange_b, bearing.flange);\n"
      "end Three;\n";
  std::unique_ptr<Loaded> loaded = loadText("Three.mo", text);
  RunOptions o;
  o.stop = 10;
  o.interval = 0.01;
  TableSink t = run(*loaded, o, {"m1.s", "m2.s", "body.phi", "body2.phi"});
  const double x0 = 0.02;
  auto x = [&](double s) { return underdamped(2, 50, 1.5, x0, s); };
  const double e1 = worstAgainst(t, "m1.s", [&](double s) { return 0.4 + x(s); });
  const double e2 = worstAgainst(t, "m2.s", [&](double s) { return 0.4 + x(s); });
  const double e3 = worstAgainst(t, "body.phi", [&](double s) { return 0.4 + x(s); });
  const double e4 = worstAgainst(t, "body2.phi", x);
  std::printf(
      "[mech] SpringDamper %.2e, Spring+ViscousFriction %.2e, rotational %.2e / %.2e (x0 = %.2f)\n",
      e1, e2, e3, e4, x0);
  for (double e : {e1, e2, e3, e4}) EXPECT_LT(e, 1e-6 * x0);
}

// ---------------------------------------------------------------------------------------------
// Sensors.

TEST(ForceSensor, SaturatesAtTheEndsOfItsRange) {
  // The frame holds a load cell that a ramped force pulls (and, at first, pushes).
  const std::string text =
      "model Cell\n"
      "  Pneumo.Mechanics.Translational.Fixed frame;\n"
      "  Pneumo.Sensors.ForceSensor cell(f_min = 0, f_max = 100);\n"
      "  Pneumo.Sensors.ForceSensor slow(T = 0.1, f_min = -1000, f_max = 1000, f_start = -50);\n"
      "  Pneumo.Mechanics.Translational.Force pull;\n"
      "  Pneumo.Blocks.Ramp ramp(offset = -50, height = 300, duration = 3, startTime = 0.5);\n"
      "  Real z(start = 0, fixed = true) \"a state, so that the solver steps\";\n"
      "equation\n"
      "  connect(frame.flange, cell.flange_a);\n"
      "  connect(cell.flange_b, slow.flange_a);\n"
      "  connect(slow.flange_b, pull.flange);\n"
      "  connect(ramp.y, pull.f);\n"
      "  der(z) = 0;\n"
      "end Cell;\n";
  std::unique_ptr<Loaded> loaded = loadText("Cell.mo", text);
  RunOptions o;
  o.stop = 4;
  o.interval = 0.01;
  TableSink t = run(*loaded, o, {"cell.f", "cell.f_true", "slow.f", "cell.flange_b.s"});
  auto F = [](double s) { return -50 + (s < 0.5 ? 0 : s < 3.5 ? 100 * (s - 0.5) : 300); };
  const std::vector<double>& f = t.column("cell.f");
  const std::vector<double>& fTrue = t.column("cell.f_true");
  const std::vector<double>& slow = t.column("slow.f");
  int low = 0, high = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double s = t.times()[i];
    // Tension positive: the pull is the force in the cell.
    EXPECT_NEAR(fTrue[i], F(s), 1e-9) << "t = " << s;
    EXPECT_NEAR(f[i], std::clamp(F(s), 0.0, 100.0), 1e-9) << "t = " << s;
    low += f[i] == 0.0;
    high += f[i] == 100.0;
    // First-order lag of the ramp: -50 until 0.5 s, then 100 (tau - T (1 - exp(-tau/T))).
    const double tau = s - 0.5;
    if (s <= 0.5) {
      EXPECT_NEAR(slow[i], -50, 1e-6);
    } else if (s < 3.5) {
      EXPECT_NEAR(slow[i], -50 + 100 * (tau - 0.1 * (1 - std::exp(-tau / 0.1))), 1e-4)
          << "t = " << s;
    }
  }
  EXPECT_GT(low, 10);
  EXPECT_GT(high, 10);
  // A rigid sensor: the chain does not move.
  EXPECT_EQ(t.column("cell.flange_b.s").back(), 0.0);
}

TEST(AngleSensor, ExactByDefaultQuantisedToTheResolutionAndLagged) {
  // A free inertia turning at 1 rad/s, read by three encoders.
  const std::string text =
      "model Encoders\n"
      "  Pneumo.Mechanics.Rotational.Inertia body(J = 0.1, phi_start = 0.2, w_start = 1);\n"
      "  Pneumo.Sensors.AngleSensor exact;\n"
      "  Pneumo.Sensors.AngleSensor counts(quantized = true);\n"
      "  Pneumo.Sensors.AngleSensor coarse(quantized = true, bits = 8);\n"
      "  Pneumo.Sensors.AngleSensor lagged(T = 0.05, phi_start = 0.2);\n"
      "equation\n"
      "  connect(body.flange_a, exact.flange);\n"
      "  connect(body.flange_a, counts.flange);\n"
      "  connect(body.flange_b, coarse.flange);\n"
      "  connect(body.flange_b, lagged.flange);\n"
      "end Encoders;\n";
  std::unique_ptr<Loaded> loaded = loadText("Encoders.mo", text);
  const double res17 = 2 * kPi / 131072, res8 = 2 * kPi / 256;
  EXPECT_NEAR(loaded->parameter("counts.resolution"), res17, 1e-18);
  EXPECT_NEAR(res17, 4.79369e-5, 1e-10);
  RunOptions o;
  o.stop = 1;
  o.interval = 1e-3;
  TableSink t =
      run(*loaded, o, {"body.phi", "exact.phi", "counts.phi", "coarse.phi", "lagged.phi"});
  const std::vector<double>& phi = t.column("body.phi");
  int coarseSteps = 0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    const double s = t.times()[i];
    EXPECT_EQ(t.column("exact.phi")[i], phi[i]);
    // The count is floor(phi/res): the output is a whole number of counts, at most one count
    // below the angle.
    for (auto [name, res] : {std::pair{"counts.phi", res17}, std::pair{"coarse.phi", res8}}) {
      const double q = t.column(name)[i];
      EXPECT_NEAR(q, res * std::floor(phi[i] / res), 1e-12) << name << " t = " << s;
      EXPECT_LE(q, phi[i]);
      EXPECT_GT(q, phi[i] - res);
    }
    if (i > 0 && t.column("coarse.phi")[i] != t.column("coarse.phi")[i - 1]) ++coarseSteps;
    // First-order lag of a ramp phi = 0.2 + t from 0.2: 0.2 + t - T (1 - exp(-t/T)).
    EXPECT_NEAR(t.column("lagged.phi")[i], 0.2 + s - 0.05 * (1 - std::exp(-s / 0.05)), 1e-7)
        << "t = " << s;
  }
  // 1 rad at 256 counts per revolution: 40 or 41 steps.
  EXPECT_GE(coarseSteps, 40);
  EXPECT_LE(coarseSteps, 41);
}

TEST(PressureSensor, ReadsThePortRelativeToItsReferenceAndDrawsNoGas) {
  const std::string text =
      "model Gauge\n"
      "  Pneumo.Sources.FixedPressure supply(p = 3e5);\n"
      "  Pneumo.Sensors.PressureSensor absolute;\n"
      "  Pneumo.Sensors.PressureSensor gauge(p_ref = 101325);\n"
      "  Pneumo.Sensors.PressureSensor lagged(T = 0.2, p_start = 1e5);\n"
      "  Pneumo.Chambers.Volume tank(p_start = 4e5);\n"
      "  Pneumo.Sensors.PressureSensor inTank;\n"
      "equation\n"
      "  connect(supply.port, absolute.port);\n"
      "  connect(supply.port, gauge.port);\n"
      "  connect(supply.port, lagged.port);\n"
      "  connect(tank.ports[1], inTank.port);\n"
      "end Gauge;\n";
  std::unique_ptr<Loaded> loaded = loadText("Gauge.mo", text);
  RunOptions o;
  o.stop = 1;
  o.interval = 0.01;
  TableSink t =
      run(*loaded, o, {"absolute.p", "gauge.p", "lagged.p", "inTank.p", "supply.port.m_flow"});
  // The lag is integrated at rtol 1e-9: allowed error 1e-7 of the 2e5 Pa step.
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_EQ(t.column("absolute.p")[i], 3e5);
    EXPECT_EQ(t.column("gauge.p")[i], 3e5 - 101325);
    EXPECT_NEAR(t.column("lagged.p")[i], 3e5 - 2e5 * std::exp(-s / 0.2), 0.02) << "t = " << s;
    // No gas flows into the sensors: the closed tank keeps its pressure.
    EXPECT_NEAR(t.column("inTank.p")[i], 4e5, 1e-6);
    EXPECT_EQ(t.column("supply.port.m_flow")[i], 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Signal sources.

TEST(Blocks, ConstantStepSineAndRampValues) {
  const std::string text =
      "model Signals\n"
      "  Pneumo.Blocks.Constant hold(k = 2.5);\n"
      "  Pneumo.Blocks.Step ideal(height = 2, offset = 1, startTime = 0.3);\n"
      "  Pneumo.Blocks.Step smooth(height = 4, offset = -1, startTime = 0.2, duration = 0.4);\n"
      "  Pneumo.Blocks.Sine sine(amplitude = 30, f = 0.25, offset = 45, phase = 0.5, startTime = "
      "0.1);\n"
      "  Pneumo.Blocks.Ramp ramp(height = 3, duration = 0.5, offset = 0.5, startTime = 0.25);\n"
      "  Real z(start = 0, fixed = true) \"a state, so that the solver steps\";\n"
      "equation\n"
      "  der(z) = smooth.y;\n"
      "end Signals;\n";
  std::unique_ptr<Loaded> loaded = loadText("Signals.mo", text);
  RunOptions o;
  o.stop = 1;
  o.interval = 0.01;
  TableSink t = run(*loaded, o, {"hold.y", "ideal.y", "smooth.y", "sine.y", "ramp.y", "z"});
  auto quintic = [](double x) { return x * x * x * (10 - 15 * x + 6 * x * x); };
  auto smoothRef = [&](double s) {
    const double x = std::clamp((s - 0.2) / 0.4, 0.0, 1.0);
    return -1 + 4 * quintic(x);
  };
  auto sineRef = [](double s) {
    return 45 + (s < 0.1 ? 0 : 30 * std::sin(2 * kPi * 0.25 * (s - 0.1) + 0.5));
  };
  auto rampRef = [](double s) {
    return 0.5 + (s < 0.25 ? 0 : s < 0.75 ? 3 * (s - 0.25) / 0.5 : 3);
  };
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_EQ(t.column("hold.y")[i], 2.5);
    EXPECT_NEAR(t.column("smooth.y")[i], smoothRef(s), 1e-12) << "t = " << s;
    // The switching instants are time events: left and right limits appear as two rows.
    const bool atSine = std::abs(s - 0.1) < 1e-12, atStep = std::abs(s - 0.3) < 1e-12;
    if (!atSine) {
      EXPECT_NEAR(t.column("sine.y")[i], sineRef(s), 1e-12) << "t = " << s;
    }
    if (!atStep) {
      EXPECT_NEAR(t.column("ideal.y")[i], s < 0.3 ? 1 : 3, 1e-15) << "t = " << s;
    }
    EXPECT_NEAR(t.column("ramp.y")[i], rampRef(s), 1e-12) << "t = " << s;
  }
  // Left and right limits of the ideal step at its start.
  std::vector<double> atStep;
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    if (std::abs(t.times()[i] - 0.3) < 1e-12) atStep.push_back(t.column("ideal.y")[i]);
  }
  ASSERT_EQ(atStep.size(), 2u);
  EXPECT_EQ(atStep.front(), 1.0);
  EXPECT_EQ(atStep.back(), 3.0);
  // Quintic smoothstep: half height at mid-ramp, 10.35 % at a quarter.
  EXPECT_NEAR(valueAt(t, "smooth.y", 0.4), -1 + 4 * 0.5, 1e-12);
  EXPECT_NEAR(quintic(0.25), 0.103515625, 1e-15);
  // Its integral over the ramp is height * duration / 2 (odd symmetry about mid-ramp):
  // z(1) = -1 * 1 + 4 * (0.4 / 2 + 0.4) = 1.4.
  EXPECT_NEAR(t.column("z").back(), 1.4, 1e-7);
}

TEST(Blocks, CsvTableInterpolatesLinearlyAndHoldsBeyondTheEnds) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("pneumo_components_mech_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "knee.csv");
    csv << "# recorded knee angle, degrees\n"
           "time,angle,other\n"
           "0,10,0\n"
           "0.5,40,1\n"
           "1.5,20,2\n"
           "2,60,3\n";
  }
  {
    std::ofstream mo(dir / "Replay.mo");
    mo << "model Replay\n"
          "  Pneumo.Blocks.CsvTable angle(fileName = \"knee.csv\", column = 2, timeOffset = 0.25,\n"
          "    scale = 0.017453292519943295);\n"
          "  Pneumo.Blocks.CsvTable other(fileName = \"knee.csv\", column = 3);\n"
          "  Real z(start = 0, fixed = true) \"a state, so that the solver steps\";\n"
          "equation\n"
          "  der(z) = other.y;\n"
          "end Replay;\n";
  }
  std::unique_ptr<Loaded> loaded = loadFile((dir / "Replay.mo").string());
  RunOptions o;
  o.stop = 2.5;
  o.interval = 0.05;
  TableSink t = run(*loaded, o, {"angle.y", "other.y"});
  fs::remove_all(dir);
  // Linear interpolation against column 1, constant beyond the ends.
  auto table = [](const std::vector<double>& ys, double x) {
    const std::vector<double> xs = {0, 0.5, 1.5, 2};
    if (x <= xs.front()) return ys.front();
    for (std::size_t k = 1; k < xs.size(); ++k) {
      if (x <= xs[k])
        return ys[k - 1] + (ys[k] - ys[k - 1]) * (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    }
    return ys.back();
  };
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_NEAR(t.column("angle.y")[i], table({10, 40, 20, 60}, s + 0.25) * kPi / 180, 1e-12)
        << "t = " << s;
    EXPECT_NEAR(t.column("other.y")[i], table({0, 1, 2, 3}, s), 1e-12) << "t = " << s;
  }
  // Held at the last value beyond the end of the table.
  EXPECT_NEAR(t.column("angle.y").back(), 60 * kPi / 180, 1e-12);
}

}  // namespace
}  // namespace pneumo
