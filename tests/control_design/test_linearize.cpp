// pneumo linearize against closed forms: a mass-spring-damper, an implicit algebraic
// unknown, a tank between two ISO 6358 orifices at its steady state, the index-3 pendulum at
// rest, a point after a simulation; the linear model as JSON and as a Modelica model that
// pneumo simulates; and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <numbers>
#include <sstream>

#include "engine/control/frequency_response.h"
#include "engine/control/linear_model_io.h"
#include "engine/sim/simulate.h"
#include "tests/control_design/test_support.h"

namespace pneumo {
namespace {

using testing::compileFile;
using testing::compileText;
using testing::linearizeModel;
using testing::runPneumo;

// m x'' + d x' + k x = F, with the spring and damper forces as (eliminated) algebraic unknowns.
const char* kMassSpringDamper = R"(
model MSD
  parameter Real m = 2;
  parameter Real k = 50;
  parameter Real d = 3;
  input Real F(start = 0);
  output Real pos;
  Real x(start = 0.1, fixed = true);
  Real v(start = 0, fixed = true);
  Real f_spring;
  Real f_damper;
equation
  der(x) = v;
  m*der(v) = F - f_spring - f_damper;
  f_spring = k*x;
  f_damper = d*v;
  pos = x;
end MSD;
)";

TEST(Linearize, MassSpringDamperGivesTheClosedFormMatrices) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, kMassSpringDamper);
  control::LinearModel lin = linearizeModel(model, {}, {"F"}, {"pos", "f_damper"});
  ASSERT_EQ(lin.states, (std::vector<std::string>{"x", "v"}));
  const double m = 2, k = 50, d = 3;
  Eigen::MatrixXd a(2, 2), b(2, 1), c(2, 2), dd(2, 1);
  a << 0, 1, -k / m, -d / m;
  b << 0, 1 / m;
  c << 1, 0, 0, d;
  dd << 0, 0;
  EXPECT_LT((lin.A - a).norm(), 1e-13) << lin.A;
  EXPECT_LT((lin.B - b).norm(), 1e-13) << lin.B;
  EXPECT_LT((lin.C - c).norm(), 1e-13) << lin.C;
  EXPECT_LT((lin.D - dd).norm(), 1e-13) << lin.D;
  // The operating point: x = 0.1 at rest, der(v) = -k x / m.
  EXPECT_DOUBLE_EQ(lin.stateValues[0], 0.1);
  EXPECT_NEAR(lin.stateDerivatives[1], -k * 0.1 / m, 1e-12);
  EXPECT_DOUBLE_EQ(lin.outputValues[0], 0.1);
}

TEST(Linearize, LibraryMassSpringDamperThroughItsFlanges) {
  // examples/mechanics: c = 100 N/m, d = 2 N.s/m, m = 1 kg; the cut forces are algebraic.
  lang::SourceManager sources;
  structure::CompiledModel model = compileFile(sources, "examples/mechanics/MassSpringDamper.mo");
  control::LinearModel lin = linearizeModel(model, {}, {}, {"mass.s"});
  ASSERT_EQ(lin.states, (std::vector<std::string>{"mass.s", "mass.v"}));
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, -100, -2;
  EXPECT_LT((lin.A - a).norm(), 1e-12) << lin.A;
  std::vector<std::complex<double>> l = control::eigenvalues(lin.A);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_NEAR(l[0].real(), -1.0, 1e-12);
  EXPECT_NEAR(std::abs(l[0].imag()), std::sqrt(99.0), 1e-12);
}

TEST(Linearize, ImplicitAlgebraicUnknownIsEliminatedExactly) {
  // z + z^3 = x stays implicit (IDA solves it); at x = 2, z = 1 and dz/dx = 1/(1 + 3 z^2) = 1/4.
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, R"(
model Implicit
  input Real u(start = 0.5);
  Real x(start = 2, fixed = true);
  Real z(start = 0.8);
  output Real y;
equation
  der(x) = -z + u;
  z + z^3 = x;
  y = 3*z + 2*der(x);
end Implicit;
)");
  ASSERT_EQ(model.report.daeSize, 2) << "z should be an algebraic unknown of the DAE";
  control::LinearModel lin = testing::linearizeDefaults(model, {});
  ASSERT_EQ(lin.inputs, std::vector<std::string>{"u"});
  ASSERT_EQ(lin.outputs, std::vector<std::string>{"y"});
  EXPECT_NEAR(lin.A(0, 0), -0.25, 1e-14);
  EXPECT_NEAR(lin.B(0, 0), 1.0, 1e-14);
  // y = 3 z + 2 x': C = 3/4 + 2 (-1/4), D = 2.
  EXPECT_NEAR(lin.C(0, 0), 0.25, 1e-14);
  EXPECT_NEAR(lin.D(0, 0), 2.0, 1e-14);
  EXPECT_NEAR(lin.stateDerivatives[0], -0.5, 1e-12);
}

// ISO 6358-1 with m = 0.5: m_flow = C rho0 p_up sqrt(1 - ((p_dn/p_up - b)/(1 - b))^2), and its
// derivatives with respect to either pressure.
struct Iso6358 {
  double c, b;
  static constexpr double kRho0 = 1.185;
  double flow(double up, double dn) const {
    double w = (dn / up - b) / (1 - b);
    return c * kRho0 * up * std::sqrt(1 - w * w);
  }
  double dFlowDup(double up, double dn) const {
    double w = (dn / up - b) / (1 - b);
    double dw = -dn / (up * up) / (1 - b);
    return c * kRho0 * (std::sqrt(1 - w * w) - up * w * dw / std::sqrt(1 - w * w));
  }
  double dFlowDdn(double up, double dn) const {
    double w = (dn / up - b) / (1 - b);
    return c * kRho0 * up * (-w / std::sqrt(1 - w * w)) / ((1 - b) * up);
  }
};

TEST(Linearize, TankAtSteadyStateHasTheIso6358Slope) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, R"(
model TankSteady
  Pneumo.Sources.FixedPressure supply(p = 6e5);
  Pneumo.Restrictions.OrificeISO6358 inlet(C = 4e-9, b = 0.3, subsonicIndex = 0.5);
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 2e5);
  Pneumo.Restrictions.OrificeISO6358 outlet(C = 1.2e-8, b = 0.3, subsonicIndex = 0.5);
  Pneumo.Sources.FixedPressure exhaust(p = 1e5);
equation
  connect(supply.port, inlet.port_a);
  connect(inlet.port_b, tank.ports[1]);
  connect(tank.ports[1], outlet.port_a);
  connect(outlet.port_b, exhaust.port);
end TankSteady;
)");
  control::OperatingPointOptions steady;
  steady.init = sim::InitMode::Steady;
  control::LinearModel lin = linearizeModel(model, steady, {}, {"inlet.m_flow"});
  ASSERT_EQ(lin.states, std::vector<std::string>{"tank.p"});
  const double p = lin.stateValues[0];
  const Iso6358 inlet{4e-9, 0.3}, outlet{1.2e-8, 0.3};
  // Both orifices subsonic at the steady state, and their flows equal there.
  ASSERT_GT(p / 6e5, 0.3);
  ASSERT_GT(1e5 / p, 0.3);
  EXPECT_NEAR(inlet.flow(6e5, p), outlet.flow(p, 1e5), 1e-10 * outlet.flow(p, 1e5));
  EXPECT_NEAR(lin.stateDerivatives[0], 0.0, 1e-6);
  // V der(p) = R T (m_in - m_out), isothermal at T0.
  const double rtOverV = 287.05 * 293.15 / 1e-4;
  const double slope = rtOverV * (inlet.dFlowDdn(6e5, p) - outlet.dFlowDup(p, 1e5));
  EXPECT_NEAR(lin.A(0, 0), slope, 1e-9 * std::abs(slope)) << "p = " << p;
  EXPECT_NEAR(lin.C(0, 0), inlet.dFlowDdn(6e5, p), 1e-9 * std::abs(inlet.dFlowDdn(6e5, p)));
}

TEST(Linearize, IndexThreePendulumAtRestOscillatesAtSqrtGOverL) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileFile(sources, "examples/mechanics/Pendulum.mo");
  ASSERT_EQ(model.report.index, 3);
  control::OperatingPointOptions rest;
  rest.overrides = {{"theta0", 0.0}, {"L", 0.5}};
  control::LinearModel lin = linearizeModel(model, rest, {}, {"x", "F"});
  // The states index reduction chose (x, vx at the bottom); y, vy and F are eliminated.
  ASSERT_EQ(lin.states, (std::vector<std::string>{"x", "vx"}));
  std::vector<std::complex<double>> l = control::eigenvalues(lin.A);
  ASSERT_EQ(l.size(), 2u);
  const double w = std::sqrt(9.81 / 0.5);
  for (std::complex<double> e : l) {
    EXPECT_NEAR(e.real(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(e.imag()), w, 1e-12);
  }
  // The tension at rest is m g, and it does not change to first order with x.
  EXPECT_NEAR(lin.outputValues[1], 9.81, 1e-9);
  EXPECT_NEAR(lin.C(1, 0), 0.0, 1e-9);
}

TEST(Linearize, AfterASimulationToT) {
  // examples/control/FirstOrderLag: y(t) = 2 (1 - exp(-2 t)) after the unit step; A = -1/T.
  lang::SourceManager sources;
  structure::CompiledModel model = compileFile(sources, "examples/control/FirstOrderLag.mo");
  control::OperatingPointOptions at;
  at.at = 1.0;
  at.rtol = 1e-10;
  control::LinearModel lin = linearizeModel(model, at, {"lag.k"}, {"lag.y"});
  EXPECT_DOUBLE_EQ(lin.time, 1.0);
  const double y = 2 * (1 - std::exp(-2.0));
  EXPECT_NEAR(lin.stateValues[0], y, 1e-8);
  EXPECT_NEAR(lin.stateDerivatives[0], (2 - y) / 0.5, 1e-7);
  EXPECT_NEAR(lin.A(0, 0), -2.0, 1e-14);
  // d(der(y))/dk = u / T = 2.
  EXPECT_NEAR(lin.B(0, 0), 2.0, 1e-14);
}

TEST(Linearize, JsonReadsBackBitForBit) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, kMassSpringDamper);
  control::LinearModel lin = linearizeModel(model, {}, {"F", "k"}, {"pos"});
  const std::string path = testing::scratchDir() + "/msd_lin.json";
  control::writeFileAtomically(path, control::linearModelJson(lin));
  control::LinearModel back = control::readLinearModel(path);
  EXPECT_EQ(back.states, lin.states);
  EXPECT_EQ(back.inputs, lin.inputs);
  EXPECT_EQ(back.outputs, lin.outputs);
  EXPECT_EQ(back.A, lin.A);
  EXPECT_EQ(back.B, lin.B);
  EXPECT_EQ(back.C, lin.C);
  EXPECT_EQ(back.D, lin.D);
  EXPECT_EQ(back.stateValues, lin.stateValues);
  EXPECT_EQ(back.inputValues, lin.inputValues);
}

// Keeps the rows of one column.
class Column : public sim::RowSink {
 public:
  void header(const std::vector<std::string>&) override {}
  void row(double t, const std::vector<double>& v) override {
    time.push_back(t);
    value.push_back(v[0]);
  }
  std::vector<double> time, value;
};

TEST(Linearize, ModelicaFormIsAModelThatSimulatesTheStepResponse) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, kMassSpringDamper);
  control::LinearModel lin = linearizeModel(model, {}, {"F"}, {"pos"});
  const std::string text = control::linearModelModelica(lin, "MSDLinear");
  lang::SourceManager sources2;
  structure::CompiledModel linear = compileText(sources2, text, "MSDLinear.mo");
  sim::SimulationOptions options;
  options.stop = 3.0;
  options.interval = 0.5;
  options.rtol = 1e-10;
  options.overrides = {{"du_F", 1.0}};
  options.vars = {"dy_pos"};
  Column rows;
  sim::simulate(linear, options, rows);
  // m x'' + d x' + k x = 1 from rest: x = (1 - exp(-z w t) (cos wd t + z w / wd sin wd t)) / k.
  const double m = 2, k = 50, d = 3, w = std::sqrt(k / m), z = d / (2 * std::sqrt(k * m)),
               wd = w * std::sqrt(1 - z * z);
  ASSERT_EQ(rows.time.size(), 7u);
  for (std::size_t r = 0; r < rows.time.size(); ++r) {
    const double t = rows.time[r];
    const double x =
        (1 - std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t))) / k;
    EXPECT_NEAR(rows.value[r], x, 1e-8) << "t = " << t << "\n" << text;
  }
}

TEST(Linearize, KneeRigAt40AgreesWithCentralDifferencesOfTheSolvedDerivatives) {
  // An independent check of the elimination on the 12-state rig: perturb one state, solve
  // x' and the algebraic unknowns again by Newton (completeOperatingPoint), difference.
  lang::SourceManager sources;
  structure::CompiledModel model = compileFile(sources, "models/KneeRig/KneeRigAt40.mo");
  control::OperatingPoint point = control::simulateToOperatingPoint(model, {});
  control::completeOperatingPoint(model, point);
  control::LinearModel lin = control::linearize(model, point, control::topLevelInputs(model),
                                                control::topLevelOutputs(model));
  ASSERT_EQ(lin.states.size(), 12u);
  // At rest at 40 degrees: no angular velocity or acceleration.
  const int w = model.unknownOf(model.flat.find("rig.shank.w"));
  EXPECT_NEAR(point.y[model.unknownOf(model.flat.find("rig.shank.phi"))],
              40 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(point.y[w], 0.0, 1e-12);
  EXPECT_NEAR(point.yp[w], 0.0, 1e-9);
  std::vector<int> stateUnknown;
  for (const std::string& s : lin.states)
    stateUnknown.push_back(model.unknownOf(model.flat.find(s)));
  for (std::size_t j = 0; j < stateUnknown.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(point.y[stateUnknown[j]]));
    std::vector<double> plus, minus;
    for (double sign : {1.0, -1.0}) {
      control::OperatingPoint moved = point;
      moved.y[stateUnknown[j]] += sign * h;
      control::completeOperatingPoint(model, moved);
      std::vector<double>& out = sign > 0 ? plus : minus;
      for (int k : stateUnknown) out.push_back(moved.yp[k]);
    }
    for (std::size_t i = 0; i < stateUnknown.size(); ++i) {
      const double difference = (plus[i] - minus[i]) / (2 * h);
      const double scale = lin.A.row(static_cast<Eigen::Index>(i)).cwiseAbs().maxCoeff();
      EXPECT_NEAR(lin.A(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), difference,
                  1e-5 * scale)
          << "d der(" << lin.states[i] << ") / d " << lin.states[j];
    }
  }
}

TEST(Linearize, InputsMustBeInputsOrFreeParametersAndFollowBindings) {
  lang::SourceManager sources;
  structure::CompiledModel model = compileText(sources, R"(
model Bad
  parameter Real k = 2;
  parameter Real k2 = 2*k;
  parameter Boolean stiff = true;
  Real x(start = 1, fixed = true);
equation
  if stiff then
    der(x) = -k2*x;
  else
    der(x) = -x;
  end if;
end Bad;
)");
  auto message = [&](const std::string& name) {
    try {
      control::resolveInputs(model, {name});
    } catch (const lang::ModelError& e) {
      return (e.loc().valid() ? e.loc().str() + ": " : std::string()) + e.message();
    }
    return std::string("no error");
  };
  EXPECT_NE(message("x").find("test.mo:6:8: --inputs x: 'x' is a variable the model computes"),
            std::string::npos)
      << message("x");
  EXPECT_NE(message("stiff").find("structural parameter"), std::string::npos) << message("stiff");
  EXPECT_NE(message("kk").find("no variable 'kk'"), std::string::npos) << message("kk");
  EXPECT_EQ(control::resolveInputs(model, {"k2"}).size(), 1u);
  // k2 = 2 k: the derivative with respect to k goes through k2's binding, d(-k2 x)/dk = -2 x;
  // with k2 an input too, k2 is set from outside and no longer follows k.
  EXPECT_DOUBLE_EQ(linearizeModel(model, {}, {"k"}, {}).B(0, 0), -2.0);
  control::LinearModel both = linearizeModel(model, {}, {"k", "k2"}, {});
  EXPECT_EQ(both.B(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(both.B(0, 1), -1.0);
}

TEST(LinearizeCommand, WritesJsonAndModelicaAndPrintsTheEigenvalues) {
  const std::string dir = testing::scratchDir();
  testing::CommandResult r =
      runPneumo("linearize examples/mechanics/MassSpringDamper.mo --outputs mass.s -o '" + dir +
                "/msd.json' --format modelica");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(
                "-1 +- 9.94987i  (time constant 1 s, natural frequency 1.59155 Hz, damping 0.1)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("slowest time constant 1 s, fastest 1 s"), std::string::npos) << r.output;
  std::ifstream json(dir + "/msd.json"), mo(dir + "/msd.mo");
  ASSERT_TRUE(json.good());
  ASSERT_TRUE(mo.good());
  // The Modelica form simulates with pneumo (at rest: the deviations stay zero).
  testing::CommandResult sim = runPneumo(
      "simulate '" + dir + "/msd.mo' --stop 1 --vars dy_mass_s -o '" + dir + "/msd_lin.csv'");
  EXPECT_EQ(sim.status, 0) << sim.output;
}

TEST(LinearizeCommand, BadArgumentsAndModels) {
  testing::CommandResult r =
      runPneumo("linearize examples/control/FirstOrderLag.mo --at 1 --init steady");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--at and --init steady exclude each other"), std::string::npos)
      << r.output;
  r = runPneumo("linearize examples/control/FirstOrderLag.mo --outputs lag.yy");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("--outputs: the model has no variable 'lag.yy'; did you mean: lag.y"),
            std::string::npos)
      << r.output;
  r = runPneumo("linearize examples/control/FirstOrderLag.mo --at -1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("before the model's start time"), std::string::npos) << r.output;
  r = runPneumo("linearize examples/control/FirstOrderLag.mo --frobnicate");
  EXPECT_EQ(r.status, 2) << r.output;
}

}  // namespace
}  // namespace pneumo
