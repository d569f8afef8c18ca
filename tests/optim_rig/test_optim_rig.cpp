// The knee rig's trajectory-optimisation models (models/KneeRig/KneeFlex*.mo): the smooth plant
// is index 1 and free of events (what direct collocation needs), its smooth restriction agrees
// with the ISO 6358-1 law, it starts in the hand-solved static balance and conserves air, and
// the replay model feeds a trajectory table's valve commands to it. Then the three problems,
// solved on coarse meshes (minimum air, minimum time, gait feedforward), with their constraints
// and the replays of their commands, and the minimum-air commands as feedforward on the library
// rig with and without a PID (KneeFlexTracking).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/optim/optimize.h"
#include "engine/optim/problem.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

const std::string kRigDir = std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig";

LoadOptions rigOptions(const std::string& modelName = "") {
  LoadOptions o;
  o.modelName = modelName;
  o.libraryPaths = {kRigDir};
  return o;
}

structure::CompiledModel compileRigFile(const std::string& file, const std::string& modelName) {
  lang::SourceManager sources;
  return structure::compileStructure(
      flattenFile(sources, kRigDir + "/" + file, rigOptions(modelName)));
}

structure::CompiledModel compileText(const std::string& text) {
  lang::SourceManager sources;
  return structure::compileStructure(flattenText(sources, "test.mo", text, rigOptions()));
}

testing::TableSink run(const structure::CompiledModel& model, double stop, double interval,
                       std::vector<std::pair<std::string, double>> overrides = {},
                       std::vector<std::string> vars = {}) {
  testing::TableSink sink;
  sim::SimulationOptions o;
  o.stop = stop;
  o.interval = interval;
  o.rtol = 1e-8;
  o.overrides = std::move(overrides);
  o.vars = std::move(vars);
  sim::simulate(model, o, sink);
  return sink;
}

// The DMSP-20-200N Tondu-Lopez factor a (1 - k eps)^2 - b (the fit of docs/physics.md), independent
// of the models.
double tonduLopezFactor(double eps) {
  const double alpha0 = 25.3 * 3.14159265358979 / 180, k = 1.446;
  const double a = 3 / std::pow(std::tan(alpha0), 2), b = 1 / std::pow(std::sin(alpha0), 2);
  return a * std::pow(1 - k * eps, 2) - b;
}
constexpr double kArea = std::numbers::pi * 0.01 * 0.01;                        // pi r0^2
constexpr double kMgl = 0.061 * 75 * 0.606 * 0.246 * 1.8 * 9.80665;             // Winter's shank
constexpr double kPulley = 0.03, kL0 = 0.2, kAmbient = 101325, kSmooth = 1000;  // KneeFlexPlant

// Collocation needs a smooth DAE of index 1 and no relation that makes an event. With the MSL's
// flanges (s, f) the muscles' der(s_rel) makes the engine differentiate the position relations
// of the cables and muscles once (index 2 reduced to 1, dummy derivatives, no dynamic state
// selection); the states stay the shank's and the muscles'.
void expectIndexOneAndEventFree(const structure::CompiledModel& m, const std::string& what) {
  EXPECT_LE(m.report.index, 2) << what;
  EXPECT_TRUE(m.report.stateSelection.empty()) << what;
  EXPECT_TRUE(m.events.crossingRelations.empty()) << what;
  EXPECT_TRUE(m.events.timeRelations.empty()) << what;
  EXPECT_EQ(m.events.relationTape.numOutputs(), 0u) << what;
  EXPECT_EQ(m.events.sampleTape.numOutputs(), 0u) << what;
  EXPECT_TRUE(m.events.clauses.empty()) << what;
  EXPECT_FALSE(m.events.any()) << what;
}

TEST(OptimRig, PlantAndProblemsAreIndexOneAndEventFree) {
  expectIndexOneAndEventFree(compileRigFile("KneeFlexPlant.mo", ""), "KneeFlexPlant");
  for (const char* name : {"KneeFlexMinAir", "KneeFlexMinTime", "KneeGaitFeedforward"}) {
    structure::CompiledModel m = compileRigFile(std::string(name) + ".mo", name);
    expectIndexOneAndEventFree(m, name);
    EXPECT_TRUE(m.flat.optimization.present) << name;
  }
}

// The full rig, for contrast, is not: its cables go slack and its muscles hit end stops.
TEST(OptimRig, TheLibraryRigHasEventsTheSmoothPlantRemoves) {
  structure::CompiledModel rig = compileRigFile("KneeRigPlant.mo", "");
  EXPECT_TRUE(rig.events.any());
}

// ISO 6358-1 (m = 1/2): m_flow = C rho0 p_up sqrt(1 - ((pr - b)/(1 - b))^2), 1 when choked.
double iso6358(double C, double b, double pUp, double pDn) {
  double pr = pDn / pUp, w = (pr - b) / (1 - b);
  return C * 1.185 * pUp * (pr <= b ? 1.0 : std::sqrt(1 - w * w));
}

TEST(OptimRig, SmoothRestrictionFollowsIso6358AndIsOddInThePressureDrop) {
  const std::vector<double> ratios = {0.1, 0.3, 0.5, 0.8, 0.95, 0.99, 0.99999};
  const double C = 4e-9, b = 0.3, pUp = 6e5;
  std::ostringstream m;
  m << std::setprecision(17) << "model Orifices\n";
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    m << "  Pneumo.Sources.FixedPressure hi" << i << "(p = " << pUp << "), lo" << i
      << "(p = " << pUp * ratios[i] << ");\n"
      << "  KneeFlexParts.Orifice fwd" << i << "(C = " << C << ", b = " << b << "), rev" << i
      << "(C = " << C << ", b = " << b << ");\n";
  }
  m << "equation\n";
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    m << "  connect(hi" << i << ".port, fwd" << i << ".port_a); connect(fwd" << i << ".port_b, lo"
      << i << ".port);\n"
      << "  connect(lo" << i << ".port, rev" << i << ".port_a); connect(rev" << i << ".port_b, hi"
      << i << ".port);\n"
      << "  fwd" << i << ".opening = 1; rev" << i << ".opening = 0.5;\n";
  }
  m << "end Orifices;\n";
  structure::CompiledModel model = compileText(m.str());
  expectIndexOneAndEventFree(model, "Orifices");
  testing::TableSink out = run(model, 1e-3, 1e-3);
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    double expected = iso6358(C, b, pUp, pUp * ratios[i]);
    double fwd = out.last("fwd" + std::to_string(i) + ".m_flow"),
           rev = out.last("rev" + std::to_string(i) + ".m_flow");
    // Choked: exact. Subsonic: the regularised root s/(s^2 + delta^2)^(1/4) is low by about
    // delta^2/(4 s^2) against sqrt(s) (2.5e-5 at s = 0.1); inside the laminar band |s| < delta the
    // flow is linear in s
    double s = 1 - ratios[i], delta = 1e-3;
    double bound = ratios[i] <= b ? 1e-12 : delta * delta / (4 * s * s) + 1e-6;
    double tol = s > 10 * delta ? bound : 1.0;
    EXPECT_NEAR(fwd / expected, 1.0, tol) << "pr = " << ratios[i];
    EXPECT_NEAR(rev / fwd, -0.5, 1e-12) << "pr = " << ratios[i];
    if (s < delta) {
      // Linear band: s/(s^2 + delta^2)^(1/4) -> s/sqrt(delta) and w -> 1, so
      // m_flow -> C rho0 sqrt(2/(delta (1 - b))) dp
      double slope = C * 1.185 * std::sqrt(2 / (delta * (1 - b)));
      EXPECT_NEAR(fwd / (pUp * s) / slope, 1.0, 1e-4) << "pr = " << ratios[i];
    }
  }
}

TEST(OptimRig, SmoothRestrictionIsContinuouslyDifferentiableAtTheCriticalRatio) {
  // Flow through a fixed upstream pressure as the downstream one passes b p_up: one-sided
  // difference quotients on both sides agree (C1), and the slope is zero there (ISO 6358-1).
  const double pUp = 6e5, b = 0.3;
  auto flow = [&](double pDn) {
    std::ostringstream m;
    m << "model One\n  Pneumo.Sources.FixedPressure hi(p = " << pUp << "), lo(p = " << pDn << ");\n"
      << "  KneeFlexParts.Orifice o(b = " << b << ");\nequation\n"
      << "  connect(hi.port, o.port_a); connect(o.port_b, lo.port); o.opening = 1;\nend One;\n";
    return run(compileText(m.str()), 1e-3, 1e-3).last("o.m_flow");
  };
  const double h = 10, at = b * pUp, f0 = flow(at), below = (f0 - flow(at - h)) / h,
               above = (flow(at + h) - f0) / h;
  const double scale = 4e-9 * 1.185;  // C rho0: the slope scale, kg/(s Pa)
  EXPECT_NEAR(below / scale, 0.0, 1e-9);
  EXPECT_NEAR(above / scale, 0.0, 1e-4);  // O(h) for the subsonic side, whose slope starts at 0
}

TEST(OptimRig, PlantStartsAtRestInTheHandSolvedStaticBalance) {
  structure::CompiledModel plant = compileRigFile("KneeFlexPlant.mo", "");
  // Seated, theta = 0: the flexor holds 0.2 bar gauge, the extensor balances r (T_E - T_F) = m g l
  {
    testing::TableSink out = run(plant, 1e-3, 1e-3, {}, {"flexor.p", "extensor.p", "shank.a"});
    double gF = 2e4, gE = (kArea * gF * tonduLopezFactor(-0.03) + kMgl / kPulley) /
                          (kArea * tonduLopezFactor(0.15));
    EXPECT_NEAR(out.column("flexor.p")[0], kAmbient + gF - kSmooth * kSmooth / (4 * gF), 1e-6);
    EXPECT_NEAR(out.column("extensor.p")[0], kAmbient + gE - kSmooth * kSmooth / (4 * gE), 1e-4);
    EXPECT_NEAR(out.column("shank.a")[0], 0.0, 1e-9);
  }
  // Standing at 5 deg: the extensor holds 0.2 bar gauge, the flexor balances r (T_F - T_E) = m g l
  // sin(theta)
  {
    const double th = 5 * std::numbers::pi / 180;
    testing::TableSink out = run(plant, 1e-3, 1e-3, {{"theta_down", 0}, {"theta_start", th}},
                                 {"flexor.p", "extensor.p", "shank.a"});
    double epsF = -0.03 + kPulley * th / kL0, epsE = 0.15 - kPulley * th / kL0;
    double gE = 2e4, gF = (kArea * gE * tonduLopezFactor(epsE) + kMgl * std::sin(th) / kPulley) /
                          (kArea * tonduLopezFactor(epsF));
    EXPECT_NEAR(out.column("flexor.p")[0], kAmbient + gF - kSmooth * kSmooth / (4 * gF), 1e-4);
    EXPECT_NEAR(out.column("shank.a")[0], 0.0, 1e-9);
  }
}

TEST(OptimRig, PlantSimulatesWithConstantCommandsAndConservesAir) {
  structure::CompiledModel plant = compileRigFile("KneeFlexPlant.mo", "");
  // Extensor vented, flexor fed a little: the knee flexes about 90 deg in 0.6 s
  testing::TableSink out = run(
      plant, 0.6, 0.01, {{"uF", 6}, {"uE", 0}},
      {"theta", "flexor.m", "extensor.m", "airUsed", "airVented", "flexor.eps", "extensor.eps"});
  EXPECT_GT(out.last("theta"), 80 * std::numbers::pi / 180);
  EXPECT_LT(out.last("theta"), 95 * std::numbers::pi / 180);
  EXPECT_LT(out.last("flexor.eps"), 0.25);
  // Air drawn from the supply minus air let out is what the muscles gained
  const std::vector<double>& mF = out.column("flexor.m");
  const std::vector<double>& mE = out.column("extensor.m");
  for (std::size_t k = 0; k < mF.size(); ++k) {
    double gained = mF[k] + mE[k] - mF[0] - mE[0];
    double balance = out.column("airUsed")[k] - out.column("airVented")[k];
    EXPECT_NEAR(gained, balance, 1e-9 + 1e-6 * std::abs(gained)) << "t = " << out.times()[k];
  }
  // With both valves closed the knee stays near rest (the valves' leakage only)
  testing::TableSink closed = run(plant, 1.0, 0.1, {}, {"theta"});
  EXPECT_LT(std::abs(closed.last("theta")), 2 * std::numbers::pi / 180);
}

// A scratch path of this process in the temporary folder: two test runs at once (from two
// checkouts, or a test run beside a developer's) never share a folder.
std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

// A trajectory table as pneumo optimize writes it: time,uF,uE,theta (hand-made here).
std::string writeTable(const std::string& name, const std::vector<std::vector<double>>& rows) {
  std::string path = scratch(name).string();
  std::ofstream f(path);
  f << "time,uF,uE,theta\n";
  for (const auto& r : rows) f << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "\n";
  return path;
}

TEST(OptimRig, ReplayFeedsTheTablesCommandsToThePlant) {
  // Piecewise-linear commands: vent the extensor over 0.1 s, then open the flexor to 6 V from 0.3 s
  std::string path = writeTable(
      "optim_rig_hand.csv",
      {{0, 5, 5, 0}, {0.1, 5, 0, 0.1}, {0.3, 5, 0, 0.5}, {0.4, 6, 0, 1.0}, {0.6, 6, 0, 1.5}});
  structure::CompiledModel replay =
      compileText("model R\n  extends KneeFlexReplay(inputFile = \"" + path + "\");\nend R;\n");
  // The same commands written as equations in time
  structure::CompiledModel reference = compileText(
      "model Ref\n  KneeFlexPlant plant;\nequation\n"
      "  plant.uE = if time < 0.1 then 5 - 50*time else 0;\n"
      "  plant.uF = if time < 0.3 then 5 elseif time < 0.4 then 5 + 10*(time - 0.3) else 6;\nend "
      "Ref;\n");
  testing::TableSink a =
      run(replay, 0.6, 0.01, {},
          {"plant.theta", "plant.uF", "plant.uE", "theta_opt_deg", "deviation_deg"});
  testing::TableSink b = run(reference, 0.6, 0.01, {}, {"plant.theta", "plant.uF", "plant.uE"});
  // The reference has events (rows at the kinks of its commands too): compare on the output grid
  std::size_t j = 0;
  for (std::size_t k = 0; k < a.times().size(); ++k) {
    while (j < b.times().size() && std::abs(b.times()[j] - a.times()[k]) > 1e-9) ++j;
    ASSERT_LT(j, b.times().size()) << "t = " << a.times()[k];
    EXPECT_NEAR(a.column("plant.uF")[k], b.column("plant.uF")[j], 1e-12);
    EXPECT_NEAR(a.column("plant.uE")[k], b.column("plant.uE")[j], 1e-12);
    EXPECT_NEAR(a.column("plant.theta")[k], b.column("plant.theta")[j], 1e-5)
        << "t = " << a.times()[k];
    double t = a.times()[k];
    // The optimised angle interpolated from the table, and the deviation from it
    double thetaTable = t < 0.1   ? t
                        : t < 0.3 ? 0.1 + 2 * (t - 0.1)
                        : t < 0.4 ? 0.5 + 5 * (t - 0.3)
                                  : 1.0 + 2.5 * (t - 0.4);
    EXPECT_NEAR(a.column("theta_opt_deg")[k], thetaTable * 180 / std::numbers::pi, 1e-9);
    EXPECT_NEAR(a.column("deviation_deg")[k],
                (a.column("plant.theta")[k] - thetaTable) * 180 / std::numbers::pi, 1e-9);
  }
  std::remove(path.c_str());
}

// A CSV with a header row, by column name.
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv readCsv(const std::string& path) {
  Csv t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  std::stringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) t.names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> values;
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
    t.rows.push_back(values);
  }
  return t;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// pneumo optimize on the minimum-air flexion (15 mesh intervals, Radau IIA with 3 points), then
// the replay of its valve commands, open loop, on the same plant.
TEST(OptimRig, MinimumAirFlexionReachesNinetyDegreesAndItsReplayStaysWithinHalfADegree) {
  const std::filesystem::path dir = scratch("optim_rig_minair");
  std::filesystem::create_directories(dir);
  const std::string csv = (dir / "flex.csv").string(), log = (dir / "log.txt").string();
  std::string command = std::string(PNEUMO_EXE) + " optimize " + kRigDir +
                        "/KneeFlexMinAir.mo --model KneeFlexMinAir" +
                        " --intervals 15 --ipopt print_level=0 -o " + csv + " > " + log + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(log);
  std::string out = slurp(log);
  ASSERT_NE(out.find("objective = "), std::string::npos) << out;
  double objective = std::stod(out.substr(out.rfind("objective = ") + 12));

  Csv opt = readCsv(csv);
  ASSERT_GT(opt.rows.size(), 10u);
  const double deg = std::numbers::pi / 180;
  const std::vector<double>& last = opt.rows.back();
  EXPECT_NEAR(last[0], 1.0, 1e-12);
  // The point constraints: 90 deg and at rest at finalTime
  EXPECT_NEAR(last[opt.column("theta")], 90 * deg, 1e-6);
  EXPECT_NEAR(last[opt.column("omega")], 0.0, 1e-6);
  // The path constraints and the command bounds at every point of the trajectory
  for (const auto& r : opt.rows) {
    EXPECT_LE(r[opt.column("theta")], 95 * deg + 1e-6);
    EXPECT_LE(r[opt.column("flexor.p")], 7.01325e5 + 1);
    EXPECT_LE(r[opt.column("extensor.p")], 7.01325e5 + 1);
    EXPECT_LE(r[opt.column("flexor.eps")], 0.25 + 1e-8);
    EXPECT_GE(r[opt.column("uF")], -1e-8);
    EXPECT_LE(r[opt.column("uF")], 10 + 1e-8);
    EXPECT_GE(r[opt.column("uE")], -1e-8);
    EXPECT_LE(r[opt.column("uE")], 10 + 1e-8);
  }
  // The objective is the cost state at finalTime (air in g plus the effort term). The air is at
  // least what the flexor valve's supply path leaks in 1 s even when closed: the flexor stays
  // below b p_supply, so that path is choked, C leakage rho0 p_supply
  EXPECT_NEAR(objective, last[opt.column("cost")], 1e-8);
  double air = last[opt.column("airUsed")];
  for (const auto& r : opt.rows) ASSERT_LT(r[opt.column("flexor.p")], 0.3 * 7e5);
  const double C = (100.0 / 60000) / (7e5 * std::sqrt(1 - std::pow((6.0 / 7 - 0.3) / 0.7, 2)));
  EXPECT_GT(air, C * 0.002 * 1.185 * 7e5 * 1.0);
  EXPECT_LT(air * 1e3, objective);

  // Replay, open loop: the simulated knee angle stays within 0.5 deg of the optimised one over
  // the whole flexion (measured: 0.26 deg at 15 intervals, 0.024 deg at 50). The difference is
  // the collocation's discretisation error plus the linear interpolation of the commands
  // between collocation points; half a degree is 1/180 of the motion.
  structure::CompiledModel replay =
      compileText("model R\n  extends KneeFlexReplay(inputFile = \"" + csv + "\");\nend R;\n");
  testing::TableSink sim =
      run(replay, 1.0, 0.005, {}, {"deviation_deg", "theta_deg", "plant.airUsed"});
  double worst = 0;
  for (double d : sim.column("deviation_deg")) worst = std::max(worst, std::abs(d));
  EXPECT_LT(worst, 0.5);
  EXPECT_NEAR(sim.last("theta_deg"), 90.0, 0.5);
  // The replay draws the same air within 1 %
  EXPECT_NEAR(sim.last("plant.airUsed") / air, 1.0, 0.01);

  // The same replay as generated fixed-step code (SDIRK2, 1 ms): the optimal commands as the
  // runtime's feedforward table. It stays within the same half degree of the optimised angle.
  const std::string replayFile = (dir / "Replay.mo").string();
  std::ofstream(replayFile) << "model Replay\n  extends KneeFlexReplay(inputFile = \"" << csv
                            << "\");\nend Replay;\n";
  const std::filesystem::path gen = dir / "gen";
  command = std::string(PNEUMO_EXE) + " codegen " + replayFile + " -L " + kRigDir +
            " --step 1e-3 -o " + gen.string() + " > " + log + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(log);
  const std::string sil = (gen / "replay_sil").string(), silCsv = (dir / "sil.csv").string();
  command = std::string(PNEUMO_CXX) + " -std=c++20 -O1 -I " + gen.string() + " " +
            (gen / "gen_model.cpp").string() + " " + (gen / "gen_sil.cpp").string() + " -o " + sil +
            " > " + log + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(log);
  command = sil + " --stop 1 --interval 0.005 -o " + silCsv + " > " + log + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(log);
  Csv generated = readCsv(silCsv);
  ASSERT_GT(generated.rows.size(), 100u);
  double worstGenerated = 0;
  for (const auto& r : generated.rows) {
    worstGenerated = std::max(worstGenerated, std::abs(r[generated.column("deviation_deg")]));
  }
  std::printf("replay: IDA %.3g deg, generated SDIRK2 at 1 ms %.3g deg from the optimised angle\n",
              worst, worstGenerated);
  EXPECT_LT(worstGenerated, 0.5);
  EXPECT_NEAR(generated.rows.back()[generated.column("theta_deg")], 90.0, 0.5);
  std::filesystem::remove_all(dir);
}

// pneumo optimize on a rig problem at a coarse mesh, quietly: the trajectory table and the
// figures the command prints.
struct RigSolution {
  Csv trajectory;
  double objective = 0, finalTime = 0;
  std::string log;
};

RigSolution optimizeRig(const std::string& problem, int intervals,
                        const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::string csv = (dir / (problem + ".csv")).string(), log = (dir / "log.txt").string();
  std::string command = std::string(PNEUMO_EXE) + " optimize " + kRigDir + "/" + problem +
                        ".mo --model " + problem + " -L " + kRigDir + " --intervals " +
                        std::to_string(intervals) + " --ipopt print_level=0 -o " + csv + " > " +
                        log + " 2>&1";
  RigSolution s;
  int status = std::system(command.c_str());
  s.log = slurp(log);
  EXPECT_EQ(status, 0) << s.log;
  EXPECT_NE(s.log.find("Ipopt: optimal solution found"), std::string::npos) << s.log;
  std::size_t at = s.log.rfind("objective = "), tf = s.log.rfind("finalTime = ");
  if (at == std::string::npos || tf == std::string::npos) {
    ADD_FAILURE() << s.log;
    return s;
  }
  s.objective = std::stod(s.log.substr(at + 12));
  s.finalTime = std::stod(s.log.substr(tf + 12));
  s.trajectory = readCsv(csv);
  return s;
}

// The limits common to the rig problems, at every point of a trajectory: commands within 0-10 V,
// muscle pressures up to the rated 6 bar gauge, contractions within the 25 % stroke, theta below
// thetaMax.
void expectRigLimits(const Csv& t, double thetaMax) {
  const double tol = 1e-6;
  for (const auto& r : t.rows) {
    double time = r[0];
    EXPECT_LE(r[t.column("theta")], thetaMax + tol) << "t = " << time;
    for (const char* p : {"flexor.p", "extensor.p"})
      EXPECT_LE(r[t.column(p)], 7.01325e5 * (1 + tol)) << p << ", t = " << time;
    for (const char* e : {"flexor.eps", "extensor.eps"})
      EXPECT_LE(r[t.column(e)], 0.25 + tol) << e << ", t = " << time;
    for (const char* u : {"uF", "uE"}) {
      EXPECT_GE(r[t.column(u)], -tol) << u << ", t = " << time;
      EXPECT_LE(r[t.column(u)], 10 + tol) << u << ", t = " << time;
    }
  }
}

// Share of the horizon over which pred holds at both ends of a step between table rows.
template <typename Pred>
double shareOfTime(const Csv& t, Pred pred) {
  double held = 0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    if (pred(t.rows[k - 1]) && pred(t.rows[k])) held += t.rows[k][0] - t.rows[k - 1][0];
  }
  return held / (t.rows.back()[0] - t.rows.front()[0]);
}

// The replay of a trajectory's valve commands through KneeFlexReplay (open loop, IDA at 1e-8).
testing::TableSink replay(const std::string& csv, double stop, const std::string& orientation) {
  structure::CompiledModel model = compileText("model R\n  extends KneeFlexReplay(inputFile = \"" +
                                               csv + "\"" + orientation + ");\nend R;\n");
  return run(model, stop, 0.005, {}, {"deviation_deg", "theta_deg"});
}

double largestDeviation(const testing::TableSink& sim) {
  double worst = 0;
  for (double d : sim.column("deviation_deg")) worst = std::max(worst, std::abs(d));
  return worst;
}

// Minimum-time flexion, free final time in [0.25, 1.5] s, on 20 intervals (the default 50 takes
// about 7 s; 20 gives the same final time within 1e-4 s).
TEST(OptimRig, MinimumTimeFlexionIsNearlyBangBangAndItsReplayStaysWithinAQuarterDegree) {
  const std::filesystem::path dir = scratch("optim_rig_mintime");
  RigSolution s = optimizeRig("KneeFlexMinTime", 20, dir);
  const Csv& t = s.trajectory;
  ASSERT_GT(t.rows.size(), 20u) << s.log;
  const double deg = std::numbers::pi / 180;
  // The final time is an interior optimum: neither bound is active
  EXPECT_GT(s.finalTime, 0.25 + 0.01);
  EXPECT_LT(s.finalTime, 1.5 - 0.01);
  EXPECT_NEAR(t.rows.back()[0], s.finalTime, 1e-9);
  // The objective is the final time plus the weighted effort state at the end
  EXPECT_NEAR(s.objective, s.finalTime + t.rows.back()[t.column("effort")], 1e-8);
  // Flexed to 90 deg and at rest at the end, within the collocation tolerance
  EXPECT_NEAR(t.rows.back()[t.column("theta")], 90 * deg, 1e-6);
  EXPECT_NEAR(t.rows.back()[t.column("omega")], 0.0, 1e-6);
  expectRigLimits(t, 95 * deg);
  // Nearly bang-bang: the extensor valve vents fully (0 V) for most of the motion and the flexor
  // valve is fully open (10 V) for a good part of it (measured 90 % and 40 %)
  double vented =
      shareOfTime(t, [&](const std::vector<double>& r) { return r[t.column("uE")] < 0.01; });
  double open =
      shareOfTime(t, [&](const std::vector<double>& r) { return r[t.column("uF")] > 9.99; });
  EXPECT_GT(vented, 0.75);
  EXPECT_GT(open, 0.3);
  // Open-loop replay on the same plant over the optimal horizon: within 0.25 deg of the optimised
  // angle throughout (measured 0.076 deg at 20 intervals, 0.031 deg at 30)
  testing::TableSink sim = replay((dir / "KneeFlexMinTime.csv").string(), s.finalTime, "");
  double worst = largestDeviation(sim);
  std::printf("minimum time: tf = %.5f s, objective %.6f, replay within %.3g deg\n", s.finalTime,
              s.objective, worst);
  EXPECT_LT(worst, 0.25);
  EXPECT_NEAR(sim.last("theta_deg"), 90.0, 0.25);
  std::filesystem::remove_all(dir);
}

// The gait curve of knee_gait.csv (cycle fraction, angle in deg), linearly interpolated, read here
// independently of the model's interpolateCsv.
struct GaitCurve {
  std::vector<double> cycle, angle;
  explicit GaitCurve(const std::string& path) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#' || !std::isdigit(static_cast<unsigned char>(line[0])))
        continue;
      std::stringstream row(line);
      std::string c, a;
      std::getline(row, c, ',');
      std::getline(row, a, ',');
      cycle.push_back(std::stod(c));
      angle.push_back(std::stod(a));
    }
  }
  double at(double fraction) const {
    if (fraction <= cycle.front()) return angle.front();
    for (std::size_t k = 1; k < cycle.size(); ++k) {
      if (fraction <= cycle[k]) {
        double w = (fraction - cycle[k - 1]) / (cycle[k] - cycle[k - 1]);
        return angle[k - 1] + w * (angle[k] - angle[k - 1]);
      }
    }
    return angle.back();
  }
};

// Gait feedforward over a 2 s cycle on 30 intervals (the default 50 takes about 7 s; at 20 the
// open-loop replay drifts by 2 deg because the commands are interpolated between points 33 ms
// apart, at 30 by 0.5 deg).
TEST(OptimRig, GaitFeedforwardTracksTheGaitCurveAndItsReplayStaysWithinOneDegree) {
  const std::filesystem::path dir = scratch("optim_rig_gait");
  RigSolution s = optimizeRig("KneeGaitFeedforward", 30, dir);
  const Csv& t = s.trajectory;
  ASSERT_GT(t.rows.size(), 30u) << s.log;
  const double deg = std::numbers::pi / 180, period = 2.0;
  const GaitCurve gait(kRigDir + "/knee_gait.csv");
  ASSERT_GT(gait.cycle.size(), 100u);
  EXPECT_NEAR(t.rows.back()[0], period, 1e-12);
  EXPECT_NEAR(t.rows.front()[t.column("theta")], 5 * deg, 1e-9);
  expectRigLimits(t, 90 * deg);
  // Tracking error against the gait curve, RMS over the cycle (trapezoidal rule on the
  // trajectory's points) and largest, and the objective recomputed from the table's columns
  double squares = 0, worst = 0, objective = 0;
  auto error = [&](const std::vector<double>& r) {
    return r[t.column("theta")] / deg - gait.at(r[0] / period);
  };
  auto integrand = [&](const std::vector<double>& r) {
    double e = error(r) * deg, uF = r[t.column("uF")] - 5, uE = r[t.column("uE")] - 5;
    return e * e + 1e-5 * (uF * uF + uE * uE);
  };
  for (std::size_t k = 1; k < t.rows.size(); ++k) {
    double dt = t.rows[k][0] - t.rows[k - 1][0], a = error(t.rows[k - 1]), b = error(t.rows[k]);
    squares += dt * (a * a + b * b) / 2;
    objective += dt * (integrand(t.rows[k - 1]) + integrand(t.rows[k])) / 2;
    worst = std::max(worst, std::abs(b));
  }
  double rms = std::sqrt(squares / period);
  // Measured: RMS 0.053 deg, largest 0.32 deg (at the start, where the curve's slope is
  // discontinuous in the periodic spline's sampling)
  EXPECT_LT(rms, 0.15);
  EXPECT_LT(worst, 0.6);
  EXPECT_NEAR(objective / s.objective, 1.0, 0.02);
  // Open-loop replay of the commands over the cycle: within 1 deg of the optimised angle
  // (measured 0.51 deg at 30 intervals, 0.26 deg at 50) and 0.5 deg RMS of the gait curve
  testing::TableSink sim = replay((dir / "KneeGaitFeedforward.csv").string(), period,
                                  ", theta_down = 0, theta_start = 5*Pneumo.Constants.pi/180");
  double deviation = largestDeviation(sim);
  double replaySquares = 0;
  const std::vector<double>& theta = sim.column("theta_deg");
  for (std::size_t k = 0; k < theta.size(); ++k) {
    double e = theta[k] - gait.at(sim.times()[k] / period);
    replaySquares += e * e;
  }
  double replayRms = std::sqrt(replaySquares / theta.size());
  std::printf(
      "gait: objective %.4g, tracking RMS %.3g deg (largest %.3g), replay within %.3g deg "
      "of the optimum, %.3g deg RMS of the curve\n",
      s.objective, rms, worst, deviation, replayRms);
  EXPECT_LT(deviation, 1.0);
  EXPECT_LT(replayRms, 0.5);
  std::filesystem::remove_all(dir);
}

// The minimum-air problem states its mesh in annotation(__pneumo(...)): the defaults, so that
// the command without options solves what the figures in docs/optimization.md were measured on.
TEST(OptimRig, MinimumAirAnnotationKeepsTheDefaultMesh) {
  lang::SourceManager sources;
  optim::Problem p = optim::buildProblem(structure::compileStructure(
      flattenFile(sources, kRigDir + "/KneeFlexMinAir.mo", rigOptions("KneeFlexMinAir"))));
  EXPECT_EQ(p.settings.scheme, std::string(optim::OptimizeOptions::kDefaultScheme));
  EXPECT_EQ(p.settings.order, optim::OptimizeOptions::kDefaultOrder);
  EXPECT_EQ(p.settings.intervals, optim::OptimizeOptions::kDefaultIntervals);
  EXPECT_FALSE(p.settings.interval);
  optim::OptimizeOptions resolved = optim::withModelSettings(p, {});
  EXPECT_EQ(resolved.scheme, "radau");
  EXPECT_EQ(resolved.order, 3);
  EXPECT_EQ(resolved.intervals, 50);
}

// Largest |error_deg| and its RMS over a simulation's output rows.
std::pair<double, double> errorFigures(const testing::TableSink& sim) {
  double worst = 0, squares = 0;
  const std::vector<double>& e = sim.column("error_deg");
  for (double d : e) {
    worst = std::max(worst, std::abs(d));
    squares += d * d;
  }
  return {worst, std::sqrt(squares / e.size())};
}

// The minimum-air flexion (30 intervals) on the library rig, which has what the smooth plant
// leaves out (spool dynamics, elastic cables that go slack, end fittings, end stops): the
// optimal commands as feedforward, with and without the PID on the optimised angle.
TEST(OptimRig, LibraryRigTracksTheMinimumAirFlexionBetterWithFeedbackThanFeedforwardAlone) {
  const std::filesystem::path dir = scratch("optim_rig_tracking");
  RigSolution s = optimizeRig("KneeFlexMinAir", 30, dir);
  ASSERT_GT(s.trajectory.rows.size(), 30u) << s.log;
  structure::CompiledModel model =
      compileText("model T\n  extends KneeFlexTracking(inputFile = \"" +
                  (dir / "KneeFlexMinAir.csv").string() + "\");\nend T;\n");
  const std::vector<std::string> vars = {"error_deg", "theta_deg"};
  testing::TableSink closed = run(model, 1.0, 0.005, {}, vars);
  testing::TableSink open = run(model, 1.0, 0.005, {{"k_valve", 0}}, vars);
  auto [closedMax, closedRms] = errorFigures(closed);
  auto [openMax, openRms] = errorFigures(open);
  std::printf(
      "library rig: feedforward alone within %.3g deg (RMS %.3g), with the PID %.3g deg "
      "(RMS %.3g)\n",
      openMax, openRms, closedMax, closedRms);
  // Measured: feedforward 0.71 deg (0.40 RMS), with the PID 0.21 deg (0.09 RMS)
  EXPECT_LT(closedMax, 0.5);
  EXPECT_LT(closedRms, 0.25);
  EXPECT_LT(closedMax, 0.5 * openMax);
  EXPECT_LT(closedRms, 0.5 * openRms);
  EXPECT_NEAR(closed.last("theta_deg"), 90.0, 0.5);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pneumo
