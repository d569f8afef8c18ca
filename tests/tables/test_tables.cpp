// Table interpolation: Pneumo.Functions.interpolateCsv (1-D) and interpolateCsv2D
// against hand-computed values, their derivatives, and bad table files.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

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

Rows runTables() {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(
      flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/tables/Tables.mo", {}));
  Rows rows;
  sim::simulate(model, {}, rows);
  return rows;
}

TEST(Tables, OneDimensionalIsLinearBetweenBreakpointsAndHeldBeyond) {
  Rows r = runTables();
  EXPECT_NEAR(r.at.at(0.5).at("y"), 5.0, 1e-12);
  EXPECT_NEAR(r.at.at(1.5).at("y"), 7.5, 1e-12);
  EXPECT_NEAR(r.at.at(2.5).at("y"), 5.0, 1e-12);
  EXPECT_NEAR(r.at.at(4.0).at("y"), 5.0, 1e-12);
  EXPECT_NEAR(r.at.at(2.5).at("w"), 3.0, 1e-12);
}

TEST(Tables, IntegralOfTheTableMatchesTheTrapezoids) {
  Rows r = runTables();
  // 0..1: 5, 1..2: 7.5, 2..3: 5, 3..4: 5 (held).
  EXPECT_NEAR(r.at.at(3.0).at("area"), 17.5, 1e-5);
  EXPECT_NEAR(r.at.at(4.0).at("area"), 22.5, 1e-5);
}

TEST(Tables, TwoDimensionalIsBilinear) {
  Rows r = runTables();
  // z = x + 10 y on the grid; (x, y) = (t, 2t), y clamped to 2.
  EXPECT_NEAR(r.at.at(0.25).at("z"), 0.25 + 10 * 0.5, 1e-12);
  EXPECT_NEAR(r.at.at(0.75).at("z"), 0.75 + 10 * 1.5, 1e-12);
  EXPECT_NEAR(r.at.at(2.0).at("z"), 2.0 + 10 * 2.0, 1e-12);
}

TEST(Tables, DerivativesAreTheTableSlopes) {
  sym::Graph g;
  sym::Table t;
  t.x = {0, 1, 3};
  t.y = {0, 2, 3};
  std::uint32_t id = g.addTable(t);
  sym::Ex x = g.symbol(1);
  sym::Ex y = g.lookup(sym::Op::Table1D, id, x);
  sym::Ex dy = g.diff(y, 1);
  auto at = [&](sym::Ex e, double v) { return g.evaluate(e, [&](sym::SymbolId) { return v; }); };
  EXPECT_DOUBLE_EQ(at(dy, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(at(dy, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(at(dy, 5.0), 0.0);
  // Bilinear cross derivative.
  sym::Table grid;
  grid.twoDimensional = true;
  grid.x = {0, 1};
  grid.y = {0, 1};
  grid.z = {0, 0, 0, 1};  // z = x y
  std::uint32_t gid = g.addTable(grid);
  sym::Ex a = g.symbol(1), b = g.symbol(3);
  sym::Ex z = g.lookup(sym::Op::Table2D, gid, a, b);
  sym::Ex dzdab = g.diff(g.diff(z, 1), 3);
  auto at2 = [&](sym::Ex e, double va, double vb) {
    return g.evaluate(e, [&](sym::SymbolId s) { return s == 1 ? va : vb; });
  };
  EXPECT_DOUBLE_EQ(at2(z, 0.5, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(at2(g.diff(z, 1), 0.5, 0.25), 0.25);
  EXPECT_DOUBLE_EQ(at2(dzdab, 0.3, 0.6), 1.0);
}

TEST(Tables, BadTableFilesAreReportedWithTheirLocation) {
  lang::SourceManager sources;
  auto expectError = [&](const std::string& call, const std::string& phrase) {
    std::string text = "model M\n  Real y = " + call + ";\nend M;\n";
    try {
      flattenText(sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/tables/bad.mo", text, {});
      FAIL() << "expected an error for " << call;
    } catch (const lang::ModelError& e) {
      EXPECT_NE(e.message().find(phrase), std::string::npos) << e.message();
      EXPECT_EQ(e.loc().line, 2u);
    }
  };
  expectError("Pneumo.Functions.interpolateCsv(\"missing.csv\", 2, time)", "cannot open the table file");
  expectError("Pneumo.Functions.interpolateCsv(\"ramp.csv\", 7, time)", "column 7 does not exist");
  expectError("Pneumo.Functions.interpolateCsv(\"ramp.csv\", 2)", "takes (fileName, column, x)");
  expectError("Pneumo.Functions.interpolateCsv(\"ragged.csv\", 3, time)",
              "column 3 does not exist in");
}

// A 1-D table's rows may differ in width: a column that every row has is read.
TEST(Tables, RaggedOneDimensionalRowsReadTheirCommonColumns) {
  lang::SourceManager sources;
  std::string text =
      "model M\n  Real y = Pneumo.Functions.interpolateCsv(\"ragged.csv\", 2, time);\nend M;\n";
  structure::CompiledModel model = structure::compileStructure(
      flattenText(sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/tables/ragged.mo", text, {}));
  Rows rows;
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.25;
  sim::simulate(model, options, rows);
  EXPECT_NEAR(rows.at.at(0.5).at("y"), 5.0, 1e-12);
}

// A bad cell of a table is reported where it is in the CSV file, with a note at the call.
TEST(Tables, BadCellOfATableIsReportedInTheCsvFile) {
  lang::SourceManager sources;
  std::string text =
      "model M\n  Real z = Pneumo.Functions.interpolateCsv2D(\"short_grid.csv\", time, 1);\n"
      "end M;\n";
  try {
    flattenText(sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/tables/bad.mo", text, {});
    FAIL() << "a grid with a short row flattened";
  } catch (const lang::ModelError& e) {
    EXPECT_EQ(e.loc().str() + ": " + e.message(),
              std::string(PNEUMO_SOURCE_DIR) +
                  "/tests/tables/short_grid.csv:3:1: this row has 2 cells, the first row 3");
    ASSERT_EQ(e.notes().size(), 1u);
    EXPECT_EQ(e.notes()[0].loc.line, 2u);
  }
}

}  // namespace
}  // namespace pneumo
