// String expressions the Modelica Standard Library writes (engine/flatten/strings.cpp):
// String(x) in assert messages, string comparisons in the conditions of conditional components,
// and two constructs of the MSL's blocks: if-expressions whose condition reads size() and whose
// branches differ in size, and an output list (a, b) = f(x) inside a when-equation.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

flat::Model flatten(const std::string& text) {
  static lang::SourceManager sources;
  return flattenText(sources, "strings.mo", text, LoadOptions{});
}

double constantBinding(const flat::Model& m, const std::string& name) {
  const int i = m.find(name);
  EXPECT_GE(i, 0) << name;
  double v = 0.0;
  EXPECT_TRUE(i >= 0 && m.variables[i].binding && m.graph.isConst(*m.variables[i].binding, &v))
      << name;
  return v;
}

TEST(StringExpressions, StringOfValuesInAssertMessages) {
  flat::Model m = flatten(R"mo(model Messages
  constant Real c = 2.5;
  constant Integer n = 3;
  parameter Real p = 1;
  Real x = time;
equation
  assert(x < 10, "c (= " + String(c) + "), n = " + String(n) + ", " + String(true));
  assert(x < 11, "third " + String(1/3, significantDigits = 3) + " " + String(c, format = "8.3f"));
  assert(x < 12, "p = " + String(p));
end Messages;
)mo");
  ASSERT_EQ(m.assertions.size(), 3u);
  EXPECT_EQ(m.assertions[0].message, "c (= 2.5), n = 3, true");
  EXPECT_EQ(m.assertions[1].message, "third 0.333    2.500");
  // A value not known until the run is shown as what it is.
  EXPECT_EQ(m.assertions[2].message, "p = {p}");
}

TEST(StringExpressions, ConditionalComponentsChosenByAStringParameter) {
  flat::Model m = flatten(R"mo(model Box
  parameter String connection = "Y";
  Real star = 1 if connection <> "D";
  Real delta = 2 if connection == "D";
  Real both = 3 if connection == "Y" and not (connection == "D");
end Box;
)mo");
  EXPECT_GE(m.find("star"), 0);
  EXPECT_LT(m.find("delta"), 0);
  EXPECT_GE(m.find("both"), 0);
}

TEST(StringExpressions, IfExpressionsOnSizesPickTheirBranch) {
  flat::Model m = flatten(R"mo(model Sizes
  constant Real v[:] = {4};
  constant Integer n = 3;
  parameter Real w[n] = if size(v, 1) == 1 then ones(n)*v[1] else v;
  parameter Real t[:, 2] = if n > 2 then [1, 2; 3, 4; 5, 6] else [0, 0];
end Sizes;
)mo");
  EXPECT_EQ(constantBinding(m, "w[3]"), 4.0);
  EXPECT_EQ(constantBinding(m, "t[3,2]"), 6.0);
}

class Rows : public sim::RowSink {
 public:
  void header(const std::vector<std::string>& names) override { names_ = names; }
  void row(double t, const std::vector<double>& values) override {
    for (std::size_t i = 0; i < values.size(); ++i) at[t][names_[i]] = values[i];
  }
  std::map<double, std::map<std::string, double>> at;

 private:
  std::vector<std::string> names_;
};

TEST(StringExpressions, OutputListsInWhenEquations) {
  structure::CompiledModel model = structure::compileStructure(flatten(R"mo(model Draw
  function next
    input Integer s[2];
    output Real r;
    output Integer out[2];
  algorithm
    out := {s[2], s[1] + s[2]};
    r := out[2] / 10;
  end next;
  discrete Real r(start = 0, fixed = true);
  discrete Integer state[2](start = {1, 1}, each fixed = true);
equation
  when sample(0.25, 0.25) then
    (r, state) = next(pre(state));
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.125));
end Draw;
)mo"));
  Rows rows;
  sim::simulate(model, {}, rows);
  // Fibonacci pairs: (1, 2), (2, 3), (3, 5), (5, 8) after the events at 0.25 .. 1.
  EXPECT_DOUBLE_EQ(rows.at.at(0.375).at("r"), 0.2);
  EXPECT_DOUBLE_EQ(rows.at.at(0.875).at("state[2]"), 5.0);
  EXPECT_DOUBLE_EQ(rows.at.at(0.875).at("r"), 0.5);
}

TEST(StringExpressions, StringStartValuesSubstringAndComparisonsInBindings) {
  // A String parameter without a value takes its start value (as a numeric one does); a
  // comparison of strings in a binding is decided when the model is translated, and substring()
  // picks characters (the MSL's transformer data: C1 = substring(VectorGroup, 1, 1)).
  flat::Model m = flatten(R"mo(model Transformer
  parameter String group = "Dy05";
  parameter String c1(start = "Y");
  parameter String c2 = Modelica.Utilities.Strings.substring(group, 2, 2);
  parameter String c3 = Modelica.Utilities.Strings.substring(group, 1, 3);
  parameter Real v1 = 400 / (if c1 == "D" then 1 else 2);
  parameter Real v2 = 230 / (if c2 == "y" then 1 else 10);
  parameter Real v3 = if c3 <> "Dy0" then 1 else 7;
  parameter Real v4 = if Modelica.Utilities.Strings.substring(group, 1, 1) == "D" then 3 else 4;
end Transformer;
)mo");
  EXPECT_DOUBLE_EQ(constantBinding(m, "v1"), 200.0);
  EXPECT_DOUBLE_EQ(constantBinding(m, "v2"), 230.0);
  EXPECT_DOUBLE_EQ(constantBinding(m, "v3"), 7.0);
  EXPECT_DOUBLE_EQ(constantBinding(m, "v4"), 3.0);
}

TEST(StringExpressions, SubstringOutOfRangeIsAnError) {
  try {
    flatten(R"mo(model Bad
  parameter String group = "Dy";
  parameter Real v = if Modelica.Utilities.Strings.substring(group, 2, 3) == "y" then 1 else 2;
end Bad;
)mo");
    FAIL() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_NE(e.message().find("substring(\"Dy\", 2, 3)"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("<= 2"), std::string::npos) << e.message();
    EXPECT_EQ(e.loc().line, 3u);
  }
}

}  // namespace
}  // namespace pneumo
