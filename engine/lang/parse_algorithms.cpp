// The grammar of algorithm sections: assignments (also to an output list), call statements,
// if/for/while/when statements, break and return; and the external clause of a function.
#include "engine/lang/parser_impl.h"

namespace pneumo::lang::detail {

namespace {
bool isSectionKeyword(const Token& t) {
  return t.kind == Tok::Keyword &&
         (t.text == "end" || t.text == "equation" || t.text == "public" || t.text == "protected" ||
          t.text == "algorithm" || t.text == "constraint" || t.text == "external" ||
          t.text == "initial" || t.text == "annotation");
}
}  // namespace

void Parser::algorithmSection(std::vector<StatementPtr>& out) {
  for (;;) {
    const Token& t = peek();
    if (t.kind == Tok::End || isSectionKeyword(t)) return;
    out.push_back(statement());
    expect(Tok::Semicolon, "at the end of the statement");
  }
}

// Statements up to one of the stop keywords (not consumed); `closer` names the construct.
void Parser::statementBlock(std::vector<StatementPtr>& out, const char* closer,
                            std::initializer_list<const char*> stops) {
  SourceLoc start = peek().loc;
  for (;;) {
    for (const char* s : stops) {
      if (isKeyword(s)) return;
    }
    if (peek().kind == Tok::End)
      fail(start, std::string("missing 'end ") + closer + ";' for the " + closer +
                      "-statement before here");
    out.push_back(statement());
    expect(Tok::Semicolon, "at the end of the statement");
  }
}

StatementPtr Parser::statement() {
  NestingGuard guard(*this);
  auto st = std::make_shared<Statement>();
  st->loc = peek().loc;
  if (acceptKeyword("break")) {
    st->kind = StatementKind::Break;
  } else if (acceptKeyword("return")) {
    st->kind = StatementKind::Return;
  } else if (isKeyword("if") || isKeyword("when")) {
    const bool isIf = isKeyword("if");
    const char* word = isIf ? "if" : "when";
    const char* again = isIf ? "elseif" : "elsewhen";
    next();
    st->kind = isIf ? StatementKind::If : StatementKind::When;
    for (;;) {
      st->conditions.push_back(expression());
      expectKeyword("then", "after the condition");
      st->branches.emplace_back();
      statementBlock(st->branches.back(), word, {again, "else", "end"});
      if (acceptKeyword(again)) continue;
      break;
    }
    if (isIf && acceptKeyword("else")) {
      st->branches.emplace_back();
      statementBlock(st->branches.back(), word, {"end"});
    }
    expectKeyword("end", std::string("to close the ") + word + "-statement");
    expectKeyword(word, std::string("after 'end' of the ") + word + "-statement");
  } else if (acceptKeyword("for")) {
    st->kind = StatementKind::For;
    st->iterator = ident("as the for-loop iterator");
    expectKeyword("in", "after the for-loop iterator");
    st->range = expression();
    expectKeyword("loop", "after the for-loop range");
    st->branches.emplace_back();
    statementBlock(st->branches.back(), "for", {"end"});
    next();
    expectKeyword("for", "after 'end' of a for-statement");
  } else if (acceptKeyword("while")) {
    st->kind = StatementKind::While;
    st->conditions.push_back(expression());
    expectKeyword("loop", "after the while condition");
    st->branches.emplace_back();
    statementBlock(st->branches.back(), "while", {"end"});
    next();
    expectKeyword("while", "after 'end' of a while-statement");
  } else {
    ExprPtr lhs = expression();
    if (accept(Tok::Assign)) {
      if (lhs->kind != ExprKind::Ref && lhs->kind != ExprKind::Tuple)
        fail(lhs->loc, "the left side of ':=' must be a variable or an output list (a, b)");
      st->kind = StatementKind::Assign;
      st->lhs = lhs;
      st->rhs = expression();
    } else if (peek().kind == Tok::Equals) {
      fail(peek().loc, "'=' is an equation; an algorithm assigns with ':='");
    } else if (lhs->kind == ExprKind::Call) {
      st->kind = StatementKind::Call;
      st->lhs = lhs;
    } else {
      fail(peek().loc, "expected ':=' in the statement, found " + describe(peek()));
    }
  }
  stringComment();
  optionalAnnotation();
  return st;
}

// external ["language"] [[output =] name(args)] [annotation(...)];
void Parser::externalClause(ClassDef& cls) {
  ExternalDecl ext;
  ext.loc = next().loc;
  if (peek().kind == Tok::String) ext.language = stringComment();
  if (peek().kind == Tok::Ident) {
    ExprPtr first = expression();
    if (accept(Tok::Equals)) {
      ext.output = first;
      first = expression();
    }
    if (first->kind != ExprKind::Call || first->ref.parts.size() != 1)
      fail(first->loc, "expected the external function call, e.g. y = f(x)");
    ext.functionName = first->ref.parts[0].name;
    ext.args = first->args;
    ext.explicitCall = true;
  }
  if (acceptKeyword("annotation")) ext.annotation = classModification();
  expect(Tok::Semicolon, "after the external clause");
  cls.external = std::move(ext);
}

}  // namespace pneumo::lang::detail
