// Replaceable elements and redeclarations (Modelica 3.6, section 7.3): redeclared classes and
// components from modifiers and from class bodies, 'redeclare model extends', 'final' and
// 'constrainedby' checks, and the class lookup that sees them. A class name read inside an
// instance first finds the instance's redeclared class of that name; classes inherited through
// 'extends' are members of the class that inherits them, and names inside them are seen through
// that class (a medium's functions use the constants of the medium that inherits them).
#include <functional>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

std::vector<std::string> partsOf(const ComponentRef& ref) {
  std::vector<std::string> parts;
  for (const auto& p : ref.parts) parts.push_back(p.name);
  return parts;
}

// A public component of a class (inherited ones included) and the class that declares it.
struct Element {
  const lang::ComponentClause* clause;
  const lang::ComponentDecl* decl;
  ClassDef* holder;
};

}  // namespace

ClassDef* Flattener::lookupClass(const ComponentRef& ref, Scope scope) {
  return lookupClass(partsOf(ref), scope, ref.global);
}

// The classes searched for a name written in `lexical`, innermost first. After a class that was
// re-rooted in the class inheriting it comes that class, then the enclosing classes of the class
// it was inherited from.
std::vector<ClassDef*> Flattener::scopeChain(ClassDef* lexical) {
  std::vector<ClassDef*> chain;
  for (ClassDef* s = lexical; s && chain.size() < 500;) {
    chain.push_back(s);
    // An encapsulated class ends lexical lookup (Modelica 3.6, 5.3.1).
    if (s->encapsulated) break;
    auto resume = rerootResume_.find(s);
    if (resume == rerootResume_.end()) {
      s = s->parent;
      continue;
    }
    if (s->parent) chain.push_back(s->parent);
    s = resume->second;
  }
  return chain;
}

ClassDef* Flattener::lookupClass(const std::vector<std::string>& parts, Scope scope, bool global) {
  if (parts.empty()) return nullptr;
  // The redeclared class of the nearest instance whose classes include s.
  auto redeclared = [&](ClassDef* s, const std::string& name) -> ClassDef* {
    for (Instance* i = scope.inst; i; i = i->parent) {
      auto classes = elementClasses_.find(i);
      if (classes == elementClasses_.end() || !classes->second.count(s)) continue;
      auto table = classRedecls_.find(i);
      if (table == classRedecls_.end()) return nullptr;
      auto it = table->second.find(name);
      return it == table->second.end() ? nullptr : it->second.cls;
    }
    return nullptr;
  };
  ClassDef* cls = nullptr;
  bool sealed = false;  // the lexical scopes end at an encapsulated class
  if (!global) {
    const std::vector<ClassDef*> chain = scopeChain(scope.lexical);
    sealed = !chain.empty() && chain.back()->encapsulated;
    for (ClassDef* s : chain) {
      cls = redeclared(s, parts[0]);
      if (!cls) cls = memberClass(s, parts[0]);
      if (!cls) cls = lib_.viaImports(s, parts[0]);
      if (!cls && s->name == parts[0] && !s->parent) cls = s;
      if (cls) break;
    }
  }
  if (!cls) cls = sealed ? lib_.predefined(parts[0]) : lib_.topLevel(parts[0]);
  for (std::size_t i = 1; cls && i < parts.size(); ++i) {
    // Through short classes (package Medium = Air) to the class that holds the members.
    for (int depth = 0; cls && cls->isShort; ++depth) {
      if (depth > 50) return nullptr;
      bool builtin = false;
      BaseType type = BaseType::Real;
      Scope ignored;
      cls = shortBaseOf(cls, &builtin, &type, &ignored);
      if (builtin) return nullptr;
    }
    cls = memberClass(cls, parts[i]);
  }
  return cls;
}

ClassDef* Flattener::memberClass(ClassDef* cls, const std::string& name) {
  if (ClassDef* own = lib_.child(cls, name)) return own;
  return inheritedClass(cls, name);
}

// A class that cls inherits through its extends clauses, re-rooted in cls, or null.
ClassDef* Flattener::inheritedClass(ClassDef* cls, const std::string& name) {
  auto key = std::make_pair(static_cast<const ClassDef*>(cls), name);
  if (auto it = inheritedClasses_.find(key); it != inheritedClasses_.end()) return it->second;
  inheritedClasses_[key] = nullptr;  // also guards against extends cycles
  ClassDef* found = nullptr;
  for (const lang::ExtendsClause& ext : cls->extends) {
    ClassDef* base = lib_.lookup(ext.base.global ? nullptr : cls, partsOf(ext.base));
    for (int depth = 0; base && base->isShort && depth < 50; ++depth)
      base = lib_.lookup(base->parent, partsOf(base->shortBase.typeName));
    if (!base || base == cls) continue;
    if ((found = memberClass(base, name))) break;
  }
  if (found && found->restriction != lang::Restriction::Type && !found->isEnumeration) {
    auto copy = std::make_shared<ClassDef>(*found);
    copy->parent = cls;
    auto deeper = rerootResume_.find(found);
    rerootResume_[copy.get()] = deeper != rerootResume_.end() ? deeper->second : found->parent;
    // The copy's short base is looked up where the original's is.
    if (found->isShort) {
      auto fixed = redeclaredTypes_.find(&found->shortBase.typeName);
      if (fixed != redeclaredTypes_.end())
        redeclaredTypes_[&copy->shortBase.typeName] = fixed->second;
      auto scope = shortRedecls_.find(found);
      if (scope != shortRedecls_.end()) shortRedecls_[copy.get()] = scope->second;
    }
    madeClasses_.push_back(copy);
    found = copy.get();
  }
  inheritedClasses_[key] = found;
  return found;
}

// An empty class standing for `base` as inherited by `derived`: names are looked up in derived
// (with its modifications of base) and then in the enclosing classes of base.
ClassDef* Flattener::partOfView(ClassDef* derived, ClassDef* base) {
  auto key =
      std::make_pair(static_cast<const ClassDef*>(derived), static_cast<const ClassDef*>(base));
  if (auto it = views_.find(key); it != views_.end()) return it->second;
  auto view = std::make_shared<ClassDef>();
  view->restriction = base->restriction;
  view->name = base->name;
  view->loc = base->loc;
  view->parent = derived;
  auto deeper = rerootResume_.find(base);
  rerootResume_[view.get()] = deeper != rerootResume_.end() ? deeper->second : base->parent;
  madeClasses_.push_back(view);
  views_[key] = view.get();
  return view.get();
}

// One step along a short class definition: its base, and where its modifiers are read.
ClassDef* Flattener::shortBaseOf(ClassDef* cls, bool* builtin, BaseType* type, Scope* scope) {
  auto made = shortRedecls_.find(cls);
  // An inherited short class reads its base in the inheriting class, then where it was written.
  ClassDef* where =
      rerootResume_.count(cls) && cls->parent ? partOfView(cls->parent, cls) : cls->parent;
  *scope = made != shortRedecls_.end() ? made->second : Scope{nullptr, where};
  return resolveClass(cls->shortBase.typeName, where, builtin, type);
}

// The function a call names: a redeclared or inherited one, through short definitions
// (replaceable function f = fLinear).
ClassDef* Flattener::calledFunction(const ComponentRef& ref, Scope scope) {
  ClassDef* cls = lookupClass(ref, scope);
  for (int depth = 0; cls && cls->isShort && cls->restriction == lang::Restriction::Function;
       ++depth) {
    if (depth > 50) throw ModelError(cls->loc, "short function definitions form a cycle");
    // function F = G(k = 2) is a function of its own: G's body with new defaults (functions.cpp).
    if (!cls->shortBase.decls[0].mod.empty()) return cls;
    bool builtin = false;
    BaseType type = BaseType::Real;
    Scope ignored;
    cls = shortBaseOf(cls, &builtin, &type, &ignored);
    if (builtin) return nullptr;
  }
  return cls;
}

// Before the elements of cls are added to inst: record cls as one of inst's classes, register
// the class redeclarations of the modification and of the class body, turn the component
// redeclarations of the body into modifiers, and add the inherited class of a class extends.
Mod Flattener::beginClassElements(Instance& inst, ClassDef* cls, const Mod& outerMod) {
  elementClasses_[&inst].insert(cls);
  for (const auto& [name, m] : outerMod.sub) {
    if (m.redecl && m.redecl->cls) registerClassRedeclaration(inst, cls, name, *m.redecl);
  }
  bindOuterClasses(inst, cls);  // outer model X: the inner X of an enclosing instance
  Mod body;
  for (const lang::ClassPtr& nested : cls->classes) {
    if (!nested->isRedeclare) continue;
    auto r = std::make_shared<Redeclaration>();
    r->cls = nested.get();
    r->scope = Scope{&inst, cls};
    r->loc = nested->loc;
    r->final = false;
    registerClassRedeclaration(inst, cls, nested->name, *r);
  }
  for (const lang::ComponentClause& clause : cls->components) {
    if (!clause.isRedeclare) continue;
    for (const lang::ComponentDecl& decl : clause.decls) {
      Mod leaf = toMod(decl.mod, Scope{&inst, cls});
      auto r = std::make_shared<Redeclaration>();
      r->clause = &clause;
      r->scope = Scope{&inst, cls};
      r->loc = clause.loc;
      r->final = clause.isFinal;
      leaf.redecl = r;
      leaf.final = clause.isFinal;
      leaf.loc = decl.loc;
      body.sub[decl.name] = leaf;
      body.subLoc[decl.name] = decl.loc;
    }
  }
  Mod mod = body.sub.empty() ? outerMod : merge(outerMod, body);
  if (cls->isClassExtends) {
    // class extends Law(mods): the inherited Law with these modifiers, then the new elements.
    ClassDef* base = classExtendsBase(cls);
    Mod baseMod = merge(mod, toMod(cls->classModification, Scope{&inst, cls}));
    for (int depth = 0; base->isShort; ++depth) {
      if (depth > 50)
        throw ModelError(cls->loc, "short classes form a cycle at '" + cls->name + "'");
      bool builtin = false;
      BaseType type = BaseType::Real;
      Scope scope;
      ClassDef* next = shortBaseOf(base, &builtin, &type, &scope);
      baseMod = merge(baseMod, toMod(base->shortBase.decls[0].mod, scope));
      if (builtin)
        throw ModelError(cls->loc,
                         "'" + cls->name + "' extends a built-in type through class extends");
      base = next;
    }
    addElements(inst, base, baseMod);
  }
  return mod;
}

// The class that `class extends Name` extends: Name as inherited by the enclosing class.
ClassDef* Flattener::classExtendsBase(ClassDef* cls) {
  ClassDef* base = cls->parent ? inheritedClass(cls->parent, cls->name) : nullptr;
  if (!base) {
    throw ModelError(cls->loc,
                     "'" + std::string(lang::restrictionName(cls->restriction)) + " extends " +
                         cls->name + "': the enclosing class " +
                         (cls->parent ? "'" + Library::fullName(cls->parent) + "' " : "") +
                         "inherits no class '" + cls->name + "' to extend");
  }
  return base;
}

void Flattener::registerClassRedeclaration(Instance& inst, ClassDef* cls, const std::string& name,
                                           const Redeclaration& r) {
  auto& table = classRedecls_[&inst];
  if (auto it = table.find(name); it != table.end()) {
    if (it->second.source == r.cls) return;  // the same redeclaration, seen from a base
    // An outer redeclaration was registered first; it may not replace a final one.
    if (r.final) {
      throw ModelError(r.loc,
                       "'" + name + "' is redeclared 'final' here and cannot be redeclared again");
    }
    return;
  }
  const std::string user = inst.path.empty() ? model_.name : inst.path;
  // The element redeclared: a class of cls (for a redeclaration in cls's body, an inherited one).
  const bool inBody = r.cls->parent == cls && r.scope.inst == &inst;
  ClassDef* original = inBody ? inheritedClass(cls, name) : memberClass(cls, name);
  if (!original) {
    const std::string holder = Library::fullName(cls);
    throw ModelError(r.loc, "'redeclare " + std::string(lang::restrictionName(r.cls->restriction)) +
                                " " + name + "': '" + user + "'" +
                                (user == holder ? "" : " (" + holder + ")") + " has no class '" +
                                name + "' to redeclare");
  }
  if (!original->isReplaceable) {
    throw ModelError(r.loc,
                     "'" + name + "' of '" + user +
                         "' is not replaceable and cannot be redeclared; "
                         "declare it 'replaceable " +
                         lang::restrictionName(original->restriction) + " " + name + " = ...'",
                     {{original->loc, "declared here"}});
  }
  ClassDef* binding = r.cls;
  if (r.cls->isShort) {
    // Its base and modifiers are read where the redeclaration is written.
    auto copy = std::make_shared<ClassDef>(*r.cls);
    copy->parent = r.scope.lexical;
    bool builtin = false;
    BaseType type = BaseType::Real;
    ClassDef* target =
        resolveClass(copy->shortBase.typeName, r.scope.lexical, &builtin, &type, r.scope.inst);
    if (!builtin) redeclaredTypes_[&copy->shortBase.typeName] = target;
    shortRedecls_[copy.get()] = r.scope;
    madeClasses_.push_back(copy);
    binding = copy.get();
  } else if (!inBody) {
    auto copy = std::make_shared<ClassDef>(*r.cls);
    copy->parent = r.scope.lexical;
    madeClasses_.push_back(copy);
    binding = copy.get();
  }
  table[name] = ClassBinding{binding, r.cls, r.final};
  if (binding->isClassExtends) return;  // it extends the class it replaces
  // constrainedby: the new class must have the constraining class's elements.
  auto longClass = [&](ClassDef* c) -> ClassDef* {
    for (int depth = 0; c && c->isShort && depth < 50; ++depth) {
      bool builtin = false;
      BaseType type = BaseType::Real;
      Scope ignored;
      c = shortBaseOf(c, &builtin, &type, &ignored);
      if (builtin) return nullptr;
    }
    return c;
  };
  ClassDef* constraint = original;
  if (original->constrainedBy) {
    constraint = lookupClass(*original->constrainedBy, Scope{&inst, original->parent});
    if (!constraint) {
      throw ModelError(original->constrainedBy->loc,
                       "unknown class '" + original->constrainedBy->str() + "' in constrainedby");
    }
  }
  ClassDef* candidate = longClass(binding);
  ClassDef* constraintClass = longClass(constraint);
  if (candidate && constraintClass) {
    checkConstraint(candidate, constraintClass, r.loc,
                    inst.path.empty() ? name : inst.path + "." + name);
  }
}

std::pair<const lang::ComponentClause*, const lang::ComponentDecl*> Flattener::redeclaredElement(
    Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
    const lang::ComponentDecl& decl, const Mod& mod) {
  auto it = mod.sub.find(decl.name);
  if (it == mod.sub.end() || !it->second.redecl) {
    if (!clause.constrainedBy || clause.constrainedByMod.args.empty()) return {&clause, &decl};
    // The default also takes the constraint's modifiers, below its own.
    auto withConstraint = std::make_shared<lang::ComponentDecl>(decl);
    for (const lang::ElementModifier& arg : clause.constrainedByMod.args) {
      bool own = false;
      for (const lang::ElementModifier& mine : decl.mod.args) own = own || mine.path == arg.path;
      if (!own) withConstraint->mod.args.push_back(arg);
    }
    madeDecls_.push_back(withConstraint);
    return {&clause, withConstraint.get()};
  }
  const Redeclaration& r = *it->second.redecl;
  const std::string path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
  if (!r.clause) {
    throw ModelError(r.loc,
                     "'" + path +
                         "' is a component, not a class: redeclare it as "
                         "'redeclare Type " +
                         decl.name + "'",
                     {{decl.loc, "declared here"}});
  }
  if (!clause.isReplaceable) {
    throw ModelError(r.loc,
                     "'" + path +
                         "' is not replaceable and cannot be redeclared; declare it "
                         "'replaceable " +
                         clause.typeName.str() + " " + decl.name + "'",
                     {{decl.loc, "declared here"}});
  }
  const lang::ComponentClause& next = *r.clause;
  const lang::ComponentDecl* nextDecl = &next.decls[0];
  for (const lang::ComponentDecl& d : next.decls) {
    if (d.name == decl.name) nextDecl = &d;
  }
  // The new type is looked up where the redeclaration is written.
  bool builtin = false;
  BaseType type = BaseType::Real;
  ClassDef* target = resolveClass(next.typeName, r.scope.lexical, &builtin, &type, r.scope.inst);
  bool constraintBuiltin = false;
  BaseType constraintType = BaseType::Real;
  const ComponentRef& constraintName =
      clause.constrainedBy ? *clause.constrainedBy : clause.typeName;
  ClassDef* constraint =
      resolveClass(constraintName, cls, &constraintBuiltin, &constraintType, &inst);
  auto longClass = [&](ClassDef* c, bool* isBuiltin, BaseType* t) -> ClassDef* {
    for (int depth = 0; c && !*isBuiltin && c->isShort && depth < 50; ++depth) {
      Scope ignored;
      c = shortBaseOf(c, isBuiltin, t, &ignored);
    }
    return *isBuiltin ? nullptr : c;
  };
  ClassDef* targetLong = builtin ? nullptr : longClass(target, &builtin, &type);
  ClassDef* constraintLong =
      constraintBuiltin ? nullptr : longClass(constraint, &constraintBuiltin, &constraintType);
  const std::string newName = next.typeName.str();
  if (builtin != constraintBuiltin || (builtin && type != constraintType)) {
    throw ModelError(r.loc,
                     "'redeclare " + newName + " " + decl.name +
                         "' does not fit the "
                         "constraint '" +
                         constraintName.str() + "' of '" + path + "': one is a " +
                         (builtin ? typeWord(type) : "class") + ", the other a " +
                         (constraintBuiltin ? typeWord(constraintType) : "class"),
                     {{constraintName.loc, "constraint here"}});
  }
  if (targetLong && constraintLong) checkConstraint(targetLong, constraintLong, r.loc, path);
  // The new declaration: its type, dimensions and prefixes; the original's name and place.
  auto made = std::make_shared<lang::ComponentClause>(clause);
  made->typeName = next.typeName;
  if (!next.dims.empty()) made->dims = next.dims;
  if (next.variability != lang::Variability::Continuous) made->variability = next.variability;
  if (next.causality != lang::Causality::None) made->causality = next.causality;
  if (next.connector != ConnectorKind::None) made->connector = next.connector;
  made->isRedeclare = false;
  made->isReplaceable = next.isReplaceable;
  if (next.constrainedBy) {
    made->constrainedBy = next.constrainedBy;
    made->constrainedByMod = next.constrainedByMod;
  }
  if (!builtin) redeclaredTypes_[&made->typeName] = target;
  // With constrainedby, the constraint's modifiers apply to the new component, else the
  // original declaration's (Modelica 3.6, 7.3.2).
  auto madeDecl = std::make_shared<lang::ComponentDecl>(decl);
  if (clause.constrainedBy) madeDecl->mod = clause.constrainedByMod;
  if (!nextDecl->dims.empty()) madeDecl->dims = nextDecl->dims;
  if (!nextDecl->description.empty()) madeDecl->description = nextDecl->description;
  madeClauses_.push_back(made);
  madeDecls_.push_back(madeDecl);
  return {made.get(), madeDecl.get()};
}

// candidate must have every public component of constraint, of a fitting type (the same
// built-in type, or a class that has the elements of the constraint's, recursively) with the
// same causality and flow prefix.
void Flattener::checkConstraint(ClassDef* candidate, ClassDef* constraint, const SourceLoc& loc,
                                const std::string& element) {
  if (candidate == constraint) return;
  std::function<void(ClassDef*, ClassDef*, const std::string&, int)> check =
      [&](ClassDef* cand, ClassDef* cons, const std::string& prefix, int depth) {
        if (cand == cons || depth > 20) return;
        std::vector<Element> want, have;
        std::function<void(ClassDef*, std::vector<Element>&, int)> collect =
            [&](ClassDef* c, std::vector<Element>& out, int d) {
              if (d > 50) return;
              for (const lang::ExtendsClause& ext : c->extends) {
                bool builtin = false;
                BaseType t = BaseType::Real;
                ClassDef* base = resolveClass(ext.base, c, &builtin, &t);
                for (int k = 0; !builtin && base && base->isShort && k < 50; ++k) {
                  Scope ignored;
                  base = shortBaseOf(base, &builtin, &t, &ignored);
                }
                if (!builtin && base) collect(base, out, d + 1);
              }
              for (const lang::ComponentClause& clause : c->components) {
                if (clause.isProtected) continue;
                for (const lang::ComponentDecl& decl : clause.decls)
                  out.push_back({&clause, &decl, c});
              }
            };
        collect(cons, want, 0);
        collect(cand, have, 0);
        const std::string inner = depth == 0 ? "" : " (in '" + Library::fullName(cand) + "')";
        auto fail = [&](const std::string& what, const Element& e) {
          throw ModelError(loc,
                           "the redeclared class '" + Library::fullName(candidate) +
                               "' does not fit the constraint '" + Library::fullName(constraint) +
                               "' of '" + element + "': " + what + inner,
                           {{e.decl->loc, "'" + prefix + e.decl->name + "' declared here"}});
        };
        auto prefixes = [](const lang::ComponentClause& c) {
          std::string p = c.causality == lang::Causality::Input    ? "input "
                          : c.causality == lang::Causality::Output ? "output "
                                                                   : "";
          p += c.connector == ConnectorKind::Flow     ? "flow "
               : c.connector == ConnectorKind::Stream ? "stream "
                                                      : "";
          return p.empty() ? std::string("without input/output/flow/stream")
                           : p.substr(0, p.size() - 1);
        };
        auto typeOf = [&](const Element& e, bool* builtin, BaseType* t) -> ClassDef* {
          *builtin = false;
          ClassDef* c = resolveClass(e.clause->typeName, e.holder, builtin, t);
          for (int k = 0; !*builtin && c && c->isShort && k < 50; ++k) {
            Scope ignored;
            c = shortBaseOf(c, builtin, t, &ignored);
          }
          if (!*builtin && c && c->isEnumeration) {
            *builtin = true;
            *t = BaseType::Enumeration;
          }
          return c;
        };
        for (const Element& w : want) {
          const Element* h = nullptr;
          for (const Element& e : have) {
            if (e.decl->name == w.decl->name) h = &e;
          }
          const std::string name = prefix + w.decl->name;
          if (!h) fail("it has no element '" + name + "'", w);
          bool wb = false, hb = false;
          BaseType wt = BaseType::Real, ht = BaseType::Real;
          ClassDef* wc = typeOf(w, &wb, &wt);
          ClassDef* hc = typeOf(*h, &hb, &ht);
          if (wb != hb || (wb && wt != ht) || (wb && wt == BaseType::Enumeration && wc != hc)) {
            fail("element '" + name + "' is " + (hb ? typeWord(ht) : Library::fullName(hc)) +
                     " there and " + (wb ? typeWord(wt) : Library::fullName(wc)) +
                     " in the constraint",
                 *h);
          }
          if (w.clause->causality != h->clause->causality ||
              w.clause->connector != h->clause->connector) {
            fail("element '" + name + "' is " + prefixes(*h->clause) + " there and " +
                     prefixes(*w.clause) + " in the constraint",
                 *h);
          }
          if (!wb && wc && hc) check(hc, wc, name + ".", depth + 1);
        }
      };
  check(candidate, constraint, "", 0);
}

}  // namespace pneumo::flat::detail
