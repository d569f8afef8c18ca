// Index reduction: Pantelides' algorithm, symbolic differentiation and dummy-derivative
// state selection (static and dynamic) on mechanical DAEs of index 2 and 3, checked against
// closed forms, hand-reduced and minimal-coordinate models simulated by pneumo, and the
// constraints and energy of the systems themselves.
//
// Accuracy checks are tied to the relative tolerance: each model runs at rtol = 1e-6 and
// 1e-8 (atol = rtol), errors must stay below kErrorFactor * rtol in the scale named at each
// check, and the tighter run must be more accurate. Constraints hold to the Newton tolerance
// of IDA's corrector, independently of rtol: the constraint is one of the equations IDA
// solves, not a quantity it integrates. The measured numbers are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/sim/state_selection.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/jacobian_check.h"

namespace pneumo {
namespace {

constexpr double kLooseRtol = 1e-6;
constexpr double kTightRtol = 1e-8;
// Allowed error in units of rtol, in the scale named at each check.
constexpr double kErrorFactor = 100.0;
// The same for runs whose states switch (each switch restarts IDA at order 1), and for
// comparing two numerical solutions over several periods (their phase errors add up).
constexpr double kRestartErrorFactor = 1000.0;
// Largest allowed violation of a position constraint over a run.
constexpr double kMaxDrift = 1e-6;
constexpr double kG = 9.81;

std::string examplePath(const std::string& name) {
  return std::string(PNEUMO_SOURCE_DIR) + "/examples/mechanics/" + name;
}

// Stores every output row, column by column.
class TableSink : public sim::RowSink {
 public:
  void header(const std::vector<std::string>& names) override {
    names_ = names;
    columns_.assign(names.size(), {});
  }
  void row(double time, const std::vector<double>& values) override {
    times_.push_back(time);
    for (std::size_t i = 0; i < values.size(); ++i) columns_[i].push_back(values[i]);
  }
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& operator[](const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return columns_[i];
    }
    throw std::out_of_range("no output column '" + name + "'");
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> times_;
  std::vector<std::vector<double>> columns_;
};

// A compiled model and the sources its messages point into.
struct Loaded {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
};

Loaded loadExample(const std::string& file, const std::string& modelName = "") {
  Loaded l;
  LoadOptions options;
  options.modelName = modelName;
  l.model = structure::compileStructure(flattenFile(*l.sources, examplePath(file), options));
  return l;
}

Loaded loadText(const std::string& text, bool library = false) {
  Loaded l;
  LoadOptions options;
  options.bundledLibrary = library;
  l.model = structure::compileStructure(flattenText(*l.sources, "inline.mo", text, options));
  return l;
}

TableSink simulate(const Loaded& l, double rtol, double stop, double interval,
                   std::vector<std::pair<std::string, double>> overrides = {}) {
  sim::SimulationOptions options;
  options.rtol = rtol;
  options.stop = stop;
  options.interval = interval;
  options.overrides = std::move(overrides);
  TableSink sink;
  sim::simulate(l.model, options, sink);
  return sink;
}

// Times at which a column crosses zero upwards (linear interpolation between rows).
std::vector<double> upwardZeros(const TableSink& t, const std::string& column) {
  const std::vector<double>& x = t[column];
  const std::vector<double>& time = t.times();
  std::vector<double> zeros;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    if (x[i] < 0.0 && x[i + 1] >= 0.0)
      zeros.push_back(time[i] - x[i] * (time[i + 1] - time[i]) / (x[i + 1] - x[i]));
  }
  return zeros;
}

// Mean period from the first to the last upward zero crossing.
double period(const TableSink& t, const std::string& column) {
  std::vector<double> z = upwardZeros(t, column);
  if (z.size() < 2) throw std::runtime_error("fewer than two zero crossings of " + column);
  return (z.back() - z.front()) / static_cast<double>(z.size() - 1);
}

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double ellipticK(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 30; ++i) {
    double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return std::numbers::pi / (2.0 * a);
}

// Exact pendulum period for the amplitude theta0.
double pendulumPeriod(double L, double theta0) {
  return 4.0 * std::sqrt(L / kG) * ellipticK(std::sin(theta0 / 2.0));
}

bool contains(const std::vector<std::string>& items, const std::string& item) {
  return std::find(items.begin(), items.end(), item) != items.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : " ") + s;
  return out;
}

// --- The Cartesian pendulum (index 3, dynamic state selection) ----------------------------

TEST(Pendulum, ReportsIndexThreeDifferentiationsDummiesAndStates) {
  Loaded l = loadExample("Pendulum.mo");
  const structure::StructureReport& r = l.model.report;
  EXPECT_EQ(r.index, 3);
  // The rod twice, der(x) = vx and der(y) = vy once.
  EXPECT_EQ(r.differentiations, 4);
  ASSERT_EQ(r.differentiatedEquations.size(), 3u);
  EXPECT_EQ(r.differentiatedEquations[2], "'x^2 + y^2 = L^2' (twice)");
  // x and vx carry fixed = true: they are the states at the start.
  EXPECT_EQ(joined(r.stateNames), "x vx");
  EXPECT_EQ(joined(r.dummyDerivatives), "der(der(x)) der(y) der(der(y)) der(vy)");
  ASSERT_EQ(r.stateSelection.size(), 1u);
  EXPECT_EQ(r.stateSelection[0],
            "dynamic: 2 of x, der(x), y, der(y), vx, vy; at the start x, vx (IDA solves the "
            "block's 11 equations together)");
  // The derivative variables are flat variables with readable names, in the output.
  for (const char* name :
       {"der(x)", "der(der(x))", "der(y)", "der(der(y))", "der(vx)", "der(vy)"}) {
    EXPECT_GE(l.model.flat.find(name), 0) << name;
  }
  ASSERT_EQ(l.model.stateSets.size(), 1u);
  EXPECT_TRUE(l.model.stateSets[0].dynamic);
}

TEST(Pendulum, KeepsItsLengthConservesEnergyAndMatchesTheAngleModel) {
  Loaded cartesian = loadExample("Pendulum.mo");
  Loaded angle = loadExample("Pendulum.mo", "PendulumAngle");
  const double L = 1.0, theta0 = std::numbers::pi / 3.0;
  const double exact = pendulumPeriod(L, theta0);
  double energyError[2], periodError[2];
  for (int k = 0; k < 2; ++k) {
    double rtol = k == 0 ? kLooseRtol : kTightRtol;
    TableSink c = simulate(cartesian, rtol, 10.0, 1e-3);
    TableSink a = simulate(angle, rtol, 10.0, 1e-3);
    const std::vector<double>&x = c["x"], &y = c["y"], &vx = c["vx"], &vy = c["vy"];
    double drift = 0.0, energy = 0.0;
    const double e0 = -kG * L * std::cos(theta0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      drift = std::max(drift, std::abs(std::sqrt(x[i] * x[i] + y[i] * y[i]) - L));
      energy = std::max(energy, std::abs(0.5 * (vx[i] * vx[i] + vy[i] * vy[i]) + kG * y[i] - e0));
    }
    // Energy in units of m g L.
    energyError[k] = energy / (kG * L);
    double tc = period(c, "x"), ta = period(a, "theta");
    periodError[k] = std::abs(tc - exact) / exact;
    std::printf(
        "[pendulum] rtol %.0e: length drift %.2e m, energy error %.2e m g L, period %.9f s (angle "
        "model %.9f s, exact %.9f s, relative error %.2e), %zu rows\n",
        rtol, drift, energyError[k], tc, ta, exact, periodError[k], x.size());
    EXPECT_LT(drift, kMaxDrift);
    EXPECT_LT(energyError[k], kErrorFactor * rtol);
    EXPECT_LT(periodError[k], kErrorFactor * rtol);
    EXPECT_LT(std::abs(tc - ta) / exact, kErrorFactor * rtol);
    // The two models describe the same motion: x = L sin(theta).
    const std::vector<double>& xa = a["x"];
    double position = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      position = std::max(position, std::abs(x[i] - xa[i]));
    EXPECT_LT(position / L, kRestartErrorFactor * rtol)
        << "largest |x - L sin(theta)| " << position;
  }
  EXPECT_LT(energyError[1], energyError[0]);
  EXPECT_LT(periodError[1], periodError[0]);
}

// Released 143 degrees from the bottom, the mass swings through the horizontal, where x is
// no longer a coordinate (dx/dtheta = 0 there): the states switch to y, vy and back.
TEST(Pendulum, SwingsOverTheHorizontalBySwitchingStates) {
  Loaded l = loadExample("Pendulum.mo");
  const double L = 1.0, theta0 = 2.5;
  const double exact = pendulumPeriod(L, theta0);
  double energyError[2];
  for (int k = 0; k < 2; ++k) {
    double rtol = k == 0 ? kLooseRtol : kTightRtol;
    TableSink t = simulate(l, rtol, 10.0, 1e-3, {{"theta0", theta0}});
    const std::vector<double>&x = t["x"], &y = t["y"], &vx = t["vx"], &vy = t["vy"];
    double drift = 0.0, energy = 0.0, highest = -L;
    const double e0 = -kG * L * std::cos(theta0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      drift = std::max(drift, std::abs(std::sqrt(x[i] * x[i] + y[i] * y[i]) - L));
      energy = std::max(energy, std::abs(0.5 * (vx[i] * vx[i] + vy[i] * vy[i]) + kG * y[i] - e0));
      highest = std::max(highest, y[i]);
    }
    energyError[k] = energy / (kG * L);
    double tc = period(t, "x");
    std::printf(
        "[pendulum over the top] rtol %.0e: length drift %.2e m, energy error %.2e m g L, period "
        "%.9f s (exact %.9f s, relative error %.2e), highest point y = %.4f m\n",
        rtol, drift, energyError[k], tc, exact, std::abs(tc - exact) / exact, highest);
    EXPECT_GT(highest, 0.75 * L) << "the mass should rise well above the pivot";
    EXPECT_LT(drift, kMaxDrift);
    EXPECT_LT(energyError[k], kRestartErrorFactor * rtol);
    EXPECT_LT(std::abs(tc - exact) / exact, kRestartErrorFactor * rtol);
  }
  EXPECT_LT(energyError[1], energyError[0]);
}

// The same run driven step by step: the selector switches before the horizontal, on both
// sides, and the Jacobian with the switched coefficients still matches finite differences.
TEST(Pendulum, DynamicSelectionSwitchesAwayFromSingularStates) {
  Loaded l = loadExample("Pendulum.mo");
  const structure::CompiledModel& m = l.model;
  sim::DaeRun dae(m, sim::parameterValues(m, {{"theta0", 2.5}}));
  sim::InitResult init = sim::initialize(m, dae.discreteState(), {});
  sim::IdaOptions ida;
  ida.rtol = ida.atol = 1e-8;
  sim::IdaSolver solver(dae, 0.0, init.y, init.yp, ida);
  sim::StateSelector selector(m, dae);
  ASSERT_TRUE(selector.active());
  selector.check(solver, 0.01);
  int x = m.flat.find("x"), y = m.flat.find("y");
  int worstX = 0;
  double worst = 1.0;
  std::vector<std::string> seen;
  for (int k = 1; k <= 400; ++k) {
    selector.advanceTo(solver, 0.01 * k, 4.0);
    std::vector<int> states = selector.currentStates();
    ASSERT_EQ(states.size(), 2u);
    std::string names = m.flat.variables[states[0]].name + " " + m.flat.variables[states[1]].name;
    if (!contains(seen, names)) seen.push_back(names);
    // The position state's share of the constraint gradient (2x, 2y) of the demoted one.
    double xv = solver.y()[m.unknownOf(x)], yv = solver.y()[m.unknownOf(y)];
    double demoted = states[0] == x ? std::abs(yv) : std::abs(xv);
    double share = demoted / std::hypot(xv, yv);
    if (share < worst) {
      worst = share;
      worstX = states[0] == x;
    }
  }
  std::printf(
      "[pendulum over the top] %d switches in 4 s; state pairs used: %s; smallest |pivot| share "
      "%.3f (states %s)\n",
      selector.switches(),
      [&] {
        std::string s;
        for (const std::string& n : seen) s += (s.empty() ? "" : ", ") + n;
        return s;
      }()
          .c_str(),
      worst, worstX ? "x, vx" : "y, vy");
  EXPECT_GE(selector.switches(), 4);
  EXPECT_TRUE(contains(seen, "x vx"));
  EXPECT_TRUE(contains(seen, "y vy"));
  // Never closer to the singular configuration than a 1 : 3.3 pivot ratio (sqrt(0.1)).
  EXPECT_GT(worst, 0.25);
  std::vector<double> yv(solver.y().begin(), solver.y().end()),
      ypv(solver.yp().begin(), solver.yp().end());
  for (double cj : {0.0, 1.0, 1e4})
    EXPECT_LT(testing::maxJacobianError(dae, solver.time(), yv, ypv, cj), 1e-6) << "cj " << cj;
}

// stateSelect = always keeps x, vx through the horizontal, where they are singular: the
// failure names the states, the candidates and the choice that would work.
TEST(Pendulum, StatesForcedThroughASingularityAreNamed) {
  Loaded l = loadText(R"mo(model ForcedStates
  parameter Real L = 1, g = 9.81, theta0 = 2.5;
  Real x(start = L*sin(theta0), fixed = true, stateSelect = StateSelect.always);
  Real y(start = -L*cos(theta0));
  Real vx(start = 0, fixed = true, stateSelect = StateSelect.always);
  Real vy(start = 0);
  Real F;
equation
  der(x) = vx;
  der(y) = vy;
  der(vx) = -F*x/L;
  der(vy) = -F*y/L - g;
  x^2 + y^2 = L^2;
end ForcedStates;
)mo");
  EXPECT_EQ(joined(l.model.report.stateNames), "x vx");
  try {
    simulate(l, 1e-8, 3.0, 0.01);
    FAIL() << "expected the simulation to stop at the horizontal";
  } catch (const sim::SolverError& e) {
    std::string msg = e.what();
    std::printf("[forced states] %s\n", msg.c_str());
    // Before the horizontal (t = 0.52 s), where the rod's angle is 90 degrees.
    EXPECT_GT(e.time(), 0.4);
    EXPECT_LT(e.time(), 0.53);
    EXPECT_NE(
        msg.find("the states of the constraint equations 'der(x) = vx', 'der(y) = vy', 'x^2 + y^2 "
                 "= L^2' (x, vx, chosen among x, der(x), y, der(y), vx, vy) have become singular"),
        std::string::npos)
        << msg;
    EXPECT_NE(msg.find("states that would work here: y, vy; stateSelect keeps them"),
              std::string::npos)
        << msg;
  }
}

TEST(Pendulum, StateSelectPreferAndNeverDecideTheStartingStates) {
  const std::string model = R"mo(model Chosen
  parameter Real L = 1, g = 9.81;
  Real x(start = 0.5, stateSelect = SX);
  Real y(start = -0.8660254037844386, stateSelect = SY);
  Real vx(start = 0, stateSelect = SX);
  Real vy(start = 0, stateSelect = SY);
  Real F;
equation
  der(x) = vx;
  der(y) = vy;
  der(vx) = -F*x/L;
  der(vy) = -F*y/L - g;
  x^2 + y^2 = L^2;
end Chosen;
)mo";
  auto with = [&](const std::string& sx, const std::string& sy) {
    std::string text = model;
    text.replace(text.find("SX"), 2, sx);
    text.replace(text.find("SY"), 2, sy);
    text.replace(text.find("SX"), 2, sx);
    text.replace(text.find("SY"), 2, sy);
    return joined(loadText(text).model.report.stateNames);
  };
  // By the numbers alone y (|2y| > |2x|) is the better pivot, so x, vx are the states.
  EXPECT_EQ(with("StateSelect.default", "StateSelect.default"), "x vx");
  EXPECT_EQ(with("StateSelect.default", "StateSelect.prefer"), "y vy");
  EXPECT_EQ(with("StateSelect.never", "StateSelect.default"), "y vy");
  EXPECT_EQ(with("StateSelect.avoid", "StateSelect.avoid"), "x vx");
}

// der(x) of a variable that index reduction gave a derivative variable means that variable,
// in initial equations too; here they replace fixed = true on x and vx.
TEST(Pendulum, InitialEquationsMayUseDerivativesOfConstrainedVariables) {
  Loaded l = loadText(R"mo(model Initialised
  parameter Real L = 1, g = 9.81;
  Real x(start = 0.5), y(start = -0.8), vx, vy, F;
initial equation
  x = 0.5;
  der(x) = 0;
equation
  der(x) = vx;
  der(y) = vy;
  der(vx) = -F*x/L;
  der(vy) = -F*y/L - g;
  x^2 + y^2 = L^2;
end Initialised;
)mo");
  TableSink t = simulate(l, kTightRtol, 1.0, 0.01);
  EXPECT_NEAR(t["x"][0], 0.5, 1e-12);
  EXPECT_NEAR(t["y"][0], -std::sqrt(0.75), 1e-10);
  EXPECT_NEAR(t["vx"][0], 0.0, 1e-12);
  EXPECT_NEAR(t["der(x)"][0], 0.0, 1e-12);
  // Released from rest at 30 degrees, the bob is lowest a quarter period later.
  const double quarter = pendulumPeriod(1.0, std::numbers::pi / 6.0) / 4.0;
  std::size_t i = static_cast<std::size_t>(std::lround(quarter / 0.01));
  EXPECT_NEAR(t["y"][i], -1.0, 1e-3);
}

TEST(Pendulum, StateSelectMustBeALiteral) {
  lang::SourceManager sources;
  try {
    flattenText(sources, "bad.mo",
                "model M\n  Real x(stateSelect = 3);\nequation\n  der(x) = -x;\nend M;\n",
                LoadOptions{});
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().line, 2u);
    EXPECT_EQ(e.loc().col, 24u);
    EXPECT_NE(e.message().find("StateSelect.prefer"), std::string::npos) << e.message();
  }
}

// --- Rigid cable over a pulley (static choice) ----------------------------------------------

TEST(RigidCablePulley, MatchesTheHandReducedOdeAndTheClosedForm) {
  Loaded dae = loadExample("RigidCablePulley.mo");
  Loaded ode = loadExample("RigidCablePulley.mo", "PulleyReduced");
  const structure::StructureReport& r = dae.model.report;
  EXPECT_EQ(r.index, 3);
  EXPECT_EQ(joined(r.stateNames), "load.s load.v");
  ASSERT_EQ(r.stateSelection.size(), 1u);
  EXPECT_EQ(r.stateSelection[0].rfind("static: load.s, load.v of ", 0), 0u) << r.stateSelection[0];
  EXPECT_TRUE(contains(r.dummyDerivatives, "der(pulley.phi)"));
  EXPECT_TRUE(dae.model.stateSets.empty())
      << "constant coefficients: nothing to watch while simulating";
  const double m = 2.0, J = 0.01, radius = 0.05, a = m * kG / (m + J / (radius * radius));
  double errors[2];
  for (int k = 0; k < 2; ++k) {
    double rtol = k == 0 ? kLooseRtol : kTightRtol;
    TableSink t = simulate(dae, rtol, 1.0, 0.01);
    TableSink h = simulate(ode, rtol, 1.0, 0.01);
    double closed = 0.0, reduced = 0.0;
    for (std::size_t i = 0; i < t.times().size(); ++i) {
      double time = t.times()[i];
      // Position in units of the final travel a/2, velocity of the final speed a, angle of phi(1).
      closed = std::max(
          {closed, std::abs(t["load.s"][i] - 0.5 * a * time * time) / (0.5 * a),
           std::abs(t["load.v"][i] - a * time) / a,
           std::abs(t["pulley.phi"][i] - 0.5 * a * time * time / radius) / (0.5 * a / radius),
           std::abs(t["cable.flange_a.f"][i] - m * (kG - a)) / (m * kG)});
      reduced = std::max({reduced, std::abs(t["load.s"][i] - h["s"][i]) / (0.5 * a),
                          std::abs(t["load.v"][i] - h["v"][i]) / a,
                          std::abs(t["pulley.phi"][i] - h["phi"][i]) / (0.5 * a / radius)});
    }
    errors[k] = closed;
    std::printf(
        "[rigid cable] rtol %.0e: largest scaled error %.2e against the closed form, %.2e against "
        "the hand-reduced ODE\n",
        rtol, closed, reduced);
    EXPECT_LT(closed, kErrorFactor * rtol);
    EXPECT_LT(reduced, kErrorFactor * rtol);
  }
  EXPECT_LE(errors[1], errors[0]);
}

// The same drive coupled at the velocity level (a flywheel without an angle): index 2.
TEST(RigidCablePulley, VelocityCouplingHasIndexTwo) {
  Loaded l = loadText(R"mo(model BeltFlywheel
  parameter Real m = 2, J = 0.01, r = 0.05, g = 9.81;
  Real s(start = 0, fixed = true), v(start = 0, fixed = true);
  Real w "flywheel speed";
  Real T "belt tension";
equation
  der(s) = v;
  m*der(v) = m*g - T;
  J*der(w) = T*r;
  v = r*w;
end BeltFlywheel;
)mo");
  const structure::StructureReport& r = l.model.report;
  EXPECT_EQ(r.index, 2);
  EXPECT_EQ(r.differentiations, 1);
  EXPECT_EQ(joined(r.stateNames), "s v");
  EXPECT_EQ(joined(r.dummyDerivatives), "der(w)");
  TableSink t = simulate(l, kTightRtol, 1.0, 0.01);
  const double a = 2.0 * kG / (2.0 + 0.01 / 0.0025);
  EXPECT_NEAR(t["v"].back(), a, kErrorFactor * kTightRtol * a);
  EXPECT_NEAR(t["w"].back(), a / 0.05, kErrorFactor * kTightRtol * a / 0.05);
  EXPECT_NEAR(t["s"].back(), 0.5 * a, kErrorFactor * kTightRtol * a);
}

// --- Slider-crank: a closed loop (index 3) --------------------------------------------------

TEST(SliderCrank, KeepsTheLoopClosedAndConservesEnergyThroughTheDeadCentres) {
  Loaded l = loadExample("SliderCrank.mo");
  const structure::StructureReport& r = l.model.report;
  EXPECT_EQ(r.index, 3);
  EXPECT_EQ(r.differentiations, 6);
  EXPECT_EQ(joined(r.stateNames), "phi w");
  ASSERT_EQ(r.stateSelection.size(), 1u);
  EXPECT_EQ(r.stateSelection[0],
            "dynamic: 2 of phi, der(phi), w, beta, der(beta), s, der(s), v; at the start phi, w "
            "(IDA solves the block's 15 equations together)");
  const double radius = 0.1, rod = 0.3, e0 = 0.01 * 30.0 * 30.0 / 2.0 + 200.0 * 0.1 * 0.1 / 2.0;
  double energyError[2];
  for (int k = 0; k < 2; ++k) {
    double rtol = k == 0 ? kLooseRtol : kTightRtol;
    TableSink t = simulate(l, rtol, 2.0, 1e-3);
    const std::vector<double>&phi = t["phi"], &beta = t["beta"], &s = t["s"], &e = t["E"];
    double loop = 0.0, energy = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      loop = std::max({loop, std::abs(radius * std::cos(phi[i]) + rod * std::cos(beta[i]) - s[i]),
                       std::abs(radius * std::sin(phi[i]) - rod * std::sin(beta[i]))});
      energy = std::max(energy, std::abs(e[i] - e0) / e0);
    }
    energyError[k] = energy;
    double turns = phi.back() / (2.0 * std::numbers::pi);
    std::printf(
        "[slider-crank] rtol %.0e: loop closure %.2e m, relative energy error %.2e, %.2f turns in "
        "2 s\n",
        rtol, loop, energy, turns);
    EXPECT_LT(loop, kMaxDrift);
    EXPECT_LT(energy, kErrorFactor * rtol);
    // Many revolutions: both dead centres are passed again and again.
    EXPECT_GT(turns, 8.0);
  }
  EXPECT_LT(energyError[1], energyError[0]);
}

// --- Other structures ---------------------------------------------------------------------------

// A prescribed motion: every derivative is a dummy and nothing is left to integrate.
TEST(IndexReduction, PrescribedMotionHasNoStatesLeft) {
  Loaded l = loadText(R"mo(model Prescribed
  Real x, v, f;
equation
  der(x) = v;
  der(v) = f;
  x = sin(2*time);
end Prescribed;
)mo");
  // x twice, v once: f = der(v) needs a third differentiation to become a state derivative.
  EXPECT_EQ(l.model.report.index, 3);
  EXPECT_EQ(l.model.report.daeSize, 0);
  TableSink t = simulate(l, kLooseRtol, 1.0, 0.1);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double time = t.times()[i];
    EXPECT_NEAR(t["v"][i], 2 * std::cos(2 * time), 1e-12);
    EXPECT_NEAR(t["f"][i], -4 * std::sin(2 * time), 1e-12);
  }
}

// Two gas volumes joined without a restriction: one pressure, index 2.
TEST(IndexReduction, TwoVolumesJoinedDirectlyShareOneState) {
  Loaded l = loadText(R"mo(model Joined
  Pneumo.Chambers.Volume a(p_start = 3e5);
  Pneumo.Chambers.Volume b(p(fixed = false));
equation
  connect(a.ports[1], b.ports[1]);
end Joined;
)mo",
                      true);
  EXPECT_EQ(l.model.report.index, 2);
  EXPECT_EQ(joined(l.model.report.stateNames), "a.p");
  EXPECT_EQ(joined(l.model.report.dummyDerivatives), "der(b.p)");
  TableSink t = simulate(l, kLooseRtol, 1.0, 0.5);
  EXPECT_DOUBLE_EQ(t["b.p"].back(), 3e5);
}

TEST(IndexReduction, IndexOneModelsAreUntouched) {
  Loaded l = loadExample("ShankPendulum.mo");
  lang::SourceManager sources;
  flat::Model flat = flattenFile(sources, examplePath("ShankPendulum.mo"), LoadOptions{});
  EXPECT_EQ(l.model.report.index, 1);
  EXPECT_EQ(l.model.report.differentiations, 0);
  EXPECT_TRUE(l.model.report.stateSelection.empty());
  EXPECT_EQ(l.model.flat.variables.size(), flat.variables.size());
  EXPECT_EQ(l.model.flat.equations.size(), flat.equations.size());
}

TEST(IndexReduction, DifferentiatingAnInputIsAnError) {
  Loaded l;
  LoadOptions options;
  options.bundledLibrary = false;
  const std::string text = R"mo(model Driven
  input Real u;
  Real x, v, f;
equation
  der(x) = v;
  der(v) = f;
  x = u;
end Driven;
)mo";
  try {
    structure::compileStructure(flattenText(*l.sources, "driven.mo", text, options));
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().line, 7u);
    EXPECT_NE(e.message().find(
                  "has to be differentiated for index reduction, but it depends on the input 'u'"),
              std::string::npos)
        << e.message();
  }
}

// --- pneumo check ---------------------------------------------------------------------------

std::string runCheck(const std::string& file) {
  std::string cmd = std::string("'") + PNEUMO_EXE + "' check '" + examplePath(file) + "' 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  pclose(p);
  return out;
}

TEST(CheckCommand, PrintsTheIndexAndTheChosenStates) {
  std::string out = runCheck("Pendulum.mo");
  std::printf("%s", out.c_str());
  EXPECT_NE(out.find("\n  index: 3, reduced to 1 (Pantelides: 4 equation differentiations; dummy "
                     "derivatives)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\n  differentiated: 'der(x) = vx' (once), 'der(y) = vy' (once), 'x^2 + y^2 = "
                     "L^2' (twice)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\n  dummy derivatives: der(der(x)) der(y) der(der(y)) der(vy)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\n  state selection: dynamic: 2 of x, der(x), y, der(y), vx, vy; at the "
                     "start x, vx (IDA solves the block's 11 equations together)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\n  states: x vx\n"), std::string::npos) << out;
  std::string crank = runCheck("RigidCablePulley.mo");
  EXPECT_NE(crank.find("\n  index: 3, reduced to 1"), std::string::npos) << crank;
  EXPECT_NE(crank.find("\n  state selection: static: load.s, load.v of "), std::string::npos)
      << crank;
  std::string plain = runCheck("ShankPendulum.mo");
  EXPECT_NE(plain.find("\n  index: 1 (no index reduction needed)\n"), std::string::npos) << plain;
}

}  // namespace
}  // namespace pneumo
