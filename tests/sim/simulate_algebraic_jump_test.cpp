// A solution branch of the algebraic equations that ends: a Schmitt trigger (an op-amp with
// saturating output and positive feedback, smooth(0, noEvent(...)) limits, no states) has, in its
// hysteresis band, two stable solutions; where the input leaves the band the one it is on
// ends in a fold and IDA's step size collapses. The run holds the states, finds the other
// solution and goes on (Run::jumpAlgebraic). Switching times against the closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// Our own pins, resistor, source and limited op-amp; vIn = -2 cos(2 pi t) starts below the
// band, so the initial solution is the lower rail (the start values say so).
constexpr const char* kSchmittTrigger = R"(package Circuit
  connector Pin
    Real v;
    flow Real i;
  end Pin;
  model Resistor
    parameter Real R;
    Pin p, n;
  equation
    p.v - n.v = R*p.i;
    p.i + n.i = 0;
  end Resistor;
  model Ground
    Pin p;
  equation
    p.v = 0;
  end Ground;
  model CosineSource
    parameter Real V, f;
    Pin p, n;
  equation
    p.v - n.v = -V*cos(2*3.14159265358979323846*f*time);
    p.i + n.i = 0;
  end CosineSource;
  model LimitedOpAmp
    parameter Real V0 = 15000, Vps = 15, Vns = -15;
    Pin in_p, in_n, out;
    Real vIn = in_p.v - in_n.v;
  equation
    in_p.i = 0;
    in_n.i = 0;
    out.v = smooth(0, noEvent(if V0*vIn > Vps then Vps else if V0*vIn < Vns then Vns else V0*vIn));
  end LimitedOpAmp;
  model HomotopyOpAmp "LimitedOpAmp whose simplified model for homotopy() is one rail"
    parameter Real V0 = 15000, Vps = 15, Vns = -15, rail = Vns;
    Pin in_p, in_n, out;
    Real vIn = in_p.v - in_n.v;
  equation
    in_p.i = 0;
    in_n.i = 0;
    out.v = homotopy(actual = smooth(0, noEvent(if V0*vIn > Vps then Vps else if V0*vIn < Vns
      then Vns else V0*vIn)), simplified = rail);
  end HomotopyOpAmp;
  model SchmittAtRest "input 0: inside the band, the lower and upper rails both solve it"
    parameter Real rail;
    HomotopyOpAmp opAmp(rail = rail);
    Resistor r1(R = 1000), r2(R = 15000);
    Ground ground;
  equation
    connect(ground.p, r1.p);
    connect(r1.n, opAmp.in_p);
    connect(r2.p, opAmp.in_p);
    connect(r2.n, opAmp.out);
    connect(opAmp.in_n, ground.p);
  end SchmittAtRest;
  model Schmitt
    parameter Real R1 = 1000, R2 = 15000;
    LimitedOpAmp opAmp(in_p(v(start = -2)), out(v(start = -15)));
    Resistor r1(R = R1), r2(R = R2);
    CosineSource source(V = 2, f = 1);
    Ground ground;
  equation
    connect(source.p, r1.p);
    connect(r1.n, opAmp.in_p);
    connect(r2.p, opAmp.in_p);
    connect(r2.n, opAmp.out);
    connect(opAmp.in_n, ground.p);
    connect(source.n, ground.p);
  end Schmitt;
end Circuit;
)";

// The input level at which the rail vRail's solution ends: V0 vIn_p = vRail there, with
// vIn_p = (vIn R2 + vRail R1) / (R1 + R2).
double switchLevel(double vRail) {
  const double V0 = 15000, R1 = 1000, R2 = 15000;
  return vRail * (R1 + R2) / (V0 * R2) - vRail * R1 / R2;
}

struct JumpRun {
  structure::CompiledModel model;
  testing::TableSink sink;
  sim::SimulationResult result;
};

void simulateText(JumpRun& run, const std::string& text, const std::string& top, double stop) {
  lang::SourceManager sources;
  LoadOptions load;
  load.modelName = top;
  run.model = structure::compileStructure(flattenText(sources, "jump.mo", text, load));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = 0.001;
  options.rtol = 1e-6;
  run.result = sim::simulate(run.model, options, run.sink);
}

// The times at which out.v changes sign, taken as the first row on the new side.
std::vector<double> switchingTimes(const testing::TableSink& sink) {
  const std::vector<double>& v = sink.column("opAmp.out.v");
  std::vector<double> times;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if ((v[i] > 0) != (v[i - 1] > 0)) times.push_back(sink.times()[i]);
  }
  return times;
}

TEST(SimulateAlgebraicJump, SchmittTriggerSwitchesAtTheEndsOfItsHysteresisBand) {
  JumpRun run;
  simulateText(run, kSchmittTrigger, "Circuit.Schmitt", 2.0);
  ASSERT_EQ(run.model.report.daeSize, 1);
  // -2 cos(2 pi t) rises through the upper level, then falls through the lower one.
  const double up = switchLevel(-15.0), down = switchLevel(15.0);
  EXPECT_NEAR(up, 1.0 - 16.0 / 15000.0, 1e-12);
  const double rise = std::acos(-up / 2.0) / (2.0 * std::numbers::pi);
  const double fall = 1.0 - std::acos(-down / 2.0) / (2.0 * std::numbers::pi);
  const std::vector<double> times = switchingTimes(run.sink);
  ASSERT_EQ(times.size(), 4u);
  const std::vector<double> exact = {rise, fall, 1.0 + rise, 1.0 + fall};
  for (std::size_t k = 0; k < exact.size(); ++k) EXPECT_NEAR(times[k], exact[k], 1e-5) << k;
  EXPECT_EQ(run.result.algebraicJumps, 4);
  // On the rails between the switches (the rows at them are IDA's last values, held to the
  // tolerances, before and after the jump): the output and the divider's voltage.
  const std::vector<double>& out = run.sink.column("opAmp.out.v");
  const std::vector<double>& inP = run.sink.column("opAmp.in_p.v");
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = run.sink.times()[i], u = -2.0 * std::cos(2.0 * std::numbers::pi * t);
    if (std::abs(std::fmod(t, 1.0) - rise) < 1e-5 || std::abs(std::fmod(t, 1.0) - fall) < 1e-5)
      continue;
    EXPECT_NEAR(std::abs(out[i]), 15.0, 1e-6) << t;
    EXPECT_NEAR(inP[i], (u * 15000.0 + out[i] * 1000.0) / 16000.0, 1e-6) << t;
  }
  ASSERT_FALSE(run.result.warnings.empty());
  EXPECT_NE(run.result.warnings[0].message.find("another solution was found"), std::string::npos)
      << run.result.warnings[0].message;
}

// At rest (input 0) the trigger has three solutions: either rail and the unstable 0 between
// them, which Newton from the start values 0 finds. homotopy()'s simplified model names the
// rail, and the initialisation follows it (Modelica's homotopy, as the MSL's op-amps use it).
TEST(SimulateAlgebraicJump, HomotopyPicksTheRailItsSimplifiedModelStartsOn) {
  for (double rail : {-15.0, 15.0}) {
    JumpRun run;
    simulateText(run,
                 std::string(kSchmittTrigger) + "model Top\n  Circuit.SchmittAtRest c(rail = " +
                     std::to_string(rail) + ");\nend Top;\n",
                 "Top", 0.01);
    EXPECT_NEAR(run.sink.column("c.opAmp.out.v").front(), rail, 1e-9) << rail;
    EXPECT_NEAR(run.sink.column("c.opAmp.in_p.v").front(), rail / 16.0, 1e-9) << rail;
    EXPECT_NEAR(run.sink.column("c.opAmp.out.v").back(), rail, 1e-9) << rail;
    EXPECT_GT(run.result.initHomotopySteps, 0);
  }
}

// x^2 = 1 - t has no real solution after t = 1: no other solution is found, and the run
// stops with IDA's failure as before.
constexpr const char* kNoContinuation = R"(model NoContinuation
  Real x(start = 1);
equation
  x^2 = 1 - time;
end NoContinuation;
)";

TEST(SimulateAlgebraicJump, ABranchWithNoOtherSolutionStillStopsTheRun) {
  JumpRun run;
  try {
    simulateText(run, kNoContinuation, "", 2.0);
    FAIL() << "the run went through";
  } catch (const sim::SolverError& e) {
    EXPECT_NEAR(e.time(), 1.0, 1e-3) << e.what();
    EXPECT_NE(std::string(e.what()).find("IDA failed at t = "), std::string::npos) << e.what();
  }
}

// A collapsed step where the algebraic solution goes on: the state's derivative steps from 0 to
// 1e12 at t = 0.5 with no event (noEvent), so IDA's corrector fails there with ever smaller
// steps. With the states held, the algebraic equation's solution is where it was (y stays 0):
// that is no jump, and the run stops with IDA's failure instead of restarting over it.
constexpr const char* kKick = R"(model Kick
  Real x(start = 0, fixed = true);
  Real y;
equation
  der(x) = noEvent(if time < 0.5 then 0 else 1e12);
  y^3 + y = x;
end Kick;
)";

TEST(SimulateAlgebraicJump, ACollapsedStepWithTheSolutionNextToItIsReportedNotJumpedOver) {
  JumpRun run;
  try {
    simulateText(run, kKick, "", 1.0);
    FAIL() << "the run went through with " << run.result.algebraicJumps << " jumps";
  } catch (const sim::SolverError& e) {
    EXPECT_NEAR(e.time(), 0.5, 1e-6) << e.what();
    EXPECT_NE(std::string(e.what()).find("IDA_CONV_FAIL"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pneumo
