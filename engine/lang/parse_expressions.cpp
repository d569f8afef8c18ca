// The grammar of expressions: precedence levels from if-expressions and logical
// operators down to primaries, component references and call arguments.
#include "engine/lang/parser_impl.h"

namespace pneumo::lang::detail {

ExprPtr Parser::makeBinary(BinaryOp op, ExprPtr a, ExprPtr b, SourceLoc loc) {
  auto e = std::make_shared<Expr>();
  e->kind = ExprKind::Binary;
  e->binaryOp = op;
  e->loc = loc;
  e->args = {std::move(a), std::move(b)};
  return measured(std::move(e));
}

ExprPtr Parser::makeUnary(UnaryOp op, ExprPtr a, SourceLoc loc) {
  auto e = std::make_shared<Expr>();
  e->kind = ExprKind::Unary;
  e->unaryOp = op;
  e->loc = loc;
  e->args = {std::move(a)};
  return measured(std::move(e));
}

ExprPtr Parser::expression() {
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

ExprPtr Parser::simpleExpression() {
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

ExprPtr Parser::logicalExpression() {
  ExprPtr e = logicalTerm();
  while (isKeyword("or")) {
    SourceLoc loc = next().loc;
    e = makeBinary(BinaryOp::Or, e, logicalTerm(), loc);
  }
  return e;
}

ExprPtr Parser::logicalTerm() {
  ExprPtr e = logicalFactor();
  while (isKeyword("and")) {
    SourceLoc loc = next().loc;
    e = makeBinary(BinaryOp::And, e, logicalFactor(), loc);
  }
  return e;
}

ExprPtr Parser::logicalFactor() {
  if (isKeyword("not")) {
    SourceLoc loc = next().loc;
    return makeUnary(UnaryOp::Not, relation(), loc);
  }
  return relation();
}

ExprPtr Parser::relation() {
  ExprPtr e = arithmetic();
  BinaryOp op;
  switch (peek().kind) {
    case Tok::Less:
      op = BinaryOp::Lt;
      break;
    case Tok::LessEq:
      op = BinaryOp::Le;
      break;
    case Tok::Greater:
      op = BinaryOp::Gt;
      break;
    case Tok::GreaterEq:
      op = BinaryOp::Ge;
      break;
    case Tok::EqEq:
      op = BinaryOp::Eq;
      break;
    case Tok::NotEq:
      op = BinaryOp::Ne;
      break;
    default:
      return e;
  }
  SourceLoc loc = next().loc;
  return makeBinary(op, e, arithmetic(), loc);
}

ExprPtr Parser::arithmetic() {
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
    } else if (peek().kind == Tok::ElemOp && (peek().text == ".+" || peek().text == ".-")) {
      BinaryOp op = peek().text == ".+" ? BinaryOp::ElemAdd : BinaryOp::ElemSub;
      SourceLoc loc = next().loc;
      e = makeBinary(op, e, term(), loc);
    } else {
      return e;
    }
  }
}

std::vector<ForIterator> Parser::forIterators() {
  std::vector<ForIterator> its;
  do {
    ForIterator it;
    it.loc = peek().loc;
    it.name = ident("as the iterator");
    if (!isKeyword("in"))
      unsupported(peek().loc, "an iterator without 'in range'", "write 'for i in 1:n'");
    next();
    it.range = expression();
    its.push_back(std::move(it));
  } while (accept(Tok::Comma));
  return its;
}

ExprPtr Parser::term() {
  ExprPtr e = factor();
  for (;;) {
    if (peek().kind == Tok::Star || peek().kind == Tok::Slash) {
      BinaryOp op = peek().kind == Tok::Star ? BinaryOp::Mul : BinaryOp::Div;
      SourceLoc loc = next().loc;
      e = makeBinary(op, e, factor(), loc);
    } else if (peek().kind == Tok::ElemOp && (peek().text == ".*" || peek().text == "./")) {
      BinaryOp op = peek().text == ".*" ? BinaryOp::ElemMul : BinaryOp::ElemDiv;
      SourceLoc loc = next().loc;
      e = makeBinary(op, e, factor(), loc);
    } else {
      return e;
    }
  }
}

ExprPtr Parser::factor() {
  ExprPtr e = primary();
  if (peek().kind == Tok::Caret || (peek().kind == Tok::ElemOp && peek().text == ".^")) {
    BinaryOp op = peek().kind == Tok::Caret ? BinaryOp::Pow : BinaryOp::ElemPow;
    SourceLoc loc = next().loc;
    // Modelica's '^' is not associative: a^b^c is a syntax error.
    e = makeBinary(op, e, primary(), loc);
    if (peek().kind == Tok::Caret || (peek().kind == Tok::ElemOp && peek().text == ".^"))
      fail(peek().loc, "'a^b^c' is ambiguous in Modelica: add parentheses");
  }
  return e;
}

ExprPtr Parser::primary() {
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
      // An output expression list (a, , b): parts may be omitted.
      ExprPtr inner = peek().kind == Tok::Comma ? nullptr : expression();
      if (peek().kind == Tok::Comma) {
        e->kind = ExprKind::Tuple;
        e->args.push_back(inner);
        while (accept(Tok::Comma)) {
          e->args.push_back(peek().kind == Tok::Comma || peek().kind == Tok::RParen ? nullptr
                                                                                    : expression());
        }
        expect(Tok::RParen, "to close the output list");
        return measured(std::move(e));
      }
      expect(Tok::RParen, "to close the parenthesis");
      return inner;
    }
    case Tok::LBrace: {
      next();
      e->kind = ExprKind::Array;
      if (peek().kind != Tok::RBrace) {
        e->args.push_back(expression());
        if (acceptKeyword("for")) {
          e->iterators = forIterators();
        } else {
          while (accept(Tok::Comma)) e->args.push_back(expression());
        }
      }
      expect(Tok::RBrace, "to close the array");
      return measured(std::move(e));
    }
    case Tok::LBracket: {
      next();
      e->kind = ExprKind::Matrix;
      do {
        e->rows.emplace_back();
        do {
          e->rows.back().push_back(expression());
        } while (accept(Tok::Comma));
      } while (accept(Tok::Semicolon));
      expect(Tok::RBracket, "to close the matrix");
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

ComponentRef Parser::componentReference() {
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

void Parser::callArguments(Expr& call) {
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
        if (!call.namedArgs.empty())
          fail(peek().loc, "positional arguments must come before named ones");
        call.args.push_back(expression());
        if (acceptKeyword("for")) {
          if (call.args.size() != 1)
            fail(call.args.back()->loc, "a reduction 'f(expr for i in r)' takes one expression");
          call.iterators = forIterators();
          break;
        }
      }
    } while (accept(Tok::Comma));
  }
  expect(Tok::RParen, "to close the argument list");
}

}  // namespace pneumo::lang::detail
