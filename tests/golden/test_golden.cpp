// Golden tests: example models simulated through the whole pipeline (flattenFile, compile,
// simulate) and compared with closed-form solutions.
//
// Every comparison is tied to the relative tolerance: each model runs at rtol = 1e-6 and
// rtol = 1e-8 (atol defaults to rtol, scaled by each variable's nominal), the error must stay
// below kErrorFactor * rtol in the scale named at each check, and the tighter run must be
// more accurate than the looser one. Parameter values come from the compiled model
// (parameterValues), never from copies of the numbers in the .mo files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "tests/support/table_sink.h"
#include "engine/structure/compiled_model.h"
#include "tests/golden/tank_reference.h"

namespace pneumo {
namespace {

// Allowed global error, in units of rtol (in the scale given at each comparison). The largest
// measured is about 50 rtol (phase error of the mass-spring-damper after 8 periods).
constexpr double kErrorFactor = 100.0;
// The two tolerances every model runs at.
constexpr double kLooseRtol = 1e-6;
constexpr double kTightRtol = 1e-8;
// The tight run (100 times smaller rtol) must be at least this many times more accurate.
constexpr double kImprovement = 10.0;

std::string examplePath(const std::string& relative) {
  return std::string(PNEUMO_SOURCE_DIR) + "/examples/" + relative;
}

// Stores every output row, column by column.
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

void readParameters(Loaded& loaded) {
  std::vector<double> values = sim::parameterValues(loaded.model, {});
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

TableSink run(const Loaded& loaded, double rtol, double stop, double interval,
              std::vector<std::string> vars) {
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

// Largest |simulated - reference| / scale over the rows with from <= t <= to.
struct Worst {
  double error = 0.0;
  double time = 0.0;
};

Worst worstError(const TableSink& table, const std::string& column,
                 const std::function<double(double)>& reference,
                 const std::function<double(double)>& scale, double from, double to) {
  Worst worst;
  const std::vector<double>& times = table.times();
  const std::vector<double>& values = table.column(column);
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (times[i] < from || times[i] > to) continue;
    double error = std::abs(values[i] - reference(times[i])) / scale(times[i]);
    if (!(error <= worst.error)) worst = {error, times[i]};
  }
  return worst;
}

void report(const std::string& what, double rtol, const Worst& worst) {
  std::printf("[golden] %-52s rtol %.0e: max error %.3e (%.1f rtol) at t = %.4g\n", what.c_str(),
              rtol, worst.error, worst.error / rtol, worst.time);
}

// Checks one error against K rtol and prints it.
void expectWithin(const std::string& what, double rtol, const Worst& worst) {
  report(what, rtol, worst);
  EXPECT_LT(worst.error, kErrorFactor * rtol)
      << what << " at rtol " << rtol << ": error " << worst.error << " at t = " << worst.time;
}

// The run at kTightRtol must beat the run at kLooseRtol by kImprovement.
void expectMoreAccurate(const std::string& what, double loose, double tight) {
  std::printf("[golden] %-52s error ratio rtol 1e-6 / rtol 1e-8: %.1f\n", what.c_str(),
              loose / tight);
  EXPECT_LT(tight * kImprovement, loose) << what << ": error " << tight << " at rtol " << kTightRtol
                                         << " vs " << loose << " at " << kLooseRtol;
}

// The library constants behind the tank's closed form, read through the pipeline.
struct AirConstants {
  double R = 0.0, rho0 = 0.0, T0 = 0.0;
};

AirConstants airConstants() {
  const std::string probe =
      "model AirProbe\n"
      "  parameter Real R = Pneumo.Media.Air.R;\n"
      "  parameter Real rho0 = Pneumo.Media.Air.rho0;\n"
      "  parameter Real T0 = Pneumo.Media.Air.T0;\n"
      "  Real x(start = 0, fixed = true);\n"
      "equation\n"
      "  der(x) = 0;\n"
      "end AirProbe;\n";
  std::unique_ptr<Loaded> loaded = loadText("AirProbe.mo", probe);
  return {loaded->parameter("R"), loaded->parameter("rho0"), loaded->parameter("T0")};
}

// TankParams from the compiled tank example; boundary is the name of the boundary pressure.
testref::TankParams tankParams(const Loaded& loaded, const std::string& boundary) {
  AirConstants air = airConstants();
  testref::TankParams q;
  q.V = loaded.parameter("tank.V");
  q.T = loaded.parameter("tank.T_start");
  q.C = loaded.parameter("orifice.C");
  q.b = loaded.parameter("orifice.b");
  q.pr_lam = loaded.parameter("orifice.pr_lam");
  q.R = air.R;
  q.rho0 = air.rho0;
  q.T0 = air.T0;
  q.p_start = loaded.parameter("tank.p_start");
  q.p_downstream_or_supply = loaded.parameter(boundary);
  // The closed form holds for the elliptic law and one temperature for tank and orifice.
  EXPECT_EQ(loaded.parameter("orifice.subsonicIndex"), 0.5);
  EXPECT_EQ(loaded.parameter("orifice.T"), q.T);
  return q;
}

struct TankErrors {
  Worst choked, subsonic, laminar, massFlow, mass;
  double overall = 0.0;
};

// Simulates a tank example at rtol and compares p, m_flow and m with the closed form.
TankErrors checkTank(const Loaded& loaded, const testref::TankParams& q, bool charge, double rtol,
                     const std::string& label) {
  const double stop = 1.0;
  TableSink table = run(loaded, rtol, stop, 1e-3, {"tank.p", "orifice.m_flow", "tank.m"});
  auto pressure = [&](double t) {
    return charge ? testref::chargePressure(q, t) : testref::dischargePressure(q, t);
  };
  const double t1 = charge ? testref::chargeChokedEndTime(q) : testref::dischargeChokedEndTime(q);
  const double tL =
      charge ? testref::chargeLaminarStartTime(q) : testref::dischargeLaminarStartTime(q);
  // Pressure relative to its current value (what rtol controls), phase by phase.
  auto relative = [&](double t) { return pressure(t); };
  TankErrors e;
  e.choked = worstError(table, "tank.p", pressure, relative, 0.0, t1);
  e.subsonic = worstError(table, "tank.p", pressure, relative, t1, tL);
  e.laminar = worstError(table, "tank.p", pressure, relative, tL, stop);
  // Mass flow (positive from supply to tank or tank to atmosphere). Near the laminar branch
  // m_flow is far more sensitive to p than to anything else (d ln m_flow / d ln p reaches about
  // 50 for the charge), so its error is measured in the scale m_flow(0) + p |dm_flow/dp|: an
  // error of rtol in p alone gives an error of about rtol there.
  const double pUp0 = std::max(q.p_start, q.p_downstream_or_supply);
  const double pDn0 = std::min(q.p_start, q.p_downstream_or_supply);
  const double flow0 = testref::orificeMassFlow(q, pUp0, pDn0);
  auto flowAt = [&](double p) {
    return charge ? testref::orificeMassFlow(q, q.p_downstream_or_supply, p)
                  : testref::orificeMassFlow(q, p, q.p_downstream_or_supply);
  };
  auto flow = [&](double t) { return flowAt(pressure(t)); };
  auto flowScale = [&](double t) {
    const double p = pressure(t), h = 1e-7 * p;
    return flow0 + p * std::abs(flowAt(p + h) - flowAt(p - h)) / (2 * h);
  };
  e.massFlow = worstError(table, "orifice.m_flow", flow, flowScale, 0.0, stop);
  // The flow is the orifice law at the simulated pressure (an eliminated algebraic variable).
  const std::vector<double>& pSim = table.column("tank.p");
  const std::vector<double>& flowSim = table.column("orifice.m_flow");
  double lawError = 0.0;
  for (std::size_t i = 0; i < pSim.size(); ++i) {
    lawError = std::max(lawError, std::abs(flowSim[i] - flowAt(pSim[i])) / flow0);
  }
  EXPECT_LT(lawError, 1e-12) << label << ": m_flow is not the orifice law of the simulated p";
  auto mass = [&](double t) { return testref::tankMass(q, pressure(t)); };
  e.mass = worstError(table, "tank.m", mass, mass, 0.0, stop);
  expectWithin(label + " p, choked phase", rtol, e.choked);
  expectWithin(label + " p, subsonic phase", rtol, e.subsonic);
  expectWithin(label + " p, laminar phase", rtol, e.laminar);
  expectWithin(label + " m_flow / (m_flow(0) + p dm_flow/dp)", rtol, e.massFlow);
  expectWithin(label + " m", rtol, e.mass);
  e.overall = std::max({e.choked.error, e.subsonic.error, e.laminar.error});
  // Every phase is actually visited by the output rows.
  EXPECT_GT(t1, 0.01);
  EXPECT_LT(tL, stop - 0.1);
  return e;
}

TEST(GoldenTank, DischargeMatchesClosedForm) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("tank/TankDischarge.mo"));
  testref::TankParams q = tankParams(*loaded, "atmosphere.p");
  TankErrors loose = checkTank(*loaded, q, false, kLooseRtol, "TankDischarge");
  TankErrors tight = checkTank(*loaded, q, false, kTightRtol, "TankDischarge");
  expectMoreAccurate("TankDischarge p", loose.overall, tight.overall);
  expectMoreAccurate("TankDischarge m_flow", loose.massFlow.error, tight.massFlow.error);
}

TEST(GoldenTank, ChargeMatchesClosedForm) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("tank/TankCharge.mo"));
  testref::TankParams q = tankParams(*loaded, "supply.p");
  TankErrors loose = checkTank(*loaded, q, true, kLooseRtol, "TankCharge");
  TankErrors tight = checkTank(*loaded, q, true, kTightRtol, "TankCharge");
  expectMoreAccurate("TankCharge p", loose.overall, tight.overall);
  expectMoreAccurate("TankCharge m_flow", loose.massFlow.error, tight.massFlow.error);
}

// The reference values quoted in the example files, as a check on the parameters read.
TEST(GoldenTank, ReferenceValuesOfTheExamples) {
  std::unique_ptr<Loaded> discharge = loadFile(examplePath("tank/TankDischarge.mo"));
  testref::TankParams qd = tankParams(*discharge, "atmosphere.p");
  EXPECT_NEAR(testref::dischargePressure(qd, 0.1), 402648.8256, 1e-3);
  EXPECT_NEAR(testref::dischargeChokedEndTime(qd), 0.14406475, 1e-8);
  std::unique_ptr<Loaded> charge = loadFile(examplePath("tank/TankCharge.mo"));
  testref::TankParams qc = tankParams(*charge, "supply.p");
  EXPECT_NEAR(testref::chargePressure(qc, 0.1), 335525.5371, 1e-3);
  EXPECT_NEAR(testref::chargeLaminarStartTime(qc), 0.29971798, 1e-8);
}

TEST(GoldenMechanics, MassSpringDamperMatchesUnderdampedSolution) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("mechanics/MassSpringDamper.mo"));
  const double m = loaded->parameter("mass.m");
  const double c = loaded->parameter("spring.c");
  const double d = loaded->parameter("damper.d");
  const double sEq = loaded->parameter("fixed.s0") + loaded->parameter("spring.s_rel0");
  const double x0 = loaded->parameter("mass.s_start") - sEq;
  const double v0 = loaded->parameter("mass.v_start");
  const double w0 = std::sqrt(c / m);
  const double zeta = d / (2.0 * std::sqrt(c * m));
  ASSERT_GT(zeta, 0.0);
  ASSERT_LT(zeta, 1.0) << "the closed form below is the underdamped one";
  ASSERT_GT(std::abs(x0), 0.0);
  const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
  const double sigma = zeta * w0;
  // x = e^(-sigma t) (x0 cos(wd t) + (v0 + sigma x0)/wd sin(wd t))
  auto position = [&](double t) {
    return sEq + std::exp(-sigma * t) *
                     (x0 * std::cos(wd * t) + (v0 + sigma * x0) / wd * std::sin(wd * t));
  };
  auto velocity = [&](double t) {
    return std::exp(-sigma * t) *
           (v0 * std::cos(wd * t) - (w0 * w0 * x0 + sigma * v0) / wd * std::sin(wd * t));
  };
  const double stop = 5.0;
  const double amplitude = std::abs(x0) + std::abs(v0) / w0;
  Worst posWorst[2], velWorst[2];
  const double rtols[2] = {kLooseRtol, kTightRtol};
  for (int k = 0; k < 2; ++k) {
    TableSink table = run(*loaded, rtols[k], stop, 0.01, {"mass.s", "mass.v", "spring.f"});
    // Position relative to its magnitude |s| (the scale rtol refers to); velocity relative
    // to its amplitude w0 x0.
    posWorst[k] = worstError(
        table, "mass.s", position, [&](double t) { return std::abs(position(t)); }, 0.0, stop);
    velWorst[k] = worstError(
        table, "mass.v", velocity, [&](double) { return w0 * amplitude; }, 0.0, stop);
    expectWithin("MassSpringDamper s / |s|", rtols[k], posWorst[k]);
    expectWithin("MassSpringDamper v / (w0 x0)", rtols[k], velWorst[k]);
    Worst displacement = worstError(
        table, "mass.s", position, [&](double) { return amplitude; }, 0.0, stop);
    report("MassSpringDamper s, relative to x0 (info)", rtols[k], displacement);
    // The spring force follows Hooke's law on the simulated position.
    Worst hooke = worstError(
        table, "spring.f", [&](double t) { return c * (position(t) - sEq); },
        [&](double) { return c * amplitude; }, 0.0, stop);
    expectWithin("MassSpringDamper spring.f / (c x0)", rtols[k], hooke);
  }
  expectMoreAccurate("MassSpringDamper s", posWorst[0].error, posWorst[1].error);
  expectMoreAccurate("MassSpringDamper v", velWorst[0].error, velWorst[1].error);
}

TEST(GoldenControl, FirstOrderLagStepResponse) {
  std::unique_ptr<Loaded> loaded = loadFile(examplePath("control/FirstOrderLag.mo"));
  const double k = loaded->parameter("lag.k");
  const double T = loaded->parameter("lag.T");
  const double y0 = loaded->parameter("lag.y_start");
  const double u = loaded->parameter("step.offset") + loaded->parameter("step.height");
  ASSERT_LE(loaded->parameter("step.startTime"), 0.0) << "the closed form assumes u = const";
  ASSERT_GT(T, 0.0);
  auto output = [&](double t) { return k * u + (y0 - k * u) * std::exp(-t / T); };
  const double stop = 6.0 * T;
  Worst worst[2];
  const double rtols[2] = {kLooseRtol, kTightRtol};
  for (int i = 0; i < 2; ++i) {
    TableSink table = run(*loaded, rtols[i], stop, T / 50.0, {"lag.y", "lag.u"});
    // Relative to the final value k u (y starts at 0, where a pointwise relative error means
    // nothing).
    worst[i] = worstError(
        table, "lag.y", output, [&](double) { return std::abs(k * u); }, 0.0, stop);
    expectWithin("FirstOrderLag y / (k u)", rtols[i], worst[i]);
    Worst input = worstError(
        table, "lag.u", [&](double) { return u; }, [&](double) { return 1.0; }, 0.0, stop);
    EXPECT_EQ(input.error, 0.0) << "the step input must be u from t = 0 on";
  }
  expectMoreAccurate("FirstOrderLag y", worst[0].error, worst[1].error);
}

// Two rigid volumes joined by an orifice: the total mass stays constant and the pressures
// settle at the mass-weighted mean (isothermal, same temperature in both).
TEST(GoldenConservation, TwoVolumesKeepTheirTotalMass) {
  const std::string text =
      "model TwoVolumes\n"
      "  Pneumo.Chambers.Volume tank1(V = 1e-4, p_start = 6e5);\n"
      "  Pneumo.Chambers.Volume tank2(V = 3e-4, p_start = 1e5);\n"
      "  Pneumo.Restrictions.OrificeISO6358 orifice(C = 4e-9, b = 0.3);\n"
      "equation\n"
      "  connect(tank1.ports[1], orifice.port_a);\n"
      "  connect(orifice.port_b, tank2.ports[1]);\n"
      "end TwoVolumes;\n";
  std::unique_ptr<Loaded> loaded = loadText("TwoVolumes.mo", text);
  const double V1 = loaded->parameter("tank1.V"), V2 = loaded->parameter("tank2.V");
  const double p1 = loaded->parameter("tank1.p_start"), p2 = loaded->parameter("tank2.p_start");
  const double pMean = (V1 * p1 + V2 * p2) / (V1 + V2);
  const double stop = 2.0;
  const double rtols[2] = {kLooseRtol, kTightRtol};
  for (double rtol : rtols) {
    TableSink table = run(*loaded, rtol, stop, 1e-3, {"tank1.m", "tank2.m", "tank1.p", "tank2.p"});
    const std::vector<double>& m1 = table.column("tank1.m");
    const std::vector<double>& m2 = table.column("tank2.m");
    const double total0 = m1.front() + m2.front();
    Worst drift;
    for (std::size_t i = 0; i < m1.size(); ++i) {
      double error = std::abs(m1[i] + m2[i] - total0) / total0;
      if (error > drift.error) drift = {error, table.times()[i]};
    }
    expectWithin("TwoVolumes (m1 + m2 - M0) / M0", rtol, drift);
    // Mass really moved from tank 1 to tank 2.
    EXPECT_LT(m1.back(), 0.5 * m1.front());
    Worst settle1 = worstError(
        table, "tank1.p", [&](double) { return pMean; }, [&](double) { return pMean; }, stop, stop);
    Worst settle2 = worstError(
        table, "tank2.p", [&](double) { return pMean; }, [&](double) { return pMean; }, stop, stop);
    expectWithin("TwoVolumes p1(stop) vs mean pressure", rtol, settle1);
    expectWithin("TwoVolumes p2(stop) vs mean pressure", rtol, settle2);
  }
}

}  // namespace
}  // namespace pneumo
