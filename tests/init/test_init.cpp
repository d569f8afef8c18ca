// Initialisation: steady states, initial equations for algebraic quantities,
// free parameters, over- and under-determined initial systems, homotopy, and
// `--init steady` through the command. Expected values are solved here
// independently of the engine (closed forms, bisection).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/command_test.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;
using lang::ModelError;

// Air and the ISO 6358 reference state, as in Pneumo.Media.Air.
constexpr double kR = 287.05;
constexpr double kT0 = 293.15;
constexpr double kRho0 = 1.185;
constexpr double kAtmosphere = 101325.0;

// ISO 6358-1 flow function with the library's laminar branch above pr_lam.
double phi(double pr, double b = 0.3, double m = 0.5, double prLam = 0.999) {
  auto subsonic = [&](double r) {
    double w = (r - b) / (1 - b);
    return std::pow(1 - w * w, m);
  };
  if (pr <= b) return 1.0;
  if (pr <= prLam) return subsonic(pr);
  return subsonic(prLam) * (1 - pr) / (1 - prLam);
}
// Mass flow from pUp to pDn (pUp >= pDn) through conductance C at T = T0.
double flow(double C, double pUp, double pDn) { return C * kRho0 * pUp * phi(pDn / pUp); }

// Root of a decreasing function on [lo, hi] by bisection.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

using testing::TableSink;

// A compiled inline model; the sources outlive every error pointing into them.
struct Compiled {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  std::optional<structure::CompiledModel> model;

  explicit Compiled(const std::string& text) {
    model = structure::compileStructure(flattenText(*sources, "init.mo", text, LoadOptions{}));
  }
  sim::InitResult init(bool steady = false, bool homotopy = true) const {
    sim::InitOptions options;
    options.steady = steady;
    options.homotopy = homotopy;
    return sim::initialize(*model, sim::parameterValues(*model, {}), options);
  }
  // Value of a flat variable at the initial point.
  double value(const sim::InitResult& r, const std::string& name) const {
    int var = model->flat.find(name);
    EXPECT_GE(var, 0) << name;
    const structure::VarInfo& info = model->varInfo[var];
    if (info.role == structure::VarRole::Unknown) return r.y[info.unknown];
    if (info.parameter >= 0) return r.parameters[info.parameter];
    sim::DaeRun dae(*model, r.parameters);
    std::vector<double> out;
    dae.outputs(0.0, r.y.data(), r.yp.data(), out);
    return out[var];
  }
  TableSink simulate(sim::SimulationOptions options) const {
    TableSink table;
    sim::simulate(*model, options, table);
    return table;
  }
};

// The ModelError that f throws (a failure if it throws none).
ModelError errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ModelError";
  return ModelError({}, "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
// True when some note is at line of init.mo and contains the phrase.
bool hasNote(const ModelError& e, std::uint32_t line, const std::string& phrase) {
  for (const lang::Note& n : e.notes()) {
    if (n.loc.valid() && n.loc.file->path == "init.mo" && n.loc.line == line &&
        contains(n.message, phrase)) {
      return true;
    }
  }
  return false;
}
bool hasNoteWith(const ModelError& e, const std::string& phrase) {
  for (const lang::Note& n : e.notes()) {
    if (contains(n.message, phrase)) return true;
  }
  return false;
}

// Supply -> inlet -> chamber -> outlet -> atmosphere; the valve opening is the conductances.
const char* kSteadyChamber = R"mo(model SteadyChamber
  Pneumo.Sources.FixedPressure supply(p = 6e5);
  Pneumo.Restrictions.OrificeISO6358 inlet(C = 4e-9, b = 0.3, subsonicIndex = 0.5);
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 1e5);
  Pneumo.Restrictions.OrificeISO6358 outlet(C = 2e-9, b = 0.3, subsonicIndex = 0.5);
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(supply.port, inlet.port_a);
  connect(inlet.port_b, tank.ports[1]);
  connect(tank.ports[1], outlet.port_a);
  connect(outlet.port_b, atmosphere.port);
end SteadyChamber;
)mo";

// Pressure at which the two orifice flows balance, by bisection.
double steadyChamberPressure(double inletC, double outletC) {
  return bisect([&](double p) { return flow(inletC, 6e5, p) - flow(outletC, p, kAtmosphere); },
                kAtmosphere, 6e5);
}

TEST(SteadyState, ChamberBetweenTwoOrificesMatchesTheFlowBalance) {
  Compiled c(kSteadyChamber);
  sim::InitResult r = c.init(/*steady=*/true);
  double expected = steadyChamberPressure(4e-9, 2e-9);
  // The balance holds with both orifices subsonic, well away from the start value 1e5 Pa.
  EXPECT_GT(expected, 3e5);
  EXPECT_LT(expected, 6e5 * (1 - 0.3) + 0.3 * 6e5);
  EXPECT_NEAR(c.value(r, "tank.p"), expected, 1e-8 * expected);
  EXPECT_NEAR(c.value(r, "inlet.m_flow"), flow(4e-9, 6e5, expected),
              1e-9 * flow(4e-9, 6e5, expected));
  EXPECT_NEAR(c.value(r, "outlet.m_flow"), c.value(r, "inlet.m_flow"), 1e-12);
  EXPECT_NEAR(r.yp[c.model->unknownOf(c.model->flat.find("tank.p"))], 0.0, 1e-6);
  EXPECT_EQ(r.homotopySteps, 0);
  EXPECT_LT(r.newtonIterations, 30);
  EXPECT_TRUE(r.defaultedStates.empty());
}

TEST(SteadyState, SimulationFromTheSteadyStateStaysThere) {
  Compiled c(kSteadyChamber);
  sim::SimulationOptions options;
  options.init = sim::InitMode::Steady;
  options.stop = 0.5;
  options.interval = 0.1;
  options.vars = {"tank.p"};
  TableSink t = c.simulate(options);
  double expected = steadyChamberPressure(4e-9, 2e-9);
  ASSERT_EQ(t.times().size(), 6u);
  for (double p : t.column("tank.p")) EXPECT_NEAR(p, expected, 1e-6 * expected);
}

TEST(SteadyState, InitialEquationDerEqualsZeroGivesTheSameState) {
  // The Modelica way of writing a steady state: der(p) = 0 instead of a fixed start.
  std::string text = kSteadyChamber;
  text.replace(text.find("p_start = 1e5)"), 14, "p_start = 1e5, p(fixed = false))");
  text.replace(text.find("end SteadyChamber;"), 18,
               "initial equation\n  der(tank.p) = 0;\nend SteadyChamber;");
  Compiled c(text);
  sim::InitResult r = c.init();
  double expected = steadyChamberPressure(4e-9, 2e-9);
  EXPECT_NEAR(c.value(r, "tank.p"), expected, 1e-8 * expected);
}

TEST(SteadyState, StartModeKeepsTheFixedStartValue) {
  Compiled c(kSteadyChamber);
  sim::InitResult r = c.init(/*steady=*/false);
  EXPECT_EQ(c.value(r, "tank.p"), 1e5);
  // der(p) is consistent: (R T / V) * (inflow - outflow), the outlet flowing back from the
  // atmosphere.
  double inflow = flow(4e-9, 6e5, 1e5) + flow(2e-9, kAtmosphere, 1e5);
  double dp = kR * kT0 / 1e-4 * inflow;
  EXPECT_NEAR(r.yp[c.model->unknownOf(c.model->flat.find("tank.p"))], dp, 1e-9 * dp);
}

TEST(InitialEquation, FixesTheMassInsteadOfThePressure) {
  Compiled c(R"mo(model InitialMass
  Pneumo.Chambers.Volume tank(V = 1e-4, p(fixed = false));
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
initial equation
  tank.m = 5e-4;
end InitialMass;
)mo");
  sim::InitResult r = c.init();
  double expected = 5e-4 * kR * kT0 / 1e-4;
  EXPECT_NEAR(c.value(r, "tank.p"), expected, 1e-10 * expected);
  EXPECT_NEAR(c.value(r, "tank.m"), 5e-4, 1e-15);
  EXPECT_TRUE(r.defaultedStates.empty());
}

TEST(FreeParameter, DeterminedByAnInitialEquationOnADerivative) {
  // der(z) = 3 der(x) = -3 k x(0) = -12 gives k = 2; z is eliminated, so der(z) goes by the chain
  // rule.
  Compiled c(R"mo(model FreeRate
  parameter Real k(fixed = false, start = 1);
  Real x(start = 2, fixed = true);
  Real z;
equation
  z = 3*x;
  der(x) = -k*x;
initial equation
  der(z) = -12;
end FreeRate;
)mo");
  sim::InitResult r = c.init();
  EXPECT_NEAR(c.value(r, "k"), 2.0, 1e-12);
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.5;
  options.rtol = 1e-8;
  options.vars = {"x", "k"};
  TableSink t = c.simulate(options);
  EXPECT_NEAR(t.column("x").back(), 2 * std::exp(-2.0), 1e-6);
  EXPECT_NEAR(t.column("k").back(), 2.0, 1e-12);
}

TEST(FreeParameter, OutletConductanceForAGivenSteadyPressure) {
  // Which outlet opening holds the chamber at 3 bar? outlet.C follows the free Cx.
  std::string text = kSteadyChamber;
  text.replace(text.find("outlet(C = 2e-9"), 15, "outlet(C = Cx");
  text.replace(text.find("  Pneumo.Sources.FixedPressure"), 0,
               "  parameter Pneumo.Types.SonicConductance Cx(fixed = false, start = 1e-9);\n");
  text.replace(text.find("end SteadyChamber;"), 18,
               "initial equation\n  tank.p = 3e5;\nend SteadyChamber;");
  Compiled c(text);
  sim::InitResult r = c.init(/*steady=*/true);
  double expected = flow(4e-9, 6e5, 3e5) / (kRho0 * 3e5 * phi(kAtmosphere / 3e5));
  EXPECT_NEAR(c.value(r, "Cx"), expected, 1e-9 * expected);
  EXPECT_NEAR(c.value(r, "outlet.C"), expected, 1e-9 * expected);
  EXPECT_NEAR(c.value(r, "tank.p"), 3e5, 1e-6);
  // --set outlet.C would contradict the initialisation.
  ModelError e = errorOf([&] { sim::parameterValues(*c.model, {{"outlet.C", 1e-9}}); });
  EXPECT_TRUE(contains(e.message(), "computed from a parameter with fixed = false")) << e.format();
}

TEST(FreeParameter, SolutionOutsideItsBoundsIsReported) {
  // der(x) = 6 needs k = -3, below min = 0: Newton stays inside the bound and says so.
  auto c = std::make_shared<Compiled>(R"mo(model Bounded
  parameter Real k(fixed = false, start = 1, min = 0);
  Real x(start = 2, fixed = true);
equation
  der(x) = -k*x;
initial equation
  der(x) = 6;
end Bounded;
)mo");
  ModelError e = errorOf([&] { c->init(); });
  SCOPED_TRACE(e.format());
  EXPECT_TRUE(contains(e.message(), "Newton's method did not converge")) << e.message();
  // In causal order der(x) = 6 comes first; the block that fails is the one solving k.
  EXPECT_TRUE(contains(e.message(), "solving k")) << e.message();
  EXPECT_TRUE(hasNote(e, 5, "not converged"));
  EXPECT_TRUE(hasNote(e, 2, "cut short by the minimum 0 of 'k'"));
}

TEST(DefaultStart, StateWithoutFixedStartIsHeldAtItsStartValue) {
  Compiled c(R"mo(model Decay
  Real x(start = 2);
equation
  der(x) = -x;
end Decay;
)mo");
  sim::InitResult r = c.init();
  ASSERT_EQ(r.defaultedStates.size(), 1u);
  EXPECT_EQ(r.defaultedStates[0], "x");
  EXPECT_EQ(r.y[0], 2.0);
  EXPECT_EQ(r.yp[0], -2.0);
}

TEST(Messages, OverDeterminedNamesTheCompetingEquations) {
  auto c = std::make_shared<Compiled>(R"mo(model Over
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
initial equation
  tank.p = 3e5;
end Over;
)mo");
  ModelError e = errorOf([&] { c->init(); });
  SCOPED_TRACE(e.format());
  EXPECT_TRUE(contains(e.message(), "initialisation of model 'Over' is over-determined"))
      << e.message();
  EXPECT_TRUE(contains(e.message(), "2 equations compete for 1 unknown (tank.p)")) << e.message();
  // The initial equation at its line, and the fixed start value of the Volume's p.
  EXPECT_TRUE(hasNote(e, 9, "initial equation 'tank.p = 3e+05'"));
  EXPECT_TRUE(hasNoteWith(e, "'tank.p' has fixed = true"));
}

TEST(Messages, UnderDeterminedNamesTheFreeParameter) {
  auto c = std::make_shared<Compiled>(R"mo(model Under
  parameter Real k(fixed = false, start = 1);
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
end Under;
)mo");
  ModelError e = errorOf([&] { c->init(); });
  SCOPED_TRACE(e.format());
  EXPECT_TRUE(contains(e.message(), "initialisation of model 'Under' is under-determined"))
      << e.message();
  // One equation too few for k and der(x): der(x) = -k x ties them, x(0) is fixed.
  EXPECT_TRUE(contains(
      e.message(), "2 equations for 3 unknowns; 1 more equation is needed to determine der(x), k"))
      << e.message();
  EXPECT_TRUE(hasNote(e, 2, "parameter 'k' (fixed = false)"));
  EXPECT_TRUE(hasNote(e, 5, "involved: equation 'der(x) = "));
}

TEST(Messages, SteadyStateOfAClosedChamberIsUnderDetermined) {
  // Nothing flows, so der(p) = 0 holds for every pressure.
  auto c = std::make_shared<Compiled>(R"mo(model Closed
  Pneumo.Chambers.Volume tank;
end Closed;
)mo");
  EXPECT_NO_THROW(c->init(false));
  ModelError e = errorOf([&] { c->init(true); });
  SCOPED_TRACE(e.format());
  // der(p) = 0 twice (the mass balance with no flow, and the steady state), and nothing for p.
  EXPECT_TRUE(contains(e.message(), "is over- and under-determined")) << e.message();
  EXPECT_TRUE(
      contains(e.message(),
               "2 equations compete for 1 unknown (der(tank.p)), and nothing determines tank.p"))
      << e.message();
  EXPECT_TRUE(contains(e.message(), "--init steady")) << e.message();
  EXPECT_TRUE(hasNoteWith(e, "steady state (--init steady): der(tank.p) = 0"));
}

// x^3 - 2 x + 2 = 0 from x = 0: damped Newton is drawn to the minimum of |f| at
// x = sqrt(2/3), where f = 0.91 and f' = 0; the root is at x = -1.7693.
const char* kNeedsHomotopy = R"mo(model NeedsHomotopy
  Real x(start = 0);
  Real s(start = 0, fixed = true);
equation
  homotopy(actual = x^3 - 2*x + 2, simplified = x + 2) = 0;
  der(s) = x;
end NeedsHomotopy;
)mo";

TEST(Homotopy, PlainNewtonFailsAndNamesTheResidual) {
  auto c = std::make_shared<Compiled>(kNeedsHomotopy);
  ModelError e = errorOf([&] { c->init(false, /*homotopy=*/false); });
  SCOPED_TRACE(e.format());
  EXPECT_TRUE(contains(e.message(), "initialisation of model 'NeedsHomotopy' failed at t = 0"))
      << e.message();
  EXPECT_TRUE(contains(e.message(), "Newton's method did not converge")) << e.message();
  EXPECT_TRUE(hasNote(e, 5, "not converged"));
  EXPECT_TRUE(hasNote(e, 5, "equation 'homotopy("));
  EXPECT_TRUE(hasNote(e, 2, "large update: 'x'"));
}

TEST(Homotopy, ContinuationFromTheSimplifiedModelFindsTheRoot) {
  Compiled c(kNeedsHomotopy);
  sim::InitResult r = c.init();
  // Newton's root of f(x) = x^3 - 2 x + 2 from x = -2, independently of the engine.
  double x = -2.0;
  for (int i = 0; i < 50; ++i) x -= (x * x * x - 2 * x + 2) / (3 * x * x - 2);
  EXPECT_NEAR(c.value(r, "x"), x, 1e-12);
  EXPECT_GT(r.homotopySteps, 0);
  EXPECT_NEAR(r.yp[c.model->unknownOf(c.model->flat.find("s"))], x, 1e-12);
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.5;
  options.vars = {"x", "s"};
  TableSink t = c.simulate(options);
  EXPECT_NEAR(t.column("s").back(), x, 1e-5);
}

// The `pneumo` command in a scratch folder.
class Cli : public testing::CommandTest {};

TEST_F(Cli, SimulateWithInitSteady) {
  write("chamber.mo", kSteadyChamber);
  ASSERT_EQ(run("simulate chamber.mo --init steady --stop 0.2 --interval 0.1 --vars "
                "tank.p,inlet.m_flow -o out.csv"),
            0)
      << err_;
  std::istringstream csv(slurp(dir_ / "out.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "time,tank.p,inlet.m_flow");
  double expected = steadyChamberPressure(4e-9, 2e-9);
  int rows = 0;
  while (std::getline(csv, line)) {
    double t = 0, p = 0, m = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &p, &m), 3) << line;
    EXPECT_NEAR(p, expected, 1e-6 * expected) << "t = " << t;
    EXPECT_NEAR(m, flow(4e-9, 6e5, expected), 1e-6 * flow(4e-9, 6e5, expected)) << "t = " << t;
    ++rows;
  }
  EXPECT_EQ(rows, 3);
  // The default starts from the fixed start value instead.
  ASSERT_EQ(run("simulate chamber.mo --stop 0.1 --interval 0.1 --vars tank.p -o start.csv"), 0)
      << err_;
  std::istringstream start(slurp(dir_ / "start.csv"));
  std::getline(start, line);
  std::getline(start, line);
  double t = -1, p = 0;
  ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &t, &p), 2) << line;
  EXPECT_EQ(t, 0.0);
  EXPECT_EQ(p, 1e5);
}

TEST_F(Cli, BadInitModeIsAUsageError) {
  write("chamber.mo", kSteadyChamber);
  EXPECT_EQ(run("simulate chamber.mo --init cold"), 2);
  EXPECT_TRUE(contains(err_, "--init must be 'start' or 'steady'")) << err_;
}

TEST_F(Cli, CheckReportsAnUnderDeterminedSteadyState) {
  write("closed.mo", "model Closed\n  Pneumo.Chambers.Volume tank;\nend Closed;\n");
  EXPECT_EQ(run("check closed.mo"), 0) << err_;
  EXPECT_EQ(run("check closed.mo --init steady"), 1);
  EXPECT_TRUE(contains(
      err_,
      "closed.mo:1:7: error: the initialisation of model 'Closed' is over- and under-determined"))
      << err_;
  EXPECT_TRUE(contains(err_, "note: 'tank.p': variable 'tank.p' declared here")) << err_;
}

// The issue's redundant start value in a component class, as a user runs it: a warning on
// standard error naming the start value, and the run goes on; `check` gives the same warning.
// With a different value, exit 1 and the over-determined error naming both.
TEST_F(Cli, RedundantStartValueInAComponentIsAWarningOrAnError) {
  auto model = [](const char* pStart) {
    return std::string("model Rig\n  model Volume\n    parameter Real p_start = ") + pStart +
           ";\n    Real p(start = 5e5, fixed = true);\n  initial equation\n    p = p_start;\n"
           "  equation\n    der(p) = -p;\n  end Volume;\n  Volume tank;\nend Rig;\n";
  };
  write("rig.mo", model("5e5"));
  ASSERT_EQ(run("simulate rig.mo --stop 1 --interval 1 -o out.csv"), 0) << err_;
  const std::string warning =
      "rig.mo:4:10: warning: redundant and dropped: 'tank.p' has fixed = true: tank.p = 5e+05 "
      "(its start value) holds at the initial solution";
  EXPECT_TRUE(contains(err_, warning)) << err_;
  std::string csv = slurp(dir_ / "out.csv");
  double t = -1, p = 0;
  ASSERT_EQ(std::sscanf(csv.c_str() + csv.rfind('\n', csv.size() - 2) + 1, "%lf,%lf", &t, &p), 2);
  EXPECT_NEAR(p, 5e5 * std::exp(-1.0), 1e-5 * 5e5);
  ASSERT_EQ(run("check rig.mo"), 0) << err_;
  EXPECT_TRUE(contains(err_, warning)) << err_;
  write("rig.mo", model("4e5"));
  EXPECT_EQ(run("simulate rig.mo --stop 1 -o bad.csv"), 1);
  EXPECT_TRUE(contains(err_,
                       "rig.mo:1:7: error: the initialisation of model 'Rig' is "
                       "over-determined: 2 equations compete for 1 unknown (tank.p)"))
      << err_;
  EXPECT_TRUE(contains(err_, "rig.mo:6:5: note: initial equation 'tank.p = tank.p_start'")) << err_;
  EXPECT_TRUE(contains(err_,
                       "note: does not hold at the solution of the others (residual "
                       "-100000, scaled -0.2): 'tank.p' has fixed = true"))
      << err_;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.csv"));
}

}  // namespace
}  // namespace pneumo
