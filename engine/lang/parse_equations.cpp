// The grammar of equation sections: equations, connect(), if- and when-equations
// with their guarded branches, and the constraint sections of optimization classes.
#include "engine/lang/parser_impl.h"

namespace pneumo::lang::detail {

void Parser::equationSection(std::vector<EquationPtr>& out, bool constraints) {
  for (;;) {
    const Token& t = peek();
    if (t.kind == Tok::End) return;
    if (t.kind == Tok::Keyword &&
        (t.text == "end" || t.text == "equation" || t.text == "public" || t.text == "protected" ||
         t.text == "algorithm" || t.text == "external" ||
         (t.text == "initial" && (isKeyword("equation", 1) || isKeyword("algorithm", 1))))) {
      return;
    }
    // 'constraint' starts Optimica's section; elsewhere too when what follows cannot continue
    // an equation that starts with a variable named constraint (the flattener then says that
    // constraint sections belong to optimization classes).
    if (t.kind == Tok::Ident && t.text == "constraint") {
      const Token& after = peek(1);
      bool continues =
          (after.kind != Tok::Ident && after.kind != Tok::Number && after.kind != Tok::String &&
           after.kind != Tok::Keyword && after.kind != Tok::LBrace && after.kind != Tok::End) ||
          (after.kind == Tok::Keyword && (after.text == "and" || after.text == "or"));
      if (inOptimization_ || !continues) {
        constraintSectionNext_ = true;
        return;
      }
    }
    // The class annotation may follow the equations: composition() stores it.
    if (t.kind == Tok::Keyword && t.text == "annotation") return;
    out.push_back(equation(constraints));
    expect(Tok::Semicolon, "at the end of the equation");
  }
}

EquationPtr Parser::equation(bool constraints) {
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
      if (peek().kind == Tok::End)
        fail(eq->loc, "missing 'end for;' for the for-equation that starts here");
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

void Parser::guardedBranches(Equation& eq, const char* first, const char* again, bool constraints) {
  std::string kw = first;
  for (;;) {
    eq.conditions.push_back(expression());
    expectKeyword(kw == "when" || kw == "elsewhen" ? "then" : "then", "after the condition");
    eq.branches.emplace_back();
    for (;;) {
      if (isKeyword(again) || isKeyword("else") || isKeyword("end")) break;
      if (peek().kind == Tok::End)
        fail(eq.loc, std::string("missing 'end ") + first + ";' for the " + first +
                         "-equation that starts here");
      eq.branches.back().push_back(equation(constraints));
      expect(Tok::Semicolon, "at the end of the equation");
    }
    if (acceptKeyword(again)) continue;
    break;
  }
  if (acceptKeyword("else")) {
    if (std::string(first) == "when")
      fail(eq.loc, "a when-equation has no 'else' branch; use 'elsewhen'");
    eq.branches.emplace_back();
    while (!isKeyword("end")) {
      if (peek().kind == Tok::End)
        fail(eq.loc, std::string("missing 'end ") + first + ";' for the " + first +
                         "-equation that starts here");
      eq.branches.back().push_back(equation(constraints));
      expect(Tok::Semicolon, "at the end of the equation");
    }
  }
  expectKeyword("end", std::string("to close the ") + first + "-equation");
  expectKeyword(first, std::string("after 'end' of the ") + first + "-equation");
}

}  // namespace pneumo::lang::detail
