// Flattening tests on inline models: modifier precedence, names, parameter evaluation,
// structural if-equations, connection sets, package constants, enumerations, declaration
// equations, the experiment annotation and the flat text (`pneumo flatten`).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

// A flat model with the sources its locations point into.
struct Flat {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  flat::Model model;

  const flat::Variable& var(const std::string& name) const {
    int i = model.find(name);
    if (i < 0) throw std::out_of_range("no variable '" + name + "'");
    return model.variables[i];
  }
  bool has(const std::string& name) const { return model.find(name) >= 0; }

  std::string text(sym::Ex e) const {
    return model.graph.toString(e, [this](sym::SymbolId s) { return model.symbolName(s); });
  }

  // Value of a constant expression (attributes given as numbers).
  double number(sym::Ex e) const {
    double v = 0.0;
    if (!model.graph.isConst(e, &v)) throw std::logic_error("not a constant: " + text(e));
    return v;
  }

  // Value of a parameter or constant from its binding, following other parameters.
  double value(const std::string& name) const { return valueOf(var(name)); }
  double valueOf(const flat::Variable& v) const {
    if (!v.binding) throw std::logic_error("'" + v.name + "' has no binding");
    return model.graph.evaluate(*v.binding, [this](sym::SymbolId s) {
      if (s == flat::kTimeSymbol || flat::isDerSymbol(s)) throw std::logic_error("not a parameter");
      return valueOf(model.variables[flat::varOfSymbol(s)]);
    });
  }
  // Value of an expression given values of named variables and time.
  double evaluate(sym::Ex e, const std::map<std::string, double>& values, double time = 0) const {
    return model.graph.evaluate(e, [&](sym::SymbolId s) {
      if (s == flat::kTimeSymbol) return time;
      std::string n = model.symbolName(s);
      auto it = values.find(n);
      if (it == values.end()) throw std::out_of_range("no value for '" + n + "'");
      return it->second;
    });
  }

  // "lhs = rhs" of every equation (optionally only those of one kind).
  std::vector<std::string> equations(const std::string* kind = nullptr) const {
    std::vector<std::string> out;
    for (const flat::Equation& eq : model.equations) {
      if (kind && eq.kind != *kind) continue;
      out.push_back(text(eq.lhs) + " = " + text(eq.rhs));
    }
    return out;
  }
  std::vector<const flat::Equation*> ofKind(const std::string& kind) const {
    std::vector<const flat::Equation*> out;
    for (const flat::Equation& eq : model.equations) {
      if (eq.kind == kind) out.push_back(&eq);
    }
    return out;
  }
  // Names of the variables an equation involves.
  std::set<std::string> names(const flat::Equation& eq) const {
    std::set<std::string> out;
    for (sym::Ex side : {eq.lhs, eq.rhs}) {
      for (sym::SymbolId s : model.graph.symbols(side)) out.insert(model.symbolName(s));
    }
    return out;
  }
};

std::unique_ptr<Flat> flatten(const std::string& text, bool library = false,
                              const std::string& modelName = "") {
  auto f = std::make_unique<Flat>();
  LoadOptions options;
  options.bundledLibrary = library;
  options.modelName = modelName;
  f->model = flattenText(*f->sources, "inline.mo", text, options);
  return f;
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const std::string& item : list) s += "\n  " + item;
  return s;
}

// ---------------------------------------------------------------- modifiers

const char* kNested =
    "model Inner\n"
    "  parameter Real k = 1;\n"
    "  Real x(start = 1);\n"
    "end Inner;\n"
    "model Mid\n"
    "  Inner i(k = 2, x(start = 2));\n"
    "  Inner j;\n"
    "end Mid;\n";

TEST(FlattenModifiers, OuterBeatsInner) {
  auto f = flatten(std::string(kNested) +
                   "model Top\n"
                   "  Mid m(i(k = 3));\n"
                   "  Mid n;\n"
                   "end Top;\n");
  EXPECT_EQ(f->value("m.i.k"), 3.0);  // outer modifier over Mid's i(k = 2)
  EXPECT_EQ(f->value("n.i.k"), 2.0);  // Mid's modifier over Inner's default
  EXPECT_EQ(f->value("m.j.k"), 1.0);  // the declaration's own value
  // A sibling modification of i survives the outer one.
  EXPECT_EQ(f->number(*f->var("m.i.x").start), 2.0);
  EXPECT_EQ(f->number(*f->var("m.j.x").start), 1.0);
}

TEST(FlattenModifiers, NestedAndDottedModifiersAreTheSame) {
  auto f = flatten(std::string(kNested) +
                   "model Top\n"
                   "  Mid a(i(k = 4, x(start = 5)));\n"
                   "  Mid b(i.k = 4, i.x.start = 5);\n"
                   "  Mid c(i(k = 4), i.x(start = 5));\n"
                   "end Top;\n");
  for (const char* m : {"a", "b", "c"}) {
    EXPECT_EQ(f->value(std::string(m) + ".i.k"), 4.0) << m;
    EXPECT_EQ(f->number(*f->var(std::string(m) + ".i.x").start), 5.0) << m;
    EXPECT_EQ(f->value(std::string(m) + ".j.k"), 1.0) << m;
  }
}

TEST(FlattenModifiers, ExtendsModifierAndOuterModifier) {
  auto f = flatten(
      "model Base\n"
      "  parameter Real k = 1;\n"
      "  parameter Real g = 10;\n"
      "end Base;\n"
      "model Derived\n"
      "  extends Base(k = 5);\n"
      "end Derived;\n"
      "model Top\n"
      "  Derived d1;\n"
      "  Derived d2(k = 7);\n"
      "  Derived d3(g = 3);\n"
      "end Top;\n");
  EXPECT_EQ(f->value("d1.k"), 5.0);  // extends modifier over the base's value
  EXPECT_EQ(f->value("d1.g"), 10.0);
  EXPECT_EQ(f->value("d2.k"), 7.0);  // the component's modifier over the extends modifier
  EXPECT_EQ(f->value("d3.k"), 5.0);
  EXPECT_EQ(f->value("d3.g"), 3.0);
}

TEST(FlattenModifiers, LibraryExtendsModifier) {
  // Pneumo.Sources.Atmosphere = FixedPressure(p = 101325).
  auto f = flatten(
      "model Top\n"
      "  Pneumo.Sources.Atmosphere air;\n"
      "  Pneumo.Sources.Atmosphere high(p = 2e5);\n"
      "  Pneumo.Sources.FixedPressure supply;\n"
      "  Pneumo.Chambers.Volume tank(p_start = 3e5);\n"
      "end Top;\n",
      true);
  EXPECT_EQ(f->value("air.p"), 101325.0);
  EXPECT_EQ(f->value("high.p"), 2e5);
  EXPECT_EQ(f->value("supply.p"), 6e5);
  // The state's start value refers to the modified parameter.
  EXPECT_EQ(f->text(*f->var("tank.p").start), "tank.p_start");
  EXPECT_EQ(f->value("tank.p_start"), 3e5);
  EXPECT_TRUE(f->var("tank.p").fixed.value_or(false));
}

TEST(FlattenModifiers, ShortTypeAttributesMergeOuterFirst) {
  auto f = flatten(
      "type Pressure = Real(unit = \"Pa\", min = 0, nominal = 1e5, displayUnit = \"bar\");\n"
      "type HighPressure = Pressure(min = 1e5);\n"
      "model Top\n"
      "  Pressure p(nominal = 2e5);\n"
      "  HighPressure q(start = 3e5);\n"
      "  parameter Pressure p0 = 4e5 \"reference\";\n"
      "end Top;\n");
  const flat::Variable& p = f->var("p");
  EXPECT_EQ(p.unit, "Pa");
  EXPECT_EQ(p.displayUnit, "bar");
  EXPECT_EQ(f->number(*p.nominal), 2e5);
  EXPECT_EQ(f->number(*p.min), 0.0);
  const flat::Variable& q = f->var("q");
  EXPECT_EQ(f->number(*q.min), 1e5);
  EXPECT_EQ(f->number(*q.nominal), 1e5);
  EXPECT_EQ(f->number(*q.start), 3e5);
  EXPECT_EQ(q.unit, "Pa");
  EXPECT_EQ(f->var("p0").variability, flat::Variability::Parameter);
  EXPECT_EQ(f->var("p0").description, "reference");
  EXPECT_EQ(f->value("p0"), 4e5);
}

// ---------------------------------------------------------------- names

TEST(FlattenNames, DottedNamesThroughThreeLevels) {
  auto f = flatten(
      "model C\n"
      "  Real v;\n"
      "  parameter Real w = 2;\n"
      "equation\n"
      "  v = w*time;\n"
      "end C;\n"
      "model B C c; end B;\n"
      "model A B b; end A;\n"
      "model Top\n"
      "  A a;\n"
      "  Real z;\n"
      "equation\n"
      "  z = a.b.c.v + a.b.c.w;\n"
      "end Top;\n");
  EXPECT_TRUE(f->has("a.b.c.v"));
  EXPECT_TRUE(f->has("a.b.c.w"));
  std::vector<std::string> eqs = f->equations();
  EXPECT_TRUE(contains(eqs, "a.b.c.v = a.b.c.w*time")) << joined(eqs);
  EXPECT_TRUE(contains(eqs, "z = a.b.c.v + a.b.c.w")) << joined(eqs);
  // Each equation records the instance it came from.
  for (const flat::Equation& eq : f->model.equations) {
    if (f->text(eq.lhs) == "a.b.c.v") {
      EXPECT_EQ(eq.origin, "a.b.c");
    }
    if (f->text(eq.lhs) == "z") {
      EXPECT_EQ(eq.origin, "");
    }
  }
  EXPECT_EQ(f->model.name, "Top");
}

TEST(FlattenNames, ModelInsideAPackage) {
  auto f = flatten(
      "package Lib\n"
      "  model Part parameter Real k = 3; Real x; equation x = k; end Part;\n"
      "  model Sys Lib.Part p; Part q(k = 4); end Sys;\n"
      "end Lib;\n",
      false, "Lib.Sys");
  EXPECT_EQ(f->model.name, "Lib.Sys");
  EXPECT_EQ(f->value("p.k"), 3.0);
  EXPECT_EQ(f->value("q.k"), 4.0);
}

// ---------------------------------------------------------------- parameters

TEST(FlattenParameters, BindingsAreParameterExpressions) {
  const std::string text =
      "model Top\n"
      "  parameter Real a = 2;\n"
      "  parameter Real b = a*3;\n"
      "  parameter Real c = b + a;\n"
      "  parameter Real d(start = 7) \"no value: takes its start value\";\n"
      "  Real x(start = c, fixed = true);\n"
      "equation\n"
      "  der(x) = -b*x + d;\n"
      "end Top;\n";
  auto f = flatten(text);
  EXPECT_EQ(f->text(*f->var("b").binding), "3*a");
  EXPECT_EQ(f->value("b"), 6.0);
  EXPECT_EQ(f->value("c"), 8.0);
  EXPECT_EQ(f->value("d"), 7.0);
  EXPECT_FALSE(f->var("b").structural);
  // The same values at run time, and after an override of a.
  structure::CompiledModel cm = structure::compileStructure(std::move(f->model));
  std::map<std::string, double> values, changed;
  std::vector<double> base = sim::parameterValues(cm, {});
  std::vector<double> over = sim::parameterValues(cm, {{"a", 4.0}});
  for (std::size_t slot = 0; slot < base.size(); ++slot) {
    values[cm.flat.variables[cm.parameterVar[slot]].name] = base[slot];
    changed[cm.flat.variables[cm.parameterVar[slot]].name] = over[slot];
  }
  EXPECT_EQ(values["b"], 6.0);
  EXPECT_EQ(values["c"], 8.0);
  EXPECT_EQ(changed["b"], 12.0);
  EXPECT_EQ(changed["c"], 16.0);
  EXPECT_EQ(changed["d"], 7.0);
  sim::DaeRun dae(cm, over);
  ASSERT_EQ(dae.initialY().size(), 1u);
  EXPECT_EQ(dae.initialY()[0], 16.0);  // x(start = c)
}

TEST(FlattenParameters, StructuralIfEquationSelectsOneBranch) {
  auto f = flatten(
      "model Top\n"
      "  parameter Boolean fast = true;\n"
      "  parameter Integer m = 1;\n"
      "  parameter Integer mode = m + 1;\n"
      "  parameter Real unused = 5;\n"
      "  Real x(start = 0, fixed = true);\n"
      "  Real y;\n"
      "equation\n"
      "  if fast then\n"
      "    der(x) = 10;\n"
      "  else\n"
      "    der(x) = 1;\n"
      "  end if;\n"
      "  if mode == 1 then\n"
      "    y = 1;\n"
      "  elseif mode == 2 then\n"
      "    y = 2;\n"
      "  else\n"
      "    y = 3;\n"
      "  end if;\n"
      "end Top;\n");
  std::vector<std::string> eqs = f->equations();
  ASSERT_EQ(eqs.size(), 2u) << joined(eqs);
  EXPECT_EQ(eqs[0], "der(x) = 10");
  EXPECT_EQ(eqs[1], "y = 2");
  // The parameters that selected equations are marked structural (and cannot be --set).
  EXPECT_TRUE(f->var("fast").structural);
  EXPECT_TRUE(f->var("mode").structural);
  EXPECT_TRUE(f->var("m").structural);
  EXPECT_FALSE(f->var("unused").structural);
  EXPECT_EQ(f->var("fast").type, flat::BaseType::Boolean);
  EXPECT_EQ(f->var("mode").type, flat::BaseType::Integer);
}

TEST(FlattenParameters, StructuralIfEquationWithoutElseMayGiveNothing) {
  auto f = flatten(
      "model Top\n"
      "  parameter Boolean extra = false;\n"
      "  Real x;\n"
      "equation\n"
      "  x = 1;\n"
      "  if extra then\n"
      "    assert(x > 0, \"never checked\");\n"
      "  end if;\n"
      "end Top;\n");
  EXPECT_EQ(f->model.equations.size(), 1u);
  EXPECT_TRUE(f->model.assertions.empty());
}

TEST(FlattenParameters, IfExpressionOnABooleanParameterSelectsOneBranch) {
  auto f = flatten(
      "model Top\n"
      "  parameter Boolean useY = false;\n"
      "  parameter Real k = 2;\n"
      "  Real x;\n"
      "  Real y;\n"
      "  Real z;\n"
      "equation\n"
      "  y = 3;\n"
      "  x = if useY then y else k;\n"
      "  z = if k > 1 then x else 0;\n"
      "end Top;\n");
  ASSERT_EQ(f->model.equations.size(), 3u);
  // The Boolean switch picks its branch now: x no longer depends on y, and useY is structural.
  EXPECT_EQ(f->text(f->model.equations[1].rhs), "k");
  EXPECT_TRUE(f->var("useY").structural);
  // A condition on a Real parameter stays in the expression, so k can still be --set.
  EXPECT_NE(f->text(f->model.equations[2].rhs).find("if"), std::string::npos);
  EXPECT_FALSE(f->var("k").structural);
}

TEST(FlattenParameters, IfEquationWithAVariableConditionBecomesResiduals) {
  auto f = flatten(
      "model Top\n"
      "  Real x;\n"
      "  Real y;\n"
      "equation\n"
      "  if noEvent(time < 1) then\n"
      "    x = 1;\n"
      "    y = x;\n"
      "  else\n"
      "    x = 2;\n"
      "    y = 2*x;\n"
      "  end if;\n"
      "end Top;\n");
  ASSERT_EQ(f->model.equations.size(), 2u);
  const flat::Equation& first = f->model.equations[0];
  sym::Ex r = f->model.graph.sub(first.lhs, first.rhs);
  // Residual x - 1 before t = 1, x - 2 after.
  EXPECT_EQ(f->evaluate(r, {{"x", 1.0}, {"y", 0.0}}, 0.5), 0.0);
  EXPECT_EQ(f->evaluate(r, {{"x", 1.0}, {"y", 0.0}}, 2.0), -1.0);
  const flat::Equation& second = f->model.equations[1];
  sym::Ex r2 = f->model.graph.sub(second.lhs, second.rhs);
  EXPECT_EQ(f->evaluate(r2, {{"x", 2.0}, {"y", 4.0}}, 2.0), 0.0);
  EXPECT_EQ(f->evaluate(r2, {{"x", 2.0}, {"y", 4.0}}, 0.5), 2.0);
}

TEST(FlattenEvents, RelationOutsideNoEventBecomesAnEventRelation) {
  auto f = flatten(
      "model Top\n"
      "  Real x;\n"
      "  Boolean high = x > 0.5;\n"
      "equation\n"
      "  der(x) = if x > 0.5 then -1 else noEvent(if x < 0.2 then 2 else 1);\n"
      "end Top;\n");
  // x > 0.5 appears twice but is one relation; x < 0.2 is inside noEvent.
  ASSERT_EQ(f->model.relations.size(), 1u);
  EXPECT_EQ(f->model.relations[0].op, sym::Op::Gt);
}

TEST(FlattenEvents, WhenClauseWithElsewhenAndReinit) {
  auto f = flatten(
      "model Top\n"
      "  Real h(start = 1);\n"
      "  Real v;\n"
      "  Integer n(start = 0);\n"
      "equation\n"
      "  der(h) = v;\n"
      "  der(v) = -9.81;\n"
      "  when h < 0 then\n"
      "    reinit(v, -0.8*pre(v));\n"
      "    n = pre(n) + 1;\n"
      "  elsewhen sample(0, 0.1) then\n"
      "    n = pre(n);\n"
      "  end when;\n"
      "end Top;\n");
  ASSERT_EQ(f->model.whenClauses.size(), 1u);
  const flat::WhenClause& w = f->model.whenClauses[0];
  ASSERT_EQ(w.branches.size(), 2u);
  EXPECT_EQ(w.branches[0].actions.size(), 2u);
  EXPECT_EQ(w.branches[0].actions[0].kind, flat::WhenAction::Kind::Reinit);
  EXPECT_EQ(w.branches[0].actions[1].kind, flat::WhenAction::Kind::Assign);
  EXPECT_EQ(f->model.samples.size(), 1u);
  EXPECT_EQ(f->model.relations.size(), 1u);
}

// ---------------------------------------------------------------- connections

const char* kPins =
    "connector Pin\n"
    "  Real v;\n"
    "  flow Real i;\n"
    "end Pin;\n"
    "model Node Pin p; end Node;\n"
    "model Sub\n"
    "  Pin p;\n"
    "  Node n;\n"
    "equation\n"
    "  connect(p, n.p);\n"
    "end Sub;\n";

TEST(FlattenConnections, ThreeWayConnectGivesEqualPotentialsAndOneFlowSum) {
  auto f = flatten(std::string(kPins) +
                   "model Top\n"
                   "  Node a;\n"
                   "  Node b;\n"
                   "  Node c;\n"
                   "  Node d;\n"
                   "equation\n"
                   "  connect(a.p, b.p);\n"
                   "  connect(b.p, c.p);\n"
                   "end Top;\n");
  std::vector<const flat::Equation*> connect = f->ofKind("connect");
  ASSERT_EQ(connect.size(), 3u);
  int potentials = 0, flows = 0;
  std::set<std::string> potentialNames;
  for (const flat::Equation* eq : connect) {
    std::set<std::string> n = f->names(*eq);
    if (n.count("a.p.i")) {
      ++flows;
      EXPECT_EQ(n, (std::set<std::string>{"a.p.i", "b.p.i", "c.p.i"}));
      // Each flow enters with coefficient +1: residual at i = (1, 2, 4) is 7.
      sym::Ex r = f->model.graph.sub(eq->lhs, eq->rhs);
      EXPECT_EQ(f->evaluate(r, {{"a.p.i", 1}, {"b.p.i", 2}, {"c.p.i", 4}}), 7.0);
    } else {
      ++potentials;
      EXPECT_EQ(n.size(), 2u);
      EXPECT_TRUE(f->text(eq->rhs) != f->text(eq->lhs));
      potentialNames.insert(n.begin(), n.end());
      sym::Ex r = f->model.graph.sub(eq->lhs, eq->rhs);
      std::map<std::string, double> same = {{"a.p.v", 3}, {"b.p.v", 3}, {"c.p.v", 3}};
      EXPECT_EQ(f->evaluate(r, same), 0.0);
    }
  }
  EXPECT_EQ(potentials, 2);
  EXPECT_EQ(flows, 1);
  EXPECT_EQ(potentialNames, (std::set<std::string>{"a.p.v", "b.p.v", "c.p.v"}));
  // The unconnected flow is zero; its potential gets no equation.
  std::vector<const flat::Equation*> zero = f->ofKind("unconnected flow");
  ASSERT_EQ(zero.size(), 1u);
  EXPECT_EQ(f->text(zero[0]->lhs), "d.p.i");
  EXPECT_EQ(f->text(zero[0]->rhs), "0");
  EXPECT_EQ(zero[0]->origin, "d");
  for (const flat::Equation& eq : f->model.equations) {
    EXPECT_EQ(f->names(eq).count("d.p.v"), 0u) << f->text(eq.lhs) << " = " << f->text(eq.rhs);
  }
}

TEST(FlattenConnections, OutsideConnectorFlowsEnterWithMinus) {
  auto f = flatten(std::string(kPins) +
                   "model Top\n"
                   "  Sub s;\n"
                   "  Node e;\n"
                   "equation\n"
                   "  connect(s.p, e.p);\n"
                   "end Top;\n");
  std::vector<std::string> flows;
  for (const flat::Equation* eq : f->ofKind("connect")) {
    if (f->names(*eq).count("s.p.i")) flows.push_back(f->text(eq->lhs) + " = " + f->text(eq->rhs));
  }
  // Inside Sub, s.p is an outside connector; at the top it is an inside one.
  EXPECT_TRUE(contains(flows, "s.n.p.i - s.p.i = 0")) << joined(flows);
  EXPECT_TRUE(contains(flows, "s.p.i + e.p.i = 0")) << joined(flows);
  EXPECT_EQ(flows.size(), 2u);
  // The potentials of both levels form one set.
  std::set<std::string> potentials;
  for (const flat::Equation* eq : f->ofKind("connect")) {
    std::set<std::string> n = f->names(*eq);
    if (!n.count("s.p.i") && !n.count("e.p.i")) potentials.insert(n.begin(), n.end());
  }
  EXPECT_EQ(potentials, (std::set<std::string>{"s.p.v", "e.p.v", "s.n.p.v"}));
  EXPECT_TRUE(f->ofKind("unconnected flow").empty());
}

// Connection sets are sets (Modelica 3.6, 9.2): connect(p, p) adds no member, so it changes no
// equation; it is reported as a warning (the MSL has such zero-length lines).
TEST(FlattenConnections, ConnectorJoinedToItselfAddsNothingAndWarns) {
  auto f = flatten(std::string(kPins) +
                   "model Looped\n"
                   "  Pin p;\n"
                   "  Node n;\n"
                   "equation\n"
                   "  connect(p, n.p);\n"
                   "  connect(p, p);\n"
                   "end Looped;\n"
                   "model Top\n"
                   "  Looped s;\n"
                   "  Node e;\n"
                   "  Node d;\n"
                   "equation\n"
                   "  connect(s.p, e.p);\n"
                   "  connect(d.p, d.p);\n"
                   "end Top;\n");
  std::vector<std::string> connects;
  for (const flat::Equation* eq : f->ofKind("connect"))
    connects.push_back(f->text(eq->lhs) + " = " + f->text(eq->rhs));
  // As without the self-connections: s.p's two flow sums and one potential set of three.
  EXPECT_TRUE(contains(connects, "s.n.p.i - s.p.i = 0")) << joined(connects);
  EXPECT_TRUE(contains(connects, "s.p.i + e.p.i = 0")) << joined(connects);
  EXPECT_EQ(connects.size(), 4u) << joined(connects);
  // d.p stays unconnected: its flow is zero.
  std::vector<const flat::Equation*> zero = f->ofKind("unconnected flow");
  ASSERT_EQ(zero.size(), 1u);
  EXPECT_EQ(f->text(zero[0]->lhs), "d.p.i");
  ASSERT_EQ(f->model.warnings.size(), 2u);
  EXPECT_EQ(f->model.warnings[0].message,
            "connect(d.p, d.p) joins 'd.p' to itself; it adds no equation and is ignored");
  EXPECT_EQ(f->model.warnings[1].message,
            "connect(p, p) joins 'p' to itself; it adds no equation and is ignored");
  EXPECT_EQ(f->model.warnings[1].loc.line, 17u);
}

TEST(FlattenConnections, ConnectedModelIsBalanced) {
  // Two volumes through an orifice: the connection equations close the system.
  auto f = flatten(
      "model Top\n"
      "  Pneumo.Chambers.Volume v1(p_start = 2e5);\n"
      "  Pneumo.Chambers.Volume v2;\n"
      "  Pneumo.Restrictions.OrificeISO6358 o;\n"
      "equation\n"
      "  connect(v1.ports[1], o.port_a);\n"
      "  connect(o.port_b, v2.ports[1]);\n"
      "end Top;\n",
      true);
  structure::CompiledModel cm = structure::compileStructure(std::move(f->model));
  EXPECT_EQ(cm.report.variables, cm.report.equations);
  EXPECT_EQ(cm.report.states, 2);
}

// ---------------------------------------------------------------- constants

TEST(FlattenConstants, PackageConstantsAndEnumerationLiterals) {
  auto f = flatten(
      "package P \"constants\"\n"
      "  constant Real c = 2;\n"
      "  constant Real d = c*3;\n"
      "  type Mode = enumeration(Off, Slow, Fast);\n"
      "  package Inner\n"
      "    constant Real e = P.d + 1;\n"
      "  end Inner;\n"
      "end P;\n"
      "model Top\n"
      "  parameter P.Mode mode = P.Mode.Fast;\n"
      "  parameter Real k = P.d;\n"
      "  parameter Real j = P.Inner.e;\n"
      "  Real x;\n"
      "equation\n"
      "  x = if mode == P.Mode.Fast then k else P.c;\n"
      "end Top;\n");
  // Constants are folded into numbers.
  EXPECT_EQ(f->text(*f->var("k").binding), "6");
  EXPECT_EQ(f->text(*f->var("j").binding), "7");
  // Enumeration literals are their 1-based positions, typed by the enumeration.
  const flat::Variable& mode = f->var("mode");
  EXPECT_EQ(mode.type, flat::BaseType::Enumeration);
  EXPECT_EQ(mode.enumName, "P.Mode");
  EXPECT_EQ(f->value("mode"), 3.0);
  ASSERT_EQ(f->model.equations.size(), 1u);
  EXPECT_EQ(f->text(f->model.equations[0].rhs), "if 3 == mode then k else 2");
  // Package constants are not variables of the model.
  EXPECT_FALSE(f->has("P.c"));
  EXPECT_FALSE(f->has("c"));
}

TEST(FlattenConstants, LibraryConstantsAndEnumerations) {
  auto f = flatten(
      "model Top\n"
      "  parameter Real cp = Pneumo.Media.Air.cp;\n"
      "  parameter Real cv = Pneumo.Media.Air.cv;\n"
      "  parameter Pneumo.Types.Thermo t = Pneumo.Types.Thermo.Adiabatic;\n"
      "  Pneumo.Chambers.Volume tank;\n"
      "end Top;\n",
      true);
  EXPECT_NEAR(f->value("cp"), 1004.675, 1e-9);
  EXPECT_NEAR(f->value("cv"), 717.625, 1e-9);
  EXPECT_EQ(f->value("t"), 2.0);
  EXPECT_EQ(f->var("t").enumName, "Pneumo.Types.Thermo");
  EXPECT_EQ(f->value("tank.thermo"), 1.0);  // Isothermal by default
  // R is folded into the chamber's equations.
  std::vector<std::string> eqs = f->equations();
  EXPECT_TRUE(contains(eqs, "tank.m = tank.p*tank.V_gas/(287.05*tank.T)")) << joined(eqs);
}

// ---------------------------------------------------------------- declarations

TEST(FlattenDeclarations, DeclarationEquations) {
  auto f = flatten(
      "model Part\n"
      "  parameter Real g = 3;\n"
      "  Real z = g*time \"declaration equation of a component\";\n"
      "end Part;\n"
      "model Top\n"
      "  parameter Real p = 3 \"a parameter value is no equation\";\n"
      "  Real y = 2*time;\n"
      "  Real w(start = 1) = y + 1;\n"
      "  Part part;\n"
      "end Top;\n");
  std::vector<const flat::Equation*> decl = f->ofKind("declaration");
  ASSERT_EQ(decl.size(), 3u);
  std::map<std::string, const flat::Equation*> byLhs;
  for (const flat::Equation* eq : decl) byLhs[f->text(eq->lhs)] = eq;
  ASSERT_EQ(byLhs.count("y"), 1u);
  EXPECT_EQ(f->text(byLhs["y"]->rhs), "2*time");
  EXPECT_EQ(byLhs["y"]->origin, "");
  ASSERT_EQ(byLhs.count("w"), 1u);
  EXPECT_EQ(f->evaluate(byLhs["w"]->rhs, {{"y", 2.0}}), 3.0);
  EXPECT_EQ(f->number(*f->var("w").start), 1.0);
  ASSERT_EQ(byLhs.count("part.z"), 1u);
  EXPECT_EQ(f->evaluate(byLhs["part.z"]->rhs, {{"part.g", 3.0}}, 2.0), 6.0);
  EXPECT_EQ(byLhs["part.z"]->origin, "part");
  EXPECT_EQ(f->model.equations.size(), 3u);
}

TEST(FlattenDeclarations, TopLevelInputsAreKnownFromOutside) {
  auto f = flatten(
      "block Gain\n"
      "  input Real u;\n"
      "  output Real y;\n"
      "  parameter Real k = 2;\n"
      "equation\n"
      "  y = k*u;\n"
      "end Gain;\n"
      "model Top\n"
      "  input Real u(start = 1);\n"
      "  Gain g;\n"
      "equation\n"
      "  g.u = u;\n"
      "end Top;\n");
  EXPECT_TRUE(f->var("u").topLevelInput);
  EXPECT_EQ(f->var("u").causality, flat::Causality::Input);
  EXPECT_FALSE(f->var("g.u").topLevelInput);
  EXPECT_EQ(f->var("g.y").causality, flat::Causality::Output);
}

// ---------------------------------------------------------------- experiment

TEST(FlattenExperiment, AnnotationBeforeTheEquations) {
  auto f = flatten(
      "model Top\n"
      "  Real x(start = 0, fixed = true);\n"
      "  annotation(experiment(StartTime = 0.5, StopTime = 2, Interval = 0.01,\n"
      "                        Tolerance = 1e-7));\n"
      "equation\n"
      "  der(x) = 1;\n"
      "end Top;\n");
  EXPECT_EQ(f->model.experiment.startTime, 0.5);
  EXPECT_EQ(f->model.experiment.stopTime, 2.0);
  EXPECT_EQ(f->model.experiment.interval, 0.01);
  EXPECT_EQ(f->model.experiment.tolerance, 1e-7);
}

// The usual Modelica layout, used by every example: the annotation closes the class.
TEST(FlattenExperiment, AnnotationAfterTheEquations) {
  auto f = flatten(
      "model Top\n"
      "  Real x(start = 0, fixed = true);\n"
      "equation\n"
      "  der(x) = 1;\n"
      "  annotation(experiment(StopTime = 5, Interval = 0.01, Tolerance = 1e-6));\n"
      "end Top;\n");
  EXPECT_EQ(f->model.experiment.stopTime, 5.0) << "experiment annotation ignored";
  EXPECT_EQ(f->model.experiment.interval, 0.01);
  EXPECT_EQ(f->model.experiment.tolerance, 1e-6);
}

// ---------------------------------------------------------------- flat text

TEST(FlattenText, ToTextListsDeclarationsAndEquations) {
  auto f = flatten(std::string(kPins) +
                   "type Voltage = Real(unit = \"V\", nominal = 10);\n"
                   "model Top\n"
                   "  parameter Real k(min = 0) = 2 \"gain\";\n"
                   "  constant Integer n = 3;\n"
                   "  Voltage u(start = 1, fixed = true);\n"
                   "  Real y = k*u;\n"
                   "  Node a;\n"
                   "  Node b;\n"
                   "  Node c;\n"
                   "equation\n"
                   "  der(u) = -u + n;\n"
                   "  a.p.v = u;\n"
                   "  connect(a.p, b.p);\n"
                   "end Top;\n");
  const std::string text = f->model.toText();
  for (const char* line :
       {"model Top\n", "  parameter Real k(min = 0) = 2 \"gain\";\n", "  constant Integer n = 3;\n",
        "  Real u(unit = \"V\", start = 1, fixed = true, nominal = 10);\n", "  Real y;\n",
        "  Real a.p.v;\n", "  flow Real a.p.i;\n", "equation\n", "  y = k*u;  // declaration\n",
        "  der(u) = 3 - u;\n", "  a.p.v = u;\n", "  a.p.v = b.p.v;  // connect\n",
        "  a.p.i + b.p.i = 0;  // connect\n", "  c.p.i = 0;  // unconnected flow, c\n",
        "end Top;\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << "missing line: " << line << "in:\n" << text;
  }
  // Declarations come before the equation section, equations in order.
  EXPECT_LT(text.find("  flow Real c.p.i;"), text.find("equation\n"));
  EXPECT_LT(text.find("  y = k*u;"), text.find("  der(u)"));
  EXPECT_LT(text.find("  der(u)"), text.find("  a.p.v = b.p.v;"));
}

}  // namespace
}  // namespace pneumo
