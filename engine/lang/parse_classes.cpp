// The grammar of classes: class definitions (long and short), compositions,
// elements and component declarations, modifications and array subscripts.
#include "engine/lang/parser_impl.h"

namespace pneumo::lang::detail {

ClassPtr Parser::classDefinition() {
  NestingGuard guard(*this);
  auto cls = std::make_shared<ClassDef>();
  cls->loc = peek().loc;
  if (acceptKeyword("encapsulated")) cls->encapsulated = true;
  if (acceptKeyword("partial")) cls->partial = true;
  if (acceptKeyword("expandable")) cls->expandable = true;
  const Token& kw = peek();
  if (kw.kind != Tok::Keyword) {
    fail(kw.loc,
         "expected a class definition (model, block, connector, package, record, "
         "type, function), found " +
             describe(kw));
  }
  std::string word = kw.text;
  if (word == "model")
    cls->restriction = Restriction::Model;
  else if (word == "block")
    cls->restriction = Restriction::Block;
  else if (word == "connector")
    cls->restriction = Restriction::Connector;
  else if (word == "package")
    cls->restriction = Restriction::Package;
  else if (word == "record")
    cls->restriction = Restriction::Record;
  else if (word == "type")
    cls->restriction = Restriction::Type;
  else if (word == "function")
    cls->restriction = Restriction::Function;
  else if (word == "class")
    cls->restriction = Restriction::Class;
  else if (word == "optimization")
    cls->restriction = Restriction::Optimization;
  else if (word == "operator")
    unsupported(kw.loc, "'operator' (operator records)", "");
  else if ((word == "pure" || word == "impure") && isKeyword("function", 1)) {
    cls->restriction = Restriction::Function;
    cls->isPure = word == "pure";
    next();
  } else {
    fail(kw.loc,
         "expected a class definition (model, block, connector, package, record, "
         "type, function), found " +
             describe(kw));
  }
  next();
  if (cls->expandable)
    unsupported(kw.loc, "'expandable connector'", "declare the connector's variables explicitly");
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

void Parser::shortClass(ClassDef& cls) {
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

void Parser::composition(ClassDef& cls) {
  bool isProtected = false;
  for (;;) {
    const Token& t = peek();
    if (t.kind == Tok::End) return;
    if (t.kind == Tok::Keyword) {
      if (t.text == "end") return;
      if (t.text == "public") {
        next();
        isProtected = false;
        continue;
      }
      if (t.text == "protected") {
        next();
        isProtected = true;
        continue;
      }
      if (t.text == "equation") {
        next();
        equationSection(cls.equations, false);
        continue;
      }
      if (t.text == "constraint") {
        next();
        equationSection(cls.constraints, true);
        continue;
      }
      if (t.text == "initial" && isKeyword("equation", 1)) {
        next();
        next();
        equationSection(cls.initialEquations, false);
        continue;
      }
      if (t.text == "algorithm") {
        next();
        cls.algorithms.emplace_back();
        algorithmSection(cls.algorithms.back());
        continue;
      }
      if (t.text == "initial" && isKeyword("algorithm", 1)) {
        next();
        next();
        cls.initialAlgorithms.emplace_back();
        algorithmSection(cls.initialAlgorithms.back());
        continue;
      }
      if (t.text == "external") {
        externalClause(cls);
        continue;
      }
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

void Parser::element(ClassDef& cls, bool isProtected) {
  // An equation written before the 'equation' keyword.
  if (isKeyword("der") || isKeyword("connect") ||
      (peek().kind == Tok::Ident && (peek(1).kind == Tok::Equals || peek(1).kind == Tok::LParen))) {
    fail(peek().loc,
         "an equation cannot stand among the declarations: write 'equation' on a line before it");
  }
  const Token& t = peek();
  if (isKeyword("import"))
    unsupported(t.loc, "'import'",
                "refer to classes by their full name, e.g. Pneumo.Chambers.Volume");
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
    if (acceptKeyword("redeclare")) {
      clause.isRedeclare = true;
      continue;
    }
    if (acceptKeyword("final")) {
      clause.isFinal = true;
      continue;
    }
    if (isKeyword("inner") || isKeyword("outer")) {
      unsupported(peek().loc, "'" + peek().text + "' (dynamic scoping)",
                  "pass the value through a parameter or a connector");
    }
    if (acceptKeyword("replaceable")) {
      clause.isReplaceable = true;
      continue;
    }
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
  if (clause.isReplaceable && isKeyword("constrainedby"))
    unsupported(peek().loc, "'constrainedby'", "");
  cls.components.push_back(std::move(clause));
}

void Parser::typePrefix(ComponentClause& c) {
  if (acceptKeyword("flow"))
    c.connector = ConnectorKind::Flow;
  else if (acceptKeyword("stream"))
    c.connector = ConnectorKind::Stream;
  if (acceptKeyword("discrete"))
    c.variability = Variability::Discrete;
  else if (acceptKeyword("parameter"))
    c.variability = Variability::Parameter;
  else if (acceptKeyword("constant"))
    c.variability = Variability::Constant;
  if (acceptKeyword("input"))
    c.causality = Causality::Input;
  else if (acceptKeyword("output"))
    c.causality = Causality::Output;
}

ComponentDecl Parser::componentDeclaration() {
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

Modification Parser::modification() {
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

Modification Parser::classModification() {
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

ElementModifier Parser::elementModifier() {
  ElementModifier em;
  em.loc = peek().loc;
  for (;;) {
    if (acceptKeyword("each")) {
      em.each = true;
      continue;
    }
    if (acceptKeyword("final")) {
      em.final = true;
      continue;
    }
    break;
  }
  if (isKeyword("redeclare") || isKeyword("replaceable"))
    unsupported(peek().loc, "'" + peek().text + "' in a modification", "");
  em.path.push_back(ident("in a modification"));
  while (peek().kind == Tok::Dot) {
    next();
    em.path.push_back(ident("in a modification"));
  }
  em.mod = std::make_shared<Modification>(modification());
  stringComment();
  return em;
}

std::vector<ExprPtr> Parser::subscripts() {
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

}  // namespace pneumo::lang::detail
