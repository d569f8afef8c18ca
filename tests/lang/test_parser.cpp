// Parser unit tests on inline text: expression precedence (printed as fully parenthesised
// prefix form), class forms, modifications, equations and locations.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "engine/lang/ast.h"
#include "engine/lang/parser.h"

namespace pneumo::lang {
namespace {

// Source files live as long as the test program, so AST locations stay valid.
SourceManager& sources() {
  static SourceManager manager;
  return manager;
}

std::string show(const Expr& e);

std::string showRef(const ComponentRef& ref) {
  std::string s = ref.global ? "." : "";
  for (std::size_t i = 0; i < ref.parts.size(); ++i) {
    if (i) s += '.';
    s += ref.parts[i].name;
    if (!ref.parts[i].subscripts.empty()) {
      s += '[';
      for (std::size_t k = 0; k < ref.parts[i].subscripts.size(); ++k) {
        if (k) s += ", ";
        s += show(*ref.parts[i].subscripts[k]);
      }
      s += ']';
    }
  }
  return s;
}

const char* binaryName(BinaryOp op) {
  switch (op) {
    case BinaryOp::Add:
      return "+";
    case BinaryOp::Sub:
      return "-";
    case BinaryOp::Mul:
      return "*";
    case BinaryOp::Div:
      return "/";
    case BinaryOp::Pow:
      return "^";
    case BinaryOp::Lt:
      return "<";
    case BinaryOp::Le:
      return "<=";
    case BinaryOp::Gt:
      return ">";
    case BinaryOp::Ge:
      return ">=";
    case BinaryOp::Eq:
      return "==";
    case BinaryOp::Ne:
      return "<>";
    case BinaryOp::And:
      return "and";
    case BinaryOp::Or:
      return "or";
    case BinaryOp::ElemAdd:
      return ".+";
    case BinaryOp::ElemSub:
      return ".-";
    case BinaryOp::ElemMul:
      return ".*";
    case BinaryOp::ElemDiv:
      return "./";
    case BinaryOp::ElemPow:
      return ".^";
  }
  return "?";
}

// Fully parenthesised prefix form: (op a b), (neg a), (if c1 v1 ... else), f(a, n=v).
std::string show(const Expr& e) {
  switch (e.kind) {
    case ExprKind::Number:
      return e.text;
    case ExprKind::String:
      return "\"" + e.text + "\"";
    case ExprKind::Bool:
      return e.boolean ? "true" : "false";
    case ExprKind::Ref:
      return showRef(e.ref);
    case ExprKind::Call: {
      std::string s = showRef(e.ref) + "(";
      bool first = true;
      for (const ExprPtr& a : e.args) {
        if (!first) s += ", ";
        s += show(*a);
        first = false;
      }
      for (const NamedArg& a : e.namedArgs) {
        if (!first) s += ", ";
        s += a.name + "=" + show(*a.value);
        first = false;
      }
      for (const ForIterator& it : e.iterators) s += " for " + it.name + " in " + show(*it.range);
      return s + ")";
    }
    case ExprKind::Unary: {
      const char* op = e.unaryOp == UnaryOp::Neg    ? "neg"
                       : e.unaryOp == UnaryOp::Plus ? "pos"
                                                    : "not";
      return std::string("(") + op + " " + show(*e.args[0]) + ")";
    }
    case ExprKind::Binary:
      return std::string("(") + binaryName(e.binaryOp) + " " + show(*e.args[0]) + " " +
             show(*e.args[1]) + ")";
    case ExprKind::If: {
      std::string s = "(if";
      for (std::size_t i = 0; i < e.conditions.size(); ++i) {
        s += ' ';
        s += show(*e.conditions[i]);
        s += ' ';
        s += show(*e.values[i]);
      }
      return s + " " + show(*e.values.back()) + ")";
    }
    case ExprKind::Array: {
      std::string s = "{";
      for (std::size_t i = 0; i < e.args.size(); ++i) {
        if (i) s += ", ";
        s += show(*e.args[i]);
      }
      for (const ForIterator& it : e.iterators) s += " for " + it.name + " in " + show(*it.range);
      return s + "}";
    }
    case ExprKind::Matrix: {
      std::string s = "[";
      for (std::size_t r = 0; r < e.rows.size(); ++r) {
        if (r) s += "; ";
        for (std::size_t i = 0; i < e.rows[r].size(); ++i) {
          if (i) s += ", ";
          s += show(*e.rows[r][i]);
        }
      }
      return s + "]";
    }
    case ExprKind::Range: {
      std::string s = "(:";
      for (const ExprPtr& a : e.args) {
        s += ' ';
        s += show(*a);
      }
      return s + ")";
    }
    case ExprKind::Colon:
      return ":";
    case ExprKind::End:
      return "end";
    case ExprKind::Tuple: {
      std::string s = "(";
      for (std::size_t i = 0; i < e.args.size(); ++i) {
        if (i) s += ", ";
        if (e.args[i]) s += show(*e.args[i]);
      }
      return s + ")";
    }
  }
  return "?";
}

ExprPtr parseExpr(const std::string& text) {
  return parseExpression(*sources().add("expr.mo", text));
}

std::string expr(const std::string& text) { return show(*parseExpr(text)); }

StoredDefinition parse(const std::string& text) {
  return parseFile(*sources().add("test.mo", text));
}

// The single class of a file.
ClassPtr parseClass(const std::string& text) {
  StoredDefinition def = parse(text);
  EXPECT_EQ(def.classes.size(), 1u);
  return def.classes.at(0);
}

// The ModelError for text parsed as a file, or an empty error when it parses.
std::string fileError(const std::string& text, std::uint32_t* line = nullptr,
                      std::uint32_t* col = nullptr) {
  try {
    parse(text);
  } catch (const ModelError& e) {
    if (line) *line = e.loc().line;
    if (col) *col = e.loc().col;
    return e.message();
  }
  return "";
}

std::string exprError(const std::string& text) {
  try {
    parseExpr(text);
  } catch (const ModelError& e) {
    return e.message();
  }
  return "";
}

// Finds the element modifier with the given dotted path.
const ElementModifier* findArg(const Modification& m, const std::string& path) {
  for (const ElementModifier& a : m.args) {
    std::string p;
    for (std::size_t i = 0; i < a.path.size(); ++i) p += (i ? "." : "") + a.path[i];
    if (p == path) return &a;
  }
  return nullptr;
}

// ---------------------------------------------------------------- expressions

TEST(ParserExpr, Primaries) {
  EXPECT_EQ(expr("42"), "42");
  EXPECT_EQ(expr("1.5e3"), "1.5e3");
  EXPECT_EQ(expr("\"text\""), "\"text\"");
  EXPECT_EQ(expr("true"), "true");
  EXPECT_EQ(expr("false"), "false");
  EXPECT_EQ(expr("time"), "time");
  EXPECT_EQ(expr("a.b.c"), "a.b.c");
  EXPECT_EQ(expr(".Pneumo.Media.Air.R"), ".Pneumo.Media.Air.R");
  EXPECT_EQ(expr("x[1, end]"), "x[1, end]");
  EXPECT_EQ(expr("{1, 2, 3}"), "{1, 2, 3}");
  EXPECT_EQ(expr("der(x)"), "der(x)");
  EXPECT_EQ(expr("f(x, 2*y, n = 1, m = z)"), "f(x, (* 2 y), n=1, m=z)");
  EXPECT_EQ(expr("Pneumo.Media.f()"), "Pneumo.Media.f()");
  EXPECT_EQ(expr("noEvent(if a > b then a else b)"), "noEvent((if (> a b) a b))");
}

TEST(ParserExpr, NumberLiteralsKeepValueAndKind) {
  ExprPtr e = parseExpr("3");
  EXPECT_EQ(e->kind, ExprKind::Number);
  EXPECT_TRUE(e->isInteger);
  EXPECT_EQ(e->number, 3.0);
  e = parseExpr("3.0");
  EXPECT_FALSE(e->isInteger);
  EXPECT_EQ(e->number, 3.0);
}

TEST(ParserExpr, AdditiveAndMultiplicativeAreLeftAssociative) {
  EXPECT_EQ(expr("a + b * c"), "(+ a (* b c))");
  EXPECT_EQ(expr("a * b + c"), "(+ (* a b) c)");
  EXPECT_EQ(expr("a - b - c"), "(- (- a b) c)");
  EXPECT_EQ(expr("a - b + c"), "(+ (- a b) c)");
  EXPECT_EQ(expr("a / b / c"), "(/ (/ a b) c)");
  EXPECT_EQ(expr("a * b / c * d"), "(* (/ (* a b) c) d)");
  EXPECT_EQ(expr("(a + b) * c"), "(* (+ a b) c)");
  EXPECT_EQ(expr("a * (b + c)"), "(* a (+ b c))");
}

TEST(ParserExpr, PowerBindsTighterThanProductAndIsNotAssociative) {
  EXPECT_EQ(expr("2 * a ^ 2"), "(* 2 (^ a 2))");
  EXPECT_EQ(expr("a ^ 2 * b"), "(* (^ a 2) b)");
  EXPECT_EQ(expr("a ^ (b ^ c)"), "(^ a (^ b c))");
  EXPECT_EQ(expr("(a ^ b) ^ c"), "(^ (^ a b) c)");
  EXPECT_EQ(expr("a.b ^ f(x)"), "(^ a.b f(x))");
  EXPECT_NE(exprError("a ^ b ^ c"), "");
}

TEST(ParserExpr, UnaryMinusAppliesToTheFirstTerm) {
  // Modelica: arithmetic-expression = [add-op] term { add-op term }.
  EXPECT_EQ(expr("-a"), "(neg a)");
  EXPECT_EQ(expr("+a"), "(pos a)");
  EXPECT_EQ(expr("-a ^ 2"), "(neg (^ a 2))");
  EXPECT_EQ(expr("-a * b"), "(neg (* a b))");
  EXPECT_EQ(expr("-a + b"), "(+ (neg a) b)");
  EXPECT_EQ(expr("a * (-b)"), "(* a (neg b))");
  EXPECT_EQ(expr("-(a + b)"), "(neg (+ a b))");
}

TEST(ParserExpr, RelationsBindLooserThanArithmetic) {
  EXPECT_EQ(expr("a + b < c * d"), "(< (+ a b) (* c d))");
  EXPECT_EQ(expr("a <= b"), "(<= a b)");
  EXPECT_EQ(expr("a > b"), "(> a b)");
  EXPECT_EQ(expr("a >= -b"), "(>= a (neg b))");
  EXPECT_EQ(expr("a == b"), "(== a b)");
  EXPECT_EQ(expr("a <> b"), "(<> a b)");
  // Relations do not chain.
  EXPECT_NE(exprError("a < b < c"), "");
}

TEST(ParserExpr, LogicalOperators) {
  EXPECT_EQ(expr("not a < b"), "(not (< a b))");
  EXPECT_EQ(expr("not a and b"), "(and (not a) b)");
  EXPECT_EQ(expr("a or b and c"), "(or a (and b c))");
  EXPECT_EQ(expr("a and b or c"), "(or (and a b) c)");
  EXPECT_EQ(expr("a or b or c"), "(or (or a b) c)");
  EXPECT_EQ(expr("a and b and c"), "(and (and a b) c)");
  EXPECT_EQ(expr("x < 1 and y >= 2 or not z"), "(or (and (< x 1) (>= y 2)) (not z))");
}

TEST(ParserExpr, IfExpressionIsTheLoosestLevel) {
  EXPECT_EQ(expr("if a then b else c"), "(if a b c)");
  EXPECT_EQ(expr("if a then b elseif c then d else e"), "(if a b c d e)");
  EXPECT_EQ(expr("if a > 0 then b + 1 else c * 2"), "(if (> a 0) (+ b 1) (* c 2))");
  // The else branch extends as far as possible.
  EXPECT_EQ(expr("if a then b else c + d"), "(if a b (+ c d))");
  EXPECT_EQ(expr("1 + (if a then b else c)"), "(+ 1 (if a b c))");
  EXPECT_EQ(expr("if a then if b then 1 else 2 else 3"), "(if a (if b 1 2) 3)");
  EXPECT_NE(exprError("if a then b"), "");
}

TEST(ParserExpr, Ranges) {
  EXPECT_EQ(expr("1:n"), "(: 1 n)");
  EXPECT_EQ(expr("1:2:n + 1"), "(: 1 2 (+ n 1))");
  EXPECT_EQ(expr("a or b : c"), "(: (or a b) c)");
}

TEST(ParserExpr, ElementwiseOperatorsShareTheLevelsOfTheirScalarTwins) {
  EXPECT_EQ(expr("a .+ b .* c"), "(.+ a (.* b c))");
  EXPECT_EQ(expr("a ./ b - c"), "(- (./ a b) c)");
  EXPECT_EQ(expr("-a .^ 2"), "(neg (.^ a 2))");
}

TEST(ParserExpr, ComprehensionsReductionsAndMatrices) {
  EXPECT_EQ(expr("{i^2 for i in 1:n}"), "{(^ i 2) for i in (: 1 n)}");
  EXPECT_EQ(expr("{i - j for i in 1:2, j in 1:3}"), "{(- i j) for i in (: 1 2) for j in (: 1 3)}");
  EXPECT_EQ(expr("sum(x[i] for i in 1:3)"), "sum(x[i] for i in (: 1 3))");
  EXPECT_EQ(expr("[1, 2; 3, 4]"), "[1, 2; 3, 4]");
  EXPECT_EQ(expr("[x; y]"), "[x; y]");
}

TEST(ParserExpr, TrailingTokensAreRejected) {
  EXPECT_NE(exprError("a = b"), "");
  EXPECT_NE(exprError("a b"), "");
  EXPECT_NE(exprError("(a + b"), "");
  EXPECT_NE(exprError("a +"), "");
}

TEST(ParserExpr, OperatorLocations) {
  ExprPtr e = parseExpr("a +\n  b * c");
  ASSERT_EQ(e->kind, ExprKind::Binary);
  EXPECT_EQ(e->loc.line, 1u);
  EXPECT_EQ(e->loc.col, 3u);
  EXPECT_EQ(e->args[1]->loc.line, 2u);
  EXPECT_EQ(e->args[1]->loc.col, 5u);
  EXPECT_EQ(e->args[1]->args[0]->loc.col, 3u);
}

// ---------------------------------------------------------------- classes

TEST(ParserClass, LongClassWithComponentsAndPrefixes) {
  ClassPtr cls = parseClass(
      "model M \"A model\"\n"
      "  parameter Real k(min = 0) = 2 \"gain\";\n"
      "  constant Integer n = 3;\n"
      "  input Real u;\n"
      "  output Real y;\n"
      "  discrete Real d;\n"
      "  Real a, b(start = 1) \"second\", c;\n"
      "protected\n"
      "  Real hidden;\n"
      "public\n"
      "  Real shown;\n"
      "end M;\n");
  EXPECT_EQ(cls->restriction, Restriction::Model);
  EXPECT_EQ(cls->name, "M");
  EXPECT_EQ(cls->description, "A model");
  EXPECT_EQ(cls->loc.line, 1u);
  EXPECT_EQ(cls->loc.col, 7u);
  ASSERT_EQ(cls->components.size(), 8u);
  const ComponentClause& k = cls->components[0];
  EXPECT_EQ(k.variability, Variability::Parameter);
  EXPECT_EQ(k.typeName.str(), "Real");
  ASSERT_EQ(k.decls.size(), 1u);
  EXPECT_EQ(k.decls[0].name, "k");
  EXPECT_EQ(k.decls[0].description, "gain");
  ASSERT_TRUE(k.decls[0].mod.value);
  EXPECT_EQ(show(*k.decls[0].mod.value), "2");
  ASSERT_NE(findArg(k.decls[0].mod, "min"), nullptr);
  EXPECT_EQ(show(*findArg(k.decls[0].mod, "min")->mod->value), "0");
  EXPECT_EQ(k.decls[0].loc.line, 2u);
  EXPECT_EQ(k.decls[0].loc.col, 18u);
  EXPECT_EQ(cls->components[1].variability, Variability::Constant);
  EXPECT_EQ(cls->components[2].causality, Causality::Input);
  EXPECT_EQ(cls->components[3].causality, Causality::Output);
  EXPECT_EQ(cls->components[4].variability, Variability::Discrete);
  const ComponentClause& abc = cls->components[5];
  ASSERT_EQ(abc.decls.size(), 3u);
  EXPECT_EQ(abc.decls[0].name, "a");
  EXPECT_EQ(abc.decls[1].name, "b");
  EXPECT_EQ(abc.decls[1].description, "second");
  EXPECT_NE(findArg(abc.decls[1].mod, "start"), nullptr);
  EXPECT_EQ(abc.decls[2].name, "c");
  EXPECT_TRUE(cls->components[6].isProtected);
  EXPECT_FALSE(cls->components[7].isProtected);
}

TEST(ParserClass, RestrictionsAndClassPrefixes) {
  StoredDefinition def = parse(
      "partial model PM end PM;\n"
      "block B end B;\n"
      "connector C Real v; flow Real i; end C;\n"
      "record R Real x; end R;\n"
      "package P end P;\n"
      "class K end K;\n"
      "encapsulated model E end E;\n");
  ASSERT_EQ(def.classes.size(), 7u);
  EXPECT_TRUE(def.classes[0]->partial);
  EXPECT_EQ(def.classes[0]->restriction, Restriction::Model);
  EXPECT_EQ(def.classes[1]->restriction, Restriction::Block);
  EXPECT_EQ(def.classes[2]->restriction, Restriction::Connector);
  EXPECT_EQ(def.classes[2]->components[1].connector, ConnectorKind::Flow);
  EXPECT_EQ(def.classes[3]->restriction, Restriction::Record);
  EXPECT_EQ(def.classes[4]->restriction, Restriction::Package);
  EXPECT_EQ(def.classes[5]->restriction, Restriction::Class);
  EXPECT_TRUE(def.classes[6]->encapsulated);
  EXPECT_FALSE(def.within.has_value());
}

TEST(ParserClass, ShortClassDefinitions) {
  StoredDefinition def = parse(
      "type Pressure = Real(unit = \"Pa\", min = 0, nominal = 1e5) \"Absolute pressure\";\n"
      "connector RealInput = input Real \"Input signal\";\n"
      "type Alias = Pressure;\n");
  ASSERT_EQ(def.classes.size(), 3u);
  const ClassDef& p = *def.classes[0];
  EXPECT_EQ(p.restriction, Restriction::Type);
  EXPECT_TRUE(p.isShort);
  EXPECT_EQ(p.shortBase.typeName.str(), "Real");
  EXPECT_EQ(p.description, "Absolute pressure");
  ASSERT_EQ(p.shortBase.decls.size(), 1u);
  const Modification& m = p.shortBase.decls[0].mod;
  ASSERT_EQ(m.args.size(), 3u);
  EXPECT_EQ(show(*findArg(m, "unit")->mod->value), "\"Pa\"");
  EXPECT_EQ(show(*findArg(m, "nominal")->mod->value), "1e5");
  const ClassDef& in = *def.classes[1];
  EXPECT_EQ(in.restriction, Restriction::Connector);
  EXPECT_TRUE(in.isShort);
  EXPECT_EQ(in.shortBase.causality, Causality::Input);
  EXPECT_EQ(in.description, "Input signal");
  EXPECT_EQ(def.classes[2]->shortBase.typeName.str(), "Pressure");
  EXPECT_TRUE(def.classes[2]->shortBase.decls[0].mod.empty());
}

TEST(ParserClass, Enumeration) {
  ClassPtr e = parseClass(
      "type Thermo = enumeration(Isothermal \"constant T\", Adiabatic, Polytropic \"n\")\n"
      "  \"Thermodynamic model\";\n");
  EXPECT_TRUE(e->isEnumeration);
  EXPECT_FALSE(e->isShort);
  EXPECT_EQ(e->description, "Thermodynamic model");
  ASSERT_EQ(e->literals.size(), 3u);
  EXPECT_EQ(e->literals[0].name, "Isothermal");
  EXPECT_EQ(e->literals[0].description, "constant T");
  EXPECT_EQ(e->literals[1].name, "Adiabatic");
  EXPECT_EQ(e->literals[1].description, "");
  EXPECT_EQ(e->literals[2].name, "Polytropic");
  EXPECT_EQ(e->literals[1].loc.line, 1u);
  EXPECT_EQ(e->literals[1].loc.col, 52u);
}

TEST(ParserClass, ExtendsWithModifiers) {
  ClassPtr cls = parseClass(
      "model B\n"
      "  extends Base.Partial(k = 2, x(start = 1, fixed = true), final n = 3);\n"
      "  extends Other;\n"
      "end B;\n");
  ASSERT_EQ(cls->extends.size(), 2u);
  const ExtendsClause& ext = cls->extends[0];
  EXPECT_EQ(ext.base.str(), "Base.Partial");
  EXPECT_EQ(ext.loc.line, 2u);
  EXPECT_EQ(ext.loc.col, 3u);
  ASSERT_EQ(ext.mod.args.size(), 3u);
  EXPECT_EQ(show(*findArg(ext.mod, "k")->mod->value), "2");
  const ElementModifier* x = findArg(ext.mod, "x");
  ASSERT_NE(x, nullptr);
  EXPECT_FALSE(x->mod->value);
  ASSERT_EQ(x->mod->args.size(), 2u);
  EXPECT_EQ(show(*findArg(*x->mod, "fixed")->mod->value), "true");
  EXPECT_TRUE(findArg(ext.mod, "n")->final);
  EXPECT_TRUE(cls->extends[1].mod.empty());
}

TEST(ParserClass, NestedAndDottedModifiers) {
  ClassPtr cls = parseClass(
      "model M\n"
      "  C a(b(c = 1, d(e = 2) = 3), f.g.h = 4, each i = 5);\n"
      "end M;\n");
  const Modification& m = cls->components[0].decls[0].mod;
  ASSERT_EQ(m.args.size(), 3u);
  const ElementModifier* b = findArg(m, "b");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(show(*findArg(*b->mod, "c")->mod->value), "1");
  const ElementModifier* d = findArg(*b->mod, "d");
  ASSERT_NE(d, nullptr);
  // d(e = 2) = 3: both a nested modification and a value.
  EXPECT_EQ(show(*d->mod->value), "3");
  EXPECT_EQ(show(*findArg(*d->mod, "e")->mod->value), "2");
  const ElementModifier* fgh = findArg(m, "f.g.h");
  ASSERT_NE(fgh, nullptr);
  EXPECT_EQ(fgh->path, (std::vector<std::string>{"f", "g", "h"}));
  EXPECT_EQ(show(*fgh->mod->value), "4");
  EXPECT_TRUE(findArg(m, "i")->each);
}

TEST(ParserClass, DescriptionStringsConcatenate) {
  ClassPtr cls = parseClass(
      "model M \"first\" + \" second\"\n"
      "  Real x \"a\" + \"b\" + \"c\";\n"
      "end M;\n");
  EXPECT_EQ(cls->description, "first second");
  EXPECT_EQ(cls->components[0].decls[0].description, "abc");
}

TEST(ParserClass, ClassAnnotationIsKeptElementAnnotationsAreDropped) {
  ClassPtr cls = parseClass(
      "model M\n"
      "  Real x annotation(Dialog(group = \"G\"));\n"
      "  annotation(experiment(StartTime = 0, StopTime = 2.5, Tolerance = 1e-8),\n"
      "             Documentation(info = \"<html></html>\"));\n"
      "equation\n"
      "  der(x) = 1 annotation(Evaluate = true);\n"
      "end M;\n");
  ASSERT_EQ(cls->components.size(), 1u);
  ASSERT_EQ(cls->equations.size(), 1u);
  const ElementModifier* experiment = findArg(cls->annotation, "experiment");
  ASSERT_NE(experiment, nullptr);
  EXPECT_EQ(show(*findArg(*experiment->mod, "StopTime")->mod->value), "2.5");
  EXPECT_EQ(show(*findArg(*experiment->mod, "Tolerance")->mod->value), "1e-8");
  EXPECT_NE(findArg(cls->annotation, "Documentation"), nullptr);
}

// Modelica puts the class annotation last, after the equations (as the examples do); it is
// the class's annotation all the same.
TEST(ParserClass, ClassAnnotationAfterTheEquationsIsKept) {
  ClassPtr cls = parseClass(
      "model M\n"
      "  Real x;\n"
      "equation\n"
      "  der(x) = 1;\n"
      "  annotation(experiment(StopTime = 5));\n"
      "end M;\n");
  EXPECT_EQ(cls->equations.size(), 1u);
  const ElementModifier* experiment = findArg(cls->annotation, "experiment");
  ASSERT_NE(experiment, nullptr) << "the annotation after the equation section was dropped";
  EXPECT_EQ(show(*findArg(*experiment->mod, "StopTime")->mod->value), "5");
}

TEST(ParserClass, WithinClause) {
  StoredDefinition def = parse("within Pneumo.Chambers;\nmodel Volume end Volume;\n");
  ASSERT_TRUE(def.within.has_value());
  EXPECT_EQ(def.within->str(), "Pneumo.Chambers");
  EXPECT_EQ(def.within->loc.line, 1u);
  EXPECT_EQ(def.within->loc.col, 8u);
  ASSERT_EQ(def.classes.size(), 1u);
  EXPECT_EQ(def.classes[0]->name, "Volume");
  StoredDefinition top = parse("within;\npackage P end P;\n");
  EXPECT_FALSE(top.within.has_value());
  EXPECT_EQ(top.classes.size(), 1u);
}

TEST(ParserClass, NestedClassesKnowTheirParent) {
  ClassPtr pkg = parseClass(
      "package P \"pkg\"\n"
      "  constant Real c = 1;\n"
      "  connector Pin Real v; flow Real i; end Pin;\n"
      "  type T = Real(unit = \"V\");\n"
      "  package Q model M P.Pin p; end M; end Q;\n"
      "end P;\n");
  EXPECT_EQ(pkg->restriction, Restriction::Package);
  ASSERT_EQ(pkg->classes.size(), 3u);
  EXPECT_EQ(pkg->classes[0]->name, "Pin");
  EXPECT_EQ(pkg->classes[0]->parent, pkg.get());
  EXPECT_TRUE(pkg->classes[1]->isShort);
  ASSERT_EQ(pkg->classes[2]->classes.size(), 1u);
  EXPECT_EQ(pkg->classes[2]->classes[0]->parent, pkg->classes[2].get());
  EXPECT_EQ(pkg->components.size(), 1u);
}

TEST(ParserClass, EndMustRepeatTheName) {
  std::uint32_t line = 0, col = 0;
  EXPECT_NE(fileError("model A\n  Real x;\nend B;\n", &line, &col), "");
  EXPECT_EQ(line, 3u);
  EXPECT_EQ(col, 5u);
  EXPECT_NE(fileError("model A\n  Real x;\n", &line, &col), "");
  EXPECT_NE(fileError("model A end A", &line, &col), "");
}

// ---------------------------------------------------------------- equations

TEST(ParserEquation, SimpleConnectAndCall) {
  ClassPtr cls = parseClass(
      "model M\n"
      "equation\n"
      "  x = y + 1 \"defines x\";\n"
      "  connect(a.port, b.c.port);\n"
      "  assert(x > 0, \"x must be positive\");\n"
      "  der(x) = -x;\n"
      "end M;\n");
  ASSERT_EQ(cls->equations.size(), 4u);
  const Equation& simple = *cls->equations[0];
  EXPECT_EQ(simple.kind, EquationKind::Simple);
  EXPECT_EQ(show(*simple.lhs), "x");
  EXPECT_EQ(show(*simple.rhs), "(+ y 1)");
  EXPECT_EQ(simple.description, "defines x");
  EXPECT_EQ(simple.loc.line, 3u);
  EXPECT_EQ(simple.loc.col, 3u);
  const Equation& connect = *cls->equations[1];
  EXPECT_EQ(connect.kind, EquationKind::Connect);
  EXPECT_EQ(connect.a.str(), "a.port");
  EXPECT_EQ(connect.b.str(), "b.c.port");
  EXPECT_EQ(connect.b.loc.col, 19u);
  const Equation& call = *cls->equations[2];
  EXPECT_EQ(call.kind, EquationKind::Call);
  EXPECT_EQ(show(*call.lhs), "assert((> x 0), \"x must be positive\")");
  EXPECT_EQ(show(*cls->equations[3]->lhs), "der(x)");
  EXPECT_EQ(show(*cls->equations[3]->rhs), "(neg x)");
}

TEST(ParserEquation, IfElseifElse) {
  ClassPtr cls = parseClass(
      "model M\n"
      "equation\n"
      "  if a > 1 then\n"
      "    x = 1;\n"
      "    y = 2;\n"
      "  elseif a > 0 then\n"
      "    x = 3;\n"
      "    y = 4;\n"
      "  else\n"
      "    x = 5;\n"
      "    y = 6;\n"
      "  end if;\n"
      "  if b then z = 1; end if;\n"
      "end M;\n");
  ASSERT_EQ(cls->equations.size(), 2u);
  const Equation& eq = *cls->equations[0];
  EXPECT_EQ(eq.kind, EquationKind::If);
  ASSERT_EQ(eq.conditions.size(), 2u);
  EXPECT_EQ(show(*eq.conditions[0]), "(> a 1)");
  EXPECT_EQ(show(*eq.conditions[1]), "(> a 0)");
  ASSERT_EQ(eq.branches.size(), 3u);  // else branch last
  EXPECT_EQ(eq.branches[0].size(), 2u);
  EXPECT_EQ(show(*eq.branches[1][1]->rhs), "4");
  EXPECT_EQ(show(*eq.branches[2][0]->rhs), "5");
  const Equation& noElse = *cls->equations[1];
  EXPECT_EQ(noElse.conditions.size(), 1u);
  EXPECT_EQ(noElse.branches.size(), 1u);
}

TEST(ParserEquation, ForAndWhenAreParsed) {
  ClassPtr cls = parseClass(
      "model M\n"
      "equation\n"
      "  for i in 1:n loop\n"
      "    x[i] = i;\n"
      "    connect(a[i].p, b[i].p);\n"
      "  end for;\n"
      "  when x > 1 then\n"
      "    y = pre(y) + 1;\n"
      "  elsewhen time > 2 then\n"
      "    y = 0;\n"
      "  end when;\n"
      "end M;\n");
  ASSERT_EQ(cls->equations.size(), 2u);
  const Equation& loop = *cls->equations[0];
  EXPECT_EQ(loop.kind, EquationKind::For);
  EXPECT_EQ(loop.iterator, "i");
  EXPECT_EQ(show(*loop.range), "(: 1 n)");
  ASSERT_EQ(loop.branches.size(), 1u);
  ASSERT_EQ(loop.branches[0].size(), 2u);
  EXPECT_EQ(show(*loop.branches[0][0]->lhs), "x[i]");
  EXPECT_EQ(loop.branches[0][1]->kind, EquationKind::Connect);
  const Equation& when = *cls->equations[1];
  EXPECT_EQ(when.kind, EquationKind::When);
  ASSERT_EQ(when.conditions.size(), 2u);
  EXPECT_EQ(show(*when.conditions[1]), "(> time 2)");
  EXPECT_EQ(when.branches.size(), 2u);
  EXPECT_EQ(show(*when.branches[0][0]->rhs), "(+ pre(y) 1)");
}

TEST(ParserEquation, WhenHasNoElse) {
  EXPECT_NE(fileError("model M equation when a then x = 1; else x = 2; end when; end M;"), "");
}

TEST(ParserEquation, InitialEquationSectionAndSeveralSections) {
  ClassPtr cls = parseClass(
      "model M\n"
      "  Real x;\n"
      "initial equation\n"
      "  x = 1;\n"
      "equation\n"
      "  der(x) = -x;\n"
      "equation\n"
      "  y = x;\n"
      "end M;\n");
  EXPECT_EQ(cls->initialEquations.size(), 1u);
  EXPECT_EQ(cls->equations.size(), 2u);
}

TEST(ParserEquation, CommentsAnywhere) {
  ClassPtr cls = parseClass(
      "// leading comment\n"
      "model /* inline */ M // trailing\n"
      "  Real x; /* block\n"
      "  spanning lines */ Real y;\n"
      "equation\n"
      "  // a comment line\n"
      "  x = /* inside */ y; // after\n"
      "end M; // the end\n");
  EXPECT_EQ(cls->name, "M");
  EXPECT_EQ(cls->components.size(), 2u);
  EXPECT_EQ(cls->components[1].decls[0].loc.line, 4u);
  ASSERT_EQ(cls->equations.size(), 1u);
  EXPECT_EQ(cls->equations[0]->loc.line, 7u);
  EXPECT_EQ(show(*cls->equations[0]->rhs), "y");
  EXPECT_EQ(cls->equations[0]->rhs->loc.col, 20u);
}

TEST(ParserEquation, MissingSemicolonPointsAtTheLineEnd) {
  std::uint32_t line = 0, col = 0;
  EXPECT_NE(fileError("model M\nequation\n  x = 1\n  y = 2;\nend M;\n", &line, &col), "");
  EXPECT_EQ(line, 3u);
  EXPECT_EQ(col, 8u);
}

// Algorithm sections: every statement kind, output lists and the external clause.
TEST(ParserAlgorithm, StatementsOfAFunction) {
  ClassPtr f = parseClass(R"mo(impure function f
  input Real u;
  output Real y;
  output Real z;
protected
  Real t;
algorithm
  y := u;
  (y, , z) := g(u);
  if u > 0 then y := 1; elseif u < 0 then y := -1; else return; end if;
  for i in 1:3 loop t := i; end for;
  while t > 0 loop t := t - 1; if t < 1 then break; end if; end while;
  print(y);
algorithm
  z := 2;
end f;
)mo");
  EXPECT_EQ(f->restriction, Restriction::Function);
  EXPECT_TRUE(f->isImpure);
  ASSERT_EQ(f->algorithms.size(), 2u);
  const auto& a = f->algorithms[0];
  ASSERT_EQ(a.size(), 6u);
  EXPECT_EQ(a[0]->kind, StatementKind::Assign);
  EXPECT_EQ(show(*a[0]->lhs) + " := " + show(*a[0]->rhs), "y := u");
  EXPECT_EQ(show(*a[1]->lhs), "(y, , z)");
  EXPECT_EQ(a[2]->kind, StatementKind::If);
  EXPECT_EQ(a[2]->conditions.size(), 2u);
  ASSERT_EQ(a[2]->branches.size(), 3u);
  EXPECT_EQ(a[2]->branches[2][0]->kind, StatementKind::Return);
  EXPECT_EQ(a[3]->kind, StatementKind::For);
  EXPECT_EQ(a[3]->iterator, "i");
  EXPECT_EQ(show(*a[3]->range), "(: 1 3)");
  EXPECT_EQ(a[4]->kind, StatementKind::While);
  EXPECT_EQ(a[4]->branches[0][1]->branches[0][0]->kind, StatementKind::Break);
  EXPECT_EQ(a[5]->kind, StatementKind::Call);
}

TEST(ParserAlgorithm, ExternalClause) {
  ClassPtr f = parseClass(R"mo(function s
  input Real u;
  output Real y;
external "builtin" y = sin(u) annotation(Library = "m");
end s;
)mo");
  ASSERT_TRUE(f->external);
  EXPECT_EQ(f->external->language, "builtin");
  EXPECT_EQ(f->external->functionName, "sin");
  EXPECT_EQ(show(*f->external->output), "y");
  ASSERT_EQ(f->external->args.size(), 1u);
  ClassPtr d = parseClass("function d input Real u; output Real y; external \"C\"; end d;\n");
  ASSERT_TRUE(d->external);
  EXPECT_EQ(d->external->language, "C");
  EXPECT_FALSE(d->external->explicitCall);
}

TEST(ParserAlgorithm, EqualsInAStatementIsNamed) {
  std::uint32_t line = 0, col = 0;
  EXPECT_NE(fileError("model M\n  Real x;\nalgorithm\n  x = 1;\nend M;\n", &line, &col)
                .find("'=' is an equation; an algorithm assigns with ':='"),
            std::string::npos);
  EXPECT_EQ(line, 4u);
  EXPECT_EQ(col, 5u);
}

}  // namespace
}  // namespace pneumo::lang
