// Instantiation: class lookup, merging of modifications (outer wins, final
// guarded), and the instance tree of components, extends and short classes.
#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

// outer wins over inner, recursively.
Mod merge(const Mod& outer, const Mod& inner) {
  Mod result = inner;
  if (inner.final && outer.value) {
    throw ModelError(outer.loc, "cannot modify a 'final' element",
                     {{inner.loc, "declared final here"}});
  }
  if (inner.final && inner.redecl && outer.redecl) {
    throw ModelError(outer.loc, "cannot redeclare an element that was redeclared 'final'",
                     {{inner.loc, "redeclared final here"}});
  }
  if (outer.redecl) result.redecl = outer.redecl;
  if (outer.value) {
    result.value = outer.value;
    result.scope = outer.scope;
    result.loc = outer.loc;
    result.pick = outer.pick;
    result.pickDims = outer.pickDims;
    result.each = outer.each;
  }
  for (const auto& [name, m] : outer.sub) {
    auto it = result.sub.find(name);
    if (it == result.sub.end()) {
      result.sub[name] = m;
      result.subLoc[name] = outer.subLoc.at(name);
    } else {
      it->second = merge(m, it->second);
      result.subLoc[name] = outer.subLoc.at(name);
    }
  }
  return result;
}

Mod toMod(const lang::Modification& m, Scope scope) {
  Mod mod;
  mod.value = m.value;
  mod.scope = scope;
  mod.loc = m.value ? m.value->loc : m.loc;
  for (const lang::ElementModifier& arg : m.args) {
    // redeclare Type c(mods) or redeclare model Law = ...: the new declaration (redeclare.cpp).
    const bool redeclares = arg.redeclare || arg.replaceable;
    Mod leaf = redeclares && arg.redeclaredComponent
                   ? toMod(arg.redeclaredComponent->decls[0].mod, scope)
                   : toMod(*arg.mod, scope);
    if (redeclares) {
      auto r = std::make_shared<Redeclaration>();
      r->clause = arg.redeclaredComponent.get();
      r->cls = arg.redeclaredClass.get();
      r->scope = scope;
      r->loc = arg.loc;
      r->final = arg.final;
      leaf.redecl = r;
    }
    leaf.final = arg.final;
    leaf.each = arg.each;
    if (!leaf.value && leaf.sub.empty()) leaf.loc = arg.loc;
    for (std::size_t i = arg.path.size(); i-- > 1;) {
      Mod wrap;
      wrap.scope = scope;
      wrap.each = arg.each;
      wrap.loc = arg.loc;
      wrap.sub[arg.path[i]] = leaf;
      wrap.subLoc[arg.path[i]] = arg.loc;
      leaf = wrap;
    }
    auto it = mod.sub.find(arg.path[0]);
    if (it != mod.sub.end()) {
      if ((leaf.value && it->second.value) || (leaf.redecl && it->second.redecl)) {
        throw ModelError(arg.loc,
                         "'" + arg.path[0] + "' is modified twice in the same modification",
                         {{mod.subLoc[arg.path[0]], "first modified here"}});
      }
      it->second = merge(leaf, it->second);
    } else {
      mod.sub[arg.path[0]] = leaf;
      mod.subLoc[arg.path[0]] = arg.loc;
    }
  }
  return mod;
}

namespace {

const std::set<std::string> kRealAttributes = {"start",       "fixed",    "min",         "max",
                                               "nominal",     "unit",     "displayUnit", "quantity",
                                               "stateSelect", "unbounded"};

}  // namespace

// Resolve a type name seen from a class, or report it as unknown.
ClassDef* Flattener::resolveClass(const ComponentRef& typeName, ClassDef* scope, bool* builtin,
                                  BaseType* type, Instance* inst) {
  *builtin = false;
  // The type of a component replaced by a redeclaration, looked up where it was written.
  if (auto fixed = redeclaredTypes_.find(&typeName); fixed != redeclaredTypes_.end())
    return fixed->second;
  std::vector<std::string> parts;
  for (const auto& p : typeName.parts) parts.push_back(p.name);
  if (parts.size() == 1) {
    static const std::map<std::string, BaseType> builtins = {{"Real", BaseType::Real},
                                                             {"Integer", BaseType::Integer},
                                                             {"Boolean", BaseType::Boolean},
                                                             {"String", BaseType::String}};
    auto it = builtins.find(parts[0]);
    if (it != builtins.end()) {
      *builtin = true;
      *type = it->second;
      return nullptr;
    }
  }
  // Seen from an instance, its redeclared classes and the classes it inherits count
  // (redeclare.cpp).
  bool rerooted = false;
  if (!inst && !rerootResume_.empty()) {
    for (ClassDef* s : scopeChain(scope)) rerooted = rerooted || rerootResume_.count(s);
  }
  ClassDef* cls = inst || rerooted ? lookupClass(typeName, Scope{inst, scope})
                                   : lib_.lookup(typeName.global ? nullptr : scope, parts);
  if (!cls) {
    std::string hint =
        parts.size() == 1
            ? " (library classes are written with their full name, e.g. Pneumo.Chambers.Volume)"
            : "";
    if (std::string note = typeName.global ? "" : lib_.encapsulationNote(scope, parts);
        !note.empty())
      hint = note;
    // A model written for the MSL (examples/mechanics/MuscleOnMSL.mo) run without it.
    if (parts.size() > 1 && parts[0] == "Modelica" && !lib_.lookup(nullptr, {"Modelica"}))
      hint =
          " (this model needs the Modelica Standard Library, which is not on the library "
          "path: give the folder that holds Modelica/ with -L DIR)";
    throw ModelError(typeName.loc, "unknown class '" + typeName.str() + "'" + hint);
  }
  return cls;
}

// Fill inst from class cls under the merged modification mod.
void Flattener::elaborateClass(Instance& inst, ClassDef* cls, Mod mod) {
  // Follow short class definitions (type X = Real(...), connector C = input Real).
  const std::string user = inst.path.empty() ? model_.name : inst.path;
  for (int depth = 0; cls && cls->isShort; ++depth) {
    Library::requireSupported(*cls, user);
    if (depth > 50)
      throw ModelError(cls->loc, "short class definitions form a cycle at '" + cls->name + "'");
    const lang::ComponentClause& base = cls->shortBase;
    if (!base.dims.empty()) {
      throw ModelError(base.loc, "array types are not supported yet: declare scalar components");
    }
    if (cls->restriction == lang::Restriction::Connector) inst.isConnector = true;
    if (base.causality != lang::Causality::None) inst.causality = base.causality;
    if (base.variability != lang::Variability::Continuous &&
        inst.variability == lang::Variability::Continuous) {
      inst.variability = base.variability;
    }
    if (base.connector != ConnectorKind::None) inst.connector = base.connector;
    bool builtin = false;
    BaseType type = BaseType::Real;
    // A short class made by a redeclaration has its base and modifiers where it was written.
    Scope modScope{nullptr, cls->parent};
    ClassDef* next = shortBaseOf(cls, &builtin, &type, &modScope);
    mod = merge(mod, toMod(base.decls[0].mod, modScope));
    if (builtin) {
      makeLeaf(inst, type, nullptr, mod);
      return;
    }
    cls = next;
  }
  Library::requireSupported(*cls, user);
  // An external object made natively is an Integer handle (standard_tables.cpp).
  if (Library::nativeExternalObject(*cls) || Library::compiledExternalObject(*cls)) {
    makeLeaf(inst, BaseType::Integer, nullptr, mod);
    return;
  }
  if (cls->isEnumeration) {
    makeLeaf(inst, BaseType::Enumeration, cls, mod);
    return;
  }
  if (cls->restriction == lang::Restriction::Function) {
    throw ModelError(inst.loc,
                     "'" + cls->name + "' is a function and cannot be instantiated as a component");
  }
  if (cls->restriction == lang::Restriction::Package) {
    throw ModelError(inst.loc,
                     "'" + cls->name + "' is a package and cannot be instantiated as a component");
  }
  // A component of its own class (directly or through its members) would never end.
  for (const Instance* outer = inst.parent; outer; outer = outer->parent) {
    if (outer->cls == cls) {
      std::string name = Library::fullName(cls);
      throw ModelError(inst.loc,
                       "class '" + name + "' contains itself: component '" + inst.path + "' is a " +
                           name + " inside " +
                           (outer->path.empty() ? "the model '" + model_.name + "'"
                                                : "'" + outer->path + "', also a " + name) +
                           "; a class cannot contain an instance of itself");
    }
  }
  inst.cls = cls;
  if (cls->restriction == lang::Restriction::Connector) inst.isConnector = true;
  if (inst.isConnector && inst.connector == ConnectorKind::Flow) {
    throw ModelError(
        inst.loc,
        "'flow' applies to the variables of a connector, not to the connector '" + inst.name + "'");
  }
  // A record's binding (Box p = Box(2, 3), or = another record) becomes one per field.
  if (cls->restriction == lang::Restriction::Record && mod.value)
    recordBindingToFields(cls, mod, &inst);
  addElements(inst, cls, mod);
  // Every modifier must name an element.
  for (const auto& [name, m] : mod.sub) {
    if (!inst.find(name) && !inst.undecided.count(name) && !(m.redecl && m.redecl->cls)) {
      throw ModelError(mod.subLoc.at(name),
                       "'" + (inst.path.empty() ? model_.name : inst.path) + "' (" +
                           Library::fullName(cls) + ") has no element '" + name +
                           "' to modify; its elements are: " + inst.childNames());
    }
  }
}

void Flattener::makeLeaf(Instance& inst, BaseType type, ClassDef* enumClass, const Mod& mod) {
  inst.isBuiltin = true;
  inst.builtin = type;
  inst.enumClass = enumClass;
  inst.mod = mod;
  for (const auto& [name, m] : mod.sub) {
    // Optimica's free and initialGuess belong to the variables of an optimization class.
    if ((name == "free" || name == "initialGuess") && type == BaseType::Real) {
      if (topClass_->restriction != lang::Restriction::Optimization) {
        throw ModelError(mod.subLoc.at(name),
                         "attribute '" + name + "' of '" + inst.path +
                             "' belongs to optimization problems (Optimica): declare it in an "
                             "'optimization' class and run pneumo optimize");
      }
      if (!m.sub.empty())
        throw ModelError(mod.subLoc.at(name),
                         "attribute '" + name + "' takes a value, not a modification");
      continue;
    }
    if (!kRealAttributes.count(name)) {
      throw ModelError(mod.subLoc.at(name),
                       "'" + name + "' is not an attribute of " + std::string(typeWord(type)) +
                           " variable '" + inst.path +
                           "'; attributes are start, fixed, min, max, nominal, unit, displayUnit");
    }
    if (!m.sub.empty()) {
      throw ModelError(mod.subLoc.at(name),
                       "attribute '" + name + "' takes a value, not a modification");
    }
  }
}

void Flattener::addElements(Instance& inst, ClassDef* cls, const Mod& outerMod) {
  if (++inheritDepth_ > 100)
    throw ModelError(cls->loc, "'extends' forms a cycle through '" + cls->name + "'");
  Library::requireSupported(*cls, inst.path.empty() ? model_.name : inst.path);
  // Redeclared classes, redeclarations in the class body, class extends (redeclare.cpp).
  const Mod mod = beginClassElements(inst, cls, outerMod);
  for (const lang::ExtendsClause& ext : cls->extends) {
    bool builtin = false;
    BaseType type = BaseType::Real;
    // The base class is looked up in the class itself (its local classes and imports first).
    ClassDef* base = resolveClass(ext.base, cls, &builtin, &type);
    if (builtin) {
      throw ModelError(ext.loc, "extending the built-in type '" + ext.base.str() +
                                    "' is not supported; use 'type X = " + ext.base.str() +
                                    "(...)'");
    }
    while (base->isShort) {
      bool b2 = false;
      base = resolveClass(base->shortBase.typeName, base->parent, &b2, &type);
      if (b2)
        throw ModelError(
            ext.loc, "extending a built-in type through '" + ext.base.str() + "' is not supported");
    }
    if (base->restriction == lang::Restriction::Connector) inst.isConnector = true;
    addElements(inst, base, merge(mod, toMod(ext.mod, Scope{&inst, cls})));
  }
  for (const lang::ComponentClause& clause : cls->components) {
    if (clause.isRedeclare) continue;  // replaces an inherited element (beginClassElements)
    for (const lang::ComponentDecl& decl : clause.decls) addComponent(inst, cls, clause, decl, mod);
  }
  for (const EquationPtr& eq : cls->equations) inst.equations.push_back({eq, cls});
  for (const EquationPtr& eq : cls->initialEquations) inst.initialEquations.push_back({eq, cls});
  for (const auto& body : cls->algorithms) inst.algorithms.push_back({&body, cls});
  for (const auto& body : cls->initialAlgorithms) inst.initialAlgorithms.push_back({&body, cls});
  if (!cls->constraints.empty() && cls->restriction == lang::Restriction::Optimization &&
      &inst == &root_) {
    for (const EquationPtr& eq : cls->constraints) constraints_.push_back({eq, cls});
  } else if (!cls->constraints.empty()) {
    throw ModelError(cls->constraints.front()->loc,
                     "'constraint' sections belong to optimization problems (pneumo optimize), not "
                     "to simulation models");
  }
  --inheritDepth_;
}

void Flattener::addComponent(Instance& inst, ClassDef* cls,
                             const lang::ComponentClause& declaredClause,
                             const lang::ComponentDecl& declaredDecl, const Mod& mod) {
  // A redeclaration of the component gives its new declaration (redeclare.cpp).
  const auto [newClause, newDecl] = redeclaredElement(inst, cls, declaredClause, declaredDecl, mod);
  const lang::ComponentClause& clause = *newClause;
  const lang::ComponentDecl& decl = *newDecl;
  if (Instance* existing = inst.find(decl.name)) {
    throw ModelError(decl.loc,
                     "'" + decl.name + "' is declared twice in '" +
                         (inst.path.empty() ? model_.name : inst.path) + "'",
                     {{existing->loc, "first declared here"}});
  }
  const std::string path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
  // Conditional components wait for the whole tree (conditional.cpp), outer ones for their
  // inner (inner_outer.cpp); both come back here with the declaration as written.
  if (decl.condition && deferConditional(inst, cls, declaredClause, declaredDecl, mod)) return;
  if ((clause.isInner || clause.isOuter) &&
      declareInnerOuter(inst, cls, declaredClause, declaredDecl, mod))
    return;
  auto child = std::make_unique<Instance>();
  child->name = decl.name;
  child->path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
  child->parent = &inst;
  child->declaredIn = cls;
  child->loc = decl.loc;
  child->description = decl.description;
  child->variability = clause.variability;
  // The prefix of a record component applies to its fields (parameter Box p: p.w is a parameter).
  if (inst.cls && inst.cls->restriction == lang::Restriction::Record &&
      inst.variability > child->variability) {
    child->variability = inst.variability;
  }
  child->causality = clause.causality;
  child->connector = clause.connector;
  child->typeName = clause.typeName.str();
  // Outer modifiers (from the instance above) win over the declaration's own.
  Mod own = toMod(decl.mod, Scope{&inst, cls});
  Mod effective = own;
  auto it = mod.sub.find(decl.name);
  if (it != mod.sub.end()) effective = merge(it->second, own);
  if (clause.isFinal && it != mod.sub.end() &&
      (it->second.value || !it->second.sub.empty() || it->second.redecl)) {
    throw ModelError(mod.subLoc.at(decl.name),
                     "'" + decl.name + "' is declared final and cannot be modified",
                     {{decl.loc, "declared here"}});
  }
  if (!clause.dims.empty() || !decl.dims.empty()) {
    // An array component: its elements are instantiated one by one (arrays.cpp).
    addArrayComponent(inst, cls, clause, decl, effective,
                      declaredDims(clause, decl, Scope{&inst, cls}));
    return;
  }
  bool builtin = false;
  BaseType type = BaseType::Real;
  ClassDef* typeClass = resolveClass(clause.typeName, cls, &builtin, &type, &inst);
  Instance* raw = child.get();
  inst.byName[decl.name] = raw;
  inst.children.push_back(std::move(child));
  if (builtin) {
    makeLeaf(*raw, type, nullptr, effective);
  } else {
    elaborateClass(*raw, typeClass, effective);
  }
}

}  // namespace pneumo::flat::detail
