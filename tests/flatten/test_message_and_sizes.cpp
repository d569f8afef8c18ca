// assert() messages built with String() and '+' inside when-equations (as the MSL's hard stops
// check their initial position), and a parameter array whose ':' sizes come from a function's
// result (a table generated from parameters).
#include <gtest/gtest.h>

#include <string>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

TableSink simulateText(const std::string& text, double stop) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "m.mo", text, LoadOptions{}));
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = stop / 10;
  TableSink table;
  sim::simulate(model, options, table);
  return table;
}

const char* kStop = R"mo(model Stop
  parameter Real smax = LIMIT;
  parameter Real L = 0.5;
  Real s(start = 1, fixed = true);
equation
  der(s) = -1;
  when initial() then
    assert(s + L/2 <= smax, "the start position is beyond the stop\n" + "(s=" + String(s) +
      ", L=" + String(L) + ", smax=" + String(smax) + ")");
  end when;
end Stop;
)mo";

std::string stopModel(const std::string& limit) {
  std::string text = kStop;
  text.replace(text.find("LIMIT"), 5, limit);
  return text;
}

TEST(WhenAssert, MessageJoinsStringsAndStringOfValues) {
  // Holds: the run goes on.
  EXPECT_NO_THROW(simulateText(stopModel("2"), 1.0));
  // Fails at the initial event; the values are named (parameters may change with --set).
  try {
    simulateText(stopModel("1"), 1.0);
    FAIL() << "the assertion did not fail";
  } catch (const lang::ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("assertion failed at t = 0: the start position is beyond the stop\n"
                        "(s={s}, L={L}, smax={smax})"),
              std::string::npos)
        << what;
  }
}

TEST(FunctionSizedParameter, ColonSizesComeFromTheFunctionsResult) {
  const char* text = R"mo(function ramp "rows (v, 2 v) for v = 1 .. n"
  input Integer n;
  output Real table[n, 2];
algorithm
  for i in 1:n loop
    table[i, 1] := i;
    table[i, 2] := 2*i;
  end for;
end ramp;
model Sized
  parameter Real f[:, 2] = ramp(4);
  Real total = sum(f[:, 2]);
  Real rows = size(f, 1);
end Sized;
)mo";
  TableSink t = simulateText(text, 1.0);
  ASSERT_FALSE(t.times().empty());
  // 2 (1 + 2 + 3 + 4) = 20 over 4 rows.
  EXPECT_EQ(t.column("total").back(), 20.0);
  EXPECT_EQ(t.column("rows").back(), 4.0);
}

}  // namespace
}  // namespace pneumo
