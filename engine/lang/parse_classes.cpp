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
  // class-prefixes: [expandable] connector, [pure|impure] [operator] function, [operator] record.
  if (acceptKeyword("expandable")) cls->expandable = true;
  if (acceptKeyword("pure"))
    cls->isPure = true;
  else if (acceptKeyword("impure"))
    cls->isImpure = true;
  SourceLoc operatorLoc = peek().loc;
  if (isKeyword("operator") && (isKeyword("record", 1) || isKeyword("function", 1))) {
    next();
    cls->isOperator = true;
  }
  const Token& kw = peek();
  // 'optimization' is an Optimica word: a class keyword only when a class name follows.
  bool optimization =
      kw.kind == Tok::Ident && kw.text == "optimization" && peek(1).kind == Tok::Ident;
  if (kw.kind != Tok::Keyword && !optimization) {
    fail(kw.loc,
         "expected a class definition (model, block, connector, package, record, "
         "type, function), found " +
             describe(kw));
  }
  std::string word = kw.text;
  SourceLoc kwLoc = kw.loc;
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
  else if (optimization)
    cls->restriction = Restriction::Optimization;
  else if (word == "operator")
    cls->restriction = Restriction::Operator;
  else {
    fail(kw.loc,
         "expected a class definition (model, block, connector, package, record, "
         "type, function), found " +
             describe(kw));
  }
  if (cls->expandable && cls->restriction != Restriction::Connector)
    fail(kwLoc, "'expandable' applies to connectors only, not to a " + word);
  if ((cls->isPure || cls->isImpure) && cls->restriction != Restriction::Function)
    fail(kwLoc, std::string("'") + (cls->isPure ? "pure" : "impure") +
                    "' applies to functions only, not to a " + word);
  next();
  if (cls->isOperator || cls->restriction == Restriction::Operator) {
    cls->deferred.push_back({std::string("'operator") + (cls->isOperator ? " " + word : "") +
                                 "' (operator overloading)",
                             "", cls->isOperator ? operatorLoc : kwLoc});
  }
  // class extends Name(mods) ... end Name; extends the inherited class of that name.
  if (acceptKeyword("extends")) {
    cls->isClassExtends = true;
  }
  cls->loc = peek().loc;
  cls->name = ident("after '" + word + "'");

  // Short class definition or enumeration.
  if (!cls->isClassExtends && accept(Tok::Equals)) {
    shortClass(*cls);
    return cls;
  }
  if ((optimization || cls->isClassExtends) && peek().kind == Tok::LParen) {
    cls->classModification = classModification();
  }
  cls->description = stringComment();
  bool enclosingOptimization = inOptimization_;
  inOptimization_ = optimization;
  composition(*cls);
  inOptimization_ = enclosingOptimization;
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

bool Parser::startsClassDefinition() const {
  static const char* const words[] = {
      "model", "block",   "connector",    "package",    "record",   "type", "function",
      "class", "partial", "encapsulated", "expandable", "operator", "pure", "impure"};
  for (const char* w : words) {
    if (isKeyword(w)) return true;
  }
  return peek().kind == Tok::Ident && peek().text == "optimization" && peek(1).kind == Tok::Ident;
}

void Parser::shortClass(ClassDef& cls) {
  if (acceptKeyword("enumeration")) {
    cls.isEnumeration = true;
    expect(Tok::LParen, "after 'enumeration'");
    if (peek().kind == Tok::Colon) {
      // An enumeration whose literals a redeclaration gives (Modelica 3.6, 4.9.5.1).
      cls.deferred.push_back({"'enumeration(:)'",
                              "redeclare it with an enumeration type, e.g. 'redeclare type " +
                                  cls.name + " = MyEnumeration'",
                              next().loc});
    } else if (peek().kind != Tok::RParen) {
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
  } else if (isKeyword("der") && peek(1).kind == Tok::LParen) {
    // function Name = der(f, x, ...): the derivative of function f.
    SourceLoc loc = next().loc;
    next();
    ComponentRef function = name();
    std::string with;
    while (accept(Tok::Comma))
      with += (with.empty() ? "" : ", ") + ident("in der(function, input)");
    expect(Tok::RParen, "to close der(...)");
    cls.deferred.push_back(
        {"the derivative function 'der(" + function.str() + ", " + with + ")'", "", loc});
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
    // Optimica's constraint section (an identifier outside optimization classes).
    if ((inOptimization_ || constraintSectionNext_) && t.kind == Tok::Ident &&
        t.text == "constraint") {
      constraintSectionNext_ = false;
      next();
      equationSection(cls.constraints, true);
      continue;
    }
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
  if (isKeyword("import")) {
    importClause(cls);
    return;
  }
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
    if (acceptKeyword("inner")) {
      clause.isInner = true;
      continue;
    }
    if (acceptKeyword("outer")) {
      clause.isOuter = true;
      continue;
    }
    if (acceptKeyword("replaceable")) {
      clause.isReplaceable = true;
      continue;
    }
    break;
  }
  // A nested class definition.
  if (startsClassDefinition()) {
    ClassPtr nested = classDefinition();
    nested->isRedeclare = clause.isRedeclare;
    nested->isReplaceable = clause.isReplaceable;
    nested->isInner = clause.isInner;
    nested->isOuter = clause.isOuter;
    if (clause.isReplaceable && isKeyword("constrainedby")) {
      Modification ignored;
      constrainingClause(nested->constrainedBy, ignored);
    }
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
  if (isKeyword("constrainedby")) {
    if (!clause.isReplaceable)
      fail(peek().loc, "'constrainedby' belongs to a replaceable element: add 'replaceable'");
    constrainingClause(clause.constrainedBy, clause.constrainedByMod);
  }
  cls.components.push_back(std::move(clause));
}

// constrainedby Name[(mods)] "comment" [annotation]
void Parser::constrainingClause(std::optional<ComponentRef>& base, Modification& mod) {
  expectKeyword("constrainedby", "");
  base = name();
  if (peek().kind == Tok::LParen) mod = classModification();
  stringComment();
  optionalAnnotation();
}

// import A.B.C; import A.B.*; import M = A.B; import A.B.{C, D};
void Parser::importClause(ClassDef& cls) {
  ImportClause imp;
  imp.loc = next().loc;
  auto partsOf = [](const ComponentRef& ref) {
    std::vector<std::string> parts;
    for (const RefPart& p : ref.parts) parts.push_back(p.name);
    return parts;
  };
  if (peek().kind == Tok::Ident && peek(1).kind == Tok::Equals) {
    imp.kind = ImportKind::Renaming;
    imp.alias = next().text;
    next();
    imp.path = partsOf(name());
    cls.imports.push_back(imp);
  } else {
    imp.path = partsOf(name());
    if (peek().kind == Tok::ElemOp && peek().text == ".*") {
      next();
      imp.kind = ImportKind::Unqualified;
      cls.imports.push_back(imp);
    } else if (peek().kind == Tok::Dot && peek(1).kind == Tok::LBrace) {
      next();
      next();
      do {
        ImportClause one = imp;
        one.alias = ident("in an import list");
        one.path.push_back(one.alias);
        cls.imports.push_back(std::move(one));
      } while (accept(Tok::Comma));
      expect(Tok::RBrace, "to close the import list");
    } else {
      imp.kind = ImportKind::Qualified;
      imp.alias = imp.path.back();
      cls.imports.push_back(imp);
    }
  }
  stringComment();
  optionalAnnotation();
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
  // Element redeclaration / replaceable element: [redeclare] [each] [final] [replaceable]
  // followed by a short class definition or a one-component clause.
  if (isKeyword("redeclare") || isKeyword("replaceable")) {
    if (acceptKeyword("redeclare")) em.redeclare = true;
    for (;;) {
      if (acceptKeyword("each")) {
        em.each = true;
      } else if (acceptKeyword("final")) {
        em.final = true;
      } else {
        break;
      }
    }
    if (acceptKeyword("replaceable")) em.replaceable = true;
    std::optional<ComponentRef> constrainedBy;
    Modification constrainedByMod;
    if (startsClassDefinition()) {
      em.redeclaredClass = classDefinition();
      em.redeclaredClass->isRedeclare = em.redeclare;
      em.redeclaredClass->isReplaceable = em.replaceable;
      em.path.push_back(em.redeclaredClass->name);
      if (em.replaceable && isKeyword("constrainedby")) {
        constrainingClause(constrainedBy, constrainedByMod);
        em.redeclaredClass->constrainedBy = constrainedBy;
      }
    } else {
      auto clause = std::make_shared<ComponentClause>();
      clause->loc = peek().loc;
      clause->isRedeclare = em.redeclare;
      clause->isReplaceable = em.replaceable;
      typePrefix(*clause);
      clause->typeName = name();
      if (peek().kind == Tok::LBracket) clause->dims = subscripts();
      clause->decls.push_back(componentDeclaration());
      if (em.replaceable && isKeyword("constrainedby"))
        constrainingClause(clause->constrainedBy, clause->constrainedByMod);
      em.path.push_back(clause->decls[0].name);
      em.redeclaredComponent = clause;
    }
    em.mod = std::make_shared<Modification>();
    return em;
  }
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
