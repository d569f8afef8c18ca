// Code generation end to end: generate C++ for the examples, build it with the
// system compiler, run the SIL binary and compare with the interpreter (IDA);
// the order of the fixed-step schemes; zero allocations in step(); the
// sparse LU; the generated CMake build and real-time loop; the FMU through
// dlopen and the standard FMI 2.0 C API.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/fmi2/fmi2Functions.h"
#include "codegen/lu_program.h"
#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "runtime/linear_solve.h"
#include "tests/codegen/fmu_host.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

TEST(Codegen, TankDischargeMatchesInterpreter) {
  Built& b = example("examples/tank/TankDischarge.mo", "tank");
  const Table ref = interpret(b.model, 1e-10);
  // SDIRK2 (the default): the error shrinks as h^2; at 1 ms it is below 1 Pa out of 6 bar.
  const double e1 = maxDiff(runSil(b.sil, stepArg(1e-3), "h1.csv"), ref, "tank.p");
  const double e2 = maxDiff(runSil(b.sil, stepArg(5e-4), "h2.csv"), ref, "tank.p");
  std::printf("tank.p: max error %.3g Pa at h = 1 ms, %.3g Pa at h = 0.5 ms (ratio %.2f)\n", e1, e2,
              e1 / e2);
  EXPECT_LT(e1, 1e7 * 1e-3 * 1e-3);
  EXPECT_GT(e1 / e2, 3.0);
  EXPECT_LT(e1 / e2, 5.0);
  // The mass flow follows the pressure.
  EXPECT_LT(maxDiff(runSil(b.sil, stepArg(1e-3), "h1.csv"), ref, "orifice.m_flow"), 1e-6);
}

// The Newton matrix's LU: dense for a small system, sparse with fixed pivots for the knee rig
// (12 unknowns, 38 entries: the sparse elimination needs far fewer than the dense n^3/3).
TEST(Codegen, NewtonMatrixLuIsSparseWhenItNeedsFewerOperations) {
  const auto note = [](const codegen::Result& r) {
    for (const std::string& n : r.notes) {
      if (n.rfind("Newton matrix:", 0) == 0) return n;
    }
    return std::string("no Newton matrix note");
  };
  const codegen::Result knee =
      generate(compileExample("models/KneeRig/KneeRigOpenLoop.mo"), "knee");
  EXPECT_NE(note(knee).find("12 unknowns, 32 entries, sparse LU with fixed pivots"),
            std::string::npos)
      << note(knee);
  const codegen::Result msd =
      generate(compileExample("examples/mechanics/MassSpringDamper.mo"), "msd");
  EXPECT_NE(note(msd).find("dense LU with partial pivoting"), std::string::npos) << note(msd);
}

// Each implicit scheme's order on a linear oscillator: halving h divides the error by about
// 2^order (implicit Euler 1, BDF2 2, SDIRK2 2, SDIRK3 3).
TEST(Codegen, MassSpringDamperOrderOfEachScheme) {
  Built& b = example("examples/mechanics/MassSpringDamper.mo", "msd");
  const Table ref = interpret(b.model, 1e-10);
  // Closed form x(t) = x0 e^(-zeta w0 t) (cos wd t + zeta w0 / wd sin wd t), x = s - 1.
  const double w0 = 10.0, zeta = 0.1, wd = w0 * std::sqrt(1.0 - zeta * zeta), x0 = 0.1;
  auto exactError = [&](const Table& t) {
    const int c = t.col("mass.s");
    double worst = 0.0;
    for (const auto& r : t.rows) {
      const double x = x0 * std::exp(-zeta * w0 * r[0]) *
                       (std::cos(wd * r[0]) + zeta * w0 / wd * std::sin(wd * r[0]));
      worst = std::max(worst, std::abs(r[c] - 1.0 - x));
    }
    return worst;
  };
  struct Case {
    const char* scheme;
    int order;
    double constant;  // the error at h is below constant * h^order (m / s^order)
  };
  for (const Case& k : {Case{"euler", 1, 20.0}, Case{"bdf2", 2, 50.0}, Case{"sdirk2", 2, 50.0},
                        Case{"sdirk3", 3, 100.0}}) {
    const std::string s = std::string("--scheme ") + k.scheme + " ";
    const Table t1 = runSil(b.sil, s + stepArg(1e-3), "a.csv"),
                t2 = runSil(b.sil, s + stepArg(5e-4), "b.csv");
    const double e1 = exactError(t1), e2 = exactError(t2);
    const double d1 = maxDiff(t1, ref, "mass.s");
    std::printf(
        "%s: mass.s error vs closed form %.3g (h = 1 ms), %.3g (h = 0.5 ms), ratio %.2f; vs IDA "
        "%.3g\n",
        k.scheme, e1, e2, e1 / e2, d1);
    const double expected = std::pow(2.0, k.order);
    EXPECT_GT(e1 / e2, 0.85 * expected) << k.scheme;
    EXPECT_LT(e1 / e2, 1.15 * expected) << k.scheme;
    EXPECT_LT(d1, k.constant * std::pow(1e-3, k.order)) << k.scheme;
  }
}

TEST(Codegen, SampledPIMatchesInterpreter) {
  Built& b = example("examples/events/SampledPI.mo", "sampledpi");
  const Table ref = interpret(b.model, 1e-10);
  const Table sil = runSil(b.sil, stepArg(1e-3), "pi.csv");
  // The controller runs every 10 steps; its held output and the plant agree closely.
  const double ex = maxDiff(sil, ref, "x"), eu = maxDiff(sil, ref, "u"),
               ei = maxDiff(sil, ref, "I");
  std::printf("SampledPI at h = 1 ms: max error x %.3g, u %.3g, I %.3g\n", ex, eu, ei);
  EXPECT_LT(ex, 1e-4);
  EXPECT_LT(eu, 1e-4);
  EXPECT_LT(ei, 1e-4);
}

TEST(Codegen, BouncingBallMatchesInterpreter) {
  Built& b = example("examples/events/BouncingBall.mo", "ball");
  const Table ref = interpret(b.model, 1e-10);
  const Table sil = runSil(b.sil, stepArg(1e-3), "ball.csv");
  // Impacts are found at step granularity: the same count (11 by t = 3.7 s), timing within steps.
  EXPECT_EQ(sil.rows.back()[sil.col("impacts")], ref.rows.back()[ref.col("impacts")]);
  EXPECT_EQ(sil.rows.back()[sil.col("impacts")], 11.0);
  const double eh = maxDiff(sil, ref, "h");
  std::printf("BouncingBall at h = 1 ms: max error h %.3g m, 11 impacts\n", eh);
  EXPECT_LT(eh, 0.02);
}

// A stiff case: a 0.2 cm3 dead volume behind a valve (time constant below the 1 ms step).
// Explicit Euler at 1 ms oscillates and diverges; the L-stable schemes (SDIRK2, the default,
// SDIRK3 and BDF2) at 1 ms follow IDA.
TEST(Codegen, StiffDeadVolumeExplicitEulerDivergesImplicitSchemesMatch) {
  Built& b = example("tests/codegen/models/DeadVolume.mo", "deadvolume");
  const Table ref = interpret(b.model, 1e-10);
  const Table expl = runSil(b.sil, stepArg(1e-3) + " --scheme explicit", "explicit.csv");
  const double settled = ref.rows.back()[ref.col("dead.p")];
  // The valve's opening at 10 ms needs more Newton iterations than the default rescue gives
  // (with --rescue 3 the step to 11 ms does not converge, and the SIL stops there with exit 1).
  for (const char* scheme : {"sdirk2", "sdirk3", "bdf2"}) {
    const Table t =
        runSil(b.sil, stepArg(1e-3) + " --rescue 10 --scheme " + scheme, "implicit.csv");
    const double e = maxDiff(t, ref, "dead.p");
    std::printf("dead volume at h = 1 ms: %s max error %.3g Pa of %.4g Pa\n", scheme, e, settled);
    EXPECT_LT(e, 5e-3 * settled) << scheme;
  }
  // Explicit Euler: the largest deviation, and whether it left the physical range (p <= 0 or
  // not finite).
  const int c = expl.col("dead.p");
  double eExplicit = 0.0;
  bool unphysical = false;
  for (std::size_t k = 0; k < expl.rows.size() && k < ref.rows.size(); ++k) {
    const double p = expl.rows[k][c];
    unphysical = unphysical || !std::isfinite(p) || p <= 0.0;
    if (std::isfinite(p))
      eExplicit = std::max(eExplicit, std::abs(p - ref.rows[k][ref.col("dead.p")]));
  }
  std::printf("dead volume at h = 1 ms: explicit Euler max error %.3g Pa%s\n", eExplicit,
              unphysical ? ", pressure non-positive or not finite" : "");
  EXPECT_GT(settled, 5e5);
  EXPECT_TRUE(unphysical);
  EXPECT_GT(eExplicit, settled);
}

TEST(Codegen, SampleNotOnTheStepIsReported) {
  structure::CompiledModel model = compileExample("examples/events/SampledPI.mo");
  codegen::Options options;
  options.step = 0.003;
  try {
    generate(model, "badstep", options);
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("sample(0, 0.01) does not fall on the fixed step 0.003"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--step"), std::string::npos) << e.what();
  }
}

TEST(Codegen, PreStartOfAComputedBooleanIsRefusedBeforeAnyFileIsWritten) {
  const fs::path dir = kWork / "PreStartOfAComputedBoolean";
  fs::create_directories(dir);
  const fs::path file = dir / "Edge.mo";
  std::ofstream(file) << R"mo(model Edge
  Boolean u = time < 0.5;
  Boolean y = u and not pre(u);
  Real x;
initial equation
  pre(u) = false;
  x = if y then 1 else 2;
equation
  der(x) = 0;
end Edge;
)mo";
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenFile(sources, file.string(), LoadOptions{}));
  const fs::path out = dir / "gen";
  fs::remove_all(out);
  try {
    codegen::generate(model, {}, out.string(), pneumo::api::initialPointForCodegen(model));
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the initial equation pre(u) = ... sets the value before the start"),
              std::string::npos)
        << what;
    EXPECT_EQ(e.loc().line, 6u) << what;
  }
  EXPECT_FALSE(fs::exists(out / "model.h"));
}

TEST(Codegen, SparseLuPathMatchesDense) {
  Built& dense = example("examples/mechanics/MassSpringDamper.mo", "msd");
  codegen::Options options;
  options.denseThreshold = 0;
  options.name = "msdsparse";
  codegen::Result r = generate(dense.model, "msdsparse", options);
  const fs::path sil = build(r, r.directory + "/msdsparse_sil.cpp", "msdsparse_sil");
  const Table a = runSil(dense.sil, stepArg(1e-3), "d.csv"),
              b = runSil(sil, stepArg(1e-3), "s.csv");
  EXPECT_LT(maxDiff(a, b, "mass.s"), 1e-12);
  EXPECT_LT(maxDiff(a, b, "mass.v"), 1e-11);
}

TEST(Codegen, SparseLuProgramSolvesRandomSystems) {
  // A random sparse, diagonally weighted 40 x 40 matrix and its solve.
  constexpr int n = 40;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<int> colPtr = {0}, rowIdx;
  std::vector<double> values;
  std::vector<double> dense(n * n, 0.0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (i == (j * 7) % n || u(rng) > 0.8) {
        const double v = u(rng) + (i == (j * 7) % n ? 4.0 : 0.0);
        rowIdx.push_back(i);
        values.push_back(v);
        dense[i * n + j] = v;
      }
    }
    colPtr.push_back(static_cast<int>(rowIdx.size()));
  }
  const codegen::LuProgram p = codegen::buildLuProgram(n, colPtr, rowIdx, values);
  rt::SparseLuProgram prog{p.n,
                           p.nnzA,
                           p.nnzLu,
                           p.scatter.data(),
                           p.rowPerm.data(),
                           p.colPerm.data(),
                           p.rowStart.data(),
                           p.col.data(),
                           p.diag.data(),
                           static_cast<int>(p.stepIk.size()),
                           p.stepIk.data(),
                           p.stepKk.data(),
                           p.stepUpdateEnd.data(),
                           p.updateDst.data(),
                           p.updateSrc.data()};
  rt::SparseLu<n, 1600> lu(prog);
  ASSERT_LE(p.nnzLu, 1600);
  // New values on the same pattern (the pivots were chosen for the first).
  for (double& v : values) v *= 1.0 + 0.1 * u(rng);
  for (int j = 0; j < n; ++j) {
    for (int k = colPtr[j]; k < colPtr[j + 1]; ++k) dense[rowIdx[k] * n + j] = values[k];
  }
  ASSERT_TRUE(lu.factor(values.data()));
  std::vector<double> x(n), b(n, 0.0);
  for (int i = 0; i < n; ++i) x[i] = u(rng);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) b[i] += dense[i * n + j] * x[j];
  }
  lu.solve(b.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(b[i], x[i], 1e-10);
}

// step() allocates nothing: a counting harness over 1000 steps with events.
TEST(Codegen, StepAllocatesNothing) {
  const std::vector<std::pair<std::string, std::string>> models = {
      {"examples/events/BouncingBall.mo", "ball"},
      {"examples/events/SampledPI.mo", "sampledpi"},
      {"examples/tank/TankDischarge.mo", "tank"}};
  for (const auto& [file, folder] : models) {
    Built& b = example(file, folder);
    const std::string defines =
        "-DMODEL_NS=" + b.result.name + " '-DMODEL_HEADER=\"" + b.result.name + "_model.h\"'";
    const fs::path exe =
        build(b.result, kSource + "/tests/codegen/alloc_harness.cpp", "alloc_harness", defines);
    std::string out;
    ASSERT_EQ(shell(q(exe), &out), 0) << out;
    long allocations = -1, steps = 0, newton = 0;
    ASSERT_EQ(std::sscanf(out.c_str(), "allocations %ld steps %ld newton %ld", &allocations, &steps,
                          &newton),
              3)
        << out;
    EXPECT_EQ(allocations, 0) << folder;
    EXPECT_EQ(steps, 1000);
    // A bounded, known number of Newton iterations: SDIRK2, 2 stages of 2 iterations per step
    // (these smooth models never need the rescue iterations, which are at most 3 per stage).
    EXPECT_EQ(newton, 2 * 2 * 1000) << folder;
  }
}

// Safety supervisor: each injected fault (encoder stuck, NaN pressure, pressure over limit,
// deadline overrun, watchdog timeout) puts both valves in the vent position in the period the
// supervisor sees it, holds it after the fault has gone until reset(), and the log keeps every
// period up to the fault (tests/codegen/fault_harness.cpp around a generated controller).
TEST(Codegen, SupervisorFaultInjection) {
  Built& b = example("tests/codegen/models/RigController.mo", "rigcontroller");
  const std::string defines =
      "-DMODEL_NS=" + b.result.name + " '-DMODEL_HEADER=\"" + b.result.name + "_model.h\"'";
  const fs::path exe =
      build(b.result, kSource + "/tests/codegen/fault_harness.cpp", "fault_harness", defines);
  std::string out;
  EXPECT_EQ(shell(q(exe), &out), 0) << out;
  std::printf("%s", out.c_str());
  for (const char* fault : {"encoder_stuck", "nan_pressure", "pressure_over_limit",
                            "deadline_overrun", "watchdog_timeout"}) {
    EXPECT_NE(out.find(std::string("PASS ") + fault), std::string::npos) << fault << "\n" << out;
  }
  EXPECT_EQ(out.find("FAIL"), std::string::npos) << out;
}

// The generated CMakeLists.txt builds (warnings are errors), the real-time loop runs,
// and the supervisor trips on a limit.
TEST(Codegen, CmakeBuildRealTimeLoopAndSupervisor) {
  structure::CompiledModel model = compileExample("examples/tank/TankDischarge.mo");
  codegen::Result r = generate(model, "tankcmake");
  const fs::path dir = r.directory, bin = dir / "build";
  std::string log;
  ASSERT_EQ(shell(std::string(PNEUMO_CMAKE) + " -S " + q(dir) + " -B " + q(bin) +
                      " -DCMAKE_BUILD_TYPE=Release -D" + r.name + "_WERROR=ON && " + PNEUMO_CMAKE +
                      " --build " + q(bin) + " -j2",
                  &log),
            0)
      << log;
  // 50 periods of 1 ms on the simulated device, logged by the second thread (overruns on a
  // loaded test machine are tolerated here: no timing is asserted).
  ASSERT_EQ(shell(q(bin / (r.name + "_rt")) +
                      " --device sim --duration 0.05 --overruns 1000000 --limit tank.p=0:7e5 -o " +
                      q(dir / "rt.csv"),
                  &log),
            0)
      << log;
  EXPECT_NE(log.find("50 periods"), std::string::npos) << log;
  const Table rt = readCsv(dir / "rt.csv");
  EXPECT_EQ(rt.rows.size(), 50u);
  // A limit below the start pressure: the safe state in the first period (exit 3).
  EXPECT_EQ(shell(q(bin / (r.name + "_rt")) +
                      " --device sim --duration 0.05 --overruns 1000000 --limit tank.p=0:5e5",
                  &log),
            3)
      << log;
  EXPECT_NE(log.find("safe state: above maximum of tank.p"), std::string::npos) << log;
  EXPECT_EQ(shell(q(bin / (r.name + "_rt")) + " --device nidaq", &log), 2) << log;
  // A Comedi board: the channel map is checked against the model's inputs, then the device
  // is opened (there is no DAQ board on a test machine, so opening fails with comedilib's reason).
  const bool haveComedi = fs::exists("/usr/include/comedilib.h");
  {
    std::FILE* f = std::fopen((dir / "bad.map").c_str(), "w");
    std::fputs("in tank.p ai 0 0 0 ground 1e5 0\n", f);
    std::fclose(f);
    f = std::fopen((dir / "empty.map").c_str(), "w");
    std::fputs("# the tank has no inputs or outputs\n", f);
    std::fclose(f);
  }
  const std::string comedi =
      q(bin / (r.name + "_rt")) + " --device comedi:/dev/comedi-absent --duration 0.01";
  if (haveComedi) {
    EXPECT_EQ(shell(comedi + " --channels " + q(dir / "bad.map"), &log), 1) << log;
    EXPECT_NE(log.find("bad.map:1: error: the model has no input 'tank.p'"), std::string::npos)
        << log;
    EXPECT_EQ(shell(comedi + " --channels " + q(dir / "empty.map"), &log), 1) << log;
    EXPECT_NE(log.find("cannot open the Comedi device '/dev/comedi-absent'"), std::string::npos)
        << log;
    EXPECT_EQ(shell(comedi, &log), 2) << log;
    EXPECT_NE(log.find("needs --channels MAP"), std::string::npos) << log;
  } else {
    EXPECT_EQ(shell(comedi + " --channels " + q(dir / "empty.map"), &log), 2) << log;
    EXPECT_NE(log.find("no Comedi support"), std::string::npos) << log;
  }
}

struct FmuFixture {
  structure::CompiledModel model;
  codegen::Result result;
  std::string fmu;
};
FmuFixture& tankFmu() {
  static FmuFixture f = [] {
    FmuFixture x{compileExample("examples/tank/TankDischarge.mo"), {}, {}};
    codegen::Options options;
    options.fmu = true;
    x.result = generate(x.model, "tankfmu", options);
    x.fmu = codegen::packageFmu(x.result);
    return x;
  }();
  return f;
}

TEST(Fmu, ModelDescriptionIsValidFmi2) {
  FmuFixture& f = tankFmu();
  std::string log;
  if (shell("command -v xmllint", &log) != 0)
    GTEST_SKIP() << "xmllint is not installed (tools/install-deps installs it)";
  const std::string schema = kSource + "/../shared/reference/fmi2/fmi2ModelDescription.xsd";
  const std::string alt = "/work/shared/reference/fmi2/fmi2ModelDescription.xsd";
  const std::string xsd = fs::exists(schema) ? schema : alt;
  if (!fs::exists(xsd)) GTEST_SKIP() << "the FMI 2.0 schema is not at " << schema;
  EXPECT_EQ(shell("xmllint --noout --schema " + q(xsd) + " " +
                      q(fs::path(f.result.directory) / "modelDescription.xml"),
                  &log),
            0)
      << log;
  // The archive holds the FMI layout.
  if (shell("command -v unzip", &log) == 0) {
    ASSERT_EQ(shell("unzip -l " + q(f.fmu), &log), 0) << log;
    EXPECT_NE(log.find("modelDescription.xml"), std::string::npos);
    EXPECT_NE(log.find("binaries/linux64/tankdischarge.so"), std::string::npos);
    EXPECT_NE(log.find("sources/tankdischarge_model.cpp"), std::string::npos);
    EXPECT_NE(log.find("sources/runtime/fixed_step.h"), std::string::npos);
  }
}

// A host written against the FMI 2.0 C API: dlopen, instantiate, step, compare.
TEST(Fmu, HostRunsTankLikeTheInterpreter) {
  FmuFixture& f = tankFmu();
  // Unpack the archive as a host would.
  const fs::path unpacked = fs::path(f.result.directory) / "unpacked";
  fs::remove_all(unpacked);
  fs::create_directories(unpacked);
  std::string log;
  if (shell("command -v unzip", &log) != 0) GTEST_SKIP() << "unzip is not installed";
  ASSERT_EQ(shell("cd " + q(unpacked) + " && unzip -q " + q(f.fmu), &log), 0) << log;
  // The GUID from modelDescription.xml.
  std::ifstream md(unpacked / "modelDescription.xml");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  const std::size_t g = text.find("guid=\"") + 6;
  const std::string guid = text.substr(g, text.find('"', g) - g);
  void* so =
      dlopen((unpacked / "binaries/linux64/tankdischarge.so").c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(so, nullptr) << dlerror();
  auto sym = [&](const char* name) {
    void* p = dlsym(so, name);
    EXPECT_NE(p, nullptr) << name;
    return p;
  };
  auto instantiate = reinterpret_cast<fmi2InstantiateTYPE*>(sym("fmi2Instantiate"));
  auto setup = reinterpret_cast<fmi2SetupExperimentTYPE*>(sym("fmi2SetupExperiment"));
  auto enter =
      reinterpret_cast<fmi2EnterInitializationModeTYPE*>(sym("fmi2EnterInitializationMode"));
  auto exit = reinterpret_cast<fmi2ExitInitializationModeTYPE*>(sym("fmi2ExitInitializationMode"));
  auto doStep = reinterpret_cast<fmi2DoStepTYPE*>(sym("fmi2DoStep"));
  auto getReal = reinterpret_cast<fmi2GetRealTYPE*>(sym("fmi2GetReal"));
  auto setReal = reinterpret_cast<fmi2SetRealTYPE*>(sym("fmi2SetReal"));
  auto terminate = reinterpret_cast<fmi2TerminateTYPE*>(sym("fmi2Terminate"));
  auto freeInstance = reinterpret_cast<fmi2FreeInstanceTYPE*>(sym("fmi2FreeInstance"));
  auto version = reinterpret_cast<fmi2GetVersionTYPE*>(sym("fmi2GetVersion"));
  ASSERT_STREQ(version(), "2.0");
  // Every function of the standard is exported.
  for (const char* name : {"fmi2GetTypesPlatform",
                           "fmi2SetDebugLogging",
                           "fmi2Reset",
                           "fmi2GetInteger",
                           "fmi2GetBoolean",
                           "fmi2GetString",
                           "fmi2SetInteger",
                           "fmi2SetBoolean",
                           "fmi2SetString",
                           "fmi2GetFMUstate",
                           "fmi2SetFMUstate",
                           "fmi2FreeFMUstate",
                           "fmi2SerializedFMUstateSize",
                           "fmi2SerializeFMUstate",
                           "fmi2DeSerializeFMUstate",
                           "fmi2GetDirectionalDerivative",
                           "fmi2SetRealInputDerivatives",
                           "fmi2GetRealOutputDerivatives",
                           "fmi2CancelStep",
                           "fmi2GetStatus",
                           "fmi2GetRealStatus",
                           "fmi2GetIntegerStatus",
                           "fmi2GetBooleanStatus",
                           "fmi2GetStringStatus"}) {
    sym(name);
  }
  static std::string lastMessage;
  struct Env {
    static void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                       fmi2String message, ...) {
      char buf[1024] = {};
      va_list args;
      va_start(args, message);
      std::vsnprintf(buf, sizeof buf, message, args);
      va_end(args);
      lastMessage = buf;
    }
  };
  const fmi2CallbackFunctions callbacks = {Env::logger, std::calloc, std::free, nullptr, nullptr};
  fmi2Component c =
      instantiate("tank", fmi2CoSimulation, guid.c_str(), "", &callbacks, fmi2False, fmi2False);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(instantiate("tank", fmi2CoSimulation, "{wrong}", "", &callbacks, fmi2False, fmi2False),
            nullptr);
  // Value references are flat variable indices: find tank.p and tank.V.
  auto vrOf = [&](const std::string& name) {
    const std::size_t at = text.find("name=\"" + name + "\" valueReference=\"");
    EXPECT_NE(at, std::string::npos) << name;
    return static_cast<fmi2ValueReference>(std::stoul(text.substr(at + name.size() + 24)));
  };
  const fmi2ValueReference p = vrOf("tank.p"), volume = vrOf("tank.V");
  ASSERT_EQ(setup(c, fmi2False, 0.0, 0.0, fmi2True, 1.0), fmi2OK);
  ASSERT_EQ(enter(c), fmi2OK);
  const fmi2Real v = 1e-4;
  ASSERT_EQ(setReal(c, &volume, 1, &v), fmi2OK);
  ASSERT_EQ(exit(c), fmi2OK);
  // Co-simulation at 10 ms communication steps against IDA.
  const Table ref = interpret(f.model, 1e-10);
  const int col = ref.col("tank.p");
  double worst = 0.0, t = 0.0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(doStep(c, t, 0.01, fmi2True), fmi2OK) << lastMessage;
    t = 0.01 * (k + 1);
    fmi2Real value = 0.0;
    ASSERT_EQ(getReal(c, &p, 1, &value), fmi2OK);
    const auto& row = ref.rows[static_cast<std::size_t>(10 * (k + 1))];
    ASSERT_NEAR(row[0], t, 1e-9);
    worst = std::max(worst, std::abs(value - row[col]));
  }
  std::printf("FMU tank.p vs IDA: max error %.3g Pa over 100 communication steps of 10 ms\n",
              worst);
  EXPECT_LT(worst, 10.0);
  // A step that is not a multiple of the fixed step is taken (1 ms, then 0.5 ms); a step
  // that is not positive is refused with a message.
  EXPECT_EQ(doStep(c, t, 0.0015, fmi2True), fmi2OK) << lastMessage;
  EXPECT_EQ(doStep(c, t + 0.0015, 0.0, fmi2True), fmi2Error);
  EXPECT_NE(lastMessage.find("positive"), std::string::npos) << lastMessage;
  EXPECT_EQ(terminate(c), fmi2OK);
  freeInstance(c);
  dlclose(so);
}

// SampledPI (a sampled controller, when-clauses, discrete state and a continuous plant) as an
// FMU: stepped to its stop time in 10 ms communication steps it matches the SIL run of the same
// generated code; an FMU state saved, stepped on from and restored gives the same steps again.
TEST(Fmu, SteppedToStopTimeMatchesSilAndStateRestores) {
  std::string log;
  if (shell("command -v unzip", &log) != 0) GTEST_SKIP() << "unzip is not installed";
  Built& b = example("examples/events/SampledPI.mo", "sampledpi");
  codegen::Options options;
  options.fmu = true;
  const codegen::Result r = generate(b.model, "sampledpifmu", options);
  const std::string fmu = codegen::packageFmu(r);
  FmuHost host;
  ASSERT_TRUE(host.load(fmu, fs::path(r.directory) / "unpacked", r.name, &log)) << log;
  const fmi2CallbackFunctions callbacks = {nullptr, std::calloc, std::free, nullptr, nullptr};
  fmi2Component c = host.instantiate("pi", fmi2CoSimulation, host.guid.c_str(), "", &callbacks,
                                     fmi2False, fmi2False);
  ASSERT_NE(c, nullptr);
  const double stop = 2.0, dt = 0.01;
  ASSERT_EQ(host.setup(c, fmi2False, 0.0, 0.0, fmi2True, stop), fmi2OK);
  ASSERT_EQ(host.enter(c), fmi2OK);
  ASSERT_EQ(host.exit(c), fmi2OK);
  const fmi2ValueReference refs[3] = {host.vr("x"), host.vr("u"), host.vr("I")};
  // The SIL run of the same model, one row every 10 ms.
  const Table sil = runSil(b.sil, "--stop 2 --interval 0.01", "sil.csv");
  const int cols[3] = {sil.col("x"), sil.col("u"), sil.col("I")};
  const int steps = static_cast<int>(std::lround(stop / dt));
  std::vector<std::vector<double>> trace;
  fmi2FMUstate saved = nullptr;
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    if (k == 50) {
      ASSERT_EQ(host.getState(c, &saved), fmi2OK);
    }
    ASSERT_EQ(host.doStep(c, k * dt, dt, fmi2True), fmi2OK);
    double v[3];
    ASSERT_EQ(host.getReal(c, refs, 3, v), fmi2OK);
    trace.push_back({v[0], v[1], v[2]});
    const auto& row = sil.rows[static_cast<std::size_t>(k + 1)];
    ASSERT_NEAR(row[0], (k + 1) * dt, 1e-9);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(v[i] - row[cols[i]]));
  }
  std::printf("SampledPI FMU stepped to t = %g in %d steps: max difference to the SIL run %.3g\n",
              stop, steps, worst);
  EXPECT_LT(worst, 1e-12);
  // Back to t = 0.5 s: the same 150 steps again, value for value.
  ASSERT_NE(saved, nullptr);
  ASSERT_EQ(host.setState(c, saved), fmi2OK);
  // Steps from t = 0.5 s to the end: how many values differ from the first run's.
  const auto replayDiffering = [&](fmi2Component component) {
    int differing = 0;
    for (int k = 50; k < steps; ++k) {
      EXPECT_EQ(host.doStep(component, k * dt, dt, fmi2True), fmi2OK);
      double v[3];
      EXPECT_EQ(host.getReal(component, refs, 3, v), fmi2OK);
      for (int i = 0; i < 3; ++i) differing += v[i] != trace[static_cast<std::size_t>(k)][i];
    }
    return differing;
  };
  EXPECT_EQ(replayDiffering(c), 0);
  // Restoring twice from the same state works too; then the state is freed.
  ASSERT_EQ(host.setState(c, saved), fmi2OK);
  ASSERT_EQ(host.doStep(c, 50 * dt, dt, fmi2True), fmi2OK);
  double x = 0.0;
  ASSERT_EQ(host.getReal(c, refs, 1, &x), fmi2OK);
  EXPECT_EQ(x, trace[50][0]);
  // The state as bytes (canSerializeFMUstate): serialised at t = 0.5 s, read back into a new
  // state in a second instance, which then takes the same 150 steps value for value.
  EXPECT_NE(host.description.find("canSerializeFMUstate=\"true\""), std::string::npos);
  size_t size = 0;
  ASSERT_EQ(host.stateSize(c, saved, &size), fmi2OK);
  std::vector<fmi2Byte> bytes(size);
  ASSERT_EQ(host.serialize(c, saved, bytes.data(), bytes.size()), fmi2OK);
  EXPECT_EQ(host.serialize(c, saved, bytes.data(), bytes.size() - 1), fmi2Error);
  ASSERT_EQ(host.freeState(c, &saved), fmi2OK);
  EXPECT_EQ(saved, nullptr);
  fmi2Component other = host.instantiate("pi2", fmi2CoSimulation, host.guid.c_str(), "", &callbacks,
                                         fmi2False, fmi2False);
  ASSERT_NE(other, nullptr);
  fmi2FMUstate restored = nullptr;
  EXPECT_EQ(host.deserialize(other, bytes.data(), bytes.size() - 1, &restored), fmi2Error);
  std::vector<fmi2Byte> foreign = bytes;
  foreign[0] = 'x';
  EXPECT_EQ(host.deserialize(other, foreign.data(), foreign.size(), &restored), fmi2Error);
  EXPECT_EQ(restored, nullptr);
  ASSERT_EQ(host.deserialize(other, bytes.data(), bytes.size(), &restored), fmi2OK);
  ASSERT_EQ(host.setState(other, restored), fmi2OK);
  EXPECT_EQ(replayDiffering(other), 0);
  ASSERT_EQ(host.freeState(other, &restored), fmi2OK);
  host.freeInstance(other);
  host.freeInstance(c);
}

}  // namespace
}  // namespace pneumo
