#include "engine/lang/parser.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>

#include "engine/lang/lexer.h"

namespace pneumo::lang {

const char* restrictionName(Restriction r) {
  switch (r) {
    case Restriction::Model: return "model";
    case Restriction::Block: return "block";
    case Restriction::Connector: return "connector";
    case Restriction::Package: return "package";
    case Restriction::Record: return "record";
    case Restriction::Type: return "type";
    case Restriction::Function: return "function";
    case Restriction::Class: return "class";
    case Restriction::Optimization: return "optimization";
  }
  return "class";
}

std::string ComponentRef::str() const {
  std::string s = global ? "." : "";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) s += '.';
    s += parts[i].name;
    if (!parts[i].subscripts.empty()) s += "[...]";
  }
  return s;
}

namespace {

// Nesting limits: deeper input is rejected with a message instead of overflowing the stack
// of the parser or of the later stages that walk the tree recursively.
constexpr int kMaxNesting = 200;
constexpr std::uint32_t kMaxExpressionDepth = 1000;

class Parser {
 public:
  explicit Parser(const SourceFile& file) : tokens_(tokenize(file)) {}

  StoredDefinition storedDefinition() {
    StoredDefinition def;
    if (isKeyword("within")) {
      next();
      if (peek().kind == Tok::Ident) def.within = name();
      expect(Tok::Semicolon, "after the 'within' clause");
    }
    while (peek().kind != Tok::End) {
      if (isKeyword("final")) next();
      def.classes.push_back(classDefinition());
      expect(Tok::Semicolon, "after 'end " + def.classes.back()->name + "'");
    }
    return def;
  }

  ExprPtr wholeExpression() {
    ExprPtr e = expression();
    if (peek().kind != Tok::End) fail(peek().loc, "unexpected " + describe(peek()) + " after the expression");
    return e;
  }

 private:
  // Token access.
  const Token& peek(std::size_t ahead = 0) const {
    std::size_t i = pos_ + ahead;
    return i < tokens_.size() ? tokens_[i] : tokens_.back();
  }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < tokens_.size() - 1) ++pos_;
    return t;
  }
  bool isKeyword(const char* word, std::size_t ahead = 0) const {
    const Token& t = peek(ahead);
    return t.kind == Tok::Keyword && t.text == word;
  }
  bool accept(Tok kind) {
    if (peek().kind != kind) return false;
    next();
    return true;
  }
  bool acceptKeyword(const char* word) {
    if (!isKeyword(word)) return false;
    next();
    return true;
  }
  // Counts nested classes, equations, modifications and parenthesised expressions.
  class NestingGuard {
   public:
    explicit NestingGuard(Parser& p) : p_(p) {
      if (++p_.nesting_ > kMaxNesting) {
        p_.fail(p_.peek().loc, "the input is nested more than " + std::to_string(kMaxNesting) +
                                   " levels deep here: split it into smaller parts (intermediate variables or classes)");
      }
    }
    ~NestingGuard() { --p_.nesting_; }
    NestingGuard(const NestingGuard&) = delete;
    NestingGuard& operator=(const NestingGuard&) = delete;

   private:
    Parser& p_;
  };

  // Records an expression's tree depth and rejects trees deeper than kMaxExpressionDepth.
  ExprPtr measured(std::shared_ptr<Expr> e) {
    std::uint32_t deepest = 0;
    auto visit = [&](const ExprPtr& child) {
      if (child) deepest = std::max(deepest, child->depth);
    };
    for (const ExprPtr& a : e->args) visit(a);
    for (const NamedArg& a : e->namedArgs) visit(a.value);
    for (const ExprPtr& c : e->conditions) visit(c);
    for (const ExprPtr& v : e->values) visit(v);
    for (const RefPart& part : e->ref.parts) {
      for (const ExprPtr& sub : part.subscripts) visit(sub);
    }
    e->depth = deepest + 1;
    if (e->depth > kMaxExpressionDepth) {
      fail(e->loc, "the expression is nested more than " + std::to_string(kMaxExpressionDepth) +
                       " levels deep: split it into intermediate variables");
    }
    return e;
  }

  [[noreturn]] void fail(const SourceLoc& loc, const std::string& message) const {
    throw ModelError(loc, message);
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Tok::End: return "end of file";
      case Tok::Ident: return "name '" + t.text + "'";
      case Tok::Number: return "number " + t.text;
      case Tok::String: return "string \"" + t.text + "\"";
      case Tok::Keyword: return "keyword '" + t.text + "'";
      default: return "'" + t.text + "'";
    }
  }
  static const char* spelling(Tok kind) {
    switch (kind) {
      case Tok::LParen: return "'('";
      case Tok::RParen: return "')'";
      case Tok::LBracket: return "'['";
      case Tok::RBracket: return "']'";
      case Tok::LBrace: return "'{'";
      case Tok::RBrace: return "'}'";
      case Tok::Comma: return "','";
      case Tok::Semicolon: return "';'";
      case Tok::Equals: return "'='";
      case Tok::Ident: return "a name";
      default: return "a token";
    }
  }
  const Token& expect(Tok kind, const std::string& context) {
    if (peek().kind != kind) {
      // Point just past the previous token when a ';' is missing at a line end.
      SourceLoc loc = peek().loc;
      if (kind == Tok::Semicolon && pos_ > 0 && tokens_[pos_ - 1].end.line < loc.line) {
        loc = tokens_[pos_ - 1].end;
      }
      fail(loc, std::string("expected ") + spelling(kind) + " " + context + ", found " +
                    describe(peek()));
    }
    return next();
  }
  void expectKeyword(const char* word, const std::string& context) {
    if (!isKeyword(word)) {
      fail(peek().loc,
           std::string("expected '") + word + "' " + context + ", found " + describe(peek()));
    }
    next();
  }
  std::string ident(const std::string& context) {
    if (peek().kind == Tok::Keyword) {
      fail(peek().loc, "'" + peek().text + "' is a reserved word and cannot be used as a name " +
                           context);
    }
    return expect(Tok::Ident, context).text;
  }

  // Constructs outside the subset, rejected by name.
  [[noreturn]] void unsupported(const SourceLoc& loc, const std::string& what,
                                const std::string& hint) const {
    fail(loc, what + " is not supported by pneumo's Modelica subset" +
                  (hint.empty() ? "" : ": " + hint));
  }

  // Dotted type or package name.
  ComponentRef name() {
    ComponentRef ref;
    ref.loc = peek().loc;
    if (accept(Tok::Dot)) ref.global = true;
    ref.parts.push_back({ident("in a name"), {}});
    while (peek().kind == Tok::Dot && peek(1).kind == Tok::Ident) {
      next();
      ref.parts.push_back({next().text, {}});
    }
    return ref;
  }

  std::string stringComment() {
    std::string text;
    if (peek().kind != Tok::String) return text;
    text = next().text;
    while (peek().kind == Tok::Plus && peek(1).kind == Tok::String) {
      next();
      text += next().text;
    }
    return text;
  }

  // Parsed and dropped (annotations on elements and equations).
  void optionalAnnotation() {
    if (acceptKeyword("annotation")) classModification();
  }

  // --- Classes -------------------------------------------------------------

  ClassPtr classDefinition() {
    NestingGuard guard(*this);
    auto cls = std::make_shared<ClassDef>();
    cls->loc = peek().loc;
    if (acceptKeyword("encapsulated")) cls->encapsulated = true;
    if (acceptKeyword("partial")) cls->partial = true;
    if (acceptKeyword("expandable")) cls->expandable = true;
    const Token& kw = peek();
    if (kw.kind != Tok::Keyword) {
      fail(kw.loc, "expected a class definition (model, block, connector, package, record, "
                   "type, function), found " + describe(kw));
    }
    std::string word = kw.text;
    if (word == "model") cls->restriction = Restriction::Model;
    else if (word == "block") cls->restriction = Restriction::Block;
    else if (word == "connector") cls->restriction = Restriction::Connector;
    else if (word == "package") cls->restriction = Restriction::Package;
    else if (word == "record") cls->restriction = Restriction::Record;
    else if (word == "type") cls->restriction = Restriction::Type;
    else if (word == "function") cls->restriction = Restriction::Function;
    else if (word == "class") cls->restriction = Restriction::Class;
    else if (word == "optimization") cls->restriction = Restriction::Optimization;
    else if (word == "operator") unsupported(kw.loc, "'operator' (operator records)", "");
    else if (word == "pure" || word == "impure") unsupported(kw.loc, "'" + word + " function'", "");
    else {
      fail(kw.loc, "expected a class definition (model, block, connector, package, record, "
                   "type, function), found " + describe(kw));
    }
    next();
    if (cls->expandable) unsupported(kw.loc, "'expandable connector'", "declare the connector's variables explicitly");
    cls->loc = peek().loc;
    cls->name = ident("after '" + word + "'");

    // Short class definition or enumeration.
    if (accept(Tok::Equals)) {
      shortClass(*cls);
      return cls;
    }
    if (cls->restriction == Restriction::Optimization && peek().kind == Tok::LParen) {
      cls->classModification = classModification();
    }
    cls->description = stringComment();
    composition(*cls);
    const Token& endTok = peek();
    if (endTok.kind == Tok::End) {
      fail(cls->loc, "missing 'end " + cls->name + ";' for the " + word + " that starts here");
    }
    next();  // 'end'
    if (endTok.kind != Tok::Keyword || endTok.text != "end") {
      fail(endTok.loc, "expected 'end " + cls->name + "', found " + describe(endTok));
    }
    const Token& endName = peek();
    if (endName.kind != Tok::Ident || endName.text != cls->name) {
      fail(endName.loc, "'end' must repeat the class name: expected 'end " + cls->name +
                            ";', found " + describe(endName));
    }
    next();
    return cls;
  }

  void shortClass(ClassDef& cls) {
    if (acceptKeyword("enumeration")) {
      cls.isEnumeration = true;
      expect(Tok::LParen, "after 'enumeration'");
      if (peek().kind == Tok::Colon) unsupported(peek().loc, "'enumeration(:)'", "list the literals");
      if (peek().kind != Tok::RParen) {
        do {
          EnumLiteral lit;
          lit.loc = peek().loc;
          lit.name = ident("as an enumeration literal");
          lit.description = stringComment();
          optionalAnnotation();
          cls.literals.push_back(std::move(lit));
        } while (accept(Tok::Comma));
      }
      expect(Tok::RParen, "to close the enumeration");
    } else {
      cls.isShort = true;
      ComponentClause& base = cls.shortBase;
      base.loc = peek().loc;
      typePrefix(base);
      base.typeName = name();
      if (peek().kind == Tok::LBracket) base.dims = subscripts();
      ComponentDecl decl;
      decl.loc = base.loc;
      if (peek().kind == Tok::LParen) decl.mod = classModification();
      base.decls.push_back(std::move(decl));
    }
    cls.description = stringComment();
    if (acceptKeyword("annotation")) cls.annotation = classModification();
  }

  void composition(ClassDef& cls) {
    bool isProtected = false;
    for (;;) {
      const Token& t = peek();
      if (t.kind == Tok::End) return;
      if (t.kind == Tok::Keyword) {
        if (t.text == "end") return;
        if (t.text == "public") { next(); isProtected = false; continue; }
        if (t.text == "protected") { next(); isProtected = true; continue; }
        if (t.text == "equation") { next(); equationSection(cls.equations, false); continue; }
        if (t.text == "constraint") { next(); equationSection(cls.constraints, true); continue; }
        if (t.text == "initial" && isKeyword("equation", 1)) {
          next();
          next();
          equationSection(cls.initialEquations, false);
          continue;
        }
        if (t.text == "algorithm" && cls.restriction == Restriction::Function) {
          unsupported(t.loc, "a user-defined function (the algorithm of '" + cls.name + "')",
                      "write the expression inline where it is used");
        }
        if (t.text == "algorithm" || (t.text == "initial" && isKeyword("algorithm", 1))) {
          unsupported(t.loc, "an 'algorithm' section", "write the statements as equations");
        }
        if (t.text == "external") unsupported(t.loc, "'external' functions", "");
        if (t.text == "annotation") {
          next();
          cls.annotation = classModification();
          expect(Tok::Semicolon, "after the annotation");
          continue;
        }
      }
      element(cls, isProtected);
      expect(Tok::Semicolon, "at the end of the declaration");
    }
  }

  void element(ClassDef& cls, bool isProtected) {
    // An equation written before the 'equation' keyword.
    if (isKeyword("der") || isKeyword("connect") ||
        (peek().kind == Tok::Ident && (peek(1).kind == Tok::Equals || peek(1).kind == Tok::LParen))) {
      fail(peek().loc, "an equation cannot stand among the declarations: write 'equation' on a line before it");
    }
    const Token& t = peek();
    if (isKeyword("import")) unsupported(t.loc, "'import'", "refer to classes by their full name, e.g. Pneumo.Chambers.Volume");
    if (isKeyword("extends")) {
      ExtendsClause ext;
      ext.loc = next().loc;
      ext.base = name();
      if (peek().kind == Tok::LParen) ext.mod = classModification();
      optionalAnnotation();
      cls.extends.push_back(std::move(ext));
      return;
    }
    ComponentClause clause;
    clause.loc = t.loc;
    clause.isProtected = isProtected;
    for (;;) {
      if (acceptKeyword("redeclare")) { clause.isRedeclare = true; continue; }
      if (acceptKeyword("final")) { clause.isFinal = true; continue; }
      if (isKeyword("inner") || isKeyword("outer")) {
        unsupported(peek().loc, "'" + peek().text + "' (dynamic scoping)", "pass the value through a parameter or a connector");
      }
      if (acceptKeyword("replaceable")) { clause.isReplaceable = true; continue; }
      break;
    }
    if (clause.isRedeclare) unsupported(clause.loc, "'redeclare'", "");
    // A nested class definition.
    if (isKeyword("model") || isKeyword("block") || isKeyword("connector") || isKeyword("package") ||
        isKeyword("record") || isKeyword("type") || isKeyword("function") || isKeyword("class") ||
        isKeyword("partial") || isKeyword("encapsulated") || isKeyword("expandable") ||
        isKeyword("operator")) {
      ClassPtr nested = classDefinition();
      nested->parent = &cls;
      cls.classes.push_back(nested);
      return;
    }
    typePrefix(clause);
    clause.typeName = name();
    if (peek().kind == Tok::LBracket) clause.dims = subscripts();
    do {
      clause.decls.push_back(componentDeclaration());
    } while (accept(Tok::Comma));
    if (clause.isReplaceable && isKeyword("constrainedby")) unsupported(peek().loc, "'constrainedby'", "");
    cls.components.push_back(std::move(clause));
  }

  void typePrefix(ComponentClause& c) {
    if (acceptKeyword("flow")) c.connector = ConnectorKind::Flow;
    else if (acceptKeyword("stream")) c.connector = ConnectorKind::Stream;
    if (acceptKeyword("discrete")) c.variability = Variability::Discrete;
    else if (acceptKeyword("parameter")) c.variability = Variability::Parameter;
    else if (acceptKeyword("constant")) c.variability = Variability::Constant;
    if (acceptKeyword("input")) c.causality = Causality::Input;
    else if (acceptKeyword("output")) c.causality = Causality::Output;
  }

  ComponentDecl componentDeclaration() {
    ComponentDecl d;
    d.loc = peek().loc;
    d.name = ident("in a declaration");
    if (peek().kind == Tok::LBracket) d.dims = subscripts();
    d.mod = modification();
    if (acceptKeyword("if")) d.condition = expression();
    d.description = stringComment();
    optionalAnnotation();
    return d;
  }

  // --- Modifications -------------------------------------------------------

  Modification modification() {
    NestingGuard guard(*this);
    Modification m;
    m.loc = peek().loc;
    if (peek().kind == Tok::LParen) m = classModification();
    if (accept(Tok::Equals)) {
      m.value = expression();
    } else if (peek().kind == Tok::Assign) {
      fail(peek().loc, "':=' is for algorithms; use '=' in a declaration");
    }
    return m;
  }

  Modification classModification() {
    Modification m;
    m.loc = expect(Tok::LParen, "to start a modification").loc;
    if (peek().kind != Tok::RParen) {
      do {
        m.args.push_back(elementModifier());
      } while (accept(Tok::Comma));
    }
    expect(Tok::RParen, "to close the modification");
    return m;
  }

  ElementModifier elementModifier() {
    ElementModifier em;
    em.loc = peek().loc;
    for (;;) {
      if (acceptKeyword("each")) { em.each = true; continue; }
      if (acceptKeyword("final")) { em.final = true; continue; }
      break;
    }
    if (isKeyword("redeclare") || isKeyword("replaceable")) unsupported(peek().loc, "'" + peek().text + "' in a modification", "");
    em.path.push_back(ident("in a modification"));
    while (peek().kind == Tok::Dot) {
      next();
      em.path.push_back(ident("in a modification"));
    }
    em.mod = std::make_shared<Modification>(modification());
    stringComment();
    return em;
  }

  std::vector<ExprPtr> subscripts() {
    std::vector<ExprPtr> subs;
    expect(Tok::LBracket, "");
    do {
      if (peek().kind == Tok::Colon) {
        auto e = std::make_shared<Expr>();
        e->kind = ExprKind::Colon;
        e->loc = next().loc;
        subs.push_back(e);
      } else {
        subs.push_back(expression());
      }
    } while (accept(Tok::Comma));
    expect(Tok::RBracket, "to close the subscripts");
    return subs;
  }

  // --- Equations -----------------------------------------------------------

  void equationSection(std::vector<EquationPtr>& out, bool constraints) {
    for (;;) {
      const Token& t = peek();
      if (t.kind == Tok::End) return;
      if (t.kind == Tok::Keyword &&
          (t.text == "end" || t.text == "equation" || t.text == "public" ||
           t.text == "protected" || t.text == "algorithm" || t.text == "constraint" ||
           t.text == "external" || (t.text == "initial" && (isKeyword("equation", 1) || isKeyword("algorithm", 1))))) {
        return;
      }
      // The class annotation may follow the equations: composition() stores it.
      if (t.kind == Tok::Keyword && t.text == "annotation") return;
      out.push_back(equation(constraints));
      expect(Tok::Semicolon, "at the end of the equation");
    }
  }

  EquationPtr equation(bool constraints) {
    NestingGuard guard(*this);
    auto eq = std::make_shared<Equation>();
    eq->loc = peek().loc;
    if (acceptKeyword("connect")) {
      eq->kind = EquationKind::Connect;
      expect(Tok::LParen, "after 'connect'");
      eq->a = componentReference();
      expect(Tok::Comma, "between the two connectors of connect()");
      eq->b = componentReference();
      expect(Tok::RParen, "to close connect()");
    } else if (acceptKeyword("if")) {
      eq->kind = EquationKind::If;
      guardedBranches(*eq, "if", "elseif", constraints);
    } else if (acceptKeyword("when")) {
      eq->kind = EquationKind::When;
      guardedBranches(*eq, "when", "elsewhen", constraints);
    } else if (acceptKeyword("for")) {
      eq->kind = EquationKind::For;
      eq->iterator = ident("as the for-loop iterator");
      expectKeyword("in", "after the for-loop iterator");
      eq->range = expression();
      expectKeyword("loop", "after the for-loop range");
      eq->branches.emplace_back();
      while (!isKeyword("end")) {
        if (peek().kind == Tok::End) fail(eq->loc, "missing 'end for;' for the for-equation that starts here");
        eq->branches.back().push_back(equation(constraints));
        expect(Tok::Semicolon, "at the end of the equation");
      }
      next();
      expectKeyword("for", "after 'end' of a for-equation");
    } else {
      ExprPtr lhs = expression();
      if (accept(Tok::Equals)) {
        eq->kind = EquationKind::Simple;
        eq->lhs = lhs;
        eq->rhs = expression();
      } else if (peek().kind == Tok::Assign) {
        fail(peek().loc, "':=' is an assignment (algorithm sections); an equation uses '='");
      } else if (constraints) {
        eq->kind = EquationKind::Simple;
        eq->lhs = lhs;
      } else if (lhs->kind == ExprKind::Call) {
        eq->kind = EquationKind::Call;
        eq->lhs = lhs;
      } else {
        fail(peek().loc, "expected '=' in the equation, found " + describe(peek()));
      }
    }
    eq->description = stringComment();
    optionalAnnotation();
    return eq;
  }

  void guardedBranches(Equation& eq, const char* first, const char* again, bool constraints) {
    std::string kw = first;
    for (;;) {
      eq.conditions.push_back(expression());
      expectKeyword(kw == "when" || kw == "elsewhen" ? "then" : "then", "after the condition");
      eq.branches.emplace_back();
      for (;;) {
        if (isKeyword(again) || isKeyword("else") || isKeyword("end")) break;
        if (peek().kind == Tok::End) fail(eq.loc, std::string("missing 'end ") + first + ";' for the " + first + "-equation that starts here");
        eq.branches.back().push_back(equation(constraints));
        expect(Tok::Semicolon, "at the end of the equation");
      }
      if (acceptKeyword(again)) continue;
      break;
    }
    if (acceptKeyword("else")) {
      if (std::string(first) == "when") fail(eq.loc, "a when-equation has no 'else' branch; use 'elsewhen'");
      eq.branches.emplace_back();
      while (!isKeyword("end")) {
        if (peek().kind == Tok::End) fail(eq.loc, std::string("missing 'end ") + first + ";' for the " + first + "-equation that starts here");
        eq.branches.back().push_back(equation(constraints));
        expect(Tok::Semicolon, "at the end of the equation");
      }
    }
    expectKeyword("end", std::string("to close the ") + first + "-equation");
    expectKeyword(first, std::string("after 'end' of the ") + first + "-equation");
  }

  // --- Expressions ---------------------------------------------------------

  ExprPtr makeBinary(BinaryOp op, ExprPtr a, ExprPtr b, SourceLoc loc) {
    auto e = std::make_shared<Expr>();
    e->kind = ExprKind::Binary;
    e->binaryOp = op;
    e->loc = loc;
    e->args = {std::move(a), std::move(b)};
    return measured(std::move(e));
  }
  ExprPtr makeUnary(UnaryOp op, ExprPtr a, SourceLoc loc) {
    auto e = std::make_shared<Expr>();
    e->kind = ExprKind::Unary;
    e->unaryOp = op;
    e->loc = loc;
    e->args = {std::move(a)};
    return measured(std::move(e));
  }

  ExprPtr expression() {
    NestingGuard guard(*this);
    if (isKeyword("if")) {
      auto e = std::make_shared<Expr>();
      e->kind = ExprKind::If;
      e->loc = next().loc;
      e->conditions.push_back(expression());
      expectKeyword("then", "after the condition of an if-expression");
      e->values.push_back(expression());
      while (acceptKeyword("elseif")) {
        e->conditions.push_back(expression());
        expectKeyword("then", "after the condition of an elseif");
        e->values.push_back(expression());
      }
      expectKeyword("else", "in the if-expression (an if-expression always needs an else branch)");
      e->values.push_back(expression());
      return measured(std::move(e));
    }
    return simpleExpression();
  }

  ExprPtr simpleExpression() {
    ExprPtr first = logicalExpression();
    if (peek().kind != Tok::Colon) return first;
    auto e = std::make_shared<Expr>();
    e->kind = ExprKind::Range;
    e->loc = first->loc;
    e->args.push_back(first);
    next();
    e->args.push_back(logicalExpression());
    if (accept(Tok::Colon)) e->args.push_back(logicalExpression());
    return measured(std::move(e));
  }

  ExprPtr logicalExpression() {
    ExprPtr e = logicalTerm();
    while (isKeyword("or")) {
      SourceLoc loc = next().loc;
      e = makeBinary(BinaryOp::Or, e, logicalTerm(), loc);
    }
    return e;
  }

  ExprPtr logicalTerm() {
    ExprPtr e = logicalFactor();
    while (isKeyword("and")) {
      SourceLoc loc = next().loc;
      e = makeBinary(BinaryOp::And, e, logicalFactor(), loc);
    }
    return e;
  }

  ExprPtr logicalFactor() {
    if (isKeyword("not")) {
      SourceLoc loc = next().loc;
      return makeUnary(UnaryOp::Not, relation(), loc);
    }
    return relation();
  }

  ExprPtr relation() {
    ExprPtr e = arithmetic();
    BinaryOp op;
    switch (peek().kind) {
      case Tok::Less: op = BinaryOp::Lt; break;
      case Tok::LessEq: op = BinaryOp::Le; break;
      case Tok::Greater: op = BinaryOp::Gt; break;
      case Tok::GreaterEq: op = BinaryOp::Ge; break;
      case Tok::EqEq: op = BinaryOp::Eq; break;
      case Tok::NotEq: op = BinaryOp::Ne; break;
      default: return e;
    }
    SourceLoc loc = next().loc;
    return makeBinary(op, e, arithmetic(), loc);
  }

  ExprPtr arithmetic() {
    ExprPtr e;
    if (peek().kind == Tok::Minus || peek().kind == Tok::Plus) {
      bool minus = peek().kind == Tok::Minus;
      SourceLoc loc = next().loc;
      e = makeUnary(minus ? UnaryOp::Neg : UnaryOp::Plus, term(), loc);
    } else {
      e = term();
    }
    for (;;) {
      if (peek().kind == Tok::Plus || peek().kind == Tok::Minus) {
        BinaryOp op = peek().kind == Tok::Plus ? BinaryOp::Add : BinaryOp::Sub;
        SourceLoc loc = next().loc;
        e = makeBinary(op, e, term(), loc);
      } else if (peek().kind == Tok::ElemOp) {
        elementwise();
      } else {
        return e;
      }
    }
  }

  [[noreturn]] void elementwise() {
    unsupported(peek().loc, "the element-wise operator '" + peek().text + "'", "use scalar operators");
  }

  ExprPtr term() {
    ExprPtr e = factor();
    for (;;) {
      if (peek().kind == Tok::Star || peek().kind == Tok::Slash) {
        BinaryOp op = peek().kind == Tok::Star ? BinaryOp::Mul : BinaryOp::Div;
        SourceLoc loc = next().loc;
        e = makeBinary(op, e, factor(), loc);
      } else if (peek().kind == Tok::ElemOp) {
        elementwise();
      } else {
        return e;
      }
    }
  }

  ExprPtr factor() {
    ExprPtr e = primary();
    if (peek().kind == Tok::Caret) {
      SourceLoc loc = next().loc;
      // Modelica's '^' is not associative: a^b^c is a syntax error.
      e = makeBinary(BinaryOp::Pow, e, primary(), loc);
      if (peek().kind == Tok::Caret) fail(peek().loc, "'a^b^c' is ambiguous in Modelica: add parentheses");
    }
    return e;
  }

  ExprPtr primary() {
    const Token& t = peek();
    auto e = std::make_shared<Expr>();
    e->loc = t.loc;
    switch (t.kind) {
      case Tok::Number:
        e->kind = ExprKind::Number;
        e->number = t.number;
        e->isInteger = t.isInteger;
        e->text = t.text;
        next();
        return e;
      case Tok::String:
        e->kind = ExprKind::String;
        e->text = stringComment();
        return e;
      case Tok::LParen: {
        next();
        ExprPtr inner = expression();
        if (peek().kind == Tok::Comma) unsupported(peek().loc, "an output expression list '(a, b)'", "");
        expect(Tok::RParen, "to close the parenthesis");
        return inner;
      }
      case Tok::LBrace: {
        next();
        e->kind = ExprKind::Array;
        if (peek().kind != Tok::RBrace) {
          do {
            e->args.push_back(expression());
            if (isKeyword("for")) unsupported(peek().loc, "an array comprehension", "");
          } while (accept(Tok::Comma));
        }
        expect(Tok::RBrace, "to close the array");
        return measured(std::move(e));
      }
      case Tok::LBracket: {
        next();
        e->kind = ExprKind::Array;
        do {
          e->args.push_back(expression());
          if (peek().kind == Tok::Semicolon) unsupported(peek().loc, "matrix constructors '[a, b; c, d]'", "");
        } while (accept(Tok::Comma));
        expect(Tok::RBracket, "to close the array");
        return measured(std::move(e));
      }
      case Tok::Keyword:
        if (t.text == "true" || t.text == "false") {
          e->kind = ExprKind::Bool;
          e->boolean = t.text == "true";
          next();
          return e;
        }
        if (t.text == "der" || t.text == "initial" || t.text == "pure") {
          e->kind = ExprKind::Call;
          e->ref.loc = t.loc;
          e->ref.parts.push_back({t.text, {}});
          next();
          callArguments(*e);
          return measured(std::move(e));
        }
        if (t.text == "end") {
          e->kind = ExprKind::End;
          next();
          return e;
        }
        if (t.text == "function") unsupported(t.loc, "a function partial application", "");
        fail(t.loc, "expected an expression, found " + describe(t));
      case Tok::Ident:
      case Tok::Dot: {
        e->ref = componentReference();
        if (peek().kind == Tok::LParen) {
          e->kind = ExprKind::Call;
          callArguments(*e);
        } else {
          e->kind = ExprKind::Ref;
        }
        return measured(std::move(e));
      }
      default:
        fail(t.loc, "expected an expression, found " + describe(t));
    }
  }

  ComponentRef componentReference() {
    ComponentRef ref;
    ref.loc = peek().loc;
    if (accept(Tok::Dot)) ref.global = true;
    for (;;) {
      RefPart part;
      part.name = ident("in a reference");
      if (peek().kind == Tok::LBracket) part.subscripts = subscripts();
      ref.parts.push_back(std::move(part));
      if (peek().kind == Tok::Dot && peek(1).kind == Tok::Ident) {
        next();
        continue;
      }
      break;
    }
    return ref;
  }

  void callArguments(Expr& call) {
    expect(Tok::LParen, "to start the argument list");
    if (peek().kind != Tok::RParen) {
      do {
        if (peek().kind == Tok::Ident && peek(1).kind == Tok::Equals) {
          NamedArg arg;
          arg.name = next().text;
          next();
          arg.value = expression();
          call.namedArgs.push_back(std::move(arg));
        } else {
          if (!call.namedArgs.empty()) fail(peek().loc, "positional arguments must come before named ones");
          call.args.push_back(expression());
          if (isKeyword("for")) unsupported(peek().loc, "a reduction or comprehension 'f(x for x in ...)'", "");
        }
      } while (accept(Tok::Comma));
    }
    expect(Tok::RParen, "to close the argument list");
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int nesting_ = 0;
};

}  // namespace

StoredDefinition parseFile(const SourceFile& file) { return Parser(file).storedDefinition(); }

ExprPtr parseExpression(const SourceFile& file) { return Parser(file).wholeExpression(); }

}  // namespace pneumo::lang
