// inner / outer components (Modelica 3.6, 5.4): an 'outer' element is not instantiated; once
// the instance tree stands it names the 'inner' element of the same name in the nearest
// enclosing instance (its variables, equations and connectors are the inner's). 'inner outer'
// is both: an inner for the instances below it, and, for its own class, the outer of an inner
// further up. An outer without an inner is an error, unless its class carries
// annotation(missingInnerMessage = "..."): then a warning, and a default inner of the outer's
// type is added to the top model, as other Modelica tools do.
#include <functional>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

const std::string* missingInnerMessage(const ClassDef* cls) {
  for (const lang::ElementModifier& arg : cls->annotation.args) {
    if (arg.path.size() == 1 && arg.path[0] == "missingInnerMessage" && arg.mod && arg.mod->value &&
        arg.mod->value->kind == ExprKind::String)
      return &arg.mod->value->text;
  }
  return nullptr;
}

std::string pathOf(const Instance& inst, const std::string& name) {
  return inst.path.empty() ? name : inst.path + "." + name;
}

}  // namespace

// Handles an inner and/or outer declaration; false when the declaration is being admitted now
// (as the inner element, by this function).
bool Flattener::declareInnerOuter(Instance& inst, ClassDef* cls,
                                  const lang::ComponentClause& clause,
                                  const lang::ComponentDecl& decl, const Mod& mod) {
  if (admittingInner_ == &decl) {
    admittingInner_ = nullptr;
    return false;
  }
  const std::string path = pathOf(inst, decl.name);
  if (clause.isOuter && !clause.isInner) {
    if (decl.mod.value || !decl.mod.args.empty()) {
      throw ModelError(decl.loc, "the outer element '" + path +
                                     "' cannot have a modification: it is the inner '" + decl.name +
                                     "' of an enclosing model; modify that one");
    }
    if (auto it = mod.sub.find(decl.name); it != mod.sub.end()) {
      throw ModelError(mod.subLoc.at(decl.name),
                       "'" + path +
                           "' is an outer element and cannot be modified: it is the inner '" +
                           decl.name + "' of an enclosing model; modify that one",
                       {{decl.loc, "declared outer here"}});
    }
  }
  if (clause.isInner) {
    admittingInner_ = &decl;
    addComponent(inst, cls, clause, decl, mod);
    admittingInner_ = nullptr;
    inst.inners[decl.name] = inst.find(decl.name);
  }
  if (clause.isOuter) {
    if (inst.outers.count(decl.name))
      throw ModelError(decl.loc, "'" + decl.name + "' is declared twice in '" +
                                     (inst.path.empty() ? model_.name : inst.path) + "'");
    outers_.push_back({&inst, cls, &clause, &decl, false});
    inst.outers.insert(decl.name);
  }
  return true;
}

// Each outer element bound to its inner (found by walking up the instance tree). One without
// an inner gets a default inner (missingInnerMessage) or is an error, unless an enclosing
// conditional component of its name is still undecided (then it waits, except with last);
// true when a default inner was added (its own components may wait for something).
bool Flattener::resolveOuters(bool last) {
  bool added = false;
  for (std::size_t k = 0; k < outers_.size(); ++k) {
    if (outers_[k].resolved) continue;
    PendingOuter p = outers_[k];
    const std::string& name = p.decl->name;
    Instance* inner = nullptr;
    bool mayCome = false;  // an enclosing conditional component of that name, not decided yet
    for (Instance* up = p.inst->parent; up && !inner; up = up->parent) {
      if (auto it = up->inners.find(name); it != up->inners.end()) inner = it->second;
      mayCome = mayCome || up->undecided.count(name);
    }
    bool builtin = false;
    BaseType base = BaseType::Real;
    if (!inner && mayCome && !last) continue;
    ClassDef* type = resolveClass(p.clause->typeName, p.cls, &builtin, &base);
    const std::string path = pathOf(*p.inst, name);
    if (!inner) {
      const std::string* message = type ? missingInnerMessage(type) : nullptr;
      if (!message) {
        throw ModelError(p.decl->loc,
                         "'" + path +
                             "' is declared 'outer', but no enclosing model declares an "
                             "'inner' element '" +
                             name + "'; add 'inner " + p.clause->typeName.str() + " " + name +
                             ";' to the model that holds it (e.g. '" + model_.name + "')");
      }
      if (!p.clause->dims.empty() || !p.decl->dims.empty()) {
        throw ModelError(p.decl->loc, "'" + path +
                                          "' is an array declared 'outer', and no enclosing "
                                          "model declares an 'inner' element '" +
                                          name +
                                          "'; pneumo adds default inners for scalars only: " +
                                          "declare 'inner' " + name + " in the top model");
      }
      model_.warnings.push_back(
          {p.decl->loc, "'" + path + "' is declared 'outer' and no enclosing model declares an " +
                            "'inner' element '" + name + "'; a default 'inner " +
                            p.clause->typeName.str() + " " + name +
                            "' is added to the top model. The class says: " + *message});
      inner = defaultInner(p, builtin ? nullptr : type);
      if (builtin) makeLeaf(*inner, base, nullptr, Mod{});
      added = true;
    }
    // An array outer names an inner array of the same sizes; each element must fit.
    std::vector<int> dims;
    if (!p.clause->dims.empty() || !p.decl->dims.empty())
      dims = declaredDims(*p.clause, *p.decl, Scope{p.inst, p.cls});
    const std::vector<int> innerDims = inner->isArray ? inner->dims : std::vector<int>{};
    if (dims != innerDims) {
      auto sizes = [](const std::vector<int>& d) {
        if (d.empty()) return std::string("a scalar");
        std::string s = "an array of size {";
        for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
        return s + "}";
      };
      throw ModelError(p.decl->loc,
                       "the outer element '" + path + "' is " + sizes(dims) + ", its inner '" +
                           inner->path + "' is " + sizes(innerDims) +
                           "; declare them with the same sizes",
                       {{inner->loc, "inner '" + name + "' declared here"}});
    }
    if (inner->isArray) {
      for (const auto& element : inner->children)
        checkInnerFits(*element, *p.inst, type, builtin, base, p.decl->loc);
    } else {
      checkInnerFits(*inner, *p.inst, type, builtin, base, p.decl->loc);
    }
    outers_[k].resolved = true;
    p.inst->byName[name] = inner;
  }
  return added;
}

// The default inner of an outer element: a component of the outer's type at the top model.
Instance* Flattener::defaultInner(const PendingOuter& p, ClassDef* type) {
  const std::string& name = p.decl->name;
  if (Instance* existing = root_.find(name)) {
    throw ModelError(p.decl->loc,
                     "'" + pathOf(*p.inst, name) + "' is declared 'outer' and no enclosing model " +
                         "declares an 'inner' '" + name +
                         "'; its default inner cannot be added to the top model, which already " +
                         "has an element '" + name + "' (declare that one 'inner')",
                     {{existing->loc, "'" + name + "' declared here"}});
  }
  auto child = std::make_unique<Instance>();
  child->name = name;
  child->path = name;
  child->parent = &root_;
  child->declaredIn = topClass_;
  child->loc = p.decl->loc;
  child->description = p.decl->description;
  child->variability = p.clause->variability;
  child->typeName = p.clause->typeName.str();
  Instance* raw = child.get();
  root_.byName[name] = raw;
  root_.inners[name] = raw;
  root_.children.push_back(std::move(child));
  if (type) elaborateClass(*raw, type, Mod{});
  return raw;
}

// The inner element must offer what the outer's type declares: the same built-in type, or a
// class that is (or extends) the outer's class, or has every element of it.
void Flattener::checkInnerFits(const Instance& inner, const Instance& user, ClassDef* outerType,
                               bool outerBuiltin, BaseType outerBase, const SourceLoc& loc) {
  const std::string& name = inner.name;
  const std::string outerPath = pathOf(user, name);
  const std::string innerPath = inner.path;
  auto innerType = [&]() {
    return inner.isBuiltin ? std::string(typeWord(inner.builtin))
                           : (inner.cls ? Library::fullName(inner.cls) : inner.typeName);
  };
  auto mismatch = [&](const std::string& why) {
    throw ModelError(loc,
                     "the outer element '" + outerPath + "' does not fit its inner '" + innerPath +
                         "' (" + innerType() + "): " + why,
                     {{inner.loc, "inner '" + name + "' declared here"}});
  };
  if (outerBuiltin || inner.isBuiltin) {
    if (!(outerBuiltin && inner.isBuiltin && inner.builtin == outerBase)) {
      mismatch("the outer is " +
               (outerBuiltin ? std::string(typeWord(outerBase)) : Library::fullName(outerType)));
    }
    return;
  }
  // The long class behind short class definitions.
  auto longClass = [&](ClassDef* c) {
    for (int depth = 0; c && c->isShort && depth < 50; ++depth) {
      bool b = false;
      BaseType t = BaseType::Real;
      c = resolveClass(c->shortBase.typeName, c->parent, &b, &t);
      if (b) return static_cast<ClassDef*>(nullptr);
    }
    return c;
  };
  ClassDef* want = longClass(outerType);
  if (!want || want == inner.cls) return;
  // Every component the outer's class declares (with its bases) must be in the inner.
  std::function<void(ClassDef*, int)> require = [&](ClassDef* c, int depth) {
    if (!c || depth > 100) return;
    for (const lang::ExtendsClause& ext : c->extends) {
      bool b = false;
      BaseType t = BaseType::Real;
      ClassDef* base = resolveClass(ext.base, c, &b, &t);
      if (!b) require(longClass(base), depth + 1);
    }
    for (const lang::ComponentClause& clause : c->components) {
      for (const lang::ComponentDecl& decl : clause.decls) {
        if (!inner.find(decl.name) && !inner.removed.count(decl.name))
          mismatch("it has no element '" + decl.name + "' of the outer's type " +
                   Library::fullName(want));
      }
    }
  };
  require(want, 0);
}

// The outer classes of cls (outer model X), as seen from inst: the inner class X of the nearest
// enclosing instance whose classes declare one. Every use of X in inst then means that class,
// as for a redeclaration. The inner must be of the same restriction (model, package, function);
// that it is a subtype of the outer's class is the author's to ensure.
void Flattener::bindOuterClasses(Instance& inst, ClassDef* cls) {
  for (const lang::ClassPtr& nested : cls->classes) {
    if (!nested->isOuter) continue;
    const std::string user = inst.path.empty() ? model_.name : inst.path;
    if (nested->isInner) {
      throw ModelError(nested->loc, "'inner outer' classes are not supported; declare '" +
                                        nested->name + "' either inner or outer");
    }
    if (nested->classModification.args.size() ||
        (nested->isShort && !nested->shortBase.decls.empty() &&
         (nested->shortBase.decls[0].mod.value || !nested->shortBase.decls[0].mod.args.empty()))) {
      throw ModelError(nested->loc, "the outer class '" + nested->name + "' of '" + user +
                                        "' cannot have modifications: it is the inner class of "
                                        "an enclosing model (Modelica 3.6, 5.4); modify that one");
    }
    ClassDef* inner = nullptr;
    Instance* holder = nullptr;
    for (Instance* up = inst.parent; up && !inner; up = up->parent) {
      auto classes = elementClasses_.find(up);
      if (classes == elementClasses_.end()) continue;
      for (const ClassDef* c : classes->second) {
        for (const lang::ClassPtr& candidate : c->classes) {
          if (candidate->isInner && candidate->name == nested->name) {
            // Seen from that instance: a redeclaration of the inner class counts.
            ClassDef* seen =
                lookupClass({nested->name}, Scope{up, const_cast<ClassDef*>(c)}, false);
            inner = seen ? seen : candidate.get();
            holder = up;
            break;
          }
        }
        if (inner) break;
      }
    }
    if (!inner) {
      throw ModelError(nested->loc,
                       "'" + user + "' declares 'outer " +
                           lang::restrictionName(nested->restriction) + " " + nested->name +
                           "', but no enclosing model declares an 'inner' class '" + nested->name +
                           "'; add 'inner " + lang::restrictionName(nested->restriction) + " " +
                           nested->name + " = ...;' to the model that holds '" + user + "'");
    }
    if (inner->restriction != nested->restriction) {
      throw ModelError(nested->loc,
                       "the outer class '" + nested->name + "' of '" + user + "' is a " +
                           lang::restrictionName(nested->restriction) + ", its inner in '" +
                           (holder->path.empty() ? model_.name : holder->path) + "' a " +
                           lang::restrictionName(inner->restriction),
                       {{inner->loc, "inner class declared here"}});
    }
    classRedecls_[&inst][nested->name] = ClassBinding{inner, inner, false};
  }
}

}  // namespace pneumo::flat::detail
