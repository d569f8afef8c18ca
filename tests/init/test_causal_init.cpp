// The initial system solved block by block in causal (BLT) order, redundant initial
// equations, and initial equations of discrete variables. Expected values are closed forms or
// an independent integration written here.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/sim/sparse_lu.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using lang::ModelError;

using testing::TableSink;

struct Compiled {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  std::optional<structure::CompiledModel> model;

  explicit Compiled(const std::string& text) {
    model = structure::compileStructure(flattenText(*sources, "init.mo", text, LoadOptions{}));
  }
  sim::InitResult init() const {
    return sim::initialize(*model, sim::parameterValues(*model, {}), sim::InitOptions{});
  }
  TableSink simulate(double stop, double interval, sim::SimulationResult* out = nullptr) const {
    sim::SimulationOptions options;
    options.stop = stop;
    options.interval = interval;
    options.rtol = 1e-9;
    options.atol = 1e-9;
    TableSink table;
    sim::SimulationResult r = sim::simulate(*model, options, table);
    if (out) *out = r;
    return table;
  }
};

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

const char* kSwing = R"mo(model Swing
  parameter Real L = 2, g = 9.81;
  Real x(start = 1.2, fixed = true), y(start = -1.6), u(start = 0, fixed = true), v(start = 0), F, len;
equation
  len = sqrt(x^2 + y^2);
  der(x) = u; der(y) = v;
  der(u) = -F*x/len; der(v) = -F*y/len - g;
  x^2 + y^2 = L^2;
end Swing;
)mo";

// The pendulum in its angle from the downward vertical: phi'' = -(g/L) sin(phi), by classical
// Runge-Kutta with a small fixed step.
std::vector<double> swingAngle(double phi0, double L, double g, double stop, int steps) {
  double phi = phi0, w = 0.0, h = stop / steps;
  auto acc = [&](double p) { return -(g / L) * std::sin(p); };
  for (int i = 0; i < steps; ++i) {
    double k1p = w, k1w = acc(phi);
    double k2p = w + 0.5 * h * k1w, k2w = acc(phi + 0.5 * h * k1p);
    double k3p = w + 0.5 * h * k2w, k3w = acc(phi + 0.5 * h * k2p);
    double k4p = w + h * k3w, k4w = acc(phi + h * k3p);
    phi += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
  }
  return {phi, w};
}

TEST(CausalInit, IndexThreeSwingStartsAtRestWithTheRodTension) {
  Compiled c(kSwing);
  sim::InitResult r = c.init();
  auto value = [&](const char* name) { return r.y[c.model->unknownOf(c.model->flat.find(name))]; };
  // At rest at x = 1.2, y = -1.6 (the lower branch of x^2 + y^2 = 4): F = g (-y) / L.
  EXPECT_NEAR(value("x"), 1.2, 1e-12);
  EXPECT_NEAR(value("y"), -1.6, 1e-12);
  EXPECT_NEAR(value("F"), 9.81 * 1.6 / 2.0, 1e-9);
}

TEST(CausalInit, IndexThreeSwingFollowsTheAngleForm) {
  Compiled c(kSwing);
  TableSink t = c.simulate(2.0, 0.5);
  const double phi0 = std::atan2(1.2, 1.6);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    std::vector<double> ref = swingAngle(phi0, 2.0, 9.81, t.times()[i], 20000);
    EXPECT_NEAR(t.column("x")[i], 2.0 * std::sin(ref[0]), 1e-5) << "t = " << t.times()[i];
    EXPECT_NEAR(t.column("y")[i], -2.0 * std::cos(ref[0]), 1e-5) << "t = " << t.times()[i];
  }
}

const char* kDrain = R"mo(model Drain
  Real h;
initial equation
  h = 4;
equation
  der(h) = -2*sqrt(h);
end Drain;
)mo";

TEST(CausalInit, DrainSolvesTheLevelBeforeItsDerivative) {
  Compiled c(kDrain);
  sim::InitResult r = c.init();
  EXPECT_DOUBLE_EQ(r.y[0], 4.0);
  EXPECT_DOUBLE_EQ(r.yp[0], -4.0);
  // Explicit blocks need one Newton step each.
  EXPECT_LE(r.newtonIterations, 2);
  TableSink t = c.simulate(1.5, 0.25);
  for (std::size_t i = 0; i < t.times().size(); ++i)
    EXPECT_NEAR(t.column("h")[i], std::pow(2.0 - t.times()[i], 2), 1e-6) << "t = " << t.times()[i];
}

TEST(CausalInit, FastDecayWithAHugeRateConstantInitialises) {
  for (double k : {1e14, 1e16, 1e20}) {
    Compiled c("model Stiff\n  parameter Real k = " + std::to_string(k) +
               ";\n  Real x(start = 1, fixed = true);\nequation\n  der(x) = -k*x;\nend Stiff;\n");
    sim::InitResult r = c.init();
    EXPECT_DOUBLE_EQ(r.y[0], 1.0);
    EXPECT_NEAR(r.yp[0], -k, 1e-12 * k);
  }
}

TEST(SparseLuScaling, ColumnsOfVeryDifferentSizeAreNotSingular) {
  // The Jacobian of x = 1, der(x) = -k x in (x, der(x)): {{1, 0}, {k, 1}}, in CSC order.
  for (double k : {1e14, 1e15, 1e20}) {
    sim::SparseLu lu(2, {0, 2, 3}, {0, 1, 1});
    std::vector<double> values{1.0, k, 1.0};
    ASSERT_TRUE(lu.factor(values)) << k;
    std::vector<double> b{1.0, 0.0};
    lu.solve(b);
    EXPECT_DOUBLE_EQ(b[0], 1.0) << k;
    EXPECT_DOUBLE_EQ(b[1], -k) << k;
  }
  // Equal columns stay singular, however they are scaled.
  sim::SparseLu lu(2, {0, 2, 4}, {0, 1, 0, 1});
  std::vector<double> values{1.0, 1e15, 2.0, 2e15};
  EXPECT_FALSE(lu.factor(values));
}

TEST(CausalInit, AFailingBlockIsNamed) {
  // sqrt of a negative number has no solution: the block for z is named.
  Compiled c(R"mo(model NoRoot
  Real x(start = 1, fixed = true), z(start = 1);
equation
  der(x) = -x;
  z^2 = -1 - x^2;
end NoRoot;
)mo");
  ModelError e = errorOf([&] { c.init(); });
  EXPECT_TRUE(contains(e.message(), "solving z")) << e.message();
}

const char* kRedundant = R"mo(model Redundant
  parameter Real p_start = 5e5;
  Real p(start = 5e5, fixed = true);
initial equation
  p = p_start;
equation
  der(p) = -p;
end Redundant;
)mo";

TEST(RedundantInit, AConsistentDuplicateIsDroppedWithAWarning) {
  Compiled c(kRedundant);
  sim::InitResult r = c.init();
  EXPECT_DOUBLE_EQ(r.y[0], 5e5);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_TRUE(contains(r.warnings[0].message, "redundant and dropped")) << r.warnings[0].message;
  EXPECT_TRUE(contains(r.warnings[0].message, "fixed = true")) << r.warnings[0].message;
  EXPECT_EQ(r.warnings[0].loc.line, 3u);
  // The simulation runs: p = 5e5 exp(-t).
  sim::SimulationResult sr;
  TableSink t = c.simulate(1.0, 0.5, &sr);
  EXPECT_NEAR(t.column("p").back(), 5e5 * std::exp(-1.0), 1e-6 * 5e5);
  EXPECT_EQ(sr.initWarnings.size(), 1u);
}

TEST(RedundantInit, AnInconsistentDuplicateIsTheOverDeterminedError) {
  Compiled c(R"mo(model Inconsistent
  parameter Real p_start = 4e5;
  Real p(start = 5e5, fixed = true);
initial equation
  p = p_start;
equation
  der(p) = -p;
end Inconsistent;
)mo");
  ModelError e = errorOf([&] { c.init(); });
  EXPECT_TRUE(contains(e.message(), "over-determined")) << e.message();
  bool named = false;
  for (const lang::Note& n : e.notes()) named = named || contains(n.message, "does not hold");
  EXPECT_TRUE(named);
}

TEST(RedundantInit, ADuplicateOfAComputedVariableIsCheckedToo) {
  // y = 2 x follows from x; the initial equation y = 2 says the same.
  Compiled c(R"mo(model Computed
  Real x(start = 1, fixed = true), y;
initial equation
  y = 2;
equation
  der(x) = -x;
  y = 2*x;
end Computed;
)mo");
  sim::InitResult r = c.init();
  EXPECT_EQ(r.warnings.size(), 1u);
  EXPECT_DOUBLE_EQ(r.y[c.model->unknownOf(c.model->flat.find("x"))], 1.0);
}

TEST(DiscreteInit, InitialEquationSetsAWhenAssignedBoolean) {
  for (const char* eq : {"on = true", "pre(on) = true"}) {
    Compiled c(std::string(R"mo(model Disc
  Boolean on;
  Real x(start = 0, fixed = true);
initial equation
  )mo") + eq + R"mo(;
equation
  when x > 0.5 then on = false; end when;
  der(x) = if on then 1 else 0;
end Disc;
)mo");
    TableSink t = c.simulate(1.0, 0.25);
    // x rises at rate 1 while on, until x = 0.5 at t = 0.5, then stays.
    EXPECT_EQ(t.column("on").front(), 1.0) << eq;
    EXPECT_NEAR(t.column("x")[1], 0.25, 1e-7) << eq;
    EXPECT_NEAR(t.column("x").back(), 0.5, 1e-7) << eq;
    EXPECT_EQ(t.column("on").back(), 0.0) << eq;
  }
}

TEST(DiscreteInit, InitialEquationSetsAnIntegerFromParameters) {
  Compiled c(R"mo(model Counter
  parameter Integer n0 = 7;
  Integer n;
initial equation
  n = n0 + 1;
equation
  when sample(0.5, 1) then n = pre(n) + 1; end when;
end Counter;
)mo");
  TableSink t = c.simulate(1.0, 0.25);
  EXPECT_EQ(t.column("n").front(), 8.0);
  EXPECT_EQ(t.column("n").back(), 9.0);
}

// Modelica 3.6, 8.6: pre(u) of a Boolean that an equation computes is an unknown of the
// initialisation, set here by its initial equation (MSL's edge detectors write pre(u) = false).
// u = time < 0.5 is true at the start, so the rising edge y = u and not pre(u) is true at the
// initialisation exactly when pre(u) starts false: x = 1 then, x = 2 otherwise.
TEST(DiscreteInit, PreOfAComputedBooleanTakesItsInitialEquation) {
  for (bool p0 : {false, true}) {
    Compiled c(std::string(R"mo(model Edge
  parameter Boolean p0 = )mo") +
               (p0 ? "true" : "false") + R"mo(;
  Boolean u = time < 0.5;
  Boolean y = u and not pre(u);
  Real x;
initial equation
  pre(u) = p0;
  x = if y then 1 else 2;
equation
  der(x) = 0;
end Edge;
)mo");
    TableSink t = c.simulate(1.0, 0.25);
    EXPECT_EQ(t.column("x").front(), p0 ? 2.0 : 1.0) << p0;
    EXPECT_EQ(t.column("x").back(), p0 ? 2.0 : 1.0) << p0;
    EXPECT_EQ(t.column("y").back(), 0.0) << p0;
  }
}

// A discrete variable whose initial equation involves an unknown of the initialisation is an
// unknown too, computed after what it reads: here `on` from x's initial value (x's start value
// is 0, so a relation held at the start values would give false).
std::string switchedDecay(const std::string& initial) {
  return R"mo(model Switched
  Boolean on;
  Real x(start = 0);
initial equation
  )mo" + initial +
         R"mo(
equation
  when x < 0.5 then on = false; end when;
  der(x) = if on then -1 else 0;
end Switched;
)mo";
}

TEST(DiscreteInit, ABooleanFromARelationOnAState) {
  // x = 1 - t while on, until x = 0.5 at t = 0.5; from x = 0.2, on is false and x stays.
  for (double x0 : {1.0, 0.2}) {
    Compiled c(switchedDecay("x = " + std::to_string(x0) + ";\n  on = x > 0.5;"));
    TableSink t = c.simulate(1.0, 0.25);
    const bool on = x0 > 0.5;
    EXPECT_EQ(t.column("on").front(), on ? 1.0 : 0.0) << x0;
    EXPECT_NEAR(t.column("x")[1], on ? 0.75 : x0, 1e-7) << x0;
    EXPECT_NEAR(t.column("x").back(), on ? 0.5 : x0, 1e-7) << x0;
    EXPECT_EQ(t.column("on").back(), 0.0) << x0;
  }
}

TEST(DiscreteInit, ADiscreteRealFromAStateAndItsPre) {
  // d = 2 x at the start and at every sample (t = 0.5, 1): der(x) = -0.1 d piecewise, so
  // x(0.5) = 3 - 0.05 * 6 = 2.7 and x(1) = 2.7 - 0.05 * 5.4 = 2.43; the same with pre(d) = 2 x.
  for (const char* eq : {"d = 2*x", "pre(d) = 2*x"}) {
    Compiled c(std::string(R"mo(model Held
  discrete Real d;
  Real x(start = 3, fixed = true);
initial equation
  )mo") + eq + R"mo(;
equation
  when sample(0.5, 0.5) then d = 2*x; end when;
  der(x) = -0.1*d;
end Held;
)mo");
    sim::InitResult r = c.init();
    EXPECT_DOUBLE_EQ(r.parameters[c.model->varInfo[c.model->flat.find("d")].parameter], 6.0) << eq;
    TableSink t = c.simulate(1.0, 0.5);
    EXPECT_NEAR(t.column("x").back(), 2.43, 1e-7) << eq;
    EXPECT_NEAR(t.column("d").back(), 4.86, 1e-7) << eq;
  }
}

TEST(DiscreteInit, AnIntegerFromAnotherDiscreteVariable) {
  Compiled c(R"mo(model Chain
  Boolean on;
  Integer n;
  Real x(start = 0, fixed = true);
initial equation
  pre(on) = true;
  n = if on then 5 else 2;
equation
  when x > 1 then on = false; n = 3; end when;
  der(x) = if on then 1 else 0;
end Chain;
)mo");
  TableSink t = c.simulate(2.0, 0.5);
  EXPECT_EQ(t.column("n").front(), 5.0);
  EXPECT_EQ(t.column("on").front(), 1.0);
  EXPECT_EQ(t.column("n").back(), 3.0);
  EXPECT_NEAR(t.column("x").back(), 1.0, 1e-7);
}

TEST(DiscreteInit, TwoEqualInitialEquationsAreDroppedWithAWarning) {
  Compiled c(switchedDecay("x = 1;\n  on = true;\n  pre(on) = true;"));
  sim::InitResult r = c.init();
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_TRUE(contains(r.warnings[0].message, "redundant and dropped: initial equation 'pre(on)"))
      << r.warnings[0].message;
  EXPECT_EQ(r.warnings[0].loc.line, 7u);
  Compiled bad(switchedDecay("x = 1;\n  on = true;\n  pre(on) = false;"));
  ModelError e = errorOf([&] { bad.init(); });
  EXPECT_TRUE(contains(e.message(), "is over-determined: 2 equations compete for 1 unknown (on)"))
      << e.message();
  bool named = false;
  for (const lang::Note& n : e.notes())
    named = named || (contains(n.message, "does not hold") && contains(n.message, "pre(on)"));
  EXPECT_TRUE(named);
}

TEST(CausalInit, AConditionIsEvaluatedAfterTheVariableItTests) {
  // sqrt(h) is NaN at h's start value, so the whole system fails and the blocks are solved in
  // turn; s's equation reads h only in a condition (a zero derivative) yet must come after h's
  // block: s^3 + s = 2 gives s = 1 (not -1, as at h = -1), and der(h) = -2 s sqrt(h) = -4.
  Compiled c(R"mo(model Sign
  Real s, h(start = -1);
initial equation
  h = 4;
equation
  der(h) = -2*s*sqrt(h);
  s^3 + s = noEvent(if h > 1 then 2 else -2);
end Sign;
)mo");
  sim::InitResult r = c.init();
  const int h = c.model->unknownOf(c.model->flat.find("h"));
  EXPECT_DOUBLE_EQ(r.y[h], 4.0);
  EXPECT_NEAR(r.y[c.model->unknownOf(c.model->flat.find("s"))], 1.0, 1e-12);
  EXPECT_NEAR(r.yp[h], -4.0, 1e-12);
}

}  // namespace
}  // namespace pneumo
