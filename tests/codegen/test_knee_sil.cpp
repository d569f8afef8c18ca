// The generated SIL of the knee rig against the interpreter (IDA, rtol 1e-7) at a 1 ms step:
// under each controller (EPSMC, PSMC, PID, FUZZY), in open loop, the plant with its valves
// closed, the passive rig (sealed and vented), and the EPSMC loop split into controller and
// plant.
//
// Tolerance (docs/codegen.md): knee angle within 0.1 deg and muscle pressures within 0.05 bar
// (5000 Pa). The closed loops run the first 3 s of their 20 s experiments (the half period
// of the 0.25 Hz reference in which the knee sweeps 10 -> 70 deg and the largest differences
// arise), the open loop its full 5 s, the passive cases 3 s; all with the default scheme
// (SDIRK2, simplified Newton) at one integration step per 1 ms step, the controllers sampled
// every step, as on the rig.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "codegen/split.h"
#include "engine/api/initial_point.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

constexpr double kAngleTolDeg = 0.1;
constexpr double kPressureTolPa = 5000.0;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct KneeRun {
  Table ida, sil;
  // Steps whose Newton iteration did not converge (the rig's supervisor trips on one).
  long unconverged = -1;
};

// Generates, builds and runs one rig model with the given substeps; IDA up to stop.
KneeRun runKnee(const std::string& file, const std::string& folder, int substeps, double stop,
                const std::string& silArgs = "") {
  structure::CompiledModel model = compileExample("models/KneeRig/" + file);
  codegen::Options options;
  options.step = 1e-3;
  options.substeps = substeps;
  options.name = folder;
  const codegen::Result r = generate(model, folder, options);
  const fs::path sil = build(r, r.directory + "/" + r.name + "_sil.cpp", r.name + "_sil");
  KneeRun run;
  sim::SimulationOptions sim;
  sim.rtol = 1e-7;
  sim.atol = 1e-7;
  sim.stop = stop;
  TableSink sink;
  sim::simulate(model, sim, sink);
  run.ida = sink.table;
  char args[64];
  std::snprintf(args, sizeof args, "--stop %g ", stop);
  const fs::path csv = sil.parent_path() / (folder + ".csv");
  std::string log;
  EXPECT_EQ(shell(q(sil) + " " + args + silArgs + " -o " + q(csv), &log), 0) << log;
  run.sil = readCsv(csv);
  const std::size_t at = log.find(" unconverged");
  const std::size_t from = log.rfind(", ", at);
  if (at != std::string::npos && from != std::string::npos)
    run.unconverged = std::stol(log.substr(from + 2, at - from - 2));
  return run;
}

// Largest differences of a fixed-step run from IDA: the knee angle (in deg after angleToDeg)
// and both muscle pressures (Pa); printed after `what`, each expected below its tolerance.
void expectMatches(const std::string& what, const Table& fixed, const Table& ida,
                   const std::string& angleColumn, double angleToDeg = 1.0,
                   double angleTolDeg = kAngleTolDeg, double pressureTolPa = kPressureTolPa,
                   const std::string& flexorColumn = "rig.p_flexor_meas",
                   const std::string& extensorColumn = "rig.p_extensor_meas") {
  const double angle = maxDiff(fixed, ida, angleColumn) * angleToDeg;
  const double pf = maxDiff(fixed, ida, flexorColumn);
  const double pe = maxDiff(fixed, ida, extensorColumn);
  std::printf("%s: max error angle %.3g deg, p_flexor %.3g Pa, p_extensor %.3g Pa\n", what.c_str(),
              angle, pf, pe);
  EXPECT_LT(angle, angleTolDeg) << what;
  EXPECT_LT(pf, pressureTolPa) << what;
  EXPECT_LT(pe, pressureTolPa) << what;
}

void expectClosedLoopMatches(const std::string& controller) {
  const KneeRun run =
      runKnee("KneeRig" + controller + ".mo", "knee" + controller, /*substeps=*/1, /*stop=*/3.0);
  expectMatches(controller + ", 3 s, 1 ms step", run.sil, run.ida, "theta_deg");
  std::printf("%s: %ld unconverged steps\n", controller.c_str(), run.unconverged);
  EXPECT_EQ(run.unconverged, 0);
}

TEST(KneeSil, EpsmcMatchesIda) { expectClosedLoopMatches("EPSMC"); }
TEST(KneeSil, PsmcMatchesIda) { expectClosedLoopMatches("PSMC"); }
TEST(KneeSil, PidMatchesIda) { expectClosedLoopMatches("PID"); }
TEST(KneeSil, FuzzyMatchesIda) { expectClosedLoopMatches("FUZZY"); }

// Open loop (a flexor fill pulse, 5 s) at 1 ms without substeps: the cables start exactly
// taut (the relation stretch >= 0 holds from the start) and the valves' time events fall on
// steps, so the fixed-step run follows IDA closely.
TEST(KneeSil, OpenLoopMatchesIda) {
  const KneeRun run = runKnee("KneeRigOpenLoop.mo", "kneeopen", /*substeps=*/1, /*stop=*/5.0);
  expectMatches("open loop, 5 s, 1 ms step", run.sil, run.ida, "rig.theta_meas", 1.0 / kDeg);
}

// The passive rig (models/KneeRig/KneeRigPassive.mo), 3 s at 1 ms: sealed muscles as gas
// springs, and vented (u_valves = 0): the muscles go limp, the cables slacken and tighten
// again as the shank swings. In the vented case a muscle's Newton matrix loses the entries
// the sparse LU's fixed pivots rely on; those steps fall back to the dense LU. And a cable
// going taut inside a step is a mode switch: the step is taken again with the cable taut,
// which makes the angle error several times smaller than holding the switch to the next step
// (--mode-redos 0). Held, SDIRK2 does not even converge (a stage sees a cable force of the
// wrong mode: the SIL stops at the first step that fails, with exit 1); BDF2, restarted by implicit
// Euler at every switch, drifts by hundredths of a degree.
TEST(KneeSil, PassiveRigSealedAndVentedMatchesIda) {
  structure::CompiledModel model = compileExample("models/KneeRig/KneeRigPassive.mo");
  codegen::Options options;
  options.step = 1e-3;
  options.name = "kneepassive";
  const codegen::Result r = generate(model, "kneepassive", options);
  const fs::path sil = build(r, r.directory + "/kneepassive_sil.cpp", "kneepassive_sil");
  double ventedAngle = 0.0;
  for (const double u : {5.0, 0.0}) {
    sim::SimulationOptions sim;
    sim.rtol = 1e-8;
    sim.atol = 1e-8;
    sim.stop = 3.0;
    sim.overrides = {{"u_valves", u}};
    TableSink sink;
    sim::simulate(model, sim, sink);
    const std::string set = u == 5.0 ? "" : " --set u_valves=0";
    const Table t = runSil(sil, "--stop 3" + set, "passive.csv");
    expectMatches(
        std::string("passive rig, ") + (u == 5.0 ? "sealed" : "vented") + ", 3 s, 1 ms step", t,
        sink.table, "theta_deg");
    if (u == 0.0) {
      ventedAngle = maxDiff(t, sink.table, "theta_deg");
      // Held, SDIRK2's Newton iteration fails: the SIL stops there with exit 1, naming it.
      std::string log;
      const fs::path late = sil.parent_path() / "late.csv";
      EXPECT_EQ(shell(q(sil) + " --stop 3 --mode-redos 0" + set + " -o " + q(late), &log), 1)
          << log;
      EXPECT_NE(log.find("error: the Newton iteration did not converge at t = "), std::string::npos)
          << log;
      EXPECT_FALSE(fs::exists(late));
      const std::size_t at = log.find("error: ");
      const std::string why =
          at == std::string::npos ? log : log.substr(at, log.find('\n', at) - at);
      const Table lateBdf2 =
          runSil(sil, "--stop 3 --mode-redos 0 --scheme bdf2" + set, "latebdf2.csv");
      const double lateBdf2Angle = maxDiff(lateBdf2, sink.table, "theta_deg");
      std::printf(
          "vented, cable switches held to the next step: SDIRK2 stops (%s), max error angle "
          "%.3g deg (BDF2)\n",
          why.c_str(), lateBdf2Angle);
      EXPECT_GT(lateBdf2Angle, 3.0 * ventedAngle);
    }
  }
}

// Passive: the plant with both valves closed (inputs at 5 V), the knee settling under gravity.
TEST(KneeSil, PassivePlantMatchesIda) {
  const KneeRun run = runKnee("KneeRigPlant.mo", "kneeplant", /*substeps=*/1, /*stop=*/3.0);
  expectMatches("passive plant, 3 s, 1 ms step", run.sil, run.ida, "theta", 1.0 / kDeg,
                kAngleTolDeg, kPressureTolPa, "p_flexor", "p_extensor");
}

// Controller/plant split of the EPSMC closed loop at the plant component `rig`: the controller
// side (reference, EPSMC, allocation) has no continuous unknowns and the plant's measurements
// as its device inputs; the plant has the two valve voltages as inputs. Stepped in lockstep
// (the generated cosim), the split follows IDA on the unsplit model within 0.5 deg and
// 0.2 bar: the allocation's inner pressure loops now run sampled on the rig's 1 kHz clock
// (the valve commands held over each step, as on the real rig), where the unsplit model
// evaluates them continuously; that hold, not the integration, is the difference.
TEST(KneeSil, ControllerPlantSplitRunsInLockstep) {
  std::shared_ptr<const flat::Model> asFlattened;
  structure::CompiledModel model = compileExample("models/KneeRig/KneeRigEPSMC.mo", &asFlattened);
  codegen::Options options;
  options.step = 1e-3;
  options.name = "kneesplit";
  options.controller = "ctrl";
  options.plant = "rig";
  const fs::path dir = kWork / "ControllerPlantSplitRunsInLockstep" / "kneesplit";
  fs::remove_all(dir);
  const codegen::Result r =
      codegen::generateSplit(asFlattened ? *asFlattened : model.flat, options, dir.string(),
                             pneumo::api::initialPointForCodegen);
  // The device channels of the controller and the plant.
  const std::string controllerHeader = [&] {
    std::ifstream in(dir / "controller" / "kneesplit_controller_model.h");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  EXPECT_NE(controllerHeader.find("kNumUnknowns = 0;"), std::string::npos);
  EXPECT_NE(controllerHeader.find("kNumInputs = 6;"), std::string::npos);
  EXPECT_NE(controllerHeader.find("kNumOutputs = 2;"), std::string::npos);
  std::string notes;
  for (const std::string& n : r.notes) notes += n + "\n";
  EXPECT_NE(notes.find("rig_theta_meas, rig_p_flexor_meas, rig_p_extensor_meas, rig_shank_w"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("its inputs (the controller's outputs): rig_u_flexor, rig_u_extensor"),
            std::string::npos)
      << notes;
  // Build the lockstep SIL from the two generated models.
  const fs::path exe = dir / "kneesplit_cosim";
  std::string log;
  const std::string cmd = std::string(PNEUMO_CXX) + " -std=c++20 -O1 -Wall -Wextra -Werror -I " +
                          q(dir / "controller") + " -I " + q(dir / "plant") + " " +
                          q(dir / "controller/kneesplit_controller_model.cpp") + " " +
                          q(dir / "plant/kneesplit_plant_model.cpp") + " " +
                          q(dir / "kneesplit_cosim.cpp") + " -o " + q(exe);
  ASSERT_EQ(shell(cmd, &log), 0) << cmd << "\n" << log;
  ASSERT_EQ(shell(q(exe) + " --stop 3 -o " + q(dir / "cosim.csv"), &log), 0) << log;
  Table cosim = readCsv(dir / "cosim.csv");
  for (std::string& name : cosim.names) {
    if (name == "rig_p_flexor_meas") name = "rig.p_flexor_meas";
    if (name == "rig_p_extensor_meas") name = "rig.p_extensor_meas";
  }
  sim::SimulationOptions sim;
  sim.rtol = 1e-7;
  sim.atol = 1e-7;
  sim.stop = 3.0;
  TableSink sink;
  sim::simulate(model, sim, sink);
  expectMatches("split EPSMC (controller | plant) vs IDA, 3 s", cosim, sink.table, "theta_deg", 1.0,
                /*angleTolDeg=*/0.5, /*pressureTolPa=*/2e4);
}

}  // namespace
}  // namespace pneumo
