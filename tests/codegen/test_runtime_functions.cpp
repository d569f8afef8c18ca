// Functions run at simulation time (a while loop on a state, a Newton iteration with two
// outputs, a recursion on an Integer that changes at events) in the generated C++: the SIL, the
// FMU and the native tapes of simulate --compile contain them as C++ functions
// (codegen/function_printer.h) and match the engine's fixed-step run and the closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "codegen/native_tapes.h"
#include "engine/sim/fixed_step_solver.h"
#include "tests/codegen/fmu_host.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

// x = 1 + t; n halvings bring x below 1 (n = floor(log2 x) + 1); (r, it) = the Newton square
// root of x and its iteration count; p = x^3 by a recursion on k = 3; der(z) = r^k - z with k
// stepping from 2 to 3 at t = 1 (a recursion whose depth changes at an event). r enters the
// Newton matrix (der(z)'s equation), so the Jacobian calls the tangent programs.
constexpr const char* kModel = R"mo(model RuntimeFunctions
  function halvings "how many halvings bring x below 1"
    input Real x;
    output Real n = 0;
  protected
    Real y = x;
  algorithm
    while y >= 1 loop
      y := y/2;
      n := n + 1;
    end while;
  end halvings;
  function newtonRoot "square root by Newton's iteration, and the iterations it took"
    input Real a;
    output Real r;
    output Real iterations = 0;
  algorithm
    r := max(a, 1);
    while abs(r*r - a) > 1e-14*a loop
      r := (r + a/r)/2;
      iterations := iterations + 1;
    end while;
  end newtonRoot;
  function power "x^k by recursion"
    input Real x;
    input Integer k;
    output Real y;
  algorithm
    if k <= 0 then
      y := 1;
    else
      y := x*power(x, k - 1);
    end if;
  end power;
  parameter Integer three = 3;
  Real x(start = 1, fixed = true);
  Real n, r, it, p;
  Real z(start = 0, fixed = true);
  Integer k = if time < 1 then 2 else 3;
equation
  der(x) = 1;
  n = halvings(x);
  (r, it) = newtonRoot(x);
  p = power(x, integer(three + 0*x));
  der(z) = power(r, k) - z;
  annotation(experiment(StopTime = 2, Interval = 0.01));
end RuntimeFunctions;
)mo";

structure::CompiledModel compileModel() {
  const fs::path dir = kWork / "RuntimeFunctionsModel";
  fs::create_directories(dir);
  const fs::path file = dir / "RuntimeFunctions.mo";
  std::ofstream(file) << kModel;
  static lang::SourceManager sources;
  return structure::compileStructure(flattenFile(sources, file.string(), LoadOptions{}));
}

// The model, its generated folder and its SIL, once per test binary.
Built& built() {
  static Built b = [] {
    Built x{compileModel(), {}, {}};
    x.result = generate(x.model, "runtimefunctions");
    x.sil = build(x.result, x.result.directory + "/" + x.result.name + "_sil.cpp",
                  x.result.name + "_sil");
    return x;
  }();
  return b;
}

TEST(RuntimeFunctions, ModelCallsFunctionsAtSimulationTime) {
  const sym::Graph& g = built().model.flat.graph;
  int calls = 0;
  for (sym::Ex e = 0; e < static_cast<sym::Ex>(g.size()); ++e)
    calls += g.node(e).op == sym::Op::Call;
  EXPECT_GE(calls, 4);
}

TEST(RuntimeFunctions, SilMatchesFixedStepSimulateAndClosedForms) {
  Built& b = built();
  const Table sil = runSil(b.sil, stepArg(1e-3), "sil.csv");
  sim::SimulationOptions options;
  options.fixedStep = rt::Scheme::Sdirk2;
  options.step = 1e-3;
  TableSink sink;
  sim::simulate(b.model, options, sink);
  const Table& engine = sink.table;
  ASSERT_EQ(engine.rows.size(), sil.rows.size());
  for (const char* column : {"x", "n", "r", "it", "p", "z"})
    EXPECT_LT(maxDiff(engine, sil, column), 1e-12) << column;
  const int cx = sil.col("x"), cn = sil.col("n"), cr = sil.col("r"), ci = sil.col("it"),
            cp = sil.col("p"), cz = sil.col("z");
  for (const auto& row : sil.rows) {
    const double t = row[0], x = 1.0 + t;
    ASSERT_NEAR(row[cx], x, 1e-12) << t;
    EXPECT_EQ(row[cn], std::floor(std::log2(row[cx])) + 1.0) << t;
    EXPECT_NEAR(row[cr], std::sqrt(x), 1e-12) << t;
    EXPECT_GE(row[ci], x > 1.0 ? 1.0 : 0.0) << t;
    EXPECT_NEAR(row[cp], x * x * x, 1e-11) << t;
  }
  // der(z) = (1 + t) - z up to t = 1: z = t (z(0) = 0, exactly), to the scheme's error.
  for (const auto& row : sil.rows) {
    if (row[0] <= 1.0) {
      EXPECT_NEAR(row[cz], row[0], 1e-6) << row[0];
    }
  }
}

TEST(RuntimeFunctions, StepAllocatesNothing) {
  Built& b = built();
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
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(steps, 1000);
}

TEST(RuntimeFunctions, FmuStepsLikeTheSil) {
  std::string log;
  if (shell("command -v unzip", &log) != 0) GTEST_SKIP() << "unzip is not installed";
  Built& b = built();
  codegen::Options options;
  options.fmu = true;
  const codegen::Result r = generate(b.model, "runtimefunctionsfmu", options);
  const std::string fmu = codegen::packageFmu(r);
  FmuHost host;
  ASSERT_TRUE(host.load(fmu, fs::path(r.directory) / "unpacked", r.name, &log)) << log;
  const fmi2CallbackFunctions callbacks = {nullptr, std::calloc, std::free, nullptr, nullptr};
  fmi2Component c = host.instantiate("fns", fmi2CoSimulation, host.guid.c_str(), "", &callbacks,
                                     fmi2False, fmi2False);
  ASSERT_NE(c, nullptr);
  const double stop = 2.0, dt = 0.01;
  ASSERT_EQ(host.setup(c, fmi2False, 0.0, 0.0, fmi2True, stop), fmi2OK);
  ASSERT_EQ(host.enter(c), fmi2OK);
  ASSERT_EQ(host.exit(c), fmi2OK);
  const fmi2ValueReference refs[4] = {host.vr("n"), host.vr("r"), host.vr("p"), host.vr("z")};
  const Table sil = runSil(b.sil, "--stop 2 --interval 0.01", "silfmu.csv");
  const int cols[4] = {sil.col("n"), sil.col("r"), sil.col("p"), sil.col("z")};
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(stop / dt));
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(host.doStep(c, k * dt, dt, fmi2True), fmi2OK);
    double v[4];
    ASSERT_EQ(host.getReal(c, refs, 4, v), fmi2OK);
    const auto& row = sil.rows[static_cast<std::size_t>(k + 1)];
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(v[i] - row[cols[i]]));
  }
  EXPECT_LT(worst, 1e-12);
  host.freeInstance(c);
}

TEST(RuntimeFunctions, NativeTapesCallTheFunctionsAndWriteTheSameRows) {
  structure::CompiledModel model = compileModel();
  codegen::NativeOptions native;
  native.compiler = PNEUMO_CXX;
  native.cacheDir = (kWork / "native-runtimefunctions").string();
  fs::remove_all(native.cacheDir);
  std::unique_ptr<codegen::NativeTapes> tapes = codegen::NativeTapes::build(model, native);
  EXPECT_NE(codegen::nativeTapeSource(model).find("Functions run at simulation time"),
            std::string::npos);
  sim::SimulationOptions options;
  TableSink interpreted, compiled;
  sim::simulate(model, options, interpreted);
  options.native = tapes->functions();
  sim::simulate(model, options, compiled);
  ASSERT_EQ(interpreted.table.rows.size(), compiled.table.rows.size());
  for (std::size_t r = 0; r < interpreted.table.rows.size(); ++r)
    ASSERT_EQ(interpreted.table.rows[r], compiled.table.rows[r]) << "row " << r;
}

// An assert in a function's loop (quarters(x) counts quarters up to x = t; a second one, past
// t = 0.25, fails it): the SIL stops at the first row past 0.25 as the interpreter does, exit 1,
// the rows before it in the .part file, no CSV.
TEST(RuntimeFunctions, SilStopsAtAFailingAssertInAFunction) {
  const fs::path dir = kWork / "RuntimeFunctionAssert";
  fs::create_directories(dir);
  const fs::path file = dir / "Steps.mo";
  std::ofstream(file) << R"mo(model Steps
  function quarters "the smallest multiple of 0.25 not below x, counted in a loop"
    input Real x;
    output Real y;
  protected
    Integer n;
  algorithm
    y := 0;
    n := 0;
    while y < x loop
      y := y + 0.25;
      n := n + 1;
      assert(n <= 1, "more than one quarter");
    end while;
  end quarters;
  Real x(start = 0, fixed = true);
  Real y;
equation
  der(x) = 1;
  y = quarters(x);
end Steps;
)mo";
  lang::SourceManager sources;
  const structure::CompiledModel model =
      structure::compileStructure(flattenFile(sources, file.string(), LoadOptions{}));
  const codegen::Result r = generate(model, "steps");
  const fs::path sil = build(r, r.directory + "/" + r.name + "_sil.cpp", r.name + "_sil");
  const fs::path csv = fs::path(r.directory) / "steps.csv", part = csv.string() + ".part";
  std::string log;
  EXPECT_EQ(shell(q(sil) + " --stop 1 --interval 0.1 " + stepArg(1e-3) + " -o " + q(csv), &log), 1)
      << log;
  EXPECT_NE(log.find("assertion failed at t = 0.3"), std::string::npos) << log;
  EXPECT_NE(log.find("more than one quarter"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(csv));
  const Table t = readCsv(part);
  // The rows at t = 0, 0.1, 0.2 and the "# incomplete" line.
  ASSERT_EQ(t.rows.size(), 4u) << log;
  EXPECT_DOUBLE_EQ(t.rows[2][t.col("y")], 0.25);
}

}  // namespace
}  // namespace pneumo
