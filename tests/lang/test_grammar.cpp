// The grammar beyond the supported subset is read into the AST: class prefixes (operator,
// expandable, pure/impure, encapsulated, partial), class extends, der short classes,
// redeclare/replaceable/constrainedby, inner/outer, conditional components, import clauses,
// annotations, algorithm and external sections (kept as deferred constructs), the UTF-8
// byte-order mark, and Optimica's words as identifiers outside optimization classes.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "engine/lang/ast.h"
#include "engine/lang/parser.h"

namespace pneumo::lang {
namespace {

SourceManager& sources() {
  static SourceManager manager;
  return manager;
}

StoredDefinition parse(const std::string& text) {
  return parseFile(*sources().add("grammar.mo", text));
}

const ClassDef& nested(const ClassDef& cls, const std::string& name) {
  for (const ClassPtr& c : cls.classes) {
    if (c->name == name) return *c;
  }
  throw std::runtime_error("no class " + name);
}

TEST(Grammar, ByteOrderMarkIsSkipped) {
  StoredDefinition def = parse("\xEF\xBB\xBFmodel M\n  Real x;\nend M;\n");
  ASSERT_EQ(def.classes.size(), 1u);
  EXPECT_EQ(def.classes[0]->name, "M");
  EXPECT_EQ(def.classes[0]->loc.line, 1u);
  EXPECT_EQ(def.classes[0]->loc.col, 7u);
}

TEST(Grammar, OptimicaWordsAreIdentifiersOutsideOptimizationClasses) {
  StoredDefinition def = parse(R"mo(model M
  Real constraint;
  Real optimization;
equation
  constraint = 1;
  optimization = constraint;
end M;
optimization O(objective = x)
  Real x;
equation
  der(x) = 1;
constraint
  x <= 2;
end O;
)mo");
  const ClassDef& m = *def.classes[0];
  EXPECT_EQ(m.components[0].decls[0].name, "constraint");
  EXPECT_EQ(m.components[1].decls[0].name, "optimization");
  EXPECT_EQ(m.equations.size(), 2u);
  const ClassDef& o = *def.classes[1];
  EXPECT_EQ(o.restriction, Restriction::Optimization);
  EXPECT_EQ(o.equations.size(), 1u);
  EXPECT_EQ(o.constraints.size(), 1u);
  // A constraint section in a model is still read as one (the flattener refuses it there).
  StoredDefinition plain =
      parse("model P\n  Real x;\nequation\n  x = 1;\nconstraint\n  x <= 1;\nend P;\n");
  EXPECT_EQ(plain.classes[0]->equations.size(), 1u);
  EXPECT_EQ(plain.classes[0]->constraints.size(), 1u);
}

TEST(Grammar, ImportClauses) {
  StoredDefinition def = parse(R"mo(package P
  import A.B.C "qualified";
  import A.B.* annotation(x = 1);
  import M = A.B;
  import A.{D, E};
end P;
)mo");
  const std::vector<ImportClause>& imports = def.classes[0]->imports;
  ASSERT_EQ(imports.size(), 5u);
  EXPECT_EQ(imports[0].kind, ImportKind::Qualified);
  EXPECT_EQ(imports[0].alias, "C");
  EXPECT_EQ(imports[0].path, (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(imports[1].kind, ImportKind::Unqualified);
  EXPECT_EQ(imports[1].path, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(imports[2].kind, ImportKind::Renaming);
  EXPECT_EQ(imports[2].alias, "M");
  EXPECT_EQ(imports[2].path, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(imports[3].alias, "D");
  EXPECT_EQ(imports[4].path, (std::vector<std::string>{"A", "E"}));
  EXPECT_EQ(imports[0].loc.line, 2u);
  EXPECT_EQ(imports[0].loc.col, 3u);
}

TEST(Grammar, ClassPrefixesAndDeferredClasses) {
  StoredDefinition def = parse(R"mo(encapsulated package P
  expandable connector Bus
  end Bus;
  operator record Complex
    Real re;
    operator '+'
      function add
        input Complex a;
        output Complex c;
      algorithm
        c := a;
      end add;
    end '+';
  end Complex;
  pure function f
    input Real u;
    output Real y;
    external "C" y = f_c(u) annotation(Library = "m");
    annotation(Inline = true);
  end f;
  impure function g
    output Real y;
  end g;
  partial model Base
  end Base;
  function df = der(f, u);
  type E = enumeration(:);
end P;
)mo");
  const ClassDef& p = *def.classes[0];
  EXPECT_TRUE(p.encapsulated);
  EXPECT_TRUE(p.deferred.empty());
  const ClassDef& bus = nested(p, "Bus");
  EXPECT_TRUE(bus.expandable);
  // Expandable connectors are flattened (engine/flatten/expandable.cpp), not deferred.
  EXPECT_TRUE(bus.deferred.empty());
  const ClassDef& complex = nested(p, "Complex");
  EXPECT_TRUE(complex.isOperator);
  EXPECT_EQ(complex.restriction, Restriction::Record);
  EXPECT_EQ(nested(complex, "'+'").restriction, Restriction::Operator);
  const ClassDef& f = nested(p, "f");
  EXPECT_TRUE(f.isPure);
  // The external clause is read (calling an external "C" function is refused at the call).
  EXPECT_TRUE(f.deferred.empty());
  ASSERT_TRUE(f.external.has_value());
  EXPECT_EQ(f.external->functionName, "f_c");
  // The class annotation after the external clause is read.
  ASSERT_EQ(f.annotation.args.size(), 1u);
  EXPECT_EQ(f.annotation.args[0].path[0], "Inline");
  EXPECT_TRUE(nested(p, "g").isImpure);
  EXPECT_TRUE(nested(p, "Base").partial);
  EXPECT_EQ(nested(p, "df").deferred.size(), 1u);
  EXPECT_EQ(nested(p, "E").deferred[0].what, "'enumeration(:)'");
}

TEST(Grammar, AlgorithmSectionsAreReadAndLaterSectionsKept) {
  StoredDefinition def = parse(R"mo(model M
  Real x, y;
algorithm
  y := 0;
  for i in 1:3 loop
    if i > 1 then y := y + i; end if;
  end for;
  while y > 10 loop y := y - 1; end while;
equation
  der(x) = y;
initial algorithm
  y := 1;
public
  Real z;
equation
  z = x;
  annotation(experiment(StopTime = 2));
end M;
)mo");
  const ClassDef& m = *def.classes[0];
  EXPECT_TRUE(m.deferred.empty());
  ASSERT_EQ(m.algorithms.size(), 1u);
  EXPECT_EQ(m.algorithms[0].size(), 3u);  // :=, for, while
  ASSERT_EQ(m.initialAlgorithms.size(), 1u);
  EXPECT_EQ(m.initialAlgorithms[0].size(), 1u);
  EXPECT_EQ(m.equations.size(), 2u);
  EXPECT_EQ(m.components.size(), 2u);
  EXPECT_EQ(m.annotation.args[0].path[0], "experiment");
}

TEST(Grammar, ReplaceableRedeclareInnerOuterAndConditionalComponents) {
  StoredDefinition def = parse(R"mo(model M
  replaceable package Medium = Air constrainedby PartialMedium "the medium"
    annotation(choicesAllMatching = true);
  replaceable Valve v(k = 1) constrainedby BaseValve(k = 2) "a valve";
  inner World world;
  outer Env env;
  parameter Boolean useHeatPort = false;
  HeatPort heatPort if useHeatPort "optional";
  Tank t(redeclare package Medium = Water, redeclare Valve2 valve(k = 3),
         replaceable model Flow = Laminar);
  redeclare model extends Base(p = 1)
    Real extra;
  end Base;
  model class1
  end class1;
end M;
)mo");
  const ClassDef& m = *def.classes[0];
  const ClassDef& medium = nested(m, "Medium");
  EXPECT_TRUE(medium.isReplaceable);
  ASSERT_TRUE(medium.constrainedBy.has_value());
  EXPECT_EQ(medium.constrainedBy->str(), "PartialMedium");
  const ComponentClause& valve = m.components[0];
  EXPECT_TRUE(valve.isReplaceable);
  ASSERT_TRUE(valve.constrainedBy.has_value());
  EXPECT_EQ(valve.constrainedBy->str(), "BaseValve");
  EXPECT_EQ(valve.constrainedByMod.args.size(), 1u);
  EXPECT_TRUE(m.components[1].isInner);
  EXPECT_TRUE(m.components[2].isOuter);
  EXPECT_TRUE(m.components[4].decls[0].condition != nullptr);
  const Modification& tank = m.components[5].decls[0].mod;
  ASSERT_EQ(tank.args.size(), 3u);
  EXPECT_TRUE(tank.args[0].redeclare);
  ASSERT_TRUE(tank.args[0].redeclaredClass);
  EXPECT_EQ(tank.args[0].path[0], "Medium");
  ASSERT_TRUE(tank.args[1].redeclaredComponent);
  EXPECT_EQ(tank.args[1].path[0], "valve");
  EXPECT_TRUE(tank.args[2].replaceable);
  EXPECT_EQ(tank.args[2].path[0], "Flow");
  const ClassDef& base = nested(m, "Base");
  EXPECT_TRUE(base.isClassExtends);
  EXPECT_TRUE(base.isRedeclare);
  // Redeclarations and class extensions are supported: nothing of M is deferred.
  EXPECT_TRUE(m.deferred.empty());
}

TEST(Grammar, PrefixMisuseIsASyntaxError) {
  EXPECT_THROW(parse("expandable model M\nend M;\n"), ModelError);
  EXPECT_THROW(parse("pure model M\nend M;\n"), ModelError);
  EXPECT_THROW(parse("model M\n  Real x constrainedby Real;\nend M;\n"), ModelError);
}

}  // namespace
}  // namespace pneumo::lang
