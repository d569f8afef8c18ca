// Dimensional analysis of flat models: consistent and inconsistent equations
// with their exact messages, der(), sqrt, powers, functions of dimensioned
// values, offset units, bindings and attributes; the bundled library and
// every example are unit-clean; `pneumo --strict-units` turns the warnings
// into errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/structure/unit_check.h"
#include "tests/support/command_test.h"

namespace pneumo::units {
namespace {

namespace fs = std::filesystem;

// The issues of one inline model; the sources own the text the locations point into.
struct Checked {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  std::vector<UnitIssue> issues;
};

Checked check(const std::string& text) {
  Checked out;
  flat::Model model = flattenText(*out.sources, "units.mo", text, LoadOptions{});
  out.issues = checkUnits(model);
  return out;
}

std::string listed(const std::vector<UnitIssue>& issues) {
  std::string s;
  for (const UnitIssue& i : issues) s += i.loc.str() + ": " + i.message + "\n";
  return s;
}

// Exactly one issue, at line:col, with exactly this message.
void expectIssue(const std::string& text, std::uint32_t line, std::uint32_t col,
                 const std::string& message) {
  Checked c = check(text);
  ASSERT_EQ(c.issues.size(), 1u) << listed(c.issues);
  const UnitIssue& i = c.issues[0];
  EXPECT_EQ(i.message, message);
  EXPECT_EQ(i.loc.line, line);
  EXPECT_EQ(i.loc.col, col);
  ASSERT_TRUE(i.loc.valid());
  EXPECT_EQ(i.loc.file->path, "units.mo");
}

void expectClean(const std::string& text) {
  Checked c = check(text);
  EXPECT_TRUE(c.issues.empty()) << listed(c.issues);
}

TEST(UnitCheck, ConsistentModelIsClean) {
  expectClean(R"mo(model Tank
  parameter Real V(unit = "m3") = 1e-3;
  parameter Real R(unit = "J/(kg.K)") = 287;
  parameter Real T(unit = "K") = 293;
  parameter Real C(unit = "m3/(s.Pa)") = 4e-9;
  parameter Real rho(unit = "kg/m3") = 1.2;
  parameter Real ps(unit = "Pa") = 6e5;
  Real p(unit = "Pa", start = 1e5, fixed = true);
  Real m_flow(unit = "kg/s");
  Real m(unit = "kg");
equation
  m_flow = C*rho*(ps - p);
  der(p) = R*T/V*m_flow;
  m = p*V/(R*T);
end Tank;
)mo");
}

TEST(UnitCheck, InconsistentEquationNamesBothSides) {
  expectIssue(R"mo(model M
  Real p(unit = "Pa", start = 1, fixed = true);
  Real m_flow(unit = "kg/s");
equation
  m_flow = 1;
  der(p) = m_flow;
end M;
)mo",
              6, 3,
              "unit mismatch in equation 'der(p) = m_flow': left side is Pa.s-1 (kg.m-1.s-3), "
              "right side is kg.s-1");
}

TEST(UnitCheck, IssueCarriesTheEquationAndItsComponent) {
  Checked c = check(R"mo(model Top
  model Part
    Real x(unit = "m");
    Real t(unit = "s");
  equation
    x = t;
    t = time;
  end Part;
  Part part;
end Top;
)mo");
  ASSERT_EQ(c.issues.size(), 1u) << listed(c.issues);
  const UnitIssue& i = c.issues[0];
  EXPECT_EQ(i.loc.line, 6u);
  EXPECT_EQ(i.origin, "part");
  EXPECT_EQ(i.equation, "part.x = part.t");
  EXPECT_EQ(i.lhs, "m");
  EXPECT_EQ(i.rhs, "s");
  EXPECT_EQ(i.message,
            "unit mismatch in equation 'part.x = part.t' in part: left side is m, right side is s");
}

TEST(UnitCheck, SumOfDifferentUnits) {
  expectIssue(R"mo(model M
  Real x(unit = "m");
  Real y(unit = "m");
  Real t(unit = "s");
equation
  t = time;
  x = 1;
  y = x + t;
end M;
)mo",
              8, 3,
              "unit mismatch in 't + x' (equation 'y = t + x'): the operands of '+' are s and m");
}

TEST(UnitCheck, DerivativeIsPerSecond) {
  expectClean(R"mo(model M
  Real s(unit = "m", start = 0, fixed = true);
  Real v(unit = "m/s", start = 0, fixed = true);
  parameter Real a(unit = "m/s2") = 9.81;
equation
  der(s) = v;
  der(v) = a;
end M;
)mo");
  expectIssue(R"mo(model M
  Real s(unit = "m", start = 0, fixed = true);
  Real v(unit = "m/s");
equation
  der(s) = v*v;
  v = 1;
end M;
)mo",
              5, 3,
              "unit mismatch in equation 'der(s) = v*v': left side is m.s-1, right side is m2.s-2");
}

TEST(UnitCheck, TimeIsSeconds) {
  expectIssue(R"mo(model M
  Real x(unit = "m");
equation
  x = time;
end M;
)mo",
              4, 3, "unit mismatch in equation 'x = time': left side is m, right side is s");
}

TEST(UnitCheck, SqrtHalvesTheDimension) {
  expectClean(R"mo(model M
  parameter Real A(unit = "m2") = 4;
  Real d(unit = "m");
equation
  d = sqrt(A);
end M;
)mo");
  expectIssue(R"mo(model M
  parameter Real A(unit = "m3") = 4;
  Real d(unit = "m");
equation
  d = sqrt(A);
end M;
)mo",
              5, 3,
              "unit mismatch in equation 'd = sqrt(A)': left side is m, right side is m^(3/2)");
}

TEST(UnitCheck, ConstantExponentScales) {
  expectClean(R"mo(model M
  parameter Real L(unit = "m") = 2;
  parameter Real n(unit = "1") = 3;
  Real V(unit = "m3");
  Real W(unit = "m3");
  Real r(unit = "1");
  Real e(unit = "1");
equation
  V = L^3;
  W = L^n;
  e = 2;
  r = (V/W)^e;
end M;
)mo");
  expectIssue(R"mo(model M
  parameter Real L(unit = "m") = 2;
  Real V(unit = "m3");
equation
  V = L^time;
end M;
)mo",
              5, 3,
              "unit mismatch in 'L^time' (equation 'V = L^time'): the exponent of '^' must be "
              "dimensionless, but it is s");
  expectIssue(R"mo(model M
  parameter Real L(unit = "m") = 2;
  Real n(unit = "1");
  Real V(unit = "m3");
equation
  n = 3;
  V = L^n;
end M;
)mo",
              7, 3,
              "unit mismatch in 'L^n' (equation 'V = L^n'): the base of '^' is m, so the exponent "
              "must be a "
              "constant (a small fraction), but 'n' is not");
}

TEST(UnitCheck, FunctionsNeedDimensionlessArguments) {
  expectIssue(R"mo(model M
  parameter Real p0(unit = "Pa") = 1e5;
  Real y(unit = "1");
equation
  y = exp(p0);
end M;
)mo",
              5, 3,
              "unit mismatch in 'exp(p0)' (equation 'y = exp(p0)'): the argument of exp must be "
              "dimensionless, but it "
              "is Pa (kg.m-1.s-2)");
  expectIssue(R"mo(model M
  Real y;
equation
  y = sin(time);
end M;
)mo",
              4, 3,
              "unit mismatch in 'sin(time)' (equation 'y = sin(time)'): the argument of sin must "
              "be dimensionless, but "
              "it is s");
  expectClean(R"mo(model M
  parameter Real w(unit = "rad/s") = 6.28;
  parameter Real tau(unit = "s") = 2;
  parameter Real x0(unit = "m") = 0.1;
  Real x(unit = "m");
  Real phi(unit = "rad");
equation
  x = x0*exp(-time/tau)*sin(w*time);
  phi = atan2(x, x0) + log(x/x0);
end M;
)mo");
  // exp() is dimensionless: it cannot equal a length.
  expectIssue(R"mo(model M
  parameter Real tau(unit = "s") = 1;
  Real x(unit = "m");
equation
  x = exp(time/tau);
end M;
)mo",
              5, 3,
              "unit mismatch in equation 'x = exp(time/tau)': left side is m, right side is 1");
}

TEST(UnitCheck, ConstantsAndUnitlessVariablesAdapt) {
  // Literals and variables without a unit take whatever unit they meet.
  expectClean(R"mo(model M
  parameter Real k = 2;
  Real p(unit = "Pa");
  Real x(unit = "m");
  Real q;
equation
  x = 3*time;
  p = k*x;
  q = k + x;
end M;
)mo");
  expectClean(R"mo(model M
  Real p(unit = "Pa");
equation
  p = 1e5 + 2;
end M;
)mo");
}

TEST(UnitCheck, IfBranchesAndRelationsAgree) {
  expectIssue(
      R"mo(model M
  Real x(unit = "m");
  Real t(unit = "s");
equation
  t = time;
  x = noEvent(if t > 1 then t else 0);
end M;
)mo",
      6, 3,
      "unit mismatch in equation 'x = if t > 1 then t else 0': left side is m, right side is s");
  expectIssue(R"mo(model M
  Real x(unit = "m");
  Real t(unit = "s");
  parameter Real L(unit = "m") = 1;
equation
  t = time;
  x = noEvent(if t > L then 1 else 0);
end M;
)mo",
              7, 3,
              "unit mismatch in 't > L' (equation 'x = if t > L then 1 else 0'): the operands of "
              "'>' are s and m");
  expectIssue(
      R"mo(model M
  Real x(unit = "m");
  Real t(unit = "s");
equation
  t = time;
  x = noEvent(max(x, t));
end M;
)mo",
      6, 3,
      "unit mismatch in 'max(x, t)' (equation 'x = max(x, t)'): the arguments of max are m and s");
}

TEST(UnitCheck, ScaledUnitsMustMatchTheirScale) {
  expectIssue(R"mo(model M
  Real p(unit = "bar");
  Real q(unit = "Pa");
equation
  q = 1e5;
  p = q;
end M;
)mo",
              6, 3,
              "unit mismatch in equation 'p = q': left side is bar (1e5 kg.m-1.s-2), right side is "
              "Pa (kg.m-1.s-2)");
  expectClean(R"mo(model M
  Real p(unit = "N/m2");
  Real q(unit = "Pa");
  Real r(unit = "kPa");
equation
  q = 1e5;
  p = q;
  r = q/1000;
end M;
)mo");
}

TEST(UnitCheck, OffsetUnitInAnEquationIsRejected) {
  expectIssue(R"mo(model M
  Real T(unit = "degC");
equation
  T = 20 + time;
end M;
)mo",
              4, 3,
              "the unit \"degC\" of 'T' is an offset unit (0 degC = 273.15 K), so 'T' cannot "
              "appear in equation 'T = 20 "
              "+ time': sums and products of offset values have no physical meaning; declare unit "
              "= \"K\" and "
              "displayUnit = \"degC\" instead");
}

TEST(UnitCheck, OffsetUnitAsDisplayUnitIsFine) {
  expectClean(R"mo(model M
  Real T(unit = "K", displayUnit = "degC");
  parameter Real Tc(unit = "degC") = 20 "not used in any equation";
equation
  T = 293.15;
end M;
)mo");
}

TEST(UnitCheck, DisplayUnitMustFitTheUnit) {
  expectIssue(
      R"mo(model M
  Real p(unit = "Pa", displayUnit = "K");
equation
  p = 1;
end M;
)mo",
      2, 8, "displayUnit \"K\" of 'p' does not fit its unit \"Pa\": Pa is Pa (kg.m-1.s-2), K is K");
}

TEST(UnitCheck, MalformedUnitStringIsReported) {
  expectIssue(
      R"mo(model M
  Real p(unit = "kg m");
equation
  p = 1;
end M;
)mo",
      2, 8,
      "malformed unit \"kg m\" of 'p': spaces are not allowed in a unit string (at character 3)");
  expectIssue(R"mo(model M
  Real p(unit = "furlong");
equation
  p = 1;
end M;
)mo",
              2, 8, "malformed unit \"furlong\" of 'p': unknown unit 'furlong'");
}

TEST(UnitCheck, ParameterBindingAgainstItsUnit) {
  expectIssue(R"mo(model M
  parameter Real L(unit = "m") = 1;
  parameter Real t(unit = "s") = L;
  Real x(unit = "m");
equation
  x = L;
end M;
)mo",
              3, 18,
              "unit mismatch in the value of parameter 't' ('t = L'): 't' is s, its value is m");
  expectIssue(
      R"mo(model M
  parameter Real L(unit = "m") = 1;
  Real x(unit = "s", start = L, fixed = true);
equation
  der(x) = 1;
end M;
)mo",
      3, 8,
      "unit mismatch in the start value of 'x' ('x(start = L)'): 'x' is s, its start value is m");
}

TEST(UnitCheck, InitialEquationsAreChecked) {
  Checked c = check(R"mo(model M
  Real x(unit = "m", start = 0);
  parameter Real t0(unit = "s") = 1;
initial equation
  x = t0;
equation
  der(x) = 0;
end M;
)mo");
  ASSERT_EQ(c.issues.size(), 1u) << listed(c.issues);
  EXPECT_EQ(c.issues[0].message,
            "unit mismatch in initial equation 'x = t0': left side is m, right side is s");
  EXPECT_EQ(c.issues[0].loc.line, 5u);
}

TEST(UnitCheck, ConnectEquationsAreChecked) {
  Checked c = check(R"mo(model M
  connector PortP
    Real p(unit = "Pa");
    flow Real q(unit = "kg/s");
  end PortP;
  connector PortX
    Real p(unit = "m");
    flow Real q(unit = "kg/s");
  end PortX;
  PortP a;
  PortX b;
equation
  connect(a, b);
  a.p = 1;
end M;
)mo");
  ASSERT_EQ(c.issues.size(), 1u) << listed(c.issues);
  EXPECT_EQ(c.issues[0].loc.line, 13u);
  EXPECT_NE(c.issues[0].message.find("left side is Pa (kg.m-1.s-2), right side is m"),
            std::string::npos)
      << c.issues[0].message;
}

// Every .mo file below dir (a folder of the repository).
std::vector<fs::path> modelFiles(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(PNEUMO_SOURCE_DIR) / dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".mo") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(UnitCheck, BundledLibraryIsUnitClean) {
  // Each non-partial model or block of the library, instantiated on its own.
  std::vector<std::string> checked;
  for (const fs::path& file : modelFiles("components")) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string t = text.str();
    auto startsLine = [&t](const std::string& word) {
      return t.rfind(word, 0) == 0 || t.find("\n" + word) != std::string::npos;
    };
    if (!startsLine("model ") && !startsLine("block ")) continue;
    std::string name = fs::relative(file, fs::path(PNEUMO_SOURCE_DIR) / "components")
                           .replace_extension("")
                           .string();
    std::replace(name.begin(), name.end(), '/', '.');
    SCOPED_TRACE(name);
    lang::SourceManager sources;
    LoadOptions options;
    options.modelName = name;
    // A model that cannot stand alone (it needs a modifier, e.g. a table file) is skipped.
    std::optional<flat::Model> model;
    try {
      model = flattenText(sources, "library.mo", "", options);
    } catch (const lang::ModelError&) {
      continue;
    }
    std::vector<UnitIssue> issues = checkUnits(*model);
    EXPECT_TRUE(issues.empty()) << listed(issues);
    checked.push_back(name);
  }
  for (const char* name : {"Pneumo.Chambers.Volume", "Pneumo.Restrictions.OrificeISO6358",
                           "Pneumo.Sources.FixedPressure", "Pneumo.Sources.Atmosphere"}) {
    EXPECT_NE(std::find(checked.begin(), checked.end(), name), checked.end()) << name;
  }
}

TEST(UnitCheck, EveryExampleIsUnitClean) {
  std::vector<fs::path> files = modelFiles("examples");
  ASSERT_FALSE(files.empty());
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    // examples/mechanics/MuscleOnMSL.mo runs only with the MSL, which is not part of the project.
    std::ifstream in(file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("NEEDS THE MSL") != std::string::npos) continue;
    lang::SourceManager sources;
    flat::Model model = flattenFile(sources, file.string(), LoadOptions{});
    std::vector<UnitIssue> issues = checkUnits(model);
    EXPECT_TRUE(issues.empty()) << listed(issues);
  }
}

// --- The command line -----------------------------------------------------------

class UnitsCli : public testing::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    std::ofstream(dir_ / "bad.mo") << "model Bad\n"
                                      "  Real p(unit = \"Pa\", start = 1, fixed = true);\n"
                                      "  Real m_flow(unit = \"kg/s\");\n"
                                      "equation\n"
                                      "  m_flow = 1;\n"
                                      "  der(p) = m_flow;\n"
                                      "end Bad;\n";
  }
};

constexpr const char* kBadMessage =
    "bad.mo:6:3: warning: unit mismatch in equation 'der(p) = m_flow': left side is Pa.s-1 "
    "(kg.m-1.s-3), right side "
    "is kg.s-1\n"
    "    der(p) = m_flow;\n"
    "    ^\n";

TEST_F(UnitsCli, CheckWarnsAndSucceeds) {
  EXPECT_EQ(run("check bad.mo"), 0) << err_;
  EXPECT_EQ(err_, kBadMessage);
  EXPECT_NE(out_.find("model Bad: balanced"), std::string::npos) << out_;
}

TEST_F(UnitsCli, SimulateWarnsAndSucceeds) {
  EXPECT_EQ(run("simulate bad.mo --stop 0.1 --interval 0.05 -o out.csv"), 0) << err_;
  EXPECT_EQ(err_, kBadMessage);
  EXPECT_TRUE(fs::exists(dir_ / "out.csv"));
}

TEST_F(UnitsCli, StrictUnitsMakesThemErrors) {
  EXPECT_EQ(run("check bad.mo --strict-units"), 1);
  EXPECT_EQ(err_.rfind("bad.mo:6:3: error: unit mismatch in equation 'der(p) = m_flow'", 0), 0u)
      << err_;
  EXPECT_TRUE(out_.empty()) << out_;
  EXPECT_EQ(run("simulate bad.mo --strict-units -o out.csv"), 1);
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
}

TEST_F(UnitsCli, StrictUnitsOnACleanModelSucceeds) {
  std::string tank = std::string(PNEUMO_SOURCE_DIR) + "/examples/tank/TankCharge.mo";
  EXPECT_EQ(run("check '" + tank + "' --strict-units"), 0) << err_;
  EXPECT_TRUE(err_.empty()) << err_;
}

TEST_F(UnitsCli, HelpListsTheFlag) {
  EXPECT_EQ(run("--help"), 0);
  EXPECT_NE(out_.find("--strict-units"), std::string::npos) << out_;
}

}  // namespace
}  // namespace pneumo::units
