// The recursive-descent Parser class, private to engine/lang/: token access and
// error reporting here, the grammar in one file per part (listed at the
// declarations below). The public entry is parser.h.
#pragma once

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/lang/ast.h"
#include "engine/lang/diagnostics.h"
#include "engine/lang/lexer.h"

namespace pneumo::lang::detail {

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
    if (peek().kind != Tok::End)
      fail(peek().loc, "unexpected " + describe(peek()) + " after the expression");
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
                                   " levels deep here: split it into smaller parts (intermediate "
                                   "variables or classes)");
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
    for (const ForIterator& it : e->iterators) visit(it.range);
    for (const auto& row : e->rows) {
      for (const ExprPtr& x : row) visit(x);
    }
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
      case Tok::End:
        return "end of file";
      case Tok::Ident:
        return "name '" + t.text + "'";
      case Tok::Number:
        return "number " + t.text;
      case Tok::String:
        return "string \"" + t.text + "\"";
      case Tok::Keyword:
        return "keyword '" + t.text + "'";
      default:
        return "'" + t.text + "'";
    }
  }
  static const char* spelling(Tok kind) {
    switch (kind) {
      case Tok::LParen:
        return "'('";
      case Tok::RParen:
        return "')'";
      case Tok::LBracket:
        return "'['";
      case Tok::RBracket:
        return "']'";
      case Tok::LBrace:
        return "'{'";
      case Tok::RBrace:
        return "'}'";
      case Tok::Comma:
        return "','";
      case Tok::Semicolon:
        return "';'";
      case Tok::Equals:
        return "'='";
      case Tok::Ident:
        return "a name";
      default:
        return "a token";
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
      fail(peek().loc,
           "'" + peek().text + "' is a reserved word and cannot be used as a name " + context);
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

  // --- Classes and modifications (parse_classes.cpp)
  ClassPtr classDefinition();
  void shortClass(ClassDef& cls);
  void composition(ClassDef& cls);
  void element(ClassDef& cls, bool isProtected);
  bool startsClassDefinition() const;
  void constrainingClause(std::optional<ComponentRef>& base, Modification& mod);
  void importClause(ClassDef& cls);
  void typePrefix(ComponentClause& c);
  ComponentDecl componentDeclaration();
  Modification modification();
  Modification classModification();
  ElementModifier elementModifier();
  std::vector<ExprPtr> subscripts();

  // --- Equations (parse_equations.cpp)
  void equationSection(std::vector<EquationPtr>& out, bool constraints);
  EquationPtr equation(bool constraints);
  void guardedBranches(Equation& eq, const char* first, const char* again, bool constraints);

  // --- Algorithms (parse_algorithms.cpp)
  void algorithmSection(std::vector<StatementPtr>& out);
  StatementPtr statement();
  void statementBlock(std::vector<StatementPtr>& out, const char* closer,
                      std::initializer_list<const char*> stops);
  void externalClause(ClassDef& cls);

  // --- Expressions (parse_expressions.cpp)
  ExprPtr makeBinary(BinaryOp op, ExprPtr a, ExprPtr b, SourceLoc loc);
  ExprPtr makeUnary(UnaryOp op, ExprPtr a, SourceLoc loc);
  ExprPtr expression();
  ExprPtr simpleExpression();
  ExprPtr logicalExpression();
  ExprPtr logicalTerm();
  ExprPtr logicalFactor();
  ExprPtr relation();
  ExprPtr arithmetic();
  // The iterators after 'for' in a comprehension or reduction: i in r, j in s.
  std::vector<ForIterator> forIterators();
  ExprPtr term();
  ExprPtr factor();
  ExprPtr primary();
  ComponentRef componentReference();
  void callArguments(Expr& call);

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int nesting_ = 0;
  // Inside the body of an optimization class (where 'constraint' starts a section).
  bool inOptimization_ = false;
  // An equation section ended at a line 'constraint' that starts a constraint section.
  bool constraintSectionNext_ = false;
};

}  // namespace pneumo::lang::detail
