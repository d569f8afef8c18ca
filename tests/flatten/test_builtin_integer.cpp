// Built-ins the Modelica Standard Library leans on: div, mod and rem (hand-computed values),
// Integer(enumeration literal), assert() messages made of String parameters, and assert()'s
// level (AssertionLevel.warning reports and goes on, AssertionLevel.error stops).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// The value of a parameter's binding, following the parameters it refers to.
double boundValue(const flat::Model& m, const std::string& name) {
  int i = m.find(name);
  if (i < 0 || !m.variables[i].binding) {
    ADD_FAILURE() << "no binding for " << name;
    return 0;
  }
  return m.graph.evaluate(*m.variables[i].binding, [&m](sym::SymbolId s) -> double {
    if (s == flat::kTimeSymbol || flat::isDerSymbol(s)) throw std::logic_error("not a parameter");
    return boundValue(m, m.variables[flat::varOfSymbol(s)].name);
  });
}

TEST(BuiltinInteger, DivModRemAndIntegerOfAnEnumeration) {
  lang::SourceManager sources;
  flat::Model m = flattenText(sources, "ints.mo", R"mo(model Ints
  type Level = enumeration(low, mid, high);
  parameter Integer d1 = div(7, 2);
  parameter Integer d2 = div(-7, 2);
  parameter Real d3 = div(-5.5, 2);
  parameter Integer m1 = mod(7, 2);
  parameter Integer m2 = mod(-7, 2);
  parameter Real m3 = mod(5.5, -2);
  parameter Integer r1 = rem(-7, 2);
  parameter Real r2 = rem(-5.5, 2);
  parameter Integer i1 = Integer(Level.high);
  parameter Level l = Level.mid;
  parameter Integer i2 = Integer(l);
end Ints;
)mo",
                              LoadOptions{});
  EXPECT_EQ(boundValue(m, "d1"), 3.0);   // 3.5 toward zero
  EXPECT_EQ(boundValue(m, "d2"), -3.0);  // -3.5 toward zero
  EXPECT_EQ(boundValue(m, "d3"), -2.0);  // -2.75 toward zero
  EXPECT_EQ(boundValue(m, "m1"), 1.0);
  EXPECT_EQ(boundValue(m, "m2"), 1.0);   // -7 - floor(-3.5)*2 = -7 + 8
  EXPECT_EQ(boundValue(m, "m3"), -0.5);  // 5.5 - floor(-2.75)*(-2) = 5.5 - 6
  EXPECT_EQ(boundValue(m, "r1"), -1.0);  // -7 - (-3)*2
  EXPECT_EQ(boundValue(m, "r2"), -1.5);  // -5.5 - (-2)*2
  EXPECT_EQ(boundValue(m, "i1"), 3.0);
  EXPECT_EQ(boundValue(m, "i2"), 2.0);
  EXPECT_EQ(m.variables[m.find("d1")].type, flat::BaseType::Integer);
}

TEST(BuiltinInteger, IntegerOfARealIsRefused) {
  lang::SourceManager sources;
  try {
    flattenText(sources, "bad.mo", "model B\n  parameter Integer i = Integer(2.5);\nend B;\n",
                LoadOptions{});
    FAIL() << "Integer(2.5) was accepted";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.format().find("bad.mo:2:33: error: Integer() takes an enumeration value"),
              std::string::npos)
        << e.format();
  }
}

// x = time crosses 0.5 at the third row (0, 0.25, 0.5, ...).
std::string assertModel(const char* level) {
  return std::string(R"mo(model A
  parameter String what = "x";
  Real x = time;
equation
  assert(x < 0.5, what + " reached " + "0.5", )mo") +
         level + ");\n  annotation(experiment(StopTime = 1, Interval = 0.25));\nend A;\n";
}

std::string run(const fs::path& dir, const std::string& args, int* rc) {
  std::string cmd = "cd '" + dir.string() + "' && '" PNEUMO_EXE "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  int status = pclose(pipe);
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(BuiltinInteger, AssertLevels) {
  fs::path dir = fs::temp_directory_path() / ("pneumo_assert_level_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "W.mo") << assertModel("AssertionLevel.warning");
  std::ofstream(dir / "E.mo") << assertModel("level = AssertionLevel.error");
  int rc = -1;
  std::string out = run(dir, "simulate W.mo -o w.csv", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("W.mo:5:3: warning: assertion failed at t = 0.5: x reached 0.5"),
            std::string::npos)
      << out;
  // Reported once, and every row written.
  EXPECT_EQ(out.find("warning: assertion", out.find("warning: assertion") + 1), std::string::npos)
      << out;
  std::ifstream csv(dir / "w.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) lines += !line.empty() && line[0] != '#';
  EXPECT_EQ(lines, 6);  // header and t = 0, 0.25, 0.5, 0.75, 1
  out = run(dir, "simulate E.mo -o e.csv", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("E.mo:5:3: error: assertion failed at t = 0.5: x reached 0.5"),
            std::string::npos)
      << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pneumo
