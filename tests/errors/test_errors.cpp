// Error messages: each kind of model error is reported at its exact line and
// column with a message that names the problem, and the `pneumo` command
// turns errors into the documented exit codes and stderr text.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace {

namespace fs = std::filesystem;
using pneumo::lang::ModelError;

// The outcome of compiling one inline model. The sources own the text the
// error's locations point into, so they live as long as the error.
struct Outcome {
  std::unique_ptr<pneumo::lang::SourceManager> sources =
      std::make_unique<pneumo::lang::SourceManager>();
  std::optional<ModelError> error;
  std::optional<pneumo::structure::CompiledModel> model;
};

Outcome compileText(const std::string& text) {
  Outcome out;
  try {
    out.model = pneumo::structure::compileStructure(
        pneumo::flattenText(*out.sources, "bad.mo", text, pneumo::LoadOptions{}));
  } catch (const ModelError& e) {
    out.error = e;
  }
  return out;
}

// Compile text and expect a ModelError at line:col whose message contains phrase.
Outcome expectError(const std::string& text, std::uint32_t line, std::uint32_t col,
                    const std::string& phrase) {
  Outcome out = compileText(text);
  if (!out.error) {
    ADD_FAILURE() << "expected an error containing \"" << phrase << "\", but the model compiled:\n"
                  << text;
    return out;
  }
  const ModelError& e = *out.error;
  SCOPED_TRACE("the error was: " + e.format());
  EXPECT_TRUE(e.loc().valid());
  EXPECT_EQ(e.loc().line, line);
  EXPECT_EQ(e.loc().col, col);
  EXPECT_NE(e.message().find(phrase), std::string::npos)
      << "message \"" << e.message() << "\" lacks \"" << phrase << "\"";
  if (e.loc().valid()) {
    EXPECT_EQ(e.loc().file->path, "bad.mo");
  }
  return out;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// --- Lexical errors ----------------------------------------------------------

TEST(LexicalErrors, UnterminatedString) {
  expectError(R"mo(model M "a description
  Real x;
end M;
)mo",
              1, 9, "unterminated string");
}

TEST(LexicalErrors, UnterminatedComment) {
  expectError(R"mo(model M
  Real x; /* this comment never ends
equation
  der(x) = 1;
end M;
)mo",
              2, 11, "unterminated comment");
}

TEST(LexicalErrors, BadCharacter) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = 1 $ 2;
end M;
)mo",
              4, 14, "unexpected character '$'");
}

TEST(LexicalErrors, ExponentWithoutDigits) {
  // The caret goes where the exponent's digits should be.
  expectError(R"mo(model M
  Real x = 1e;
end M;
)mo",
              2, 14, "malformed number: an exponent needs digits");
}

TEST(LexicalErrors, NameStartingWithDigitShowsTheWholeWord) {
  expectError(R"mo(model M
  Real x = 12abc;
end M;
)mo",
              2, 12, "malformed number '12abc': a name cannot start with a digit");
}

TEST(LexicalErrors, UnterminatedQuotedIdentifier) {
  expectError("model M\n  Real 'x\n;\nend M;\n", 2, 8, "unterminated quoted identifier");
}

// --- Syntax errors -----------------------------------------------------------

TEST(SyntaxErrors, MissingSemicolonPointsPastThePreviousToken) {
  expectError(R"mo(model M
  Real x
equation
  x = 1;
end M;
)mo",
              2, 9, "expected ';' at the end of the declaration, found keyword 'equation'");
}

TEST(SyntaxErrors, MissingSemicolonAfterAStringWithEscapes) {
  // Past the closing quote in the source, not past the unescaped text.
  expectError(R"mo(model M
  Real x "a \"b\" c"
  Real y;
end M;
)mo",
              2, 21, "expected ';'");
}

TEST(SyntaxErrors, MissingSemicolonAfterAMultiLineString) {
  expectError(R"mo(model M
  Real x "line one
line two"
  Real y;
end M;
)mo",
              3, 10, "expected ';'");
}

TEST(SyntaxErrors, MissingSemicolonAfterEndAtEndOfFile) {
  expectError("model M\n  Real x;\nequation\n  der(x) = 1;\nend M", 5, 6,
              "expected ';' after 'end M', found end of file");
}

TEST(SyntaxErrors, UnexpectedToken) {
  expectError(R"mo(model M
  Real x;
equation
  x = * 2;
end M;
)mo",
              4, 7, "expected an expression, found '*'");
}

TEST(SyntaxErrors, MissingEnd) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = 1;
)mo",
              1, 7, "missing 'end M;' for the model that starts here");
}

TEST(SyntaxErrors, WrongNameAfterEnd) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = 1;
end N;
)mo",
              5, 5, "'end' must repeat the class name: expected 'end M;', found name 'N'");
}

TEST(SyntaxErrors, ReservedWordAsName) {
  expectError(R"mo(model M
  Real flow;
end M;
)mo",
              2, 8, "'flow' is a reserved word and cannot be used as a name");
}

TEST(SyntaxErrors, AssignmentInAnEquation) {
  expectError(R"mo(model M
  Real x;
equation
  x := 1;
end M;
)mo",
              4, 5, "':=' is an assignment");
}

TEST(SyntaxErrors, IfExpressionWithoutElse) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = if x > 1 then 1;
end M;
)mo",
              4, 27, "an if-expression always needs an else branch");
}

TEST(SyntaxErrors, PowerChainNeedsParentheses) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = 2^3^2;
end M;
)mo",
              4, 15, "'a^b^c' is ambiguous in Modelica: add parentheses");
}

// --- Unsupported constructs, rejected by name ---------------------------------

TEST(Unsupported, ImportOfAMissingClass) {
  expectError(R"mo(model M
  import Pneumo.NoSuchClass;
  NoSuchClass x;
end M;
)mo",
              2, 3, "import 'Pneumo.NoSuchClass': no such class");
}

TEST(Unsupported, WhenEquationNestedInIf) {
  expectError(R"mo(model M
  parameter Boolean on = true;
  Real x;
  discrete Real y;
equation
  der(x) = 1;
  if x > 0.5 then
    when x > 1 then
      y = x;
    end when;
  end if;
end M;
)mo",
              8, 5, "cannot be nested in an if-equation");
}

// --- User functions: wrong calls and incomplete algorithms ---------------------

// A package with one function of two inputs (one with a default) and a model using it in a
// component, so that messages name the instance path.
const char* kScaleFunction = R"mo(package P
  function scale
    input Real u;
    input Real k = 2;
    output Real y;
  algorithm
    y := k*u;
  end scale;
end P;
)mo";

TEST(FunctionErrors, UnknownNamedArgument) {
  expectError(std::string(kScaleFunction) + R"mo(model C
  Real x(start = 1, fixed = true);
equation
  der(x) = P.scale(x, gain = 3);
end C;
model M
  C c;
end M;
)mo",
              13, 30, "'P.scale' has no input 'gain'; its inputs are: u, k (in 'c')");
}

TEST(FunctionErrors, MissingInput) {
  expectError(std::string(kScaleFunction) + R"mo(model M
  Real x(start = 1, fixed = true);
equation
  der(x) = P.scale(k = 3);
end M;
)mo",
              13, 12, "missing input 'u' of 'P.scale' (it has no default value)");
}

TEST(FunctionErrors, TooManyArguments) {
  expectError(std::string(kScaleFunction) + R"mo(model M
  Real x(start = 1, fixed = true);
equation
  der(x) = P.scale(x, 2, 3);
end M;
)mo",
              13, 12, "function 'P.scale' takes 2 inputs (u, k), found 3 positional arguments");
}

TEST(FunctionErrors, InputGivenTwice) {
  expectError(std::string(kScaleFunction) + R"mo(model M
  Real x(start = 1, fixed = true);
equation
  der(x) = P.scale(x, u = 3);
end M;
)mo",
              13, 27, "input 'u' of 'P.scale' is given twice");
}

TEST(FunctionErrors, OutputNotAssignedOnEveryPath) {
  // y is assigned only when u > 0: the output's declaration is where the fix goes.
  expectError(R"mo(function f
  input Real u;
  output Real y;
  output Real z;
algorithm
  y := u;
end f;
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = f(x);
end M;
)mo",
              4, 15, "the algorithm of 'f' does not assign its output 'z' (called at line 11");
}

TEST(FunctionErrors, AssigningAnInput) {
  expectError(R"mo(function f
  input Real u;
  output Real y;
algorithm
  u := 2;
  y := u;
end f;
model M
  Real x = f(time);
end M;
)mo",
              5, 3, "input 'u' of 'f' cannot be assigned");
}

TEST(FunctionErrors, ForLoopOnATimeVaryingRangeInAFunctionRunAtSimulationTime) {
  // A while-loop on a time-varying value makes the function run at simulation time; a for-loop
  // whose range is time-varying is not supported there yet.
  expectError(R"mo(function halve
  input Real u;
  output Real y;
algorithm
  y := u;
  while y > 1 loop
    y := y/2;
  end while;
  for i in 1:integer(u) loop
    y := y + 1;
  end for;
end halve;
model M
  Real x = halve(10 + time);
end M;
)mo",
              9, 14, "a for-loop whose range depends on time-varying values");
}

TEST(FunctionErrors, ExternalCFunctionWithAMissingLibraryIsNamed) {
  expectError(R"mo(function cfun
  input Real u;
  output Real y;
external "C" y = cfun_impl(u) annotation(Library = "cfunlib");
end cfun;
model M
  Real x = cfun(time);
end M;
)mo",
              7, 12,
              "'cfun' (the C function 'cfun_impl') cannot be called: its library 'cfunlib' "
              "(annotation Library) is neither in the LibraryDirectory");
}

TEST(FunctionErrors, AlgorithmReadsBeforeAssigning) {
  expectError(R"mo(model M
  Real y;
algorithm
  y := y + time;
end M;
)mo",
              4, 8, "the algorithm reads 'y' before it assigns it");
}

TEST(StreamErrors, InStreamOfAVariableThatIsNotAStream) {
  expectError(R"mo(connector C
  Real p;
  flow Real m_flow;
  stream Real h_outflow;
end C;
model M
  C c;
  Real h = inStream(c.p);
end M;
)mo",
              8, 21, "inStream() takes a stream variable of a connector");
}

// --- Names, classes and modifiers ---------------------------------------------

TEST(NameErrors, UnknownClass) {
  expectError(R"mo(model M
  Foo x;
end M;
)mo",
              2, 3, "unknown class 'Foo'");
}

TEST(NameErrors, UnknownModifierNamesTheElements) {
  Outcome out = expectError(R"mo(model M
  Pneumo.Chambers.Volume tank(VV = 1e-3);
end M;
)mo",
                            2, 31, "has no element 'VV' to modify");
  ASSERT_TRUE(out.error);
  EXPECT_TRUE(contains(out.error->message(), "its elements are: thermo, T_start,") &&
              contains(out.error->message(), ", m_flow, H_flow, Q_flow, V, nPorts, ports"))
      << out.error->message();
}

TEST(NameErrors, UnknownAttribute) {
  expectError(R"mo(model M
  Real x(foo = 1);
equation
  der(x) = 1;
end M;
)mo",
              2, 10, "'foo' is not an attribute of Real variable 'x'");
}

TEST(NameErrors, AttributeModifiedTwice) {
  Outcome out = expectError(R"mo(model M
  Real x(start = 1, start = 2);
equation
  der(x) = 1;
end M;
)mo",
                            2, 21, "'start' is modified twice");
  ASSERT_TRUE(out.error);
  ASSERT_EQ(out.error->notes().size(), 1u);
  EXPECT_EQ(out.error->notes()[0].loc.col, 10u);
}

TEST(NameErrors, DuplicateDeclarationNotesTheFirst) {
  Outcome out = expectError(R"mo(model M
  Real x;
  Real x;
equation
  der(x) = 1;
end M;
)mo",
                            3, 8, "'x' is declared twice in 'M'");
  ASSERT_TRUE(out.error);
  ASSERT_EQ(out.error->notes().size(), 1u);
  const pneumo::lang::Note& note = out.error->notes()[0];
  EXPECT_EQ(note.loc.line, 2u);
  EXPECT_EQ(note.loc.col, 8u);
  EXPECT_EQ(note.message, "first declared here");
}

TEST(NameErrors, UnknownVariable) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = y;
end M;
)mo",
              4, 12, "unknown variable 'y' in 'M'; visible components are: x");
}

TEST(NameErrors, UnknownElementOfAComponent) {
  expectError(R"mo(model M
  Pneumo.Chambers.Volume tank;
  Real y;
equation
  y = tank.nosuch;
end M;
)mo",
              5, 7, "'tank' has no element 'nosuch'; its elements are: thermo, T_start,");
}

TEST(NameErrors, ComponentUsedAsAVariable) {
  expectError(R"mo(model M
  Pneumo.Sources.FixedPressure supply;
  Real y;
equation
  y = supply.port;
end M;
)mo",
              5, 7, "'supply.port' is a component (Pneumo.Interfaces.GasPort), not a variable");
}

TEST(NameErrors, UnknownFunction) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = foo(x);
end M;
)mo",
              4, 12, "unknown function 'foo'; built-in functions are sqrt,");
}

TEST(NameErrors, WrongArgumentCount) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = sqrt(x, 2);
end M;
)mo",
              4, 12, "sqrt() takes 1 argument, found 2");
}

TEST(NameErrors, ClassContainingItself) {
  expectError(R"mo(model A
  Real x;
  A nested;
end A;
model M
  A a;
end M;
)mo",
              3, 5, "class 'A' contains itself: component 'a.nested' is a A");
}

TEST(NameErrors, PartialModelAsTop) {
  expectError(R"mo(partial model M
  Real x;
equation
  der(x) = 1;
end M;
)mo",
              1, 15, "cannot simulate partial class 'M'");
}

// --- Connections and types ----------------------------------------------------

TEST(TypeErrors, ConnectIncompatibleConnectors) {
  expectError(
      R"mo(connector Pin
  Real v;
  flow Real i;
end Pin;
model M
  Pneumo.Sources.FixedPressure supply;
  Pin pin;
equation
  connect(supply.port, pin);
end M;
)mo",
      9, 3, "incompatible connectors: 'supply.port' is Pneumo.Interfaces.GasPort and 'pin' is Pin");
}

TEST(TypeErrors, ConnectOfANonConnector) {
  expectError(R"mo(model M
  Pneumo.Chambers.Volume tank;
  Pneumo.Sources.FixedPressure supply;
equation
  connect(tank.p, supply.port);
end M;
)mo",
              5, 11, "'tank.p' is not a connector (Real)");
}

TEST(TypeErrors, BooleanEqualsReal) {
  expectError(R"mo(model M
  Real x;
  Boolean b;
equation
  der(x) = 1;
  b = x;
end M;
)mo",
              6, 3, "type mismatch: the left side is Boolean and the right side is Real");
}

TEST(TypeErrors, ConditionThatIsNotBoolean) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = if x then 1 else 2;
end M;
)mo",
              4, 15, "type mismatch: an if-condition needs a Boolean, found Real");
}

// --- Structure: balance and index ----------------------------------------------

TEST(StructureErrors, OverDeterminedListsTheCompetingEquations) {
  Outcome out = expectError(R"mo(model M
  Real x;
  Real y;
equation
  x = 1 + y;
  x = 2*y;
  y = 3 + x;
end M;
)mo",
                            1, 7, "model 'M' is over-determined: 3 equations for 2 unknowns");
  ASSERT_TRUE(out.error);
  const std::vector<pneumo::lang::Note>& notes = out.error->notes();
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0].loc.line, 5u);
  EXPECT_EQ(notes[1].loc.line, 6u);
  EXPECT_EQ(notes[2].loc.line, 7u);
  EXPECT_EQ(notes[1].loc.col, 3u);
  EXPECT_EQ(notes[1].message, "equation 'x = 2*y'");
}

TEST(StructureErrors, UnderDeterminedNamesTheVariable) {
  Outcome out = expectError(
      R"mo(model M
  Real x;
  Real y;
equation
  der(x) = 1;
end M;
)mo",
      1, 7, "is under-determined: 1 equation for 2 unknowns; no equation determines 'y'");
  ASSERT_TRUE(out.error);
  ASSERT_EQ(out.error->notes().size(), 1u);
  const pneumo::lang::Note& note = out.error->notes()[0];
  EXPECT_EQ(note.loc.line, 3u);
  EXPECT_EQ(note.loc.col, 8u);
  EXPECT_EQ(note.message, "variable 'y' declared here");
}

TEST(StructureErrors, EquationWithoutUnknowns) {
  expectError(R"mo(model M
  Real x;
equation
  der(x) = 1;
  1 = 2;
end M;
)mo",
              5, 3, "equation '1 = 2' involves no unknown variable");
}

// Two volumes joined without a restriction are a valid index-2 model now (tests/index); what
// index reduction cannot do is differentiate an input.
TEST(StructureErrors, IndexReductionCannotDifferentiateAnInput) {
  Outcome out = expectError(
      R"mo(model M
  input Real u;
  Real x, v, f;
equation
  der(x) = v;
  der(v) = f;
  x = u;
end M;
)mo",
      7, 3, "has to be differentiated for index reduction, but it depends on the input 'u'");
  ASSERT_TRUE(out.error);
  EXPECT_TRUE(contains(out.error->message(), "equation 'x = u'")) << out.error->message();
}

// --- Parameters ------------------------------------------------------------------

TEST(ParameterErrors, ParameterWithoutValueIsReportedWhenUsed) {
  Outcome out = compileText(R"mo(model M
  parameter Real k;
  Real x;
equation
  der(x) = k;
end M;
)mo");
  ASSERT_FALSE(out.error) << out.error->format();
  try {
    pneumo::sim::parameterValues(*out.model, {});
    FAIL() << "expected an error for the parameter without a value";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.loc().line, 2u);
    EXPECT_EQ(e.loc().col, 18u);
    EXPECT_TRUE(contains(e.message(), "parameter 'k' has no value")) << e.message();
    EXPECT_TRUE(contains(e.message(), "--set k=VALUE")) << e.message();
  }
}

TEST(ParameterErrors, SetOfAnUnknownParameter) {
  Outcome out = compileText(R"mo(model M
  Pneumo.Chambers.Volume tank;
  Pneumo.Sources.FixedPressure supply;
  Pneumo.Restrictions.OrificeISO6358 orifice;
equation
  connect(supply.port, orifice.port_a);
  connect(orifice.port_b, tank.ports[1]);
end M;
)mo");
  ASSERT_FALSE(out.error) << out.error->format();
  EXPECT_NO_THROW(pneumo::sim::parameterValues(*out.model, {{"tank.V", 2e-4}}));
  try {
    pneumo::sim::parameterValues(*out.model, {{"tank.VV", 1.0}});
    FAIL() << "expected an error for --set tank.VV";
  } catch (const ModelError& e) {
    // A command-line error has no place in the model text.
    EXPECT_FALSE(e.loc().valid());
    EXPECT_TRUE(contains(e.message(), "--set tank.VV: the model has no parameter 'tank.VV'"))
        << e.message();
    EXPECT_TRUE(contains(e.message(), "did you mean: tank.V")) << e.message();
  }
}

// --- Formatting -------------------------------------------------------------------

TEST(Format, LocationThenSourceLineThenCaret) {
  Outcome out =
      expectError("model M\n  Real x\nequation\n  x = 1;\nend M;\n", 2, 9, "expected ';'");
  ASSERT_TRUE(out.error);
  EXPECT_EQ(out.error->format(),
            "bad.mo:2:9: error: expected ';' at the end of the declaration, found keyword "
            "'equation'\n"
            "    Real x\n"
            "          ^\n");
  EXPECT_EQ(std::string(out.error->what()),
            "bad.mo:2:9: error: expected ';' at the end of the declaration, found keyword "
            "'equation'");
}

TEST(Format, CaretKeepsTabsAligned) {
  Outcome out = expectError("model M\n\tReal x\n\tReal y;\nend M;\n", 2, 8, "expected ';'");
  ASSERT_TRUE(out.error);
  std::string text = out.error->format();
  EXPECT_TRUE(contains(text, "\n  \tReal x\n  \t      ^\n")) << text;
}

TEST(Format, NotesFollowTheError) {
  Outcome out = expectError("model M\n  Real x;\n  Real x;\nequation\n  der(x) = 1;\nend M;\n", 3,
                            8, "declared twice");
  ASSERT_TRUE(out.error);
  EXPECT_EQ(out.error->format(),
            "bad.mo:3:8: error: 'x' is declared twice in 'M'\n"
            "    Real x;\n"
            "         ^\n"
            "bad.mo:2:8: note: first declared here\n"
            "    Real x;\n"
            "         ^\n");
}

// --- The command line ---------------------------------------------------------------

// A scratch folder per test, removed afterwards.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("pneumo_errors_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  // Run pneumo in the scratch folder; returns its exit code.
  int run(const std::string& args) {
    std::string cmd = "cd " + quote(dir_.string()) + " && " + quote(PNEUMO_EXE) + " " + args +
                      " >" + quote((dir_ / "stdout.txt").string()) + " 2>" +
                      quote((dir_ / "stderr.txt").string());
    int status = std::system(cmd.c_str());
    out_ = slurp(dir_ / "stdout.txt");
    err_ = slurp(dir_ / "stderr.txt");
    if (status == -1 || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
  }
  static std::string example(const std::string& name) {
    return quote(std::string(PNEUMO_SOURCE_DIR) + "/examples/tank/" + name);
  }

  fs::path dir_;
  std::string out_, err_;
};

TEST_F(Cli, NoArgumentsIsAUsageError) {
  EXPECT_EQ(run(""), 2);
  EXPECT_TRUE(contains(err_, "pneumo: error: missing command")) << err_;
  EXPECT_TRUE(contains(err_, "pneumo --help")) << err_;
}

TEST_F(Cli, UnknownOptionIsAUsageError) {
  EXPECT_EQ(run("check " + example("TankDischarge.mo") + " --bogus"), 2);
  EXPECT_TRUE(contains(err_, "unknown option '--bogus'")) << err_;
  // Also as the first argument, where a command is expected.
  EXPECT_EQ(run("--bogus"), 2);
  EXPECT_TRUE(contains(err_, "unknown option '--bogus'")) << err_;
}

TEST_F(Cli, UnknownCommandIsAUsageError) {
  EXPECT_EQ(run("frobnicate " + example("TankDischarge.mo")), 2);
  EXPECT_TRUE(contains(err_, "unknown command 'frobnicate'")) << err_;
}

TEST_F(Cli, HelpPrintsUsage) {
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(out_.rfind("usage: pneumo", 0), 0u) << out_;
  EXPECT_TRUE(contains(out_, "exit codes: 0 success, 1 model or input error, 2 usage error"));
  EXPECT_TRUE(err_.empty()) << err_;
}

// --stats counts the events: SampledPI samples every 10 ms (the instants 0.01 .. 0.99 before a
// stop at 0.995; the one at t = 0 belongs to the initialisation); the bouncing ball's 11
// impacts before 3.7 s (closed form in the model) each make h < 0 true and then false again.
TEST_F(Cli, StatsCountTheEvents) {
  const std::string events = std::string(PNEUMO_SOURCE_DIR) + "/examples/events/";
  ASSERT_EQ(
      run("simulate " + quote(events + "SampledPI.mo") + " --stop 0.995 --stats -o sampled.csv"), 0)
      << err_;
  EXPECT_TRUE(contains(err_, " time_events=99 state_events=0\n")) << err_;
  ASSERT_EQ(run("simulate " + quote(events + "BouncingBall.mo") + " --stats -o ball.csv"), 0)
      << err_;
  EXPECT_TRUE(contains(err_, " time_events=0 state_events=22\n")) << err_;
}

// --stats splits the time spent formatting and writing the rows (write_ms) out of simulate_ms,
// as benchmarks against tools that keep their results in memory need it.
TEST_F(Cli, StatsSplitOutTheTimeSpentWritingRows) {
  ASSERT_EQ(run("simulate " + example("TankDischarge.mo") + " --stop 1 --stats -o tank.csv"), 0)
      << err_;
  const auto value = [&](const std::string& key) {
    const std::size_t at = err_.find(" " + key + "=");
    return at == std::string::npos ? -1.0 : std::stod(err_.substr(at + key.size() + 2));
  };
  const double simulateMs = value("simulate_ms"), writeMs = value("write_ms");
  EXPECT_GT(writeMs, 0.0) << err_;
  EXPECT_LE(writeMs, simulateMs) << err_;
}

// simulate --compile: native tapes compiled once, then from the cache; the same CSV as the
// interpreter either way.
TEST_F(Cli, CompileWritesTheSameRowsAndUsesItsCache) {
  ::setenv("PNEUMO_CACHE", (dir_ / "cache").c_str(), 1);
  const std::string model = example("TankDischarge.mo") + " --stop 1";
  ASSERT_EQ(run("simulate " + model + " -o interpreted.csv"), 0) << err_;
  ASSERT_EQ(run("simulate " + model + " --compile --stats -o compiled.csv"), 0) << err_;
  EXPECT_TRUE(contains(err_, "native=compiled native_tapes=residual+jacobian+roots")) << err_;
  ASSERT_EQ(run("simulate " + model + " --compile --stats -o cached.csv"), 0) << err_;
  EXPECT_TRUE(contains(err_, "native=cached")) << err_;
  EXPECT_EQ(slurp(dir_ / "compiled.csv"), slurp(dir_ / "interpreted.csv"));
  EXPECT_EQ(slurp(dir_ / "cached.csv"), slurp(dir_ / "interpreted.csv"));
  ::unsetenv("PNEUMO_CACHE");
}

// Without a working compiler the run warns and simulates with the interpreter (exit 0).
TEST_F(Cli, CompileWithoutACompilerWarnsAndInterprets) {
  ::setenv("PNEUMO_CACHE", (dir_ / "cache").c_str(), 1);
  ::setenv("CXX", "/nonexistent/c++", 1);
  const std::string model = example("TankDischarge.mo") + " --stop 1";
  ASSERT_EQ(run("simulate " + model + " -o interpreted.csv"), 0) << err_;
  ASSERT_EQ(run("simulate " + model + " --compile --stats -o out.csv"), 0) << err_;
  EXPECT_EQ(err_.rfind("pneumo: warning: compiling the native tapes: '/nonexistent/c++ -O2", 0), 0u)
      << err_;
  EXPECT_TRUE(contains(err_,
                       "could not be started (is a C++ compiler installed? set CXX); simulating "
                       "with the tape interpreter instead"))
      << err_;
  EXPECT_TRUE(contains(err_, "native=no")) << err_;
  EXPECT_EQ(slurp(dir_ / "out.csv"), slurp(dir_ / "interpreted.csv"));
  ::unsetenv("CXX");
  ::unsetenv("PNEUMO_CACHE");
}

TEST_F(Cli, BadModelFileIsAModelError) {
  write("bad.mo", "model M\n  Real x\nequation\n  der(x) = 1;\nend M;\n");
  EXPECT_EQ(run("check bad.mo"), 1);
  EXPECT_EQ(err_.rfind("bad.mo:2:9: error: expected ';'", 0), 0u) << err_;
  EXPECT_TRUE(contains(err_, "\n    Real x\n          ^\n")) << err_;
}

TEST_F(Cli, StructuralErrorPrintsItsNotes) {
  write("bad.mo", "model M\n  Real x;\n  Real y;\nequation\n  der(x) = 1;\nend M;\n");
  EXPECT_EQ(run("check bad.mo"), 1);
  EXPECT_EQ(err_.rfind("bad.mo:1:7: error: model 'M' is under-determined", 0), 0u) << err_;
  EXPECT_TRUE(contains(err_, "bad.mo:3:8: note: variable 'y' declared here")) << err_;
}

TEST_F(Cli, MissingFileIsAModelError) {
  EXPECT_EQ(run("check nosuch.mo"), 1);
  EXPECT_TRUE(contains(err_, "cannot open 'nosuch.mo'")) << err_;
}

TEST_F(Cli, CheckOfTheExampleSucceeds) {
  EXPECT_EQ(run("check " + example("TankDischarge.mo")), 0) << err_;
  EXPECT_TRUE(contains(out_, "model TankDischarge: balanced")) << out_;
}

// check reports the tapes' lengths and their instructions on parameters alone (the orifice's
// constants), which simulate computes once per parameter set.
TEST_F(Cli, CheckReportsTheParameterOnlyInstructions) {
  ASSERT_EQ(run("check " + example("TankDischarge.mo")), 0) << err_;
  const std::string key = "  tapes: residual ";
  const std::size_t at = out_.find(key);
  ASSERT_NE(at, std::string::npos) << out_;
  std::size_t total = 0, invariant = 0;
  ASSERT_EQ(
      std::sscanf(out_.c_str() + at + key.size(), "%zu instructions (%zu", &total, &invariant), 2)
      << out_;
  EXPECT_GT(invariant, 0u) << out_;
  EXPECT_LT(invariant, total) << out_;
}

TEST_F(Cli, SimulateWritesTheCsvFile) {
  EXPECT_EQ(
      run("simulate " + example("TankDischarge.mo") + " --stop 0.1 --interval 0.01 -o out.csv"), 0)
      << err_;
  ASSERT_TRUE(fs::exists(dir_ / "out.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out.csv.part"));
  std::string csv = slurp(dir_ / "out.csv");
  EXPECT_EQ(csv.rfind("time,", 0), 0u) << csv.substr(0, 200);
  EXPECT_TRUE(contains(csv.substr(0, csv.find('\n')), "tank.p")) << csv.substr(0, 200);
}

TEST_F(Cli, SimulateWithAnUnknownOutputVariableWritesNothing) {
  EXPECT_EQ(run("simulate " + example("TankDischarge.mo") + " --vars nosuch.x -o out.csv"), 1);
  EXPECT_TRUE(contains(err_, "--vars: the model has no variable 'nosuch.x'")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out.csv.part"));
  EXPECT_FALSE(contains(err_, "the run stopped")) << err_;
}

TEST_F(Cli, SimulateWithAnUnknownParameterWritesNothing) {
  EXPECT_EQ(run("simulate " + example("TankDischarge.mo") + " --set nosuch=1 -o out.csv"), 1);
  EXPECT_EQ(err_.rfind("pneumo: error: --set nosuch: the model has no parameter 'nosuch'", 0), 0u)
      << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out.csv.part"));
}

}  // namespace
