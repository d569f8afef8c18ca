// The public C++ API (include/pneumo): loading from a file and from a string, parameters
// against a closed form, results against the command line's CSV bit for bit, errors with their
// location, row callbacks, the check report, optimisation and code generation against the
// command line, and one model simulated from two threads at once, also interleaved row by row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pneumo/control.h"
#include "pneumo/flat_model.h"
#include "pneumo/model.h"
#include "tests/bad/run_pneumo.h"

namespace {

namespace fs = std::filesystem;
using pneumo_bad::runPneumo;
using pneumo_bad::ScratchDir;
using pneumo_bad::slurp;

std::string source(const std::string& relative) {
  return std::string(PNEUMO_SOURCE_DIR) + "/" + relative;
}

// A first-order lag T y' = k - y, y(0) = 0: y = k (1 - exp(-t / T)).
const char* kLag = R"(model Lag "First-order lag"
  parameter Real T(unit = "s") = 0.5 "Time constant";
  parameter Real k(unit = "1", min = 0) = 2 "Gain";
  Real y(start = 0, fixed = true) "Output";
equation
  T*der(y) = k - y;
end Lag;
)";

// A CSV file of the command line: its header and its values, read back exactly.
pneumo::Table readCsv(const fs::path& path) {
  pneumo::Table t;
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  std::string cell;
  std::getline(header, cell, ',');  // time
  while (std::getline(header, cell, ',')) t.names.push_back(cell);
  t.columns.assign(t.names.size(), {});
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::getline(cells, cell, ',');
    t.time.push_back(std::strtod(cell.c_str(), nullptr));
    for (std::size_t k = 0; k < t.names.size() && std::getline(cells, cell, ','); ++k) {
      t.columns[k].push_back(std::strtod(cell.c_str(), nullptr));
    }
  }
  return t;
}

// Every value equal, bit for bit (NaN equal to NaN).
void expectIdentical(const pneumo::Table& cli, const pneumo::Table& api) {
  ASSERT_EQ(cli.names, api.names);
  ASSERT_EQ(cli.rows(), api.rows());
  auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  for (std::size_t r = 0; r < cli.rows(); ++r) {
    ASSERT_TRUE(same(cli.time[r], api.time[r])) << "row " << r;
    for (std::size_t k = 0; k < cli.names.size(); ++k) {
      ASSERT_TRUE(same(cli.columns[k][r], api.columns[k][r]))
          << cli.names[k] << " at t = " << cli.time[r] << ": " << cli.columns[k][r] << " vs "
          << api.columns[k][r];
    }
  }
}

TEST(ApiLoad, BundledModelFileWithParametersAndVariables) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/tank/TankDischarge.mo"));
  EXPECT_EQ(m.name(), "TankDischarge");
  bool found = false;
  for (const pneumo::ParameterInfo& p : m.parameters()) {
    if (p.name != "tank.p_start") continue;
    found = true;
    EXPECT_EQ(p.value, 6e5);
    EXPECT_EQ(p.unit, "Pa");
    EXPECT_FALSE(p.description.empty());
    ASSERT_TRUE(p.min.has_value());
    EXPECT_EQ(*p.min, 0.0);
    EXPECT_TRUE(p.settable);
  }
  EXPECT_TRUE(found) << "tank.p_start is not among the parameters";
  bool state = false;
  for (const pneumo::VariableInfo& v : m.variables()) {
    if (v.name == "tank.p") state = v.kind == pneumo::VariableKind::State && v.unit == "Pa";
  }
  EXPECT_TRUE(state) << "tank.p is not listed as a state in Pa";
  EXPECT_NE(m.flatText().find("tank.p"), std::string::npos);
}

TEST(ApiParameters, SetParameterMatchesTheClosedFormOfTheLag) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  pneumo::SimulationOptions o;
  o.stop = 1.0;
  o.interval = 0.05;
  o.rtol = 1e-9;
  o.variables = {"y"};
  auto worstError = [&](double T, double k) {
    pneumo::SimulationResult r = m.simulate(o);
    const std::vector<double>& y = r.table.column("y");
    double worst = 0;
    for (std::size_t i = 0; i < r.table.rows(); ++i) {
      worst = std::max(worst, std::abs(y[i] - k * (1 - std::exp(-r.table.time[i] / T))));
    }
    return worst;
  };
  EXPECT_LT(worstError(0.5, 2.0), 1e-6);
  m.setParameter("T", 0.2);
  m.setParameter("k", 3.0);
  EXPECT_EQ(m.parameter("T"), 0.2);
  EXPECT_LT(worstError(0.2, 3.0), 1e-6);
  // Per-run values go on top of the model's, without changing it.
  o.parameters = {{"k", 1.5}};
  EXPECT_LT(worstError(0.2, 1.5), 1e-6);
  o.parameters.clear();
  EXPECT_EQ(m.parameter("k"), 3.0);
  m.resetParameters();
  EXPECT_EQ(m.parameter("T"), 0.5);
  EXPECT_LT(worstError(0.5, 2.0), 1e-6);
}

TEST(ApiParameters, BadValuesAndNamesAreParameterErrors) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  try {
    m.setParameter("k", -1.0);
    FAIL() << "a value below min was accepted";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Parameter);
    EXPECT_EQ(e.instancePath(), "k");
    EXPECT_EQ(e.file(), "lag.mo");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(e.message().find("below its minimum"), std::string::npos) << e.message();
  }
  EXPECT_EQ(m.parameter("k"), 2.0) << "a refused value was kept";
  EXPECT_THROW(m.setParameter("y", 1.0), pneumo::Error);
  try {
    m.parameter("Tt");
    FAIL();
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Parameter);
    EXPECT_EQ(e.instancePath(), "Tt");
  }
}

TEST(ApiErrors, ABadModelThrowsWithItsLocation) {
  const char* bad = "model M\n  Real x(start = 1);\nequation\n  der(x) = -sqrt(x > 0);\nend M;\n";
  try {
    pneumo::Model::fromString(bad, "bad.mo");
    FAIL() << "the model loaded";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Model);
    EXPECT_EQ(e.file(), "bad.mo");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.column(), 20);  // the Boolean operand, x > 0
    EXPECT_NE(e.message().find("sqrt() needs a Real or Integer operand"), std::string::npos)
        << e.message();
    EXPECT_EQ(e.formatted().rfind("bad.mo:4:20: error: ", 0), 0u) << e.formatted();
  }
  // The same text as the command line prints for the same file.
  ScratchDir dir("api_bad");
  std::ofstream(dir.path() / "bad.mo") << bad;
  pneumo_bad::RunResult cli = runPneumo(dir.path(), "check bad.mo");
  EXPECT_EQ(cli.exitCode, 1);
  try {
    pneumo::Model::fromFile((dir.path() / "bad.mo").string());
    FAIL();
  } catch (const pneumo::Error& e) {
    std::string cliText = cli.err;
    const std::string prefix = "bad.mo:";
    EXPECT_NE(e.formatted().find(cliText.substr(0, cliText.find('\n')).substr(prefix.size())),
              std::string::npos)
        << e.formatted() << "\nvs\n"
        << cli.err;
  }
  // An unbalanced model: a structure error at the model's declaration.
  try {
    pneumo::Model::fromString("model U\n  Real x;\n  Real y;\nequation\n  der(x) = 1;\nend U;\n",
                              "u.mo");
    FAIL();
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Model);
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(e.message().find("under-determined"), std::string::npos) << e.message();
  }
  try {
    pneumo::Model::fromFile(source("examples/no_such_model.mo"));
    FAIL();
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Io) << e.what();
  }
}

TEST(ApiErrors, AnErrorInsideAComponentNamesItsInstance) {
  // A loop whose second equation is twice the first: numerically singular, inside part.
  const char* text =
      "model Outer\n  model Part\n    Real x(start = 0);\n    Real y(start = 0);\n"
      "  equation\n    x + y = time;\n    2*x + 2*y = 2*time + 1;\n  end Part;\n"
      "  Part part;\nend Outer;\n";
  try {
    pneumo::Model::fromString(text, "outer.mo");
    FAIL() << "the model loaded";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Model);
    EXPECT_EQ(e.file(), "outer.mo");
    EXPECT_GE(e.line(), 6);
    EXPECT_LE(e.line(), 7);
    EXPECT_EQ(e.instancePath(), "part") << e.what();
  }
  // A parameter outside its bounds in the model text: the parameter's path.
  try {
    pneumo::Model m = pneumo::Model::fromString(
        "model B\n  model Valve\n    parameter Real k(min = 0, max = 1) = 2;\n  end Valve;\n"
        "  Valve v;\n  Real x(start = 1, fixed = true);\nequation\n  der(x) = -x;\nend B;\n",
        "b.mo");
    m.simulate({});
    FAIL() << "the run started";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.instancePath(), "v.k") << e.what();
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(ApiErrors, BadRunOptionsAndColumns) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  pneumo::SimulationOptions o;
  o.variables = {"z"};
  try {
    m.simulate(o);
    FAIL();
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Option) << e.what();
  }
  pneumo::SimulationResult r = m.simulate({});
  EXPECT_THROW(r.table.column("nothing"), pneumo::Error);
  EXPECT_EQ(&r.table.column("time"), &r.table.time);
}

// The API gives the values of `pneumo simulate` with the same options, bit for bit.
void compareWithCli(const std::string& model, const std::string& cliOptions,
                    const pneumo::SimulationOptions& o, const std::string& name,
                    const std::vector<std::pair<std::string, double>>& set = {}) {
  ScratchDir dir("api_cli_" + name);
  pneumo_bad::RunResult cli =
      runPneumo(dir.path(), "simulate " + source(model) + " " + cliOptions + " -o out.csv");
  ASSERT_EQ(cli.exitCode, 0) << cli.err;
  pneumo::Model m = pneumo::Model::fromFile(source(model));
  for (const auto& [parameter, value] : set) m.setParameter(parameter, value);
  pneumo::SimulationResult r = m.simulate(o);
  expectIdentical(readCsv(dir.path() / "out.csv"), r.table);
}

TEST(ApiSimulate, EqualsTheCommandLinesCsvBitForBit) {
  pneumo::SimulationOptions tank;
  tank.variables = {"tank.p", "orifice.m_flow"};
  compareWithCli("examples/tank/TankCharge.mo", "--set supply.p=7e5 --vars tank.p,orifice.m_flow",
                 tank, "tank", {{"supply.p", 7e5}});
  // Every column of an event-driven model.
  compareWithCli("examples/events/BouncingBall.mo", "", {}, "ball");
  // The EPSMC rig (1 kHz sampled controller) for 2 s, with a tolerance and an interval given.
  pneumo::SimulationOptions rig;
  rig.stop = 2.0;
  rig.interval = 0.005;
  rig.rtol = 1e-6;
  rig.variables = {"theta_deg", "theta_d_deg", "rig.flexor.p"};
  compareWithCli("models/KneeRig/KneeRigEPSMC.mo",
                 "--stop 2 --interval 0.005 --rtol 1e-6 --vars theta_deg,theta_d_deg,rig.flexor.p",
                 rig, "epsmc");
}

TEST(ApiSimulate, RowCallbackSeesTheRowsOfTheTableAndCanStop) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  pneumo::SimulationResult whole = m.simulate({});
  std::vector<std::string> names;
  std::vector<double> times, ys;
  pneumo::RunStats stats = m.simulate(
      {},
      [&](double t, std::span<const double> values) {
        times.push_back(t);
        ys.push_back(values[whole.table.find("y")]);
        return true;
      },
      [&](const std::vector<std::string>& n) { names = n; });
  EXPECT_EQ(names, whole.table.names);
  EXPECT_EQ(times, whole.table.time);
  EXPECT_EQ(ys, whole.table.column("y"));
  EXPECT_EQ(stats.rows, static_cast<long>(whole.table.rows()));
  EXPECT_GT(stats.steps, 0);
  EXPECT_EQ(stats.stop, 1.0);
  try {
    m.simulate({}, [](double t, std::span<const double>) { return t < 0.5; });
    FAIL() << "the run did not stop";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Stopped);
    EXPECT_GE(e.time(), 0.5);
    EXPECT_LT(e.time(), 0.51);
  }
}

TEST(ApiCheck, ReportOfAnIndexThreeModelAsTheCommandLinePrintsIt) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/mechanics/Pendulum.mo"));
  pneumo::CheckReport c = m.check();
  ScratchDir dir("api_check");
  pneumo_bad::RunResult cli =
      runPneumo(dir.path(), "check " + source("examples/mechanics/Pendulum.mo"));
  ASSERT_EQ(cli.exitCode, 0) << cli.err;
  EXPECT_EQ(c.model, "Pendulum");
  EXPECT_EQ(c.index, 3);
  EXPECT_GT(c.differentiations, 0);
  std::string balance = "model Pendulum: balanced, " + std::to_string(c.equations) +
                        " equations, " + std::to_string(c.unknowns) + " unknowns, " +
                        std::to_string(c.parameters) + " parameters";
  EXPECT_NE(cli.out.find(balance), std::string::npos) << cli.out;
  std::string dae = "DAE for IDA: " + std::to_string(c.daeSize) + " unknowns (" +
                    std::to_string(c.states) + " states, " + std::to_string(c.daeSize - c.states) +
                    " algebraic), Jacobian " + std::to_string(c.jacobianNonZeros) + " non-zeros";
  EXPECT_NE(cli.out.find(dae), std::string::npos) << cli.out;
  std::string states = "  states:";
  for (const std::string& s : c.stateNames) states += " " + s;
  EXPECT_NE(cli.out.find(states + "\n"), std::string::npos) << cli.out;
}

TEST(ApiOptimize, DoubleIntegratorAgainstItsClosedFormAndTheCommandLine) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/optim/DoubleIntegrator.mo"));
  pneumo::OptimizationResult r = m.optimize();
  EXPECT_NEAR(r.objective, 12.0, 1e-6);  // J = 12 for u = 6 - 12 t
  // x = 3 t^2 - 2 t^3 is a cubic, which Radau IIA with 3 points integrates exactly; u = 6 - 12 t
  // at the collocation points (t = 0 is none: u there is the first point's).
  const std::vector<double>& t = r.trajectory.time;
  const std::vector<double>& x = r.trajectory.column("x");
  const std::vector<double>& u = r.trajectory.column("u");
  for (std::size_t i = 0; i < r.trajectory.rows(); ++i) {
    EXPECT_NEAR(x[i], 3 * t[i] * t[i] - 2 * t[i] * t[i] * t[i], 1e-6) << "t = " << t[i];
    if (t[i] > 0) {
      EXPECT_NEAR(u[i], 6 - 12 * t[i], 1e-4) << "t = " << t[i];
    }
  }
  ScratchDir dir("api_optimize");
  pneumo_bad::RunResult cli = runPneumo(
      dir.path(), "optimize " + source("examples/optim/DoubleIntegrator.mo") + " -o t.csv");
  ASSERT_EQ(cli.exitCode, 0) << cli.err;
  char objective[64];
  std::snprintf(objective, sizeof objective, "objective = %.10g\n", r.objective);
  EXPECT_NE(cli.out.find(objective), std::string::npos) << cli.out;
  expectIdentical(readCsv(dir.path() / "t.csv"), r.trajectory);
}

TEST(ApiCodegen, WritesTheFilesOfTheCommandLine) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/tank/TankDischarge.mo"));
  ScratchDir dir("api_codegen");
  pneumo::CodegenOptions o;
  o.step = 1e-3;
  pneumo::CodegenResult r = m.generateCode((dir.path() / "api" / "tank").string(), o);
  EXPECT_EQ(r.name, "tank");
  EXPECT_EQ(r.step, 1e-3);
  ASSERT_FALSE(r.files.empty());
  pneumo_bad::RunResult cli =
      runPneumo(dir.path(),
                "codegen " + source("examples/tank/TankDischarge.mo") + " --step 1e-3 -o cli/tank");
  ASSERT_EQ(cli.exitCode, 0) << cli.err;
  for (const std::string& f : r.files) {
    EXPECT_EQ(slurp(dir.path() / "api" / "tank" / f), slurp(dir.path() / "cli" / "tank" / f)) << f;
  }
  o.newtonIterations = 0;
  EXPECT_THROW(m.generateCode((dir.path() / "x").string(), o), pneumo::Error);
}

// One loaded model, two threads at once with different parameter values: each gets what a
// serial run with its values gives, bit for bit.
TEST(ApiThreads, TwoThreadsSimulatingOneModelGiveTheSerialResults) {
  const pneumo::Model m = pneumo::Model::fromFile(source("models/KneeRig/KneeRigPID.mo"));
  pneumo::SimulationOptions a, b;
  a.stop = b.stop = 1.0;
  a.variables = b.variables = {"theta_deg", "rig.flexor.p", "rig.extensor.p"};
  b.parameters = {{"load_mass", 2.0}};
  pneumo::SimulationResult serialA = m.simulate(a), serialB = m.simulate(b);
  ASSERT_NE(serialA.table.column("theta_deg").back(), serialB.table.column("theta_deg").back());
  for (int round = 0; round < 2; ++round) {
    pneumo::SimulationResult threadA, threadB;
    std::thread ta([&] { threadA = m.simulate(a); });
    std::thread tb([&] { threadB = m.simulate(b); });
    ta.join();
    tb.join();
    expectIdentical(serialA.table, threadA.table);
    expectIdentical(serialB.table, threadB.table);
  }
}

// Two runs of one loaded model interleaved row by row: each run's row callback hands the turn
// to the other and waits for it back, so both runs' solvers, banks and event state are alive at
// once and advance alternately over the one compiled model. Each gets what a run on its own
// gives, bit for bit.
TEST(ApiThreads, TwoRunsInterleavedRowByRowGiveTheSeparateResults) {
  const pneumo::Model m = pneumo::Model::fromFile(source("models/KneeRig/KneeRigPID.mo"));
  pneumo::SimulationOptions a, b;
  a.stop = b.stop = 0.5;
  a.variables = b.variables = {"theta_deg", "rig.flexor.p", "rig.extensor.p"};
  b.parameters = {{"load_mass", 2.0}};
  const pneumo::SimulationResult aloneA = m.simulate(a), aloneB = m.simulate(b);
  ASSERT_NE(aloneA.table.column("theta_deg").back(), aloneB.table.column("theta_deg").back());
  ASSERT_GT(aloneA.table.rows(), 10u);

  std::mutex mutex;
  std::condition_variable turnChanged;
  int turn = 0;                       // the run whose row comes next
  bool finished[2] = {false, false};  // a finished run passes every later turn on
  int switches = 0;                   // turns handed from one run to the other
  pneumo::Table tables[2];
  auto run = [&](int self, const pneumo::SimulationOptions& options) {
    pneumo::Table& t = tables[self];
    auto onColumns = [&](const std::vector<std::string>& names) {
      t.names = names;
      t.columns.assign(names.size(), {});
    };
    auto onRow = [&](double time, std::span<const double> values) {
      std::unique_lock<std::mutex> lock(mutex);
      turnChanged.wait(lock, [&] { return turn == self || finished[1 - self]; });
      t.time.push_back(time);
      for (std::size_t k = 0; k < values.size(); ++k) t.columns[k].push_back(values[k]);
      if (!finished[1 - self]) {
        turn = 1 - self;
        ++switches;
      }
      turnChanged.notify_all();
      return true;
    };
    m.simulate(options, onRow, onColumns);
    std::lock_guard<std::mutex> lock(mutex);
    finished[self] = true;
    turnChanged.notify_all();
  };
  std::thread ta([&] { run(0, a); });
  std::thread tb([&] { run(1, b); });
  ta.join();
  tb.join();
  // Every row of the shorter run alternated with one of the other.
  EXPECT_GE(switches, 2 * static_cast<int>(std::min(aloneA.table.rows(), aloneB.table.rows())) - 1);
  expectIdentical(aloneA.table, tables[0]);
  expectIdentical(aloneB.table, tables[1]);
}

// The example of docs/api.md, with the model's path from the source tree; returns p(1 s).
double documentedExample(const std::string& path) {
  try {
    pneumo::Model tank = pneumo::Model::fromFile(path);
    for (const pneumo::ParameterInfo& p : tank.parameters()) {
      std::printf("%-14s %-10g %-8s %s\n", p.name.c_str(), p.value, p.unit.c_str(),
                  p.description.c_str());
    }
    tank.setParameter("tank.V", 2e-4);  // a 0.2 l tank instead of 0.1 l
    pneumo::SimulationResult r =
        tank.simulate({.stop = 1.0, .variables = {"tank.p", "orifice.m_flow"}});
    const std::vector<double>& p = r.table.column("tank.p");
    std::printf("p(%g s) = %g Pa after %ld steps\n", r.table.time.back(), p.back(), r.stats.steps);
    return p.back();
  } catch (const pneumo::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());  // file:line:col: error: message
    return -1;
  }
}

// The two steps of loading apart: a flat model that is not balanced still flattens (as `pneumo
// flatten` prints it) and fails to compile; the files read include the library's.
TEST(ApiFlatModel, FlattensWithoutCompilingAndListsItsFiles) {
  const char* unbalanced = "model Unb\n  Real x, y;\nequation\n  der(x) = -x;\nend Unb;\n";
  pneumo::FlatModel flat = pneumo::FlatModel::fromString(unbalanced, "unb.mo");
  EXPECT_EQ(flat.name(), "Unb");
  EXPECT_NE(flat.text().find("der(x) = -x"), std::string::npos) << flat.text();
  try {
    pneumo::Model::fromFlat(std::move(flat));
    FAIL() << "an under-determined model compiled";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Model);
    EXPECT_NE(e.message().find("under-determined"), std::string::npos) << e.message();
    EXPECT_EQ(e.line(), 1);
  }
  pneumo::FlatModel tank = pneumo::FlatModel::fromFile(source("examples/tank/TankDischarge.mo"));
  std::vector<std::string> files = tank.sourceFiles();
  ASSERT_GE(files.size(), 2u);
  EXPECT_EQ(files.front(), source("examples/tank/TankDischarge.mo"));
  EXPECT_TRUE(std::any_of(files.begin(), files.end(), [](const std::string& f) {
    return f.find("components/Pneumo/") != std::string::npos;
  }));
  pneumo::Model m = pneumo::Model::fromFlat(std::move(tank));
  EXPECT_EQ(m.name(), "TankDischarge");
}

// Unit issues as warnings or, for --strict-units, as errors; the compiled model keeps them.
TEST(ApiFlatModel, UnitIssuesAsWarningsOrErrors) {
  const char* mixed =
      "model U\n  Real x(unit=\"m\", start=1, fixed=true);\n  Real v(unit=\"s\");\nequation\n"
      "  der(x) = v;\n  v = 1;\nend U;\n";
  pneumo::FlatModel flat = pneumo::FlatModel::fromString(mixed, "u.mo");
  std::vector<pneumo::Diagnostic> warnings = flat.unitIssues();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].line, 5);
  EXPECT_EQ(warnings[0].formatted.rfind("u.mo:5:3: warning: unit mismatch", 0), 0u)
      << warnings[0].formatted;
  EXPECT_EQ(flat.unitIssues(true)[0].formatted.rfind("u.mo:5:3: error: unit mismatch", 0), 0u);
  pneumo::ModelOptions strict;
  strict.strictUnits = true;
  EXPECT_THROW(pneumo::Model::fromFlat(pneumo::FlatModel::fromString(mixed, "u.mo"), strict),
               pneumo::Error);
  EXPECT_EQ(pneumo::Model::fromFlat(std::move(flat)).check().unitWarnings.size(), 1u);
}

// dy/dt = (k - y) / T integrated by the fixed-step implicit Euler scheme with h = 0.01: the
// recurrence y_{n+1} = y_n + h (k - y_{n+1}) / T, i.e. y_n = k (1 - (1 + h/T)^-n).
TEST(ApiSimulate, FixedStepEulerFollowsItsRecurrence) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  pneumo::SimulationOptions o;
  o.stop = 1.0;
  o.interval = 0.1;
  o.solver = pneumo::Solver::Euler;
  o.step = 0.01;
  pneumo::SimulationResult r = m.simulate(o);
  const std::vector<double>& y = r.table.column("y");
  ASSERT_EQ(r.table.rows(), 11u);
  for (std::size_t i = 0; i < r.table.rows(); ++i) {
    const double steps = std::round(r.table.time[i] / 0.01);
    EXPECT_NEAR(y[i], 2 * (1 - std::pow(1 + 0.01 / 0.5, -steps)), 1e-12)
        << "t = " << r.table.time[i];
  }
  // IDA instead is close to the exact solution, which Euler with this step misses by ~1e-2.
  o.solver = pneumo::Solver::Ida;
  EXPECT_NEAR(m.simulate(o).table.column("y").back(), 2 * (1 - std::exp(-2.0)), 1e-4);
  EXPECT_GT(std::abs(y.back() - 2 * (1 - std::exp(-2.0))), 1e-3);
}

// The interrupt flag stops a run (as SIGINT does on the command line); an exception of a
// callback reaches the caller as it is.
TEST(ApiSimulate, InterruptFlagStopsAndCallbackExceptionsPassThrough) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  volatile std::sig_atomic_t flag = SIGINT;
  pneumo::SimulationOptions o;
  o.interrupt = &flag;
  try {
    m.simulate(o);
    FAIL() << "the run did not stop";
  } catch (const pneumo::Error& e) {
    EXPECT_EQ(e.kind(), pneumo::ErrorKind::Stopped) << e.what();
  }
  flag = 0;
  EXPECT_EQ(m.simulate(o).table.rows(), 501u);
  struct Full : std::runtime_error {
    Full() : std::runtime_error("disk full") {}
  };
  EXPECT_THROW(m.simulate(o, [](double, std::span<const double>) -> bool { throw Full(); }), Full);
}

// Check with a parameter value for the check only: a value below the declared min fails.
TEST(ApiCheck, ParameterValuesOfTheCheckAreChecked) {
  pneumo::Model m = pneumo::Model::fromString(kLag, "lag.mo");
  EXPECT_EQ(m.check(pneumo::CheckOptions{.parameters = {{"k", 3.0}}}).daeSize, 1);
  EXPECT_THROW(m.check(pneumo::CheckOptions{.parameters = {{"k", -1.0}}}), pneumo::Error);
}

// Generated code never replaces a file of the user's: a folder with other files and no
// manifest is refused, unless force.
TEST(ApiCodegen, RefusesAFolderOfTheUsersUnlessForced) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/tank/TankDischarge.mo"));
  ScratchDir dir("api_codegen_force");
  fs::create_directories(dir.path() / "mine");
  std::ofstream(dir.path() / "mine" / "notes.txt") << "keep me\n";
  const std::string folder = (dir.path() / "mine").string();
  EXPECT_FALSE(pneumo::codegenFolderProblem(folder).empty());
  EXPECT_THROW(m.generateCode(folder), pneumo::Error);
  EXPECT_FALSE(fs::exists(dir.path() / "mine" / "mine_model.cpp"));
  pneumo::CodegenOptions forced;
  forced.force = true;
  pneumo::CodegenResult r = m.generateCode(folder, forced);
  EXPECT_EQ(r.directory, folder);
  EXPECT_TRUE(fs::exists(dir.path() / "mine" / "pneumo-manifest.txt"));
  EXPECT_EQ(slurp(dir.path() / "mine" / "notes.txt"), "keep me\n");
}

// The lag T y' = k u - y with u = 1: A = -1/T, B = dy'/dk = u/T, C = 1, D = 0; its gain at
// low frequency C (-A)^-1 B + D = u = 1 (0 dB), -3 dB at the corner 1/(2 pi T).
TEST(ApiControl, LinearModelOfTheLagAgainstItsClosedForm) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/control/FirstOrderLag.mo"));
  pneumo::LinearizeOptions o;
  o.inputs = std::vector<std::string>{"lag.k"};
  o.outputs = std::vector<std::string>{"lag.y"};
  pneumo::LinearModel lin = m.linearize(o);
  ASSERT_EQ(lin.A.rows, 1);
  ASSERT_EQ(lin.B.cols, 1);
  EXPECT_NEAR(lin.A(0, 0), -2.0, 1e-12);
  EXPECT_NEAR(lin.B(0, 0), 2.0, 1e-12);
  EXPECT_NEAR(lin.C(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(lin.D(0, 0), 0.0, 1e-12);
  const double corner = 1 / (2 * M_PI * 0.5);
  std::vector<pneumo::BodePoint> bode = pneumo::frequencyResponse(lin, 0, 0, 1e-4, corner, 2);
  EXPECT_NEAR(bode.front().magnitudeDb, 0.0, 1e-6);
  EXPECT_NEAR(bode.back().magnitudeDb, -10 * std::log10(2.0), 1e-9);
  EXPECT_NEAR(bode.back().phaseDeg, -45.0, 1e-9);
  // LIN.json reads back bit for bit.
  ScratchDir dir("api_control");
  const std::string path = (dir.path() / "lin.json").string();
  pneumo::writeFileAtomically(path, pneumo::linearModelJson(lin));
  pneumo::LinearModel back = pneumo::readLinearModel(path);
  EXPECT_EQ(back.A.values, lin.A.values);
  EXPECT_EQ(back.B.values, lin.B.values);
  EXPECT_EQ(back.states, lin.states);
  EXPECT_THROW(pneumo::readLinearModel((dir.path() / "none.json").string()), pneumo::Error);
}

// Data simulated with k = 2.5, T = 0.4: the fit from k = 2, T = 0.5 finds them.
TEST(ApiControl, FitRecoversTheParametersOfTheData) {
  pneumo::Model truth = pneumo::Model::fromString(kLag, "lag.mo");
  pneumo::SimulationOptions o;
  o.stop = 2.0;
  o.interval = 0.05;
  o.variables = {"y"};
  o.parameters = {{"k", 2.5}, {"T", 0.4}};
  pneumo::SimulationResult data = truth.simulate(o);
  ScratchDir dir("api_fit");
  const std::string csv = (dir.path() / "meas.csv").string();
  {
    std::ofstream out(csv);
    out << "time,y\n";
    char line[64];
    for (std::size_t i = 0; i < data.table.rows(); ++i) {
      std::snprintf(line, sizeof line, "%.17g,%.17g\n", data.table.time[i],
                    data.table.columns[0][i]);
      out << line;
    }
  }
  pneumo::FlatModel flat = pneumo::FlatModel::fromString(kLag, (dir.path() / "lag.mo").string());
  pneumo::FitOptions fit;
  fit.estimate = {"k", "T"};
  pneumo::FitResult r = pneumo::fitParameters(flat, {{csv}}, fit);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.names, (std::vector<std::string>{"k", "T"}));
  EXPECT_NEAR(r.value[0], 2.5, 1e-4);
  EXPECT_NEAR(r.value[1], 0.4, 1e-4);
  EXPECT_EQ(r.initial[0], 2.0);
  EXPECT_EQ(r.correlation.rows, 2);
  EXPECT_NEAR(r.correlation(0, 0), 1.0, 1e-12);
}

TEST(ApiExample, TheDocumentedExampleRuns) {
  const std::string path = source("examples/tank/TankDischarge.mo");
  double bigTank = documentedExample(path);
  // The doubled volume discharges more slowly: at 1 s it is still above the default tank's
  // pressure there.
  pneumo::Model tank = pneumo::Model::fromFile(path);
  pneumo::SimulationResult r = tank.simulate({.stop = 1.0, .variables = {"tank.p"}});
  EXPECT_GT(bigTank, r.table.column("tank.p").back());
}

// Native code (Model::compileNative): the interpreted values bit for bit, from two threads too.
TEST(ApiThreads, NativeCodeGivesTheInterpretedValuesFromTwoThreads) {
  pneumo::Model m = pneumo::Model::fromFile(source("examples/pneumatics/MuscleLift.mo"));
  pneumo::SimulationOptions a, b;
  a.stop = b.stop = 1.0;
  b.parameters = {{"mLoad", 25.0}};
  pneumo::SimulationResult interpretedA = m.simulate(a), interpretedB = m.simulate(b);
  std::string why;
  if (!m.compileNative(&why)) GTEST_SKIP() << "no native code: " << why;
  pneumo::SimulationResult nativeA, nativeB;
  std::thread ta([&] { nativeA = m.simulate(a); });
  std::thread tb([&] { nativeB = m.simulate(b); });
  ta.join();
  tb.join();
  EXPECT_TRUE(nativeA.stats.native);
  EXPECT_FALSE(interpretedA.stats.native);
  expectIdentical(interpretedA.table, nativeA.table);
  expectIdentical(interpretedB.table, nativeB.table);
  // SimulationOptions::native = false interprets again.
  a.native = false;
  EXPECT_FALSE(m.simulate(a).stats.native);
}

}  // namespace
