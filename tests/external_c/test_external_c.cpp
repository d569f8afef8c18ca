// External "C" functions (engine/flatten/external_c.cpp, external_library.cpp): our own C
// code from Include annotations and from a library, called at flattening (constant
// arguments) and at run time, against hand-computed values and closed forms; ModelicaError,
// a missing library and a missing C compiler as errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "codegen/codegen.h"
#include "engine/api/initial_point.h"
#include "engine/flatten/external_library.h"
#include "engine/sym/function.h"
#include "tests/functions/function_test_support.h"

namespace pneumo {
namespace {

using testing::TableSink;

// The tests cache their shared objects in a folder of the build tree (concurrent processes
// store each object by a rename, so they may share it).
class ExternalC : public ::testing::Test {
 protected:
  void SetUp() override { setenv("PNEUMO_CACHE", PNEUMO_EXTC_CACHE, 1); }
};

const std::string kSources = PNEUMO_EXTC_SOURCES;
const std::string kLibrary = PNEUMO_EXTC_LIBRARY;

// The functions of the tests, over the C code in tests/external_c/c.
std::string functions() {
  return R"(package P
  function poly "3 + 2 x + x^2"
    input Real x;
    output Real y;
  external "C" y = ext_poly(x) annotation(IncludeDirectory = ")" +
         kSources + R"(", Include = "#include \"ext_poly.h\"");
  end poly;
  function scaled "the default mapping with Integer and Boolean inputs"
    input Real x;
    input Integer k;
    input Boolean on;
    output Real y;
  external "C" y = ext_scaled(x, k, on) annotation(IncludeDirectory = ")" +
         kSources + R"(", Include = "#include \"ext_poly.h\"");
  end scaled;
  function asum "the sum of an array, from a library"
    input Real u[:];
    output Real s;
  external "C" s = ext_sum(u, size(u, 1)) annotation(LibraryDirectory = ")" +
         kLibrary + R"(", Library = "ext_sum");
  end asum;
  function ext_ramp "the default mapping: array sizes as size_t, outputs by pointer"
    input Real u[:];
    output Real y[size(u, 1)];
    output Integer count;
  external "C" annotation(LibraryDirectory = ")" +
         kLibrary + R"(", Library = {"ext_sum", "m"});
  end ext_ramp;
  function cube "code in the Include annotation itself"
    input Real x;
    output Real y;
  external "C" y = ext_cube(x) annotation(Include = "static double ext_cube(double x) { return x*x*x; }");
  end cube;
  impure function counted "an impure function: a counter kept by the C code"
    input Real x;
    output Real y;
  external "C" y = ext_counted(x) annotation(Include = "static int ext_calls = 0; static double ext_counted(double x) { return x + ++ext_calls; }");
  end counted;
  impure function setSeed "sets the state of the library compiled from C sources"
    input Integer seed;
  external "C" ext_set_seed(seed) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
  end setSeed;
  function initSeed
    input Integer seed;
    output Integer id;
  algorithm
    setSeed(seed);
    id := seed;
  end initSeed;
  function seedTimes "reads the state that setSeed set"
    input Real x;
    output Real y;
  external "C" y = ext_seed_times(x) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
  end seedTimes;
  class Gain "an external object"
    extends ExternalObject;
    function constructor
      input Real gain;
      output Gain g;
    external "C" g = ext_gain_new(gain) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
    end constructor;
    function destructor
      input Gain g;
    external "C" ext_gain_free(g) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
    end destructor;
  end Gain;
  function applyGain
    input Gain g;
    input Real x;
    output Real y;
  external "C" y = ext_gain_apply(g, x) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
  end applyGain;
  function liveGains "the number of Gain objects not destroyed"
    input Integer unused;
    output Integer n;
  external "C" n = ext_live_gains(unused) annotation(LibraryDirectory = ")" +
         kSources + R"(/Resources/Library", Library = "ext_state");
  end liveGains;
  function checkedSqrt
    input Real x;
    output Real y;
  external "C" y = ext_checked_sqrt(x) annotation(IncludeDirectory = ")" +
         kSources + R"(", Include = "#include \"ext_checked.h\"");
  end checkedSqrt;
)";
}

std::unique_ptr<testing::CompiledText> compileText(const std::string& model) {
  return testing::compileModelText(functions() + model + "end P;\n", "P.M", "extc.mo");
}

std::size_t callNodes(const structure::CompiledModel& m) {
  std::size_t n = 0;
  for (sym::Ex e : m.flat.graph.topoOrder(m.outputExpr)) {
    if (m.flat.graph.node(e).op == sym::Op::Call) ++n;
  }
  return n;
}

TEST_F(ExternalC, ConstantArgumentsAreEvaluatedWhenFlattening) {
  auto c = compileText(R"(  model M
    Real a = poly(2.0);
    Real b = asum({1.5, 2.5, 4.0});
    Real d = scaled(1.5, 4, true) + scaled(1.5, 4, false);
    Real e = cube(3.0);
    Real r[3];
    Integer n;
  equation
    (r, n) = ext_ramp({1.0, 2.0, 4.0});
  end M;
)");
  EXPECT_EQ(callNodes(c->model), 0u);
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  EXPECT_DOUBLE_EQ(t.column("a")[0], 11.0);  // 3 + 4 + 4
  EXPECT_DOUBLE_EQ(t.column("b")[0], 8.0);
  EXPECT_DOUBLE_EQ(t.column("d")[0], 2.0);  // 6 - 4
  EXPECT_DOUBLE_EQ(t.column("e")[0], 27.0);
  EXPECT_DOUBLE_EQ(t.column("r[1]")[0], 1.0);
  EXPECT_DOUBLE_EQ(t.column("r[2]")[0], 4.0);
  EXPECT_DOUBLE_EQ(t.column("r[3]")[0], 12.0);
  EXPECT_DOUBLE_EQ(t.column("n")[0], 6.0);
}

// der(x) = 3 - poly(x) = -x (2 + x), x(0) = 1: x/(x + 2) = e^(-2t)/3.
TEST_F(ExternalC, RunTimeCallsFollowTheClosedForm) {
  auto c = compileText(R"(  model M
    Real x(start = 1, fixed = true);
    Real s = asum({x, 2*x, 3.0});
    Real q = cube(x);
  equation
    der(x) = 3 - poly(x);
  end M;
)");
  EXPECT_GT(callNodes(c->model), 0u);
  TableSink t = testing::runModel(c->model, 2.0, 0.25);
  for (std::size_t k = 0; k < t.times().size(); ++k) {
    const double time = t.times()[k];
    const double q = std::exp(-2.0 * time) / 3.0;
    const double x = 2.0 * q / (1.0 - q);
    EXPECT_NEAR(t.column("x")[k], x, 1e-7) << "t = " << time;
    EXPECT_NEAR(t.column("s")[k], 3.0 * t.column("x")[k] + 3.0, 1e-12);
    EXPECT_NEAR(t.column("q")[k], std::pow(t.column("x")[k], 3), 1e-12);
  }
}

// Generated folders do not carry external C code: codegen refuses a model that calls it at
// simulation time, at the model, before any file is written.
TEST_F(ExternalC, CodegenRefusesARunTimeCallBeforeAnyFileIsWritten) {
  auto c = compileText(R"(  model M
    Real x(start = 1, fixed = true);
    Real q = cube(x);
  equation
    der(x) = -q;
  end M;
)");
  ASSERT_GT(callNodes(c->model), 0u);
  const std::filesystem::path out =
      std::filesystem::path(PNEUMO_EXTC_CACHE).parent_path() / "codegen-refused";
  std::filesystem::remove_all(out);
  try {
    codegen::generate(c->model, {}, out.string(), api::initialPointForCodegen(c->model));
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("calls the external \"C\" function 'P.cube' at simulation time"),
              std::string::npos)
        << what;
  }
  EXPECT_FALSE(std::filesystem::exists(out / "model.h"));
}

// An impure function on constant arguments is not folded: it runs when the model is evaluated.
TEST_F(ExternalC, AnImpureFunctionIsCalledWhenTheModelRuns) {
  auto c = compileText(R"(  model M
    Real y = counted(0.5);
  end M;
)");
  EXPECT_EQ(callNodes(c->model), 1u);
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  EXPECT_GE(t.column("y")[0], 1.5);
  EXPECT_GT(t.last("y"), t.column("y")[0]);
}

// The library's sources are compiled into one shared object: the state setSeed keeps (when
// the parameter is translated) is the state seedTimes reads at run time.
TEST_F(ExternalC, ALibraryFromCSourcesSharesItsStateBetweenFunctions) {
  auto c = compileText(R"(  model M
    parameter Integer id = initSeed(7);
    Real y = seedTimes(time);
  end M;
)");
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  for (std::size_t k = 0; k < t.times().size(); ++k)
    EXPECT_DOUBLE_EQ(t.column("y")[k], 7.0 * t.times()[k]);
}

// An external object made by its C constructor, used by a function at run time, destroyed by
// its destructor when the objects are destroyed (at the latest when the process ends).
TEST_F(ExternalC, AnExternalObjectIsMadeUsedAndDestroyed) {
  auto c = compileText(R"(  model M
    parameter Gain g = Gain(2.5);
    parameter Gain h = Gain(-1);
    Real y = applyGain(g, time) + applyGain(h, 1);
  end M;
)");
  TableSink t = testing::runModel(c->model, 1.0, 0.25);
  for (std::size_t k = 0; k < t.times().size(); ++k)
    EXPECT_DOUBLE_EQ(t.column("y")[k], 2.5 * t.times()[k] - 1.0);
  const auto live = [](int arg) {
    auto m = compileText("  model M\n    Integer n = liveGains(" + std::to_string(arg) +
                         ");\n  end M;\n");
    return testing::runModel(m->model, 1.0, 1.0).column("n")[0];
  };
  EXPECT_GE(live(0), 2.0);
  flat::detail::destroyExternalObjects();
  EXPECT_EQ(live(1), 0.0);
}

TEST_F(ExternalC, ModelicaErrorWithConstantArgumentsIsAnErrorAtTheCall) {
  const std::string model = R"(  model M
    Real y = checkedSqrt(-4.0);
  end M;
)";
  const std::string text = functions() + model + "end P;\n";
  // The call: the line of "Real y = checkedSqrt(-4.0);", column of the call.
  std::uint32_t line = 1;
  for (std::size_t k = 0; k < text.find("checkedSqrt(-4.0)"); ++k) line += text[k] == '\n';
  const std::size_t col =
      text.find("checkedSqrt(-4.0)") - text.rfind('\n', text.find("checkedSqrt(-4.0)"));
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = "P.M";
  try {
    structure::compileStructure(flattenText(sources, "extc.mo", text, options));
    ADD_FAILURE() << "expected the C function's error";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().line, line);
    EXPECT_EQ(e.loc().col, col);
    EXPECT_NE(e.message().find("ext_checked_sqrt: negative argument -4"), std::string::npos)
        << e.format();
    EXPECT_NE(e.message().find("'P.checkedSqrt'"), std::string::npos) << e.format();
  }
}

TEST_F(ExternalC, ModelicaErrorAtRunTimeFailsTheRun) {
  // sqrt(1 - t) is fine until t = 1, then the C function reports the negative argument.
  auto c = compileText(R"(  model M
    Real y = checkedSqrt(1 - time);
  end M;
)");
  TableSink ok = testing::runModel(c->model, 0.75, 0.25);
  EXPECT_NEAR(ok.last("y"), 0.5, 1e-12);
  EXPECT_ANY_THROW(testing::runModel(c->model, 2.0, 0.25));
}

TEST_F(ExternalC, AMissingLibraryIsNamed) {
  const std::string text = R"(package Q
  function f
    input Real x;
    output Real y;
  external "C" y = no_such_function(x) annotation(Library = "pneumoNoSuchLibrary");
  end f;
  model M
    Real y = f(time);
  end M;
end Q;
)";
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = "Q.M";
  try {
    structure::compileStructure(flattenText(sources, "missing.mo", text, options));
    ADD_FAILURE() << "expected an error naming the library";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().line, 8u);
    EXPECT_EQ(e.loc().col, 14u);
    EXPECT_NE(e.message().find("'Q.f' (the C function 'no_such_function')"), std::string::npos)
        << e.format();
    EXPECT_NE(e.message().find("its library 'pneumoNoSuchLibrary'"), std::string::npos)
        << e.format();
  }
}

TEST_F(ExternalC, WithoutACompilerTheErrorSaysWhatToInstall) {
  setenv("CC", "/nonexistent/pneumo-cc", 1);
  const std::string text = R"(package Q
  function f
    input Real x;
    output Real y;
  external "C" y = twice(x) annotation(Include = "static double twice(double x) { return 2*x; }");
  end f;
  model M
    Real y = f(time);
  end M;
end Q;
)";
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = "Q.M";
  std::string message;
  try {
    structure::compileStructure(flattenText(sources, "nocc.mo", text, options));
  } catch (const lang::ModelError& e) {
    message = e.message();
  }
  unsetenv("CC");
  EXPECT_NE(message.find("'Q.f' (the C function 'twice')"), std::string::npos) << message;
  EXPECT_NE(message.find("install a C compiler"), std::string::npos) << message;
}

// The hash the C code of StringArgumentsAndInstanceNames computes (djb2 modulo 100000),
// written out here.
int djb2(const std::string& text) {
  unsigned h = 5381;
  for (unsigned char ch : text) h = h * 33u + ch;
  return static_cast<int>(h % 100000u);
}

// A String input known when the model is translated reaches the C function as a C string:
// a literal, and getInstanceName() (the simulated class's name, then the instance's path)
// through a Modelica function's String input, as the MSL's automaticLocalSeed passes it.
TEST_F(ExternalC, StringArgumentsAndInstanceNames) {
  auto c = testing::compileModelText(R"(package Q
  function hash
    input String s;
    output Integer h;
  external "C" h = ext_hash(s) annotation(Include = "static int ext_hash(const char* s) { unsigned h = 5381; while (*s) h = h*33u + (unsigned char)*s++; return (int)(h % 100000u); }");
  end hash;
  function seedOf
    input String path;
    output Integer seed;
  algorithm
    seed := hash(path);
  end seedOf;
  block Source
    parameter Integer seed = seedOf(getInstanceName());
    Real y = seed;
  end Source;
  model M
    Source inner1;
    Source deep[2];
    parameter Integer top = seedOf(getInstanceName());
    Real a = top;
    Real b = hash("a \"quoted\" string");
  end M;
end Q;
)",
                                     "Q.M", "extc_strings.mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  EXPECT_DOUBLE_EQ(t.column("inner1.y")[0], djb2("M.inner1"));
  EXPECT_DOUBLE_EQ(t.column("deep[2].y")[0], djb2("M.deep[2]"));
  EXPECT_DOUBLE_EQ(t.column("a")[0], djb2("M"));
  EXPECT_DOUBLE_EQ(t.column("b")[0], djb2("a \"quoted\" string"));
}

// Integer parameters with fixed = false (the MSL's GlobalSeed.seed and PartialNoise.localSeed)
// take the value of their explicit initial equation, in dependency order: seed = 2 fs = 8,
// id = g(seed, 3)[3] = seed + 3 = 11 through a function whose loop and sizes need the value
// (size(st, 1) is a scalar argument, not a vectorised call), so der(x) = 11.
TEST_F(ExternalC, DiscreteParametersWithFixedFalseFollowTheirInitialEquations) {
  auto c = testing::compileModelText(R"(model A
  function g
    input Integer a;
    input Integer n;
    output Integer[n] s;
  algorithm
    for i in 1:n loop
      s[i] := a + i;
    end for;
  end g;
  function f
    input Integer seed;
    output Integer id;
  protected
    Integer st[3];
  algorithm
    st := g(seed, size(st, 1));
    id := st[size(st, 1)];
  end f;
  parameter Integer fs = 4;
  final parameter Integer id(fixed = false);
  final parameter Integer seed(fixed = false);
  final parameter Boolean on(fixed = false);
  Real x(start = 0, fixed = true);
initial equation
  id = f(seed);
  seed = fs * 2;
  on = seed > 5;
equation
  der(x) = if on then id else -1;
end A;
)",
                                     "A", "fixed_false.mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  EXPECT_NEAR(t.last("x"), 11.0, 1e-9);
}

// The compiled glue of a call is kept in the cache under a key of what it compiles: a second
// process running the same model compiles nothing (the glue's per-process file name is not in
// the key).
TEST_F(ExternalC, ASecondProcessFindsTheCompiledCallInTheCache) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(PNEUMO_EXTC_CACHE).parent_path() / "second-process";
  fs::remove_all(folder);
  fs::create_directories(folder / "cache");
  {
    std::ofstream(folder / "M.mo") << R"(model M
  function cube
    input Real x;
    output Real y;
  external "C" y = ext_cube(x) annotation(Include = "static double ext_cube(double x) { return x*x*x; }");
  end cube;
  Real x(start = 1, fixed = true);
equation
  der(x) = -cube(x);
end M;
)";
  }
  auto objects = [&] {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(folder / "cache" / "external"))
      if (e.path().extension() == ".so") ++n;
    return n;
  };
  const std::string command = "PNEUMO_CACHE=" + (folder / "cache").string() +
                              " " PNEUMO_EXE " simulate " + (folder / "M.mo").string() +
                              " --stop 0.1 -o " + (folder / "x.csv").string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::size_t first = objects();
  EXPECT_GE(first, 2u);  // ModelicaUtilities and the glue
  const auto stamp = fs::last_write_time(folder / "cache" / "external");
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  EXPECT_EQ(objects(), first);
  EXPECT_EQ(fs::last_write_time(folder / "cache" / "external"), stamp);
}

}  // namespace
}  // namespace pneumo
