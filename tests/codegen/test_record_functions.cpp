// Records in functions run at simulation time, in the generated C++: a record input, a record
// output, a nested record, an array field and a record among several outputs are the programs'
// scalar slots (codegen/function_printer.h), so the SIL matches the engine's fixed-step run and
// the hand-computed values of the loops.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "engine/sim/fixed_step_solver.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

// grow: two passes for every t (w0 = 1 + t/2, limit 3 + t): q = Box(4 + 2t, t + 2). turn: three
// passes (the limit 0.6 + 0.1t <= 0.7): fr = Frame(Box(7 + 2t, t + 2), 0.75), area = (7 + 2t)(t +
// 2). der(z) = fr.b.h - z, z(0) = 0: z = t + 1 - exp(-t).
constexpr const char* kModel = R"mo(model RecordFunctions
  record Box
    Real w;
    Real h;
  end Box;
  record Frame
    Box b;
    Real angle;
  end Frame;
  function grow "doubles w and adds 1 to h while w is below limit (decided at run time)"
    input Box b;
    input Real limit;
    output Box r;
  algorithm
    r := b;
    while r.w < limit loop
      r.w := 2*r.w;
      r.h := r.h + 1;
    end while;
  end grow;
  function turn "steps the angle by 0.25 below limit, widening the box by one a step"
    input Frame f;
    input Real limit;
    output Frame g;
    output Real area;
  algorithm
    g := f;
    while g.angle < limit loop
      g.angle := g.angle + 0.25;
      g.b.w := g.b.w + 1;
    end while;
    area := g.b.w*g.b.h;
  end turn;
  record Poly
    Real c[3];
    Real scale;
  end Poly;
  function eval "Horner's scheme over an array field, the loop decided at run time"
    input Poly p;
    input Real x;
    output Real y;
  protected
    Integer i;
  algorithm
    y := 0;
    i := size(p.c, 1);
    while i >= 1 and x > -100 loop
      y := y*x + p.c[i];
      i := i - 1;
    end while;
    y := y*p.scale;
  end eval;
  Poly pq(c = {1, 2, 3}, scale = 2);
  Real py;
  Real x(start = 0, fixed = true);
  Box q;
  Frame fr;
  Real area;
  Real z(start = 0, fixed = true);
equation
  der(x) = 1;
  q = grow(Box(w = 1 + 0.5*x, h = x), 3 + x);
  (fr, area) = turn(Frame(b = q, angle = 0), 0.6 + 0.1*x);
  der(z) = fr.b.h - z;
  py = eval(pq, x);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end RecordFunctions;
)mo";

TEST(RecordFunctions, SilMatchesFixedStepSimulateAndTheHandValues) {
  const fs::path dir = kWork / "RecordFunctionsModel";
  fs::create_directories(dir);
  const fs::path file = dir / "RecordFunctions.mo";
  std::ofstream(file) << kModel;
  lang::SourceManager sources;
  const structure::CompiledModel model =
      structure::compileStructure(flattenFile(sources, file.string(), LoadOptions{}));
  const codegen::Result result = generate(model, "recordfunctions");
  const fs::path sil =
      build(result, result.directory + "/" + result.name + "_sil.cpp", result.name + "_sil");
  const Table out = runSil(sil, stepArg(1e-3), "sil.csv");
  sim::SimulationOptions options;
  options.fixedStep = rt::Scheme::Sdirk2;
  options.step = 1e-3;
  TableSink sink;
  sim::simulate(model, options, sink);
  ASSERT_EQ(sink.table.rows.size(), out.rows.size());
  for (const char* column : {"q.w", "q.h", "fr.b.w", "fr.b.h", "fr.angle", "area", "z", "py"})
    EXPECT_LT(maxDiff(sink.table, out, column), 1e-12) << column;
  const int cw = out.col("q.w"), ch = out.col("q.h"), cbw = out.col("fr.b.w"),
            cbh = out.col("fr.b.h"), ca = out.col("fr.angle"), carea = out.col("area"),
            cz = out.col("z"), cpy = out.col("py");
  for (const auto& row : out.rows) {
    const double t = row[0];
    EXPECT_NEAR(row[cw], 4 + 2 * t, 1e-9) << t;
    EXPECT_NEAR(row[ch], t + 2, 1e-9) << t;
    EXPECT_NEAR(row[cbw], 7 + 2 * t, 1e-9) << t;
    EXPECT_NEAR(row[cbh], t + 2, 1e-9) << t;
    EXPECT_EQ(row[ca], 0.75) << t;
    EXPECT_NEAR(row[carea], (7 + 2 * t) * (t + 2), 1e-8) << t;
    EXPECT_NEAR(row[cpy], 2 * (1 + 2 * t + 3 * t * t), 1e-9) << t;
    // The scheme's error on z, second order in the step.
    EXPECT_NEAR(row[cz], t + 1 - std::exp(-t), 1e-6) << t;
  }
}

}  // namespace
}  // namespace pneumo
