// simulate --solver SCHEME --step DT against the generated SIL of the same model: the engine's
// tapes on the runtime's integrator (engine/sim/fixed_step_solver.h) take the steps the deployed
// code takes, with the samples and events at the step ends.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/simulate.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

Table fixedStep(const structure::CompiledModel& model, const std::string& scheme, double step) {
  sim::SimulationOptions options;
  // The SIL's --scheme name of each of the engine's schemes.
  options.fixedStep = scheme == "euler"    ? rt::Scheme::ImplicitEuler
                      : scheme == "bdf2"   ? rt::Scheme::Bdf2
                      : scheme == "sdirk2" ? rt::Scheme::Sdirk2
                                           : rt::Scheme::Sdirk3;
  EXPECT_EQ(sim::fixedStepSchemeName(*options.fixedStep), scheme);
  options.step = step;
  TableSink sink;
  sim::simulate(model, options, sink);
  return sink.table;
}

// The largest difference, relative above 1, over the columns both tables have.
double largestDifference(const Table& a, const Table& b, std::string* where) {
  double worst = 0.0;
  for (const std::string& name : a.names) {
    if (name == "time" || std::find(b.names.begin(), b.names.end(), name) == b.names.end())
      continue;
    const double d = maxDiff(a, b, name);
    if (d > worst) {
      worst = d;
      *where = name;
    }
  }
  return worst;
}

struct Case {
  const char* example;
  const char* folder;
  const char* scheme;
};

TEST(FixedStepSimulate, TakesTheStepsOfTheGeneratedSil) {
  const Case cases[] = {{"examples/events/SampledPI.mo", "sampledpi", "sdirk2"},
                        {"examples/events/SampledPI.mo", "sampledpi", "bdf2"},
                        {"examples/tank/TankDischarge.mo", "tank", "sdirk3"},
                        {"examples/tank/TankDischarge.mo", "tank", "euler"}};
  for (const Case& c : cases) {
    Built& b = example(c.example, c.folder);
    const Table sil =
        runSil(b.sil, stepArg(1e-3) + " --scheme " + c.scheme, std::string(c.scheme) + ".csv");
    const Table engine = fixedStep(b.model, c.scheme, 1e-3);
    ASSERT_EQ(engine.rows.size(), sil.rows.size()) << c.example << " " << c.scheme;
    std::string where;
    const double worst = largestDifference(engine, sil, &where);
    std::printf("%s %s: largest difference to the SIL %.3g (%s)\n", c.example, c.scheme, worst,
                where.c_str());
    // The same integrator, tapes and events; the initialisations differ (the engine's Newton
    // with KLU, the generated damped Newton) in the last bits of the start values.
    EXPECT_LT(worst, 1e-9) << c.example << " " << c.scheme << ": " << where;
  }
}

// An index-reduced model (two masses joined rigidly on a spring, index 3, dummy derivatives):
// simulate --solver sdirk2 and the generated SIL take the same steps on the same reduced DAE.
TEST(FixedStepSimulate, IndexReducedModelTakesTheStepsOfTheGeneratedSil) {
  static lang::SourceManager sources;
  const structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "RigidPair.mo", R"(model RigidPair
  parameter Real m1 = 1, m2 = 3, c = 100, s0 = 0.1;
  Real s1(start = s0, fixed = true), v1(start = 0, fixed = true);
  Real s2, v2, f;
equation
  der(s1) = v1;
  m1*der(v1) = -c*s1 + f;
  der(s2) = v2;
  m2*der(v2) = -f;
  s2 = s1;
  annotation(experiment(StopTime = 2, Interval = 0.01));
end RigidPair;
)",
                                              {}));
  ASSERT_GT(model.report.index, 1);
  const codegen::Result r = generate(model, "rigidpair");
  const fs::path sil = build(r, r.directory + "/" + r.name + "_sil.cpp", r.name + "_sil");
  for (const char* scheme : {"sdirk2", "sdirk3"}) {
    const Table silTable =
        runSil(sil, stepArg(1e-3) + " --scheme " + scheme, std::string(scheme) + ".csv");
    const Table engine = fixedStep(model, scheme, 1e-3);
    ASSERT_EQ(engine.rows.size(), silTable.rows.size()) << scheme;
    ASSERT_EQ(engine.rows.size(), 201u) << scheme;
    std::string where;
    const double worst = largestDifference(engine, silTable, &where);
    std::printf("RigidPair %s: largest difference to the SIL %.3g (%s)\n", scheme, worst,
                where.c_str());
    EXPECT_LT(worst, 1e-9) << scheme << ": " << where;
    // Both against the closed form s1 = s0 cos(5 t).
    const int t = silTable.col("time"), s1 = silTable.col("s1");
    for (const auto& row : silTable.rows)
      EXPECT_NEAR(row[s1], 0.1 * std::cos(5.0 * row[t]), 1e-5) << scheme << " t = " << row[t];
  }
}

}  // namespace
}  // namespace pneumo
