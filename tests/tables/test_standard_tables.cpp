// The Modelica Standard Tables run natively (engine/flatten/standard_tables.cpp): time tables
// declared as the MSL declares them (tests/tables/StandardTables.mo), against values computed
// by hand from the segments, Akima's slopes, periodic extrapolation and the integrals across
// the table's steps; and a table left without extrapolation.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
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

Rows run(const std::string& model) {
  lang::SourceManager sources;
  LoadOptions options;
  options.modelName = model;
  structure::CompiledModel compiled = structure::compileStructure(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/tables/StandardTables.mo", options));
  Rows rows;
  sim::simulate(compiled, {}, rows);
  return rows;
}

const Rows& steps() {
  static const Rows r = run("StandardTables.Steps");
  return r;
}

double at(double t, const std::string& name) { return steps().at.at(t).at(name); }

TEST(StandardTables, ConstantSegmentsHoldTheLeftValueUntilTheNextTimePoint) {
  EXPECT_DOUBLE_EQ(at(0.75, "steps.y[1]"), 1.0);
  EXPECT_DOUBLE_EQ(at(1.0, "steps.y[1]"), 3.0);
  EXPECT_DOUBLE_EQ(at(2.5, "steps.y[1]"), -2.0);
  EXPECT_DOUBLE_EQ(at(5.0, "steps.y[1]"), 5.0);
  // The integral across the steps (events at every time point): 1 + 3 - 2, then + 5.
  EXPECT_NEAR(at(3.0, "areaConstant"), 2.0, 1e-6);
  EXPECT_NEAR(at(4.0, "areaConstant"), 7.0, 1e-6);
}

TEST(StandardTables, LinearSegmentsJumpAtARepeatedTimePointAndExtrapolate) {
  EXPECT_NEAR(at(0.5, "linear.y[1]"), 1.0, 1e-12);
  EXPECT_NEAR(at(1.5, "linear.y[1]"), 6.0, 1e-12);
  // Beyond the last point: the line through the last two (slope 2).
  EXPECT_NEAR(at(3.0, "linear.y[1]"), 9.0, 1e-12);
  EXPECT_NEAR(at(1.5, "linear.y[2]"), 2.0, 1e-12);
  // 0..1: the ramp 0..2 (area 1); 1..2: 5..7 (area 6).
  EXPECT_NEAR(at(1.0, "areaLinear"), 1.0, 1e-6);
  EXPECT_NEAR(at(2.0, "areaLinear"), 7.0, 1e-6);
}

TEST(StandardTables, PeriodicExtrapolationRepeatsTheTableAfterItsStartTime) {
  EXPECT_DOUBLE_EQ(at(0.25, "periodic.y[1]"), 0.0);  // before startTime
  EXPECT_NEAR(at(1.0, "periodic.y[1]"), 0.5, 1e-12);
  EXPECT_NEAR(at(2.0, "periodic.y[1]"), 0.5, 1e-12);
  EXPECT_NEAR(at(3.0, "periodic.y[1]"), 0.5, 1e-12);
  EXPECT_NEAR(at(4.25, "periodic.y[1]"), 0.25, 1e-12);
  EXPECT_NEAR(at(5.5, "periodic.y[1]"), 1.0, 1e-12);
}

TEST(StandardTables, AkimaSplinesMatchHandComputedSlopes) {
  // On y = x^2 Akima's slopes are 2x, so the cubic segments are the parabola itself.
  EXPECT_NEAR(at(2.5, "akima.y[1]"), 6.25, 1e-12);
  EXPECT_NEAR(at(4.5, "akima.y[1]"), 20.25, 1e-12);
  EXPECT_NEAR(at(6.0, "akima.y[1]"), 35.0, 1e-12);  // 25 + 10 (t - 5)
  EXPECT_NEAR(at(5.0, "areaAkima"), 125.0 / 3.0, 1e-6);
  // 0, 1, 0, 1, 0: slopes 2, 0, 0, 0, -2; Hermite midpoints 0.75 and 0.5.
  EXPECT_NEAR(at(0.5, "akima2.y[1]"), 0.75, 1e-12);
  EXPECT_NEAR(at(1.5, "akima2.y[1]"), 0.5, 1e-12);
  EXPECT_NEAR(at(3.5, "akima2.y[1]"), 0.75, 1e-12);
}

TEST(StandardTables, TablesAreReadFromTextFiles) {
  EXPECT_NEAR(at(0.5, "file.y[1]"), 15.0, 1e-12);
  EXPECT_NEAR(at(1.5, "file.y[1]"), 30.0, 1e-12);
  EXPECT_NEAR(at(1.0, "fileEnd"), 2.0, 1e-12);
}

TEST(StandardTables, NoExtrapolationStopsWhenTimeLeavesTheTable) {
  try {
    run("StandardTables.Outside");
    FAIL() << "expected the extrapolation error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("extrapolation error"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pneumo
