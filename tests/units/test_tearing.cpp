// Tearing of algebraic loops: hand-made blocks with a known minimal number
// of tearing variables, explicit solvability, the validity check itself, and
// the loops of compiled models (an inline linear system, a resistor bridge,
// two orifices in series with an algebraic middle node) with every block's
// inner equations in a valid order.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/tearing.h"
#include "tests/support/volume_chain.h"

namespace pneumo::structure {
namespace {

using pneumo::testing::volumeChain;

using sym::Ex;
using sym::Op;
using sym::SymbolId;

// A block over the symbols 1..n, built by hand.
struct Block {
  sym::Graph g;
  std::vector<Ex> residuals;
  std::vector<SymbolId> unknowns;
  Ex x(int i) { return g.symbol(static_cast<SymbolId>(i + 1)); }
  Ex c(double v) { return g.constant(v); }
  explicit Block(int n) {
    for (int i = 0; i < n; ++i) unknowns.push_back(static_cast<SymbolId>(i + 1));
  }
  Tearing tear() { return tearBlock(g, residuals, unknowns); }
  std::string check(const Tearing& t) { return checkTearing(g, residuals, unknowns, t); }
};

TEST(Tearing, LinearCycleNeedsOneTearingVariable) {
  // x0 = 2 x1, x1 = x2 + 1, x2 = 0.5 x0 + 3.
  Block b(3);
  b.residuals = {b.g.sub(b.x(0), b.g.mul(b.c(2), b.x(1))), b.g.sub(b.x(1), b.g.add(b.x(2), b.c(1))),
                 b.g.sub(b.x(2), b.g.add(b.g.mul(b.c(0.5), b.x(0)), b.c(3)))};
  Tearing t = b.tear();
  EXPECT_EQ(t.tearVariables.size(), 1u);
  EXPECT_EQ(t.residualEquations.size(), 1u);
  EXPECT_EQ(t.inner.size(), 2u);
  EXPECT_EQ(b.check(t), "");
}

TEST(Tearing, MostFrequentVariableIsTorn) {
  // x0 appears in every equation: tearing it makes all others explicit.
  Block b(4);
  b.residuals = {b.g.sub(b.x(1), b.g.make(Op::Sin, b.x(0))),
                 b.g.sub(b.x(2), b.g.mul(b.x(0), b.x(1))), b.g.sub(b.x(3), b.g.add(b.x(0), b.x(2))),
                 b.g.sub(b.x(0), b.g.mul(b.c(0.1), b.x(3)))};
  Tearing t = b.tear();
  ASSERT_EQ(t.tearVariables.size(), 1u);
  EXPECT_EQ(t.tearVariables[0], 0);
  // x1 from equation 0 and x3 from equation 3 (both have one unknown left), then x2.
  EXPECT_EQ(t.residualEquations, std::vector<int>{2});
  std::vector<std::pair<int, int>> order = {{0, 1}, {3, 3}, {1, 2}};
  EXPECT_EQ(t.inner, order);
  EXPECT_EQ(b.check(t), "");
}

TEST(Tearing, NonLinearOccurrencesAreNotSolvedFor) {
  // x0 x1 = 1 cannot be solved explicitly for either; x0 + x1 = 3 can.
  Block b(2);
  b.residuals = {b.g.sub(b.g.mul(b.x(0), b.x(1)), b.c(1)),
                 b.g.sub(b.g.add(b.x(0), b.x(1)), b.c(3))};
  EXPECT_FALSE(solvableFor(b.g, b.residuals[0], b.unknowns[0], b.unknowns));
  EXPECT_TRUE(solvableFor(b.g, b.residuals[1], b.unknowns[0], b.unknowns));
  Tearing t = b.tear();
  EXPECT_EQ(t.tearVariables.size(), 1u);
  EXPECT_EQ(t.residualEquations, std::vector<int>{0});
  EXPECT_EQ(b.check(t), "");
}

TEST(Tearing, NothingSolvableTearsEverything) {
  // x0 x1 = 1 and x0^2 + x1^2 = 3.
  Block b(2);
  b.residuals = {b.g.sub(b.g.mul(b.x(0), b.x(1)), b.c(1)),
                 b.g.sub(b.g.add(b.g.mul(b.x(0), b.x(0)), b.g.mul(b.x(1), b.x(1))), b.c(3))};
  Tearing t = b.tear();
  EXPECT_EQ(t.tearVariables.size(), 2u);
  EXPECT_TRUE(t.inner.empty());
  EXPECT_EQ(b.check(t), "");
}

TEST(Tearing, SolvabilityRules) {
  Block b(2);
  sym::Graph& g = b.g;
  Ex p = g.symbol(100);  // a parameter: not an unknown of the block
  // p x0 + x1 = 0: solvable for x0 (coefficient p is known) and x1.
  Ex r = g.add(g.mul(p, b.x(0)), b.x(1));
  EXPECT_TRUE(solvableFor(g, r, b.unknowns[0], b.unknowns));
  EXPECT_TRUE(solvableFor(g, r, b.unknowns[1], b.unknowns));
  // x1 x0 = 1: the coefficient of x0 involves the unknown x1.
  EXPECT_FALSE(solvableFor(g, g.sub(g.mul(b.x(1), b.x(0)), b.c(1)), b.unknowns[0], b.unknowns));
  // x0 - floor(x0) = 0.5 has dr/dx0 = 1 but is not linear.
  EXPECT_FALSE(solvableFor(g, g.sub(g.sub(b.x(0), g.make(Op::Floor, b.x(0))), b.c(0.5)),
                           b.unknowns[0], b.unknowns));
  // x0 + (if x0 > 0 then 1 else 2) = x1 is not linear in x0 either.
  Ex branch = g.ifElse(g.make(Op::Gt, b.x(0), b.c(0)), b.c(1), b.c(2));
  EXPECT_FALSE(solvableFor(g, g.sub(g.add(b.x(0), branch), b.x(1)), b.unknowns[0], b.unknowns));
  // sin(x0) = x1 does not contain x0 linearly.
  EXPECT_FALSE(solvableFor(g, g.sub(g.make(Op::Sin, b.x(0)), b.x(1)), b.unknowns[0], b.unknowns));
  // An equation without x0.
  EXPECT_FALSE(solvableFor(g, g.sub(b.x(1), b.c(1)), b.unknowns[0], b.unknowns));
}

// P = i v and i = 2 P + 1 in P (x0) and i (x1), with v (symbol 100) known before the block and
// 0 at the start: solving the first equation for i would divide by v. Without a coefficient
// test the tearing does that (x0 torn, the first equation made explicit first); told that v's
// coefficient is zero at the start, it solves that equation for P instead, and a test that
// finds no such coefficient leaves the tearing as it was.
TEST(Tearing, CoefficientZeroAtTheStartIsNotDividedBy) {
  Block b(2);
  sym::Graph& g = b.g;
  const Ex v = g.symbol(100);
  b.residuals = {g.sub(b.x(0), g.mul(b.x(1), v)),
                 g.sub(b.x(1), g.add(g.mul(b.c(2), b.x(0)), b.c(1)))};
  auto dividesByV = [](const Tearing& t) {
    return std::find(t.inner.begin(), t.inner.end(), std::pair<int, int>{0, 1}) != t.inner.end();
  };
  const Tearing plain = b.tear();
  EXPECT_TRUE(dividesByV(plain));
  // The coefficient at v = 0 and every other symbol 1.
  const CoefficientTest zeroAtStart = [&g](Ex c) {
    const double value = g.evaluate(c, [](SymbolId s) { return s == 100 ? 0.0 : 1.0; });
    return value == 0.0;
  };
  const Tearing careful = tearBlock(g, b.residuals, b.unknowns, 0, zeroAtStart);
  EXPECT_FALSE(dividesByV(careful));
  EXPECT_EQ(careful.tearVariables.size(), 1u);
  EXPECT_EQ(b.check(careful), "");
  // With v = 1 at the start nothing is zero: the same tearing as without the test.
  const CoefficientTest neverZero = [&g](Ex c) {
    return g.evaluate(c, [](SymbolId) { return 1.0; }) == 0.0;
  };
  const Tearing same = tearBlock(g, b.residuals, b.unknowns, 0, neverZero);
  EXPECT_EQ(same.tearVariables, plain.tearVariables);
  EXPECT_EQ(same.residualEquations, plain.residualEquations);
  EXPECT_EQ(same.inner, plain.inner);
}

TEST(Tearing, CheckRejectsInvalidTearings) {
  Block b(3);
  b.residuals = {b.g.sub(b.x(0), b.g.mul(b.c(2), b.x(1))), b.g.sub(b.x(1), b.g.add(b.x(2), b.c(1))),
                 b.g.sub(b.x(2), b.g.add(b.g.mul(b.c(0.5), b.x(0)), b.c(3)))};
  // Equation 0 computes x0 from x1 before x1 is known.
  Tearing early{{2}, {2}, {{0, 0}, {1, 1}}};
  EXPECT_EQ(b.check(early), "inner equation 0 uses unknown 1 before it is computed");
  // Correct order.
  Tearing good{{2}, {2}, {{1, 1}, {0, 0}}};
  EXPECT_EQ(b.check(good), "");
  // An unknown left out.
  Tearing missing{{2}, {1, 2}, {{0, 0}}};
  EXPECT_EQ(b.check(missing), "inner equation 0 uses unknown 1 before it is computed");
  Tearing counts{{2, 1}, {2}, {{0, 0}}};
  EXPECT_EQ(b.check(counts), "equation 1 is used 0 times");
  // The residual does not depend on the tearing variable: the block is structurally singular.
  Block s(2);
  s.residuals = {s.g.sub(s.x(1), s.c(1)), s.g.sub(s.x(1), s.c(2))};
  Tearing singular{{0}, {1}, {{0, 1}}};
  EXPECT_EQ(s.check(singular),
            "the residual equations are structurally singular in the tearing variables (the block "
            "itself is structurally singular)");
}

TEST(Tearing, EmptyAndSingleBlocks) {
  Block one(1);
  one.residuals = {one.g.sub(one.x(0), one.c(1))};
  Tearing t = one.tear();
  EXPECT_TRUE(t.tearVariables.empty());
  EXPECT_EQ(t.inner.size(), 1u);
  EXPECT_EQ(one.check(t), "");
}

// --- Compiled models -------------------------------------------------------------

struct Compiled {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  std::unique_ptr<CompiledModel> model;
};

Compiled compileText(const std::string& text) {
  Compiled c;
  c.model = std::make_unique<CompiledModel>(
      compileStructure(flattenText(*c.sources, "loop.mo", text, LoadOptions{})));
  return c;
}

// Each torn block of m rebuilt from the flat equations (aliases and the explicitly
// solved variables outside the block substituted) and checked with checkTearing.
// The tearing variables must be IDA unknowns; the inner variables are solved
// explicitly (Eliminated) unless their coefficient varies.
void expectValidBlocks(CompiledModel& m) {
  sym::Graph& g = m.flat.graph;
  for (std::size_t k = 0; k < m.report.tornBlocks.size(); ++k) {
    SCOPED_TRACE("loop " + std::to_string(k + 1));
    const TornBlock& b = m.report.tornBlocks[k];
    std::vector<int> eqs, vars;
    for (const auto& [e, v] : b.inner) {
      eqs.push_back(e);
      vars.push_back(v);
    }
    eqs.insert(eqs.end(), b.residualEquations.begin(), b.residualEquations.end());
    vars.insert(vars.end(), b.tearVariables.begin(), b.tearVariables.end());
    ASSERT_EQ(static_cast<int>(eqs.size()), b.size);
    ASSERT_EQ(static_cast<int>(vars.size()), b.size);
    // The block's own variables stay symbols, and so do their aliases.
    std::unordered_set<int> inBlock(vars.begin(), vars.end());
    std::unordered_map<SymbolId, Ex> known;
    for (std::size_t v = 0; v < m.flat.variables.size(); ++v) {
      const VarInfo& info = m.varInfo[v];
      if ((info.role != VarRole::Alias && info.role != VarRole::Eliminated) ||
          inBlock.count(static_cast<int>(v)))
        continue;
      Ex value = m.outputExpr[v];
      if (info.role == VarRole::Alias && inBlock.count(info.aliasRoot)) {
        Ex root = g.symbol(flat::valueSymbol(info.aliasRoot));
        value = info.aliasSign > 0 ? root : g.neg(root);
      }
      known[flat::valueSymbol(v)] = value;
    }
    std::vector<Ex> residuals;
    std::vector<SymbolId> unknowns;
    for (int e : eqs)
      residuals.push_back(
          g.substitute(g.sub(m.flat.equations[e].lhs, m.flat.equations[e].rhs), known));
    // A loop solved in closed form leaves its tearing variable to the outputs as well.
    for (int v : b.tearVariables)
      EXPECT_EQ(m.varInfo[v].role, b.closedForm ? VarRole::Eliminated : VarRole::Unknown)
          << m.flat.variables[v].name;
    for (int v : vars) {
      EXPECT_TRUE(m.varInfo[v].role == VarRole::Unknown || m.varInfo[v].role == VarRole::Eliminated)
          << m.flat.variables[v].name;
      bool state = m.varInfo[v].unknown >= 0 && m.differential[m.varInfo[v].unknown];
      unknowns.push_back(state ? flat::derSymbol(v) : flat::valueSymbol(v));
    }
    // Local indices: inner pairs first, then residuals against tearing variables.
    Tearing t;
    int n = static_cast<int>(b.inner.size());
    for (int i = 0; i < n; ++i) t.inner.push_back({i, i});
    for (int i = n; i < b.size; ++i) {
      t.residualEquations.push_back(i);
      t.tearVariables.push_back(i);
    }
    EXPECT_EQ(checkTearing(g, residuals, unknowns, t), "");
  }
}

TEST(TearingCompiled, InlineLinearLoop) {
  Compiled c = compileText(R"mo(model Loop
  Real x, y, z;
equation
  x = 2*y + time;
  y = z - 1;
  z = 0.25*x + 3;
end Loop;
)mo");
  const StructureReport& r = c.model->report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  EXPECT_EQ(r.tornBlocks[0].size, 3);
  EXPECT_EQ(r.tornBlocks[0].tearVariables.size(), 1u);
  EXPECT_EQ(r.tornBlocks[0].inner.size(), 2u);
  ASSERT_EQ(r.blockTears.size(), r.blockSizes.size());
  int torn = 0;
  for (std::size_t k = 0; k < r.blockSizes.size(); ++k) {
    if (r.blockSizes[k] > 1) torn += r.blockTears[k];
    if (r.blockSizes[k] == 1) {
      EXPECT_EQ(r.blockTears[k], 0);
    }
  }
  EXPECT_EQ(torn, 1);
  // The loop is linear in its tearing variable with a constant slope: solved in closed form,
  // nothing is left for IDA.
  EXPECT_TRUE(r.tornBlocks[0].closedForm);
  EXPECT_EQ(r.daeSize, 0);
  expectValidBlocks(*c.model);
}

TEST(TearingCompiled, ResistorBridgeTearsToOnePotential) {
  // A Wheatstone bridge: with one node potential guessed, every current and
  // the other potential follow; Kirchhoff's law at the other node is the residual.
  Compiled c = compileText(R"mo(package E
  connector Pin
    Real v(unit = "V");
    flow Real i(unit = "A");
  end Pin;
  partial model OnePort
    Pin p;
    Pin n;
    Real v(unit = "V");
    Real i(unit = "A");
  equation
    v = p.v - n.v;
    0 = p.i + n.i;
    i = p.i;
  end OnePort;
  model Resistor
    extends OnePort;
    parameter Real R(unit = "Ohm") = 1;
  equation
    v = R*i;
  end Resistor;
  model Source
    extends OnePort;
    parameter Real V0(unit = "V") = 10;
  equation
    v = V0;
  end Source;
  model Ground
    Pin p;
  equation
    p.v = 0;
  end Ground;
end E;
model Bridge
  E.Source src;
  E.Ground gnd;
  E.Resistor r1(R = 1);
  E.Resistor r2(R = 2);
  E.Resistor r3(R = 3);
  E.Resistor r4(R = 4);
  E.Resistor r5(R = 5);
equation
  connect(src.n, gnd.p);
  connect(src.p, r1.p);
  connect(src.p, r3.p);
  connect(r1.n, r2.p);
  connect(r1.n, r5.p);
  connect(r3.n, r4.p);
  connect(r3.n, r5.n);
  connect(r2.n, gnd.p);
  connect(r4.n, gnd.p);
end Bridge;
)mo");
  const StructureReport& r = c.model->report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  EXPECT_EQ(r.tornBlocks[0].size, 12);
  EXPECT_EQ(r.tornBlocks[0].tearVariables.size(), 1u);
  EXPECT_EQ(r.tornBlocks[0].inner.size(), 11u);
  // Linear with constant coefficients: the guessed potential itself is solved in closed form.
  EXPECT_TRUE(r.tornBlocks[0].closedForm);
  EXPECT_EQ(r.eliminatedInLoops, 12);
  EXPECT_EQ(r.daeSize, 0);
  expectValidBlocks(*c.model);
}

TEST(TearingCompiled, TwoOrificesInSeriesTearTheMiddlePressure) {
  Compiled c = compileText(R"mo(model Series
  Pneumo.Sources.FixedPressure supply(p = 6e5);
  Pneumo.Restrictions.OrificeISO6358 o1(C = 4e-9);
  Pneumo.Restrictions.OrificeISO6358 o2(C = 2e-9);
  Pneumo.Sources.FixedPressure exhaust(p = 1e5);
equation
  connect(supply.port, o1.port_a);
  connect(o1.port_b, o2.port_a);
  connect(o2.port_b, exhaust.port);
end Series;
)mo");
  const StructureReport& r = c.model->report;
  ASSERT_EQ(r.tornBlocks.size(), 1u);
  const TornBlock& b = r.tornBlocks[0];
  ASSERT_EQ(b.tearVariables.size(), 1u);
  EXPECT_EQ(static_cast<int>(b.inner.size()), b.size - 1);
  // The middle node's pressure (under whichever name alias elimination kept).
  const std::string& name = c.model->flat.variables[b.tearVariables[0]].name;
  EXPECT_TRUE(name == "o1.port_b.p" || name == "o2.port_a.p") << name;
  expectValidBlocks(*c.model);
}

// Two-port volumes: no loop, and IDA gets the n pressures alone, as the hand-written program
// (bench/handwritten/chain_handwritten.cpp) has them, with its tridiagonal Jacobian.
TEST(TearingCompiled, TwoPortVolumeChainHasNoLoopAndOnlyThePressures) {
  for (int n : {1, 8, 32}) {
    SCOPED_TRACE(n);
    Compiled c = compileText(volumeChain(n, true));
    const StructureReport& r = c.model->report;
    EXPECT_TRUE(r.tornBlocks.empty());
    EXPECT_EQ(r.daeSize, n);
    EXPECT_EQ(r.jacobianNonZeros, 3 * n - 2);
    expectValidBlocks(*c.model);
  }
}

// The tearing variables each inner variable of block b depends on, through the inner equations
// before it, computed from the flat equations (independently of tearing.cpp's bookkeeping).
std::size_t largestFill(CompiledModel& m, const TornBlock& b) {
  std::unordered_map<int, std::set<int>> deps;
  for (int t : b.tearVariables) deps[t] = {t};
  std::size_t largest = 0;
  for (const auto& [e, v] : b.inner) {
    std::set<int> mine;
    const flat::Equation& eq = m.flat.equations[e];
    for (SymbolId s : m.flat.graph.symbols(m.flat.graph.sub(eq.lhs, eq.rhs))) {
      if (!flat::isVarSymbol(s)) continue;
      auto it = deps.find(static_cast<int>(flat::varOfSymbol(s)));
      if (it != deps.end() && it->first != v) mine.insert(it->second.begin(), it->second.end());
    }
    largest = std::max(largest, mine.size());
    deps[v] = std::move(mine);
  }
  return largest;
}

// Torn plainly, the chain's mixed enthalpies follow each other from one end to the other, so
// every residual references every tearing variable (a Jacobian growing with n^2: 2850 entries
// at n = 50, 41400 at n = 200). Up to a few volumes that is still smaller than the loop itself;
// beyond, the loop is torn again with each inner variable from at most 4 tearing variables:
// more of them, but a banded Jacobian that grows linearly, and fewer unknowns than the whole
// loop (7n + 1).
TEST(TearingCompiled, StreamChainLoopIsTornWithBoundedFill) {
  Compiled few = compileText(volumeChain(8));
  ASSERT_EQ(few.model->report.tornBlocks.size(), 1u);
  EXPECT_TRUE(few.model->report.tornBlocks[0].torn);
  EXPECT_EQ(few.model->report.tornBlocks[0].maxFill, 0);
  EXPECT_EQ(few.model->report.daeSize, 8 + 9);
  expectValidBlocks(*few.model);
  Compiled small = compileText(volumeChain(32));
  Compiled large = compileText(volumeChain(64));
  for (const Compiled* c : {&small, &large}) {
    const StructureReport& r = c->model->report;
    ASSERT_EQ(r.tornBlocks.size(), 1u);
    EXPECT_TRUE(r.tornBlocks[0].torn);
    EXPECT_EQ(r.tornBlocks[0].maxFill, 4);
    EXPECT_LE(largestFill(*c->model, r.tornBlocks[0]), 4u);
    expectValidBlocks(*c->model);
  }
  EXPECT_LT(small.model->report.daeSize, 4 * 32);
  EXPECT_LT(large.model->report.daeSize, 4 * 64);
  EXPECT_LT(large.model->report.jacobianNonZeros, 2.1 * small.model->report.jacobianNonZeros);
}

// The knee rig's valve loop with the valve paths reading the stream temperature (26 equations:
// the valves' flows and upstream temperatures through the stream mixing at their ports) is torn
// to 6 variables for IDA (10 before redundant tearing variables were dropped).
TEST(TearingCompiled, KneeRigValveLoopIsTorn) {
  lang::SourceManager sources;
  LoadOptions load;
  load.libraryPaths = {std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig"};
  CompiledModel m = compileStructure(flattenText(sources, "streams.mo",
                                                 "model Streams\n"
                                                 "  KneeRig rig(streamTemperature = true);\n"
                                                 "equation\n"
                                                 "  rig.u_flexor = 7;\n"
                                                 "  rig.u_extensor = 5;\n"
                                                 "end Streams;\n",
                                                 load));
  ASSERT_EQ(m.report.tornBlocks.size(), 1u);
  EXPECT_TRUE(m.report.tornBlocks[0].torn);
  EXPECT_EQ(m.report.tornBlocks[0].size, 26);
  EXPECT_EQ(m.report.tornBlocks[0].tearVariables.size(), 6u);
  EXPECT_EQ(m.report.eliminatedInLoops, 20);
  EXPECT_EQ(m.report.daeSize, 18);
  expectValidBlocks(m);
}

// With its isothermal muscles (the default) the rig's valve paths take their upstream
// temperature from the supply and the muscles: the flows leave the loop, and what remains are
// the two linear loops of the enthalpies mixed at the valves' ports (4 equations, one tearing
// variable each), which no state reads: they are solved in closed form, and IDA has the 12
// states of the hand-written program.
TEST(TearingCompiled, IsothermalKneeRigKeepsOnlyTheEnthalpyLoops) {
  lang::SourceManager sources;
  CompiledModel m = compileStructure(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig/KneeRigOpenLoop.mo", {}));
  ASSERT_EQ(m.report.tornBlocks.size(), 2u);
  for (const TornBlock& b : m.report.tornBlocks) {
    EXPECT_TRUE(b.torn);
    EXPECT_TRUE(b.closedForm);
    EXPECT_EQ(b.size, 4);
    EXPECT_EQ(b.tearVariables.size(), 1u);
  }
  EXPECT_EQ(m.report.daeSize, 12);
  expectValidBlocks(m);
}

TEST(TearingCompiled, ExamplesHaveValidBlocks) {
  for (const char* file :
       {"tank/TankCharge.mo", "mechanics/MassSpringDamper.mo", "control/FirstOrderLag.mo"}) {
    SCOPED_TRACE(file);
    lang::SourceManager sources;
    CompiledModel m = compileStructure(
        flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/examples/" + file, {}));
    EXPECT_EQ(m.report.blockTears.size(), m.report.blockSizes.size());
    expectValidBlocks(m);
  }
}

}  // namespace
}  // namespace pneumo::structure
