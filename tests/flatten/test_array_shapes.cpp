// Sizes known when the model is translated that need more than parameter arithmetic: a
// parameter declared after the array it sizes (and given by the enclosing model's modifier),
// ':' sizes from bindings that are not array constructors (fill(), ranges, matrices of another
// array), max() over a matrix of sizes in an extends modifier (the MSL's CombiTimeTable
// pattern), and stateSelect given by a parameter. Values against hand-computed ones.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

LoadOptions optionsFor(const std::string& name) {
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = name;
  return options;
}

TableSink simulateText(const std::string& text, const std::string& name) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "shapes.mo", text, optionsFor(name)));
  sim::SimulationOptions sim;
  sim.start = 0.0;
  sim.stop = 1.0;
  sim.interval = 0.25;
  TableSink sink;
  sim::simulate(model, sim, sink);
  return sink;
}

TEST(ArrayShapes, AParameterDeclaredAfterTheArrayItSizesTakesTheModifiersValue) {
  TableSink t = simulateText(R"mo(block Conv
  Real y[N];
  parameter Integer N(min = 1, start = 8);
  parameter Real k[N] = fill(2, N);
equation
  y = k*time;
end Conv;
model M
  parameter Integer n = 3;
  Conv c(N = n);
  Conv d(N = 1);
end M;
)mo",
                             "M");
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    EXPECT_DOUBLE_EQ(t.column("c.y[3]")[i], 2 * t.times()[i]);
    EXPECT_DOUBLE_EQ(t.column("d.y[1]")[i], 2 * t.times()[i]);
  }
  EXPECT_THROW(t.column("c.y[4]"), std::out_of_range);
  EXPECT_THROW(t.column("d.y[2]"), std::out_of_range);
}

TEST(ArrayShapes, ColonSizesComeFromFillRangesAndOtherArrays) {
  // columns = 2:size(table, 2) = {2, 3, 4}, so nout = max([3; size(offset, 1)]) = 3.
  TableSink t = simulateText(R"mo(block MO
  parameter Integer nout = 1;
  Real y[nout];
end MO;
block Table
  extends MO(final nout = max([size(columns, 1); size(offset, 1)]));
  parameter Real table[:, :] = fill(0.0, 0, 2);
  parameter Integer columns[:] = 2:size(table, 2);
  parameter Real offset[:] = {0.5};
  parameter Real b[:] = fill(0.25, 2);
  Real s = sum(b);
equation
  for i in 1:nout loop
    y[i] = offset[1] + columns[i]*time;
  end for;
end Table;
model M
  Table t(table = [0, 1, 2, 3; 1, 2, 3, 4]);
  Table u;
end M;
)mo",
                             "M");
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    double tm = t.times()[i];
    EXPECT_DOUBLE_EQ(t.column("t.y[1]")[i], 0.5 + 2 * tm);
    EXPECT_DOUBLE_EQ(t.column("t.y[3]")[i], 0.5 + 4 * tm);
    EXPECT_DOUBLE_EQ(t.column("u.y[1]")[i], 0.5 + 2 * tm);  // the default table has 2 columns
    EXPECT_DOUBLE_EQ(t.column("t.s")[i], 0.5);
  }
  EXPECT_THROW(t.column("t.y[4]"), std::out_of_range);
  EXPECT_THROW(t.column("u.y[2]"), std::out_of_range);
}

TEST(ArrayShapes, StateSelectGivenByAParameter) {
  lang::SourceManager sources;
  flat::Model m = flattenText(sources, "shapes.mo", R"mo(model M
  parameter StateSelect ss = StateSelect.always;
  Real x(start = 1, fixed = true, stateSelect = ss);
  Real v(stateSelect = StateSelect.never);
equation
  der(x) = v;
  v = -x;
end M;
)mo",
                              optionsFor("M"));
  bool seen = false;
  for (const flat::Variable& v : m.variables) {
    if (v.name == "x") {
      EXPECT_EQ(v.stateSelect, flat::StateSelect::Always);
      seen = true;
    }
    if (v.name == "v") {
      EXPECT_EQ(v.stateSelect, flat::StateSelect::Never);
    }
    if (v.name == "ss") {
      EXPECT_TRUE(v.structural);
    }
  }
  EXPECT_TRUE(seen);
}

TEST(ArrayShapes, ALaterParameterWithoutAValueIsNamed) {
  lang::SourceManager sources;
  try {
    flattenText(sources, "bad.mo", R"mo(block Conv
  Real y[N];
  parameter Integer N(start = 8);
end Conv;
model M
  Conv c;
end M;
)mo",
                optionsFor("M"));
    ADD_FAILURE() << "expected an error";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().line, 2u);
    EXPECT_EQ(e.loc().col, 10u);
    EXPECT_NE(e.message().find("depends on parameter 'c.N', which has no value"), std::string::npos)
        << e.message();
  }
}

}  // namespace
}  // namespace pneumo
