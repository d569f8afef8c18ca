// Records in functions run at simulation time (engine/flatten/function_programs.cpp): a record
// is its scalar fields (an array field its elements), so record inputs, record outputs, nested
// records, array fields and a record output among several outputs are slots of the function's
// program; a function returning a record binds a record component. Simulated and compared with the
// hand-computed values of the loops; the Jacobian through the programs against central
// differences.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/sim/dae_run.h"
#include "engine/sim/parameters.h"
#include "engine/sym/function.h"
#include "tests/functions/function_test_support.h"
#include "tests/support/jacobian_check.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

// grow: w doubles and h grows by one while w < limit. With x = t, w0 = 1 + t/2 < 3 + t and
// 2 w0 = 2 + t < 3 + t but 4 w0 = 4 + 2t >= 3 + t: two passes, q = Box(4 + 2t, t + 2).
// turn: the angle steps 0, 0.25, 0.5, 0.75 (the limit is 0.6 + 0.1t <= 0.7), three passes,
// fr = Frame(Box(q.w + 3, q.h), 0.75), area = (7 + 2t)(t + 2). der(z) = fr.b.h - z = t + 2 - z,
// z(0) = 0: z = t + 1 - exp(-t).
const char* kModel = R"mo(model RecordPrograms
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
end RecordPrograms;
)mo";

std::unique_ptr<testing::CompiledText> compileModel() {
  return testing::compileModelText(kModel, "RecordPrograms", "records.mo");
}

// The number of call nodes (functions run at simulation time) in the model's outputs.
std::size_t callNodes(const structure::CompiledModel& m) {
  std::size_t n = 0;
  for (sym::Ex e : m.flat.graph.topoOrder(m.outputExpr)) {
    if (m.flat.graph.node(e).op == sym::Op::Call) ++n;
  }
  return n;
}

TEST(RecordPrograms, RecordInputsAndOutputsOfRunTimeFunctionsGiveTheHandValues) {
  auto c = compileModel();
  // q.w, q.h, fr.b.w, fr.b.h, fr.angle and area are outputs of the two programs.
  EXPECT_GE(callNodes(c->model), 6u);
  TableSink t = testing::runModel(c->model, 1.0, 0.1);
  ASSERT_EQ(t.times().size(), 11u);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_NEAR(t.column("q.w")[i], 4 + 2 * s, 1e-9) << s;
    EXPECT_NEAR(t.column("q.h")[i], s + 2, 1e-9) << s;
    EXPECT_NEAR(t.column("fr.b.w")[i], 7 + 2 * s, 1e-9) << s;
    EXPECT_NEAR(t.column("fr.b.h")[i], s + 2, 1e-9) << s;
    EXPECT_EQ(t.column("fr.angle")[i], 0.75) << s;
    EXPECT_NEAR(t.column("area")[i], (7 + 2 * s) * (s + 2), 1e-8) << s;
    EXPECT_NEAR(t.column("z")[i], s + 1 - std::exp(-s), 1e-7) << s;
  }
}

TEST(RecordPrograms, JacobianThroughRecordProgramsMatchesCentralDifferences) {
  auto c = compileModel();
  sim::DaeRun dae(c->model, sim::parameterValues(c->model, {}));
  ASSERT_GE(dae.size(), 2);
  std::vector<double> y(dae.size()), yp(dae.size());
  for (int i = 0; i < dae.size(); ++i) {
    y[i] = 0.3 + 0.1 * i;
    yp[i] = 0.5 - 0.1 * i;
  }
  for (double cj : {0.0, 1.0, 1e3})
    EXPECT_LT(testing::checkJacobian(dae, 0.3, y, yp, cj).maxError, 1e-6);
}

// A record output's fields come out of the program in the order their slots were written:
// with fields declared out of alphabetical order (w before h), each field gets its own value.
TEST(RecordPrograms, ARecordOutputKeepsItsFieldsApartWhateverTheirOrder) {
  auto c = testing::compileModelText(R"mo(model M
  record R
    Real zeta;
    Real alpha;
    Integer mid;
  end R;
  function f
    input Real u;
    output R r;
  algorithm
    r := R(zeta = 0, alpha = 0, mid = 0);
    while r.zeta < u loop
      r.zeta := r.zeta + 1;
      r.alpha := r.alpha - 2;
      r.mid := r.mid + 10;
    end while;
  end f;
  R r = f(2.5 + time);
end M;
)mo",
                                     "M", "order.mo");
  EXPECT_GE(callNodes(c->model), 3u);
  TableSink t = testing::runModel(c->model, 0.4, 0.1);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    EXPECT_EQ(t.column("r.zeta")[i], 3.0);
    EXPECT_EQ(t.column("r.alpha")[i], -6.0);
    EXPECT_EQ(t.column("r.mid")[i], 30.0);
  }
}

// R r = f(x) as a record component's binding: each field is bound to that field of the call's
// first output, so a parameter's fields stay parameters (nested records too).
TEST(RecordPrograms, AFunctionReturningARecordBindsARecordComponent) {
  auto c = testing::compileModelText(R"mo(model M
  record Box
    Real w;
    Real h;
  end Box;
  record Frame
    Box b;
    Real angle;
  end Frame;
  function mk
    input Real a;
    output Box b;
  algorithm
    b.w := a;
    b.h := 2*a;
  end mk;
  function frameOf
    input Real a;
    output Frame f;
    output Real extra;
  algorithm
    f := Frame(b = mk(a), angle = -a);
    extra := 0;
  end frameOf;
  parameter Box p = mk(3);
  parameter Frame pf = frameOf(p.w + 1);
  Box q = mk(2*time);
  Real z = p.w + p.h*time;
  Real pw = p.w, ph = p.h, bw = pf.b.w, bh = pf.b.h, angle = pf.angle;
end M;
)mo",
                                     "M", "binding.mo");
  TableSink t = testing::runModel(c->model, 1.0, 0.5);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_EQ(t.column("pw")[i], 3.0);
    EXPECT_EQ(t.column("ph")[i], 6.0);
    EXPECT_EQ(t.column("bw")[i], 4.0);
    EXPECT_EQ(t.column("bh")[i], 8.0);
    EXPECT_EQ(t.column("angle")[i], -4.0);
    EXPECT_NEAR(t.column("q.w")[i], 2 * s, 1e-12);
    EXPECT_NEAR(t.column("q.h")[i], 4 * s, 1e-12);
    EXPECT_NEAR(t.column("z")[i], 3 + 6 * s, 1e-12);
  }
  // The fields stay parameters: p.w set to 5 gives pf.b.w = 6, and p.h keeps mk(3).h = 6.
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.5;
  options.overrides = {{"p.w", 5.0}};
  TableSink set;
  sim::simulate(c->model, options, set);
  EXPECT_EQ(set.last("pw"), 5.0);
  EXPECT_EQ(set.last("ph"), 6.0);
  EXPECT_EQ(set.last("bw"), 6.0);
  EXPECT_EQ(set.last("bh"), 12.0);
  EXPECT_NEAR(set.last("z"), 5 + 6, 1e-12);
}

// A record-valued call still cannot stand where a scalar is expected.
TEST(RecordPrograms, ARecordResultWhereAScalarIsExpectedIsAnError) {
  testing::expectModelError(R"mo(model M
  record Box
    Real w;
    Real h;
  end Box;
  function mk
    input Real a;
    output Box b;
  algorithm
    b.w := a;
    b.h := 2*a;
  end mk;
  Real y = 1 + mk(time);
end M;
)mo",
                            "M", 13, 16, "gives a record");
}

// Array fields of records in functions: p.c[i] read in a loop decided at run time, size(p.c, 1),
// a record output whose array field is assigned whole (d.c := zeros(3)) and element by element,
// and model records with array fields passed in and equated to the result. q = 1 + 2x + 3x^2
// (scale 2): y = 2(1 + 2t + 3t^2); its derivative record dq = ({2, 6, 0}, 2), dy = 2(2 + 6t).
TEST(RecordPrograms, ArrayFieldsOfRecordsAreReadAndAssignedInFunctions) {
  auto c = testing::compileModelText(R"mo(model M
  record Poly
    Real c[3];
    Real scale;
  end Poly;
  function eval "Horner's scheme, the loop decided at run time"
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
  function derivative "the derivative polynomial, padded with zero"
    input Poly p;
    output Poly d;
  algorithm
    d.scale := p.scale;
    d.c := zeros(3);
    for k in 1:2 loop
      d.c[k] := k*p.c[k + 1];
    end for;
  end derivative;
  Poly q(c = {1, 2, 3}, scale = 2);
  Poly dq;
  Real y, dy, y2;
equation
  y = eval(q, time);
  dq = derivative(q);
  dy = eval(dq, time);
  y2 = eval(Poly(c = {time, 0, 1}, scale = 1), 2);
end M;
)mo",
                                     "M", "fields.mo");
  EXPECT_GE(callNodes(c->model), 2u);
  TableSink t = testing::runModel(c->model, 1.0, 0.25);
  ASSERT_EQ(t.times().size(), 5u);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    EXPECT_NEAR(t.column("y")[i], 2 * (1 + 2 * s + 3 * s * s), 1e-12) << s;
    EXPECT_EQ(t.column("dq.c[1]")[i], 2.0);
    EXPECT_EQ(t.column("dq.c[2]")[i], 6.0);
    EXPECT_EQ(t.column("dq.c[3]")[i], 0.0);
    EXPECT_EQ(t.column("dq.scale")[i], 2.0);
    EXPECT_NEAR(t.column("dy")[i], 2 * (2 + 6 * s), 1e-12) << s;
    EXPECT_NEAR(t.column("y2")[i], s + 4, 1e-12) << s;
  }
}

// An array field of a record whose size is not known is an error at its size.
TEST(RecordPrograms, AnArrayFieldOfUnknownSizeIsAnError) {
  testing::expectModelError(R"mo(model M
  record V
    Real c[:];
  end V;
  function f
    input V v;
    output Real y;
  algorithm
    y := v.c[1];
  end f;
  Real y = f(V(c = {time}));
end M;
)mo",
                            "M", 3, 12, "is ':'");
}

}  // namespace
}  // namespace pneumo
