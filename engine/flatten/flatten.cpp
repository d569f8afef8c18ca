#include "engine/flatten/flatten.h"

#include "engine/sym/table.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace pneumo::flat {

using lang::ClassDef;
using lang::ComponentRef;
using lang::ConnectorKind;
using lang::EquationKind;
using lang::EquationPtr;
using lang::Expr;
using lang::ExprKind;
using lang::ExprPtr;
using lang::ModelError;
using lang::SourceLoc;
using sym::Ex;
using sym::Op;

namespace {

struct Instance;

// Where names in an expression are resolved: the instance whose components
// are visible, and the class (with its enclosing classes) the text is in.
struct Scope {
  Instance* inst = nullptr;
  ClassDef* lexical = nullptr;
};

// A merged modification: value, attributes and nested element modifiers.
struct Mod {
  ExprPtr value;
  Scope scope;
  SourceLoc loc;
  bool final = false;
  std::map<std::string, Mod> sub;
  std::map<std::string, SourceLoc> subLoc;
};

// outer wins over inner, recursively.
Mod merge(const Mod& outer, const Mod& inner) {
  Mod result = inner;
  if (inner.final && outer.value) {
    throw ModelError(outer.loc, "cannot modify a 'final' element", {{inner.loc, "declared final here"}});
  }
  if (outer.value) {
    result.value = outer.value;
    result.scope = outer.scope;
    result.loc = outer.loc;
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
    // a.b.c = v becomes nested single-element modifiers.
    Mod leaf = toMod(*arg.mod, scope);
    leaf.final = arg.final;
    if (!leaf.value && leaf.sub.empty()) leaf.loc = arg.loc;
    for (std::size_t i = arg.path.size(); i-- > 1;) {
      Mod wrap;
      wrap.scope = scope;
      wrap.loc = arg.loc;
      wrap.sub[arg.path[i]] = leaf;
      wrap.subLoc[arg.path[i]] = arg.loc;
      leaf = wrap;
    }
    auto it = mod.sub.find(arg.path[0]);
    if (it != mod.sub.end()) {
      if (leaf.value && it->second.value) {
        throw ModelError(arg.loc, "'" + arg.path[0] + "' is modified twice in the same modification",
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

// One node of the instance tree.
struct Instance {
  std::string name;
  std::string path;
  Instance* parent = nullptr;
  ClassDef* cls = nullptr;  // long class of a composite instance
  ClassDef* declaredIn = nullptr;
  bool isBuiltin = false;
  BaseType builtin = BaseType::Real;
  ClassDef* enumClass = nullptr;
  std::string typeName;
  lang::Variability variability = lang::Variability::Continuous;
  lang::Causality causality = lang::Causality::None;
  ConnectorKind connector = ConnectorKind::None;
  bool isConnector = false;
  std::vector<std::unique_ptr<Instance>> children;
  std::map<std::string, Instance*> byName;
  Mod mod;
  SourceLoc loc;
  std::string description;
  std::vector<std::pair<EquationPtr, ClassDef*>> equations, initialEquations;
  int var = -1;

  Instance* find(const std::string& n) const {
    auto it = byName.find(n);
    return it == byName.end() ? nullptr : it->second;
  }
  std::string childNames() const {
    std::string s;
    for (const auto& c : children) s += (s.empty() ? "" : ", ") + c->name;
    return s.empty() ? "none" : s;
  }
};

// A typed expression value during translation.
struct Value {
  Ex ex = 0;
  BaseType type = BaseType::Real;
  std::string enumName;
};

const char* typeWord(BaseType t) { return baseTypeName(t); }

bool isNumeric(BaseType t) { return t == BaseType::Real || t == BaseType::Integer; }

const std::set<std::string> kRealAttributes = {"start", "fixed", "min", "max", "nominal", "unit",
                                               "displayUnit", "quantity", "stateSelect",
                                               "unbounded"};

// StateSelect.never ... StateSelect.always (the builtin enumeration, written as a literal).
flat::StateSelect stateSelectValue(const lang::Expr& e) {
  static const std::map<std::string, flat::StateSelect> kLiterals = {
      {"never", flat::StateSelect::Never},     {"avoid", flat::StateSelect::Avoid},
      {"default", flat::StateSelect::Default}, {"prefer", flat::StateSelect::Prefer},
      {"always", flat::StateSelect::Always}};
  if (e.kind == ExprKind::Ref && e.ref.parts.size() == 2 && e.ref.parts[0].name == "StateSelect" &&
      e.ref.parts[1].subscripts.empty() && kLiterals.count(e.ref.parts[1].name)) {
    return kLiterals.at(e.ref.parts[1].name);
  }
  throw ModelError(e.loc, "attribute 'stateSelect' must be one of StateSelect.never, StateSelect.avoid, "
                          "StateSelect.default, StateSelect.prefer or StateSelect.always");
}

struct PendingConnect {
  ComponentRef a, b;
  Scope scope;
  SourceLoc loc;
};

class Flattener {
 public:
  Flattener(Library& lib, ClassDef* top) : lib_(lib), topClass_(top) {}

  // A variable may not be called time (the built-in one), and pre() outside when-clauses
  // takes a discrete-time variable: assigned in a when-clause, discrete, Integer or Boolean.
  void checkTimeAndPre() {
    for (const flat::Variable& v : model_.variables) {
      std::string_view leaf = v.name;
      if (std::size_t dot = leaf.rfind('.'); dot != std::string_view::npos)
        leaf = leaf.substr(dot + 1);
      if (leaf == "time") {
        throw ModelError(
            v.loc,
            "a variable cannot be named 'time': that name is the built-in simulation time, "
            "which every equation that writes 'time' refers to; rename the variable");
      }
    }
    std::vector<bool> assigned(model_.variables.size(), false);
    for (const flat::WhenClause& w : model_.whenClauses) {
      for (const flat::WhenBranch& b : w.branches) {
        for (const flat::WhenAction& a : b.actions) {
          if (a.kind == flat::WhenAction::Kind::Assign && a.var >= 0) assigned[a.var] = true;
        }
      }
    }
    for (const flat::Equation& e : model_.equations) {
      for (Ex side : {e.lhs, e.rhs}) {
        for (sym::SymbolId s : model_.graph.symbols(side)) {
          if (!flat::isPreSymbol(s)) continue;
          std::size_t var = s - flat::kPreBase;
          if (var >= model_.variables.size()) continue;
          const flat::Variable& v = model_.variables[var];
          if (v.type != BaseType::Real || v.variability != lang::Variability::Continuous ||
              assigned[var])
            continue;
          throw ModelError(
              e.loc,
              "pre(" + v.name + ") outside a when-clause: '" + v.name +
                  "' is a continuous variable, whose left limit is itself; pre() applies to "
                  "discrete-time variables (assigned in a when-clause, discrete, Integer or "
                  "Boolean), and to continuous ones only inside when-clauses",
              {{v.loc, "'" + v.name + "' declared here"}});
        }
      }
    }
  }

  Model run() {
    model_.name = Library::fullName(topClass_);
    model_.loc = topClass_->loc;
    if (topClass_->partial) {
      throw ModelError(topClass_->loc, "cannot simulate partial class '" + topClass_->name +
                                           "': extend it in a complete model");
    }
    if (topClass_->restriction == lang::Restriction::Package ||
        topClass_->restriction == lang::Restriction::Function ||
        topClass_->restriction == lang::Restriction::Type ||
        topClass_->restriction == lang::Restriction::Connector) {
      throw ModelError(topClass_->loc, std::string("'") + topClass_->name + "' is a " +
                                           lang::restrictionName(topClass_->restriction) +
                                           ", not a model: choose a model with --model");
    }
    root_.name = "";
    root_.path = "";
    root_.loc = topClass_->loc;
    elaborateClass(root_, topClass_, Mod{});
    createVariables(root_);
    translateAttributes();
    collectEquations(root_);
    generateConnections();
    addOutsideStreamEquations();
    resolveInStreams();
    checkTimeAndPre();
    readExperiment();
    readOptimization();
    return std::move(model_);
  }

 private:
  // --- Instantiation ---------------------------------------------------------

  // Resolve a type name seen from a class, or report it as unknown.
  ClassDef* resolveClass(const ComponentRef& typeName, ClassDef* scope, bool* builtin,
                         BaseType* type) {
    *builtin = false;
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
    ClassDef* cls = lib_.lookup(typeName.global ? nullptr : scope, parts);
    if (!cls) {
      std::string hint = parts.size() == 1 ? " (library classes are written with their full name, e.g. Pneumo.Chambers.Volume)" : "";
      throw ModelError(typeName.loc, "unknown class '" + typeName.str() + "'" + hint);
    }
    return cls;
  }

  // Fill inst from class cls under the merged modification mod.
  void elaborateClass(Instance& inst, ClassDef* cls, Mod mod) {
    // Follow short class definitions (type X = Real(...), connector C = input Real).
    for (int depth = 0; cls && cls->isShort; ++depth) {
      if (depth > 50) throw ModelError(cls->loc, "short class definitions form a cycle at '" + cls->name + "'");
      const lang::ComponentClause& base = cls->shortBase;
      if (!base.dims.empty()) {
        throw ModelError(base.loc, "array types are not supported yet: declare scalar components");
      }
      if (cls->restriction == lang::Restriction::Connector) inst.isConnector = true;
      if (base.causality != lang::Causality::None) inst.causality = base.causality;
      if (base.variability != lang::Variability::Continuous && inst.variability == lang::Variability::Continuous) {
        inst.variability = base.variability;
      }
      if (base.connector != ConnectorKind::None) inst.connector = base.connector;
      mod = merge(mod, toMod(base.decls[0].mod, Scope{nullptr, cls->parent}));
      bool builtin = false;
      BaseType type = BaseType::Real;
      ClassDef* next = resolveClass(base.typeName, cls->parent, &builtin, &type);
      if (builtin) {
        makeLeaf(inst, type, nullptr, mod);
        return;
      }
      cls = next;
    }
    if (cls->isEnumeration) {
      makeLeaf(inst, BaseType::Enumeration, cls, mod);
      return;
    }
    if (cls->restriction == lang::Restriction::Function) {
      throw ModelError(inst.loc, "'" + cls->name + "' is a function and cannot be instantiated as a component");
    }
    if (cls->restriction == lang::Restriction::Package) {
      throw ModelError(inst.loc, "'" + cls->name + "' is a package and cannot be instantiated as a component");
    }
    // A component of its own class (directly or through its members) would never end.
    for (const Instance* outer = inst.parent; outer; outer = outer->parent) {
      if (outer->cls == cls) {
        std::string name = Library::fullName(cls);
        throw ModelError(
            inst.loc, "class '" + name + "' contains itself: component '" + inst.path + "' is a " +
                          name + " inside " +
                          (outer->path.empty() ? "the model '" + model_.name + "'"
                                               : "'" + outer->path + "', also a " + name) +
                          "; a class cannot contain an instance of itself");
      }
    }
    inst.cls = cls;
    if (cls->restriction == lang::Restriction::Connector) inst.isConnector = true;
    if (inst.isConnector && inst.connector == ConnectorKind::Flow) {
      throw ModelError(inst.loc, "'flow' applies to the variables of a connector, not to the connector '" + inst.name + "'");
    }
    addElements(inst, cls, mod);
    // Every modifier must name an element.
    for (const auto& [name, m] : mod.sub) {
      if (!inst.find(name)) {
        throw ModelError(mod.subLoc.at(name), "'" + (inst.path.empty() ? model_.name : inst.path) + "' (" +
                                                  Library::fullName(cls) + ") has no element '" + name +
                                                  "' to modify; its elements are: " + inst.childNames());
      }
    }
  }

  void makeLeaf(Instance& inst, BaseType type, ClassDef* enumClass, const Mod& mod) {
    inst.isBuiltin = true;
    inst.builtin = type;
    inst.enumClass = enumClass;
    inst.mod = mod;
    for (const auto& [name, m] : mod.sub) {
      // Optimica's free and initialGuess belong to the variables of an optimization class.
      if ((name == "free" || name == "initialGuess") && type == BaseType::Real) {
        if (topClass_->restriction != lang::Restriction::Optimization) {
          throw ModelError(mod.subLoc.at(name), "attribute '" + name + "' of '" + inst.path +
                                                    "' belongs to optimization problems (Optimica): declare it in an "
                                                    "'optimization' class and run pneumo optimize");
        }
        if (!m.sub.empty()) throw ModelError(mod.subLoc.at(name), "attribute '" + name + "' takes a value, not a modification");
        continue;
      }
      if (!kRealAttributes.count(name)) {
        throw ModelError(mod.subLoc.at(name), "'" + name + "' is not an attribute of " +
                                                  std::string(typeWord(type)) + " variable '" + inst.path +
                                                  "'; attributes are start, fixed, min, max, nominal, unit, displayUnit");
      }
      if (!m.sub.empty()) {
        throw ModelError(mod.subLoc.at(name), "attribute '" + name + "' takes a value, not a modification");
      }
    }
  }

  void addElements(Instance& inst, ClassDef* cls, const Mod& mod) {
    if (++inheritDepth_ > 100) throw ModelError(cls->loc, "'extends' forms a cycle through '" + cls->name + "'");
    for (const lang::ExtendsClause& ext : cls->extends) {
      bool builtin = false;
      BaseType type = BaseType::Real;
      ClassDef* base = resolveClass(ext.base, cls->parent ? cls->parent : cls, &builtin, &type);
      if (builtin) {
        throw ModelError(ext.loc, "extending the built-in type '" + ext.base.str() + "' is not supported; use 'type X = " + ext.base.str() + "(...)'");
      }
      while (base->isShort) {
        bool b2 = false;
        base = resolveClass(base->shortBase.typeName, base->parent, &b2, &type);
        if (b2) throw ModelError(ext.loc, "extending a built-in type through '" + ext.base.str() + "' is not supported");
      }
      if (base->restriction == lang::Restriction::Connector) inst.isConnector = true;
      addElements(inst, base, merge(mod, toMod(ext.mod, Scope{&inst, cls})));
    }
    for (const lang::ComponentClause& clause : cls->components) {
      for (const lang::ComponentDecl& decl : clause.decls) addComponent(inst, cls, clause, decl, mod);
    }
    for (const EquationPtr& eq : cls->equations) inst.equations.push_back({eq, cls});
    for (const EquationPtr& eq : cls->initialEquations) inst.initialEquations.push_back({eq, cls});
    if (!cls->constraints.empty() && cls->restriction == lang::Restriction::Optimization && &inst == &root_) {
      for (const EquationPtr& eq : cls->constraints) constraints_.push_back({eq, cls});
    } else if (!cls->constraints.empty()) {
      throw ModelError(cls->constraints.front()->loc, "'constraint' sections belong to optimization problems (pneumo optimize), not to simulation models");
    }
    --inheritDepth_;
  }

  void addComponent(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                    const lang::ComponentDecl& decl, const Mod& mod) {
    if (Instance* existing = inst.find(decl.name)) {
      throw ModelError(decl.loc, "'" + decl.name + "' is declared twice in '" + (inst.path.empty() ? model_.name : inst.path) + "'",
                       {{existing->loc, "first declared here"}});
    }
    if (!clause.dims.empty() || !decl.dims.empty()) {
      throw ModelError(decl.loc, "array declarations are not supported yet: declare '" + decl.name + "' as scalars");
    }
    if (decl.condition) {
      throw ModelError(decl.condition->loc, "conditional components ('if' in a declaration) are not supported");
    }
    auto child = std::make_unique<Instance>();
    child->name = decl.name;
    child->path = inst.path.empty() ? decl.name : inst.path + "." + decl.name;
    child->parent = &inst;
    child->declaredIn = cls;
    child->loc = decl.loc;
    child->description = decl.description;
    child->variability = clause.variability;
    child->causality = clause.causality;
    child->connector = clause.connector;
    child->typeName = clause.typeName.str();
    // Outer modifiers (from the instance above) win over the declaration's own.
    Mod own = toMod(decl.mod, Scope{&inst, cls});
    Mod effective = own;
    auto it = mod.sub.find(decl.name);
    if (it != mod.sub.end()) effective = merge(it->second, own);
    if (clause.isFinal && it != mod.sub.end() && (it->second.value || !it->second.sub.empty())) {
      throw ModelError(mod.subLoc.at(decl.name), "'" + decl.name + "' is declared final and cannot be modified", {{decl.loc, "declared here"}});
    }
    bool builtin = false;
    BaseType type = BaseType::Real;
    ClassDef* typeClass = resolveClass(clause.typeName, cls, &builtin, &type);
    Instance* raw = child.get();
    inst.byName[decl.name] = raw;
    inst.children.push_back(std::move(child));
    if (builtin) {
      makeLeaf(*raw, type, nullptr, effective);
    } else {
      elaborateClass(*raw, typeClass, effective);
    }
  }

  // --- Variables -------------------------------------------------------------

  void createVariables(Instance& inst) {
    for (auto& child : inst.children) {
      if (child->isBuiltin) {
        Variable v;
        v.name = child->path;
        v.type = child->builtin;
        if (child->enumClass) v.enumName = Library::fullName(child->enumClass);
        v.variability = child->variability;
        v.causality = child->causality;
        v.isFlow = child->connector == ConnectorKind::Flow;
        v.isStream = child->connector == ConnectorKind::Stream;
        v.loc = child->loc;
        v.description = child->description;
        // An input of the top-level model (or of its connectors) is known from outside.
        bool top = child->parent == &root_ || (child->parent->isConnector && child->parent->parent == &root_);
        v.topLevelInput = top && child->causality == lang::Causality::Input;
        if (v.type == BaseType::String && v.variability != lang::Variability::Parameter && v.variability != lang::Variability::Constant) {
          throw ModelError(child->loc, "String variables are only supported as parameters or constants");
        }
        child->var = static_cast<int>(model_.variables.size());
        model_.variables.push_back(std::move(v));
        leaves_.push_back(child.get());
      } else {
        createVariables(*child);
      }
    }
  }

  void translateAttributes() {
    for (Instance* leaf : leaves_) {
      Variable& v = model_.variables[leaf->var];
      const Mod& mod = leaf->mod;
      if (mod.value) {
        if (v.type == BaseType::String) {
          // String parameters are carried for documentation only.
        } else {
          Value val = bindingValue(*leaf);
          v.binding = val.ex;
          v.bindingLoc = mod.value->loc;
        }
      }
      for (const auto& [name, m] : mod.sub) {
        if (!m.value) continue;
        if (name == "unit" || name == "displayUnit" || name == "quantity") {
          if (m.value->kind != ExprKind::String) {
            throw ModelError(m.value->loc, "attribute '" + name + "' must be a string, e.g. " + name + " = \"Pa\"");
          }
          if (name == "unit") v.unit = m.value->text;
          if (name == "displayUnit") v.displayUnit = m.value->text;
          continue;
        }
        if (name == "stateSelect") {
          v.stateSelect = stateSelectValue(*m.value);
          continue;
        }
        if (name == "unbounded") continue;
        Value val = translate(*m.value, m.scope);
        if (name == "fixed") {
          if (val.type != BaseType::Boolean) throw ModelError(m.value->loc, "attribute 'fixed' must be true or false");
          v.fixed = evaluateStructural(val.ex, m.value->loc, "the 'fixed' attribute") != 0.0;
          continue;
        }
        if (name == "free") {
          if (val.type != BaseType::Boolean) throw ModelError(m.value->loc, "attribute 'free' must be true or false");
          v.free = evaluateStructural(val.ex, m.value->loc, "the 'free' attribute") != 0.0;
          if (v.free && v.variability != lang::Variability::Parameter) {
            throw ModelError(m.value->loc, "'free = true' makes a parameter a decision variable, but '" + v.name +
                                               "' is not a parameter; declare it 'parameter Real " + leaf->name + "(free = true)'");
          }
          continue;
        }
        if (val.type == BaseType::Boolean && v.type != BaseType::Boolean) {
          throw ModelError(m.value->loc, "type mismatch: attribute '" + name + "' of " + typeWord(v.type) + " '" + v.name + "' cannot be a Boolean");
        }
        if (!model_.graph.symbols(val.ex).empty()) {
          for (sym::SymbolId s : model_.graph.symbols(val.ex)) {
            if (!isParameterSymbol(s)) {
              throw ModelError(m.value->loc, "attribute '" + name + "' of '" + v.name + "' must be a parameter expression");
            }
          }
        }
        if (name == "start") v.start = val.ex;
        if (name == "min") v.min = val.ex;
        if (name == "max") v.max = val.ex;
        if (name == "nominal") v.nominal = val.ex;
        if (name == "initialGuess") v.initialGuess = val.ex;
      }
      if ((v.variability == lang::Variability::Parameter || v.variability == lang::Variability::Constant) && !v.binding &&
          v.type != BaseType::String) {
        if (v.variability == lang::Variability::Constant) {
          throw ModelError(leaf->loc, "constant '" + v.name + "' has no value: give it one with '= value'");
        }
        // A parameter without a value takes its start value (Modelica tools warn; we accept).
        if (v.start) v.binding = v.start;
      }
    }
  }

  // The declaration equation of a leaf, translated once (constants and parameters are used by others).
  Value bindingValue(Instance& leaf) {
    auto it = bindingCache_.find(leaf.var);
    if (it != bindingCache_.end()) return it->second;
    if (bindingInProgress_.count(leaf.var)) {
      throw ModelError(leaf.mod.loc, "the value of '" + leaf.path + "' depends on itself");
    }
    bindingInProgress_.insert(leaf.var);
    Value val = translate(*leaf.mod.value, leaf.mod.scope);
    checkAssignable(leaf, val, leaf.mod.value->loc);
    bindingInProgress_.erase(leaf.var);
    bindingCache_[leaf.var] = val;
    return val;
  }

  void checkAssignable(const Instance& leaf, const Value& val, const SourceLoc& loc) {
    const Variable& v = model_.variables[leaf.var];
    bool ok = (isNumeric(v.type) && isNumeric(val.type)) || v.type == val.type;
    if (v.type == BaseType::Enumeration && val.type == BaseType::Enumeration && v.enumName != val.enumName) ok = false;
    if (v.type == BaseType::Integer && val.type == BaseType::Real && v.variability != lang::Variability::Continuous) {
      double value = 0;
      ok = model_.graph.isConst(val.ex, &value) && value == std::floor(value);
    }
    if (!ok) {
      throw ModelError(loc, std::string("type mismatch: '") + v.name + "' is " + typeWord(v.type) +
                                (v.type == BaseType::Enumeration ? " (" + v.enumName + ")" : "") +
                                " but the value is " + typeWord(val.type) +
                                (val.type == BaseType::Enumeration ? " (" + val.enumName + ")" : ""));
    }
  }

  // --- Structural evaluation ---------------------------------------------

  // True for the value of a parameter (not time, der(), pre(), relations or samples).
  bool isParameterSymbol(sym::SymbolId s) const {
    return isVarSymbol(s) && !isDerSymbol(s) && model_.variables[varOfSymbol(s)].variability == lang::Variability::Parameter;
  }
  // True when e changes during simulation (it involves more than parameters and constants).
  bool isTimeVarying(Ex e) const {
    for (sym::SymbolId s : model_.graph.symbols(e)) {
      if (!isParameterSymbol(s)) return true;
    }
    return false;
  }

  // True when e involves parameters, all of them Boolean ones (option switches such as
  // useStreamTemperature), and nothing else that varies.
  bool isBooleanParameterCondition(Ex e) const {
    bool any = false;
    for (sym::SymbolId s : model_.graph.symbols(e)) {
      if (!isParameterSymbol(s) || model_.variables[varOfSymbol(s)].type != BaseType::Boolean) return false;
      any = true;
    }
    return any;
  }

  // Value of a parameter expression at flattening time (marks the parameters structural).
  double evaluateStructural(Ex e, const SourceLoc& loc, const std::string& what) {
    std::function<double(sym::SymbolId)> value = [&](sym::SymbolId s) -> double {
      if (!isVarSymbol(s) || isDerSymbol(s)) {
        throw ModelError(loc, what + " must be known before simulation (a parameter expression), but it depends on " + model_.symbolName(s));
      }
      std::size_t var = varOfSymbol(s);
      Variable& v = model_.variables[var];
      if (v.variability != lang::Variability::Parameter && v.variability != lang::Variability::Constant) {
        throw ModelError(loc, what + " must be a parameter expression, but it depends on the variable '" + v.name + "'");
      }
      if (!v.binding && leaves_[var]->mod.value) v.binding = bindingValue(*leaves_[var]).ex;
      if (!v.binding) throw ModelError(loc, what + " depends on parameter '" + v.name + "', which has no value");
      v.structural = true;
      if (evalGuard_.count(var)) throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
      evalGuard_.insert(var);
      double r = model_.graph.evaluate(*v.binding, value);
      evalGuard_.erase(var);
      return r;
    };
    return model_.graph.evaluate(e, value);
  }

  // --- Expressions -------------------------------------------------------

  Value translate(const Expr& e, Scope scope) {
    sym::Graph& g = model_.graph;
    switch (e.kind) {
      case ExprKind::Number:
        return {g.constant(e.number), e.isInteger ? BaseType::Integer : BaseType::Real, ""};
      case ExprKind::Bool:
        return {g.constant(e.boolean ? 1.0 : 0.0), BaseType::Boolean, ""};
      case ExprKind::String:
        throw ModelError(e.loc, "a string cannot be used in an equation or as a number here");
      case ExprKind::Ref:
        return translateRef(e.ref, scope);
      case ExprKind::Call:
        return translateCall(e, scope);
      case ExprKind::Unary: {
        Value a = translate(*e.args[0], scope);
        if (e.unaryOp == lang::UnaryOp::Not) {
          requireType(a, BaseType::Boolean, e.args[0]->loc, "'not'");
          return {g.make(Op::Not, a.ex), BaseType::Boolean, ""};
        }
        requireNumeric(a, e.args[0]->loc, "unary minus");
        if (e.unaryOp == lang::UnaryOp::Plus) return a;
        return {g.neg(a.ex), a.type, ""};
      }
      case ExprKind::Binary:
        return translateBinary(e, scope);
      case ExprKind::If: {
        Value result = translate(*e.values.back(), scope);
        for (std::size_t i = e.conditions.size(); i-- > 0;) {
          Value c = translate(*e.conditions[i], scope);
          requireType(c, BaseType::Boolean, e.conditions[i]->loc, "an if-condition");
          Value v = translate(*e.values[i], scope);
          if (isNumeric(v.type) != isNumeric(result.type) || (!isNumeric(v.type) && v.type != result.type)) {
            throw ModelError(e.values[i]->loc, std::string("type mismatch: the branches of the if-expression are ") +
                                                   typeWord(v.type) + " and " + typeWord(result.type));
          }
          BaseType t = (v.type == BaseType::Real || result.type == BaseType::Real) ? BaseType::Real : v.type;
          // A condition on Boolean parameters alone picks its branch now, as an if-equation's
          // does (the parameters become structural): the other branch's variables, such as the
          // inStream() mix behind an option switched off, then add no incidence and no
          // algebraic loop. Conditions on other parameters stay in the expression (--set-able).
          if (isBooleanParameterCondition(c.ex)) {
            if (evaluateStructural(c.ex, e.conditions[i]->loc, "the if-expression condition") != 0.0) result = {v.ex, t, v.enumName};
            else result.type = t;
            continue;
          }
          result = {g.ifElse(c.ex, v.ex, result.ex), t, v.enumName};
        }
        return result;
      }
      case ExprKind::Array:
      case ExprKind::Range:
      case ExprKind::Colon:
        throw ModelError(e.loc, "arrays are not supported yet in expressions");
      case ExprKind::End:
        throw ModelError(e.loc, "'end' is only meaningful inside array subscripts");
    }
    throw ModelError(e.loc, "unsupported expression");
  }

  void requireNumeric(const Value& v, const SourceLoc& loc, const std::string& what) {
    if (!isNumeric(v.type)) {
      throw ModelError(loc, std::string("type mismatch: ") + what + " needs a Real or Integer operand, found " + typeWord(v.type));
    }
  }
  void requireType(const Value& v, BaseType t, const SourceLoc& loc, const std::string& what) {
    if (v.type != t) {
      throw ModelError(loc, std::string("type mismatch: ") + what + " needs a " + typeWord(t) + ", found " + typeWord(v.type));
    }
  }

  Value translateBinary(const Expr& e, Scope scope) {
    sym::Graph& g = model_.graph;
    Value a = translate(*e.args[0], scope);
    Value b = translate(*e.args[1], scope);
    using lang::BinaryOp;
    auto arith = [&](Op op) -> Value {
      requireNumeric(a, e.args[0]->loc, "arithmetic");
      requireNumeric(b, e.args[1]->loc, "arithmetic");
      BaseType t = (a.type == BaseType::Integer && b.type == BaseType::Integer && op != Op::Div && op != Op::Pow)
                       ? BaseType::Integer
                       : BaseType::Real;
      return {g.make(op, a.ex, b.ex), t, ""};
    };
    auto relation = [&](Op op) -> Value {
      bool comparable = (isNumeric(a.type) && isNumeric(b.type)) ||
                        (a.type == b.type && a.type != BaseType::String && a.enumName == b.enumName);
      if (!comparable) {
        throw ModelError(e.loc, std::string("type mismatch: cannot compare ") + typeWord(a.type) + " with " + typeWord(b.type));
      }
      Ex rel = g.make(op, a.ex, b.ex);
      // Outside noEvent() a time-varying relation changes only at events.
      bool crossing = op == Op::Lt || op == Op::Le || op == Op::Gt || op == Op::Ge;
      if (noEventDepth_ == 0 && crossing && isNumeric(a.type) && isTimeVarying(rel)) {
        auto [it, inserted] = relationIndex_.emplace(rel, model_.relations.size());
        if (inserted) model_.relations.push_back({op, a.ex, b.ex, e.loc});
        return {g.symbol(relationSymbol(it->second)), BaseType::Boolean, ""};
      }
      return {rel, BaseType::Boolean, ""};
    };
    switch (e.binaryOp) {
      case BinaryOp::Add: return arith(Op::Add);
      case BinaryOp::Sub: return arith(Op::Sub);
      case BinaryOp::Mul: return arith(Op::Mul);
      case BinaryOp::Div: return arith(Op::Div);
      case BinaryOp::Pow: return arith(Op::Pow);
      case BinaryOp::Lt: return relation(Op::Lt);
      case BinaryOp::Le: return relation(Op::Le);
      case BinaryOp::Gt: return relation(Op::Gt);
      case BinaryOp::Ge: return relation(Op::Ge);
      case BinaryOp::Eq: return relation(Op::Eq);
      case BinaryOp::Ne: return relation(Op::Ne);
      case BinaryOp::And:
      case BinaryOp::Or:
        requireType(a, BaseType::Boolean, e.args[0]->loc, e.binaryOp == BinaryOp::And ? "'and'" : "'or'");
        requireType(b, BaseType::Boolean, e.args[1]->loc, e.binaryOp == BinaryOp::And ? "'and'" : "'or'");
        return {g.make(e.binaryOp == BinaryOp::And ? Op::And : Op::Or, a.ex, b.ex), BaseType::Boolean, ""};
    }
    throw ModelError(e.loc, "unsupported operator");
  }

  // Variable value of a leaf, folding constants into their values.
  Value leafValue(Instance& leaf, const SourceLoc& loc) {
    const Variable& v = model_.variables[leaf.var];
    if (v.type == BaseType::String) throw ModelError(loc, "String '" + v.name + "' cannot be used in an expression");
    if (v.variability == lang::Variability::Constant) {
      if (!leaf.mod.value) throw ModelError(loc, "constant '" + v.name + "' has no value");
      return bindingValue(leaf);
    }
    return {model_.graph.symbol(valueSymbol(leaf.var)), v.type, v.enumName};
  }

  // Resolve an instance path; returns null when the first part is not a component.
  Instance* resolveInstance(const ComponentRef& ref, Scope scope, std::size_t* consumed) {
    *consumed = 0;
    if (!scope.inst || ref.global) return nullptr;
    Instance* cur = scope.inst->find(ref.parts[0].name);
    if (!cur) return nullptr;
    for (std::size_t i = 0; i < ref.parts.size(); ++i) {
      if (!ref.parts[i].subscripts.empty()) {
        throw ModelError(ref.loc, "array subscripts are not supported yet ('" + ref.str() + "')");
      }
      if (i > 0) {
        Instance* next = cur->find(ref.parts[i].name);
        if (!next) {
          if (cur->isBuiltin) {
            throw ModelError(ref.loc, "'" + cur->path + "' is a " + typeWord(cur->builtin) + " variable and has no element '" + ref.parts[i].name + "'");
          }
          throw ModelError(ref.loc, "'" + cur->path + "' has no element '" + ref.parts[i].name + "'; its elements are: " + cur->childNames());
        }
        cur = next;
      }
      *consumed = i + 1;
    }
    return cur;
  }

  Value translateRef(const ComponentRef& ref, Scope scope) {
    if (ref.parts.size() == 1 && ref.parts[0].name == "time" && !ref.global) {
      return {model_.graph.symbol(kTimeSymbol), BaseType::Real, ""};
    }
    if (optimizationContext_ && ref.parts.size() == 1 && !ref.global && ref.parts[0].subscripts.empty() &&
        (ref.parts[0].name == "startTime" || ref.parts[0].name == "finalTime") && !root_.find(ref.parts[0].name)) {
      return {model_.graph.symbol(ref.parts[0].name == "startTime" ? kStartTimeSymbol : kFinalTimeSymbol), BaseType::Real, ""};
    }
    std::size_t consumed = 0;
    if (Instance* inst = resolveInstance(ref, scope, &consumed)) {
      if (!inst->isBuiltin) {
        throw ModelError(ref.loc, "'" + ref.str() + "' is a component (" + inst->typeName +
                                      "), not a variable; refer to one of its variables: " + inst->childNames());
      }
      return leafValue(*inst, ref.loc);
    }
    // Package constants and enumeration literals, found through class lookup.
    if (std::optional<Value> v = classConstant(ref, scope)) return *v;
    std::string where = scope.inst ? (scope.inst->path.empty() ? model_.name : scope.inst->path) : (scope.lexical ? Library::fullName(scope.lexical) : "");
    throw ModelError(ref.loc, "unknown variable '" + ref.str() + "' in '" + where + "'" +
                                  (scope.inst ? "; visible components are: " + scope.inst->childNames() : ""));
  }

  std::optional<Value> classConstant(const ComponentRef& ref, Scope scope) {
    std::vector<std::string> parts;
    for (const auto& p : ref.parts) parts.push_back(p.name);
    // A constant of an enclosing class written by its simple name.
    if (parts.size() == 1) {
      for (ClassDef* c = scope.lexical; c; c = c->parent) {
        if (std::optional<Value> v = constantOf(c, parts[0], ref.loc)) return v;
      }
      return std::nullopt;
    }
    for (std::size_t n = parts.size() - 1; n >= 1; --n) {
      std::vector<std::string> prefix(parts.begin(), parts.begin() + static_cast<long>(n));
      ClassDef* cls = lib_.lookup(ref.global ? nullptr : scope.lexical, prefix);
      if (!cls) continue;
      if (n != parts.size() - 1) {
        throw ModelError(ref.loc, "'" + ref.str() + "': '" + parts[n] + "' is not a class in '" + Library::fullName(cls) + "'");
      }
      while (cls->isShort) {
        bool builtin = false;
        BaseType t;
        ClassDef* next = resolveClass(cls->shortBase.typeName, cls->parent, &builtin, &t);
        if (builtin) break;
        cls = next;
      }
      if (cls->isEnumeration) {
        for (std::size_t i = 0; i < cls->literals.size(); ++i) {
          if (cls->literals[i].name == parts.back()) {
            return Value{model_.graph.constant(static_cast<double>(i + 1)), BaseType::Enumeration, Library::fullName(cls)};
          }
        }
        std::string names;
        for (const auto& l : cls->literals) names += (names.empty() ? "" : ", ") + l.name;
        throw ModelError(ref.loc, "enumeration '" + Library::fullName(cls) + "' has no literal '" + parts.back() + "'; its literals are: " + names);
      }
      if (std::optional<Value> v = constantOf(cls, parts.back(), ref.loc)) return v;
      throw ModelError(ref.loc, "class '" + Library::fullName(cls) + "' has no constant '" + parts.back() + "'");
    }
    return std::nullopt;
  }

  // The value of `constant T name = value` declared in cls (or inherited).
  std::optional<Value> constantOf(ClassDef* cls, const std::string& name, const SourceLoc& loc) {
    for (const lang::ComponentClause& clause : cls->components) {
      for (const lang::ComponentDecl& decl : clause.decls) {
        if (decl.name != name) continue;
        if (clause.variability != lang::Variability::Constant) {
          throw ModelError(loc, "'" + name + "' in '" + Library::fullName(cls) + "' is not a constant; only constants can be used from a class");
        }
        if (!decl.mod.value) throw ModelError(decl.loc, "constant '" + name + "' has no value");
        std::string key = Library::fullName(cls) + "." + name;
        auto it = constantCache_.find(key);
        if (it != constantCache_.end()) return it->second;
        if (!constantGuard_.insert(key).second) throw ModelError(decl.loc, "constant '" + key + "' depends on itself");
        Value v = translate(*decl.mod.value, Scope{nullptr, cls});
        constantGuard_.erase(key);
        if (!model_.graph.symbols(v.ex).empty()) throw ModelError(decl.loc, "constant '" + key + "' must have a constant value");
        constantCache_[key] = v;
        return v;
      }
    }
    for (const lang::ExtendsClause& ext : cls->extends) {
      bool builtin = false;
      BaseType t;
      ClassDef* base = resolveClass(ext.base, cls->parent ? cls->parent : cls, &builtin, &t);
      if (!builtin) {
        if (std::optional<Value> v = constantOf(base, name, loc)) return v;
      }
    }
    return std::nullopt;
  }

  Value translateCall(const Expr& e, Scope scope) {
    sym::Graph& g = model_.graph;
    std::string fn = e.ref.str();
    auto argCount = [&](std::size_t n) {
      if (e.args.size() != n || !e.namedArgs.empty()) {
        throw ModelError(e.loc, fn + "() takes " + std::to_string(n) + " argument" + (n == 1 ? "" : "s") +
                                    ", found " + std::to_string(e.args.size() + e.namedArgs.size()));
      }
    };
    auto numericArg = [&](std::size_t i) {
      Value v = translate(*e.args[i], scope);
      requireNumeric(v, e.args[i]->loc, fn + "()");
      return v;
    };
    static const std::map<std::string, Op> unary = {
        {"sqrt", Op::Sqrt}, {"exp", Op::Exp},   {"log", Op::Log},   {"log10", Op::Log10}, {"sin", Op::Sin},
        {"cos", Op::Cos},   {"tan", Op::Tan},   {"asin", Op::Asin}, {"acos", Op::Acos},   {"atan", Op::Atan},
        {"sinh", Op::Sinh}, {"cosh", Op::Cosh}, {"tanh", Op::Tanh}, {"abs", Op::Abs},     {"sign", Op::Sign},
        {"floor", Op::Floor}, {"ceil", Op::Ceil}};
    if (auto it = unary.find(fn); it != unary.end()) {
      argCount(1);
      Value a = numericArg(0);
      BaseType t = (fn == "abs" && a.type == BaseType::Integer) || fn == "sign" ? a.type : BaseType::Real;
      if (fn == "sign") t = BaseType::Integer;
      return {g.make(it->second, a.ex), t, ""};
    }
    if (optimizationContext_ && e.args.size() == 1 && e.namedArgs.empty() && !unary.count(fn)) {
      if (std::optional<Value> v = pointValue(e, scope)) return *v;
    }
    if (fn == "atan2" || fn == "min" || fn == "max") {
      argCount(2);
      Value a = numericArg(0);
      Value b = numericArg(1);
      Op op = fn == "atan2" ? Op::Atan2 : fn == "min" ? Op::Min : Op::Max;
      BaseType t = (fn != "atan2" && a.type == BaseType::Integer && b.type == BaseType::Integer) ? BaseType::Integer : BaseType::Real;
      return {g.make(op, a.ex, b.ex), t, ""};
    }
    if (fn == "noEvent") {
      argCount(1);
      return withoutEvents([&] { return translate(*e.args[0], scope); });
    }
    if (fn == "smooth") {
      argCount(2);
      return withoutEvents([&] { return translate(*e.args[1], scope); });
    }
    if (fn == "inStream" || fn == "actualStream") {
      argCount(1);
      std::size_t consumed = 0;
      Instance* inst = e.args[0]->kind == ExprKind::Ref ? resolveInstance(e.args[0]->ref, scope, &consumed) : nullptr;
      if (!inst || !inst->isBuiltin || inst->connector != ConnectorKind::Stream) {
        throw ModelError(e.args[0]->loc, fn + "() takes a stream variable of a connector, e.g. " + fn + "(port.h_outflow)");
      }
      Ex in = g.symbol(inStreamSymbol(static_cast<std::size_t>(inst->var)));
      if (fn == "inStream") return {in, BaseType::Real, ""};
      // actualStream: the incoming value while the flow enters, the own outflow value otherwise.
      Instance* flowVar = nullptr;
      for (auto& sibling : inst->parent->children) {
        if (sibling->isBuiltin && sibling->connector == ConnectorKind::Flow) flowVar = sibling.get();
      }
      if (!flowVar) throw ModelError(e.loc, "actualStream() needs a connector with a flow variable");
      Ex flow = g.symbol(valueSymbol(static_cast<std::size_t>(flowVar->var)));
      Ex own = g.symbol(valueSymbol(static_cast<std::size_t>(inst->var)));
      return {g.ifElse(g.make(Op::Gt, flow, g.zero()), in, own), BaseType::Real, ""};
    }
    if (fn == "pre") {
      argCount(1);
      return {g.symbol(preSymbol(preVariable(*e.args[0], scope))), translate(*e.args[0], scope).type, ""};
    }
    if (fn == "edge") {
      argCount(1);
      Value b = translate(*e.args[0], scope);
      requireType(b, BaseType::Boolean, e.args[0]->loc, "edge()");
      Ex pre = g.symbol(preSymbol(preVariable(*e.args[0], scope)));
      return {g.make(Op::And, b.ex, g.make(Op::Not, pre)), BaseType::Boolean, ""};
    }
    if (fn == "change") {
      argCount(1);
      Value v = translate(*e.args[0], scope);
      Ex pre = g.symbol(preSymbol(preVariable(*e.args[0], scope)));
      return {g.make(Op::Ne, v.ex, pre), BaseType::Boolean, ""};
    }
    if (fn == "initial") {
      argCount(0);
      return {g.symbol(kInitialSymbol), BaseType::Boolean, ""};
    }
    if (fn == "terminal") {
      argCount(0);
      return {g.zero(), BaseType::Boolean, ""};
    }
    if (fn == "sample") {
      argCount(2);
      Value start = numericArg(0);
      Value interval = numericArg(1);
      if (isTimeVarying(start.ex) || isTimeVarying(interval.ex)) {
        throw ModelError(e.loc, "sample(start, interval) needs parameter expressions for start and interval");
      }
      model_.samples.push_back({start.ex, interval.ex, e.loc});
      return {g.symbol(sampleSymbol(model_.samples.size() - 1)), BaseType::Boolean, ""};
    }
    if (fn == "homotopy") {
      // Both expressions are kept: simulation uses actual, initialisation may blend them.
      const Expr* actual = e.args.size() >= 1 ? e.args[0].get() : nullptr;
      const Expr* simplified = e.args.size() >= 2 ? e.args[1].get() : nullptr;
      for (const auto& na : e.namedArgs) {
        if (na.name == "actual") actual = na.value.get();
        else if (na.name == "simplified") simplified = na.value.get();
        else throw ModelError(e.loc, "homotopy() has no argument '" + na.name + "'");
      }
      if (!actual || !simplified) throw ModelError(e.loc, "homotopy() needs the arguments 'actual' and 'simplified'");
      Value a = translate(*actual, scope);
      Value b = translate(*simplified, scope);
      requireNumeric(a, actual->loc, "homotopy()");
      requireNumeric(b, simplified->loc, "homotopy()");
      return {g.make(Op::Homotopy, a.ex, b.ex), BaseType::Real, ""};
    }
    if (fn == "der") {
      argCount(1);
      return translateDer(*e.args[0], scope);
    }
    if (fn == "integer") {
      argCount(1);
      return {g.make(Op::Floor, numericArg(0).ex), BaseType::Integer, ""};
    }
    if (fn == "reinit") throw ModelError(e.loc, "reinit() is only allowed as a statement inside a when-equation");
    static const std::set<std::string> unsupported = {"delay", "spatialDistribution", "cardinality"};
    if (unsupported.count(fn)) throw ModelError(e.loc, fn + "() is not supported by pneumo");
    ClassDef* cls = nullptr;
    {
      std::vector<std::string> parts;
      for (const auto& p : e.ref.parts) parts.push_back(p.name);
      cls = lib_.lookup(scope.lexical, parts);
    }
    if (cls && cls->restriction == lang::Restriction::Function) {
      std::string builtin = builtinName(*cls);
      if (builtin == "interpolateCsv" || builtin == "interpolateCsv2D") return tableCall(e, scope, builtin);
      throw ModelError(e.loc, "calls of user-defined functions ('" + fn + "') are not supported yet; write the expression inline");
    }
    throw ModelError(e.loc, "unknown function '" + fn + "'; built-in functions are sqrt, exp, log, log10, sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, abs, sign, min, max, floor, ceil, integer, noEvent, smooth, homotopy, der");
  }

  // --- Builtin table functions -------------------------------------------------

  // The __pneumo_builtin annotation of a function declaration, or "".
  static std::string builtinName(const ClassDef& fn) {
    for (const lang::ElementModifier& arg : fn.annotation.args) {
      if (arg.path.size() == 1 && arg.path[0] == "__pneumo_builtin" && arg.mod->value &&
          arg.mod->value->kind == ExprKind::String) {
        return arg.mod->value->text;
      }
    }
    return "";
  }

  // A String argument: a literal, or a String parameter (followed to its value).
  std::pair<std::string, SourceLoc> stringValue(const Expr& e, Scope scope, int depth = 0) {
    if (depth > 50) throw ModelError(e.loc, "the string value refers to itself");
    if (e.kind == ExprKind::String) return {e.text, e.loc};
    std::size_t consumed = 0;
    Instance* inst = e.kind == ExprKind::Ref ? resolveInstance(e.ref, scope, &consumed) : nullptr;
    if (inst && inst->isBuiltin && inst->builtin == BaseType::String && inst->mod.value) {
      return stringValue(*inst->mod.value, inst->mod.scope, depth + 1);
    }
    throw ModelError(e.loc, "expected a string (a literal or a String parameter with a value)");
  }

  // File named in a model: modelica://Pkg/path, absolute, or relative to the file naming it.
  std::string resolveFile(const std::string& name, const SourceLoc& loc) {
    const std::string scheme = "modelica://";
    if (name.rfind(scheme, 0) == 0) {
      std::string rest = name.substr(scheme.size());
      std::size_t slash = rest.find('/');
      std::string package = rest.substr(0, slash);
      ClassDef* top = lib_.topLevel(package.substr(0, package.find('.')));
      if (!top || top->directory.empty()) throw ModelError(loc, "cannot resolve '" + name + "': no library folder for '" + package + "'");
      return top->directory + (slash == std::string::npos ? "" : rest.substr(slash));
    }
    if (!name.empty() && name[0] == '/') return name;
    std::string dir = loc.file ? loc.file->path : "";
    std::size_t cut = dir.rfind('/');
    return cut == std::string::npos ? name : dir.substr(0, cut + 1) + name;
  }

  // Rows of numbers from a CSV file (a non-numeric first line is a header).
  // With gridHeader, the first row is a 2-D table's breakpoint row, whose first cell is a label.
  std::vector<std::vector<double>> readCsv(const std::string& path, const SourceLoc& loc, bool gridHeader = false) {
    std::ifstream in(path);
    if (!in) throw ModelError(loc, "cannot open the table file '" + path + "'");
    std::vector<std::vector<double>> rows;
    std::string line;
    int lineNo = 0;
    bool header = false;
    while (std::getline(in, line)) {
      ++lineNo;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::size_t first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      std::vector<double> row;
      bool numeric = true;
      std::stringstream cells(line);
      bool labelCell = gridHeader && rows.empty();
      for (std::string cell; std::getline(cells, cell, ',');) {
        if (labelCell) {
          labelCell = false;
          row.push_back(0.0);
          continue;
        }
        char* end = nullptr;
        double v = std::strtod(cell.c_str(), &end);
        while (end && (*end == ' ' || *end == '\t')) ++end;
        if (end == cell.c_str() || (end && *end != '\0')) {
          numeric = false;
          break;
        }
        row.push_back(v);
      }
      if (!numeric) {
        if (rows.empty() && !header) {
          header = true;
          continue;
        }
        throw ModelError(loc, path + ":" + std::to_string(lineNo) + ": not a row of numbers: '" + line + "'");
      }
      rows.push_back(std::move(row));
    }
    if (rows.size() < 2) throw ModelError(loc, "the table file '" + path + "' needs at least two rows of numbers");
    return rows;
  }

  static void requireIncreasing(const std::vector<double>& v, const std::string& what, const SourceLoc& loc) {
    for (std::size_t i = 1; i < v.size(); ++i) {
      if (!(v[i] > v[i - 1])) throw ModelError(loc, what + " must be strictly increasing (entry " + std::to_string(i + 1) + ")");
    }
  }

  Value tableCall(const Expr& e, Scope scope, const std::string& builtin) {
    sym::Graph& g = model_.graph;
    bool twoD = builtin == "interpolateCsv2D";
    std::vector<std::string> names = twoD ? std::vector<std::string>{"fileName", "x", "y"}
                                          : std::vector<std::string>{"fileName", "column", "x"};
    std::vector<const Expr*> args(3, nullptr);
    for (std::size_t i = 0; i < e.args.size() && i < 3; ++i) args[i] = e.args[i].get();
    for (const auto& na : e.namedArgs) {
      auto it = std::find(names.begin(), names.end(), na.name);
      if (it == names.end()) throw ModelError(e.loc, builtin + "() has no argument '" + na.name + "'");
      args[static_cast<std::size_t>(it - names.begin())] = na.value.get();
    }
    if (e.args.size() > 3 || !args[0] || !args[1] || !args[2]) {
      throw ModelError(e.loc, builtin + "() takes (" + names[0] + ", " + names[1] + ", " + names[2] + ")");
    }
    auto [fileName, fileLoc] = stringValue(*args[0], scope);
    std::string path = resolveFile(fileName, fileLoc);
    if (!twoD) {
      Value col = translate(*args[1], scope);
      int column = static_cast<int>(evaluateStructural(col.ex, args[1]->loc, "the table column"));
      std::string key = path + "#" + std::to_string(column);
      auto it = tableIds_.find(key);
      if (it == tableIds_.end()) {
        std::vector<std::vector<double>> rows = readCsv(path, fileLoc);
        sym::Table t;
        t.label = "\"" + fileName + "\", " + std::to_string(column);
        for (const auto& row : rows) {
          if (column < 2 || static_cast<std::size_t>(column) > row.size()) {
            throw ModelError(args[1]->loc, "column " + std::to_string(column) + " does not exist in '" + path + "' (rows have " + std::to_string(row.size()) + " columns; column 1 is the abscissa)");
          }
          t.x.push_back(row[0]);
          t.y.push_back(row[static_cast<std::size_t>(column) - 1]);
        }
        requireIncreasing(t.x, "the first column of '" + path + "'", fileLoc);
        it = tableIds_.emplace(key, g.addTable(std::move(t))).first;
      }
      Value x = translate(*args[2], scope);
      requireNumeric(x, args[2]->loc, builtin + "()");
      return {g.lookup(Op::Table1D, it->second, x.ex), BaseType::Real, ""};
    }
    std::string key = path + "#2D";
    auto it = tableIds_.find(key);
    if (it == tableIds_.end()) {
      std::vector<std::vector<double>> rows = readCsv(path, fileLoc, true);
      sym::Table t;
      t.twoDimensional = true;
      t.label = "\"" + fileName + "\"";
      t.y.assign(rows[0].begin() + 1, rows[0].end());
      for (std::size_t r = 1; r < rows.size(); ++r) {
        if (rows[r].size() != rows[0].size()) throw ModelError(fileLoc, "row " + std::to_string(r + 1) + " of '" + path + "' has " + std::to_string(rows[r].size()) + " cells, the first row " + std::to_string(rows[0].size()));
        t.x.push_back(rows[r][0]);
        t.z.insert(t.z.end(), rows[r].begin() + 1, rows[r].end());
      }
      if (t.x.size() < 2 || t.y.size() < 2) throw ModelError(fileLoc, "a 2-D table needs at least two rows and two columns of values");
      requireIncreasing(t.x, "the first column of '" + path + "'", fileLoc);
      requireIncreasing(t.y, "the first row of '" + path + "'", fileLoc);
      it = tableIds_.emplace(key, g.addTable(std::move(t))).first;
    }
    Value x = translate(*args[1], scope);
    Value y = translate(*args[2], scope);
    requireNumeric(x, args[1]->loc, builtin + "()");
    requireNumeric(y, args[2]->loc, builtin + "()");
    return {g.lookup(Op::Table2D, it->second, x.ex, y.ex), BaseType::Real, ""};
  }

  template <typename F>
  Value withoutEvents(F translateInner) {
    ++noEventDepth_;
    Value v = translateInner();
    --noEventDepth_;
    return v;
  }

  // The variable under pre(), edge() or change(): a plain reference to a variable.
  std::size_t preVariable(const Expr& arg, Scope scope) {
    std::size_t consumed = 0;
    Instance* inst = arg.kind == ExprKind::Ref ? resolveInstance(arg.ref, scope, &consumed) : nullptr;
    if (!inst || !inst->isBuiltin) {
      throw ModelError(arg.loc, "pre(), edge() and change() take a variable, e.g. pre(n)");
    }
    const Variable& v = model_.variables[inst->var];
    if (v.variability == lang::Variability::Parameter || v.variability == lang::Variability::Constant) {
      throw ModelError(arg.loc, "pre() of the parameter '" + v.name + "' is the parameter itself");
    }
    return static_cast<std::size_t>(inst->var);
  }

  // der(expr): the derivative symbol of a variable, or the chain rule over expr.
  Value translateDer(const Expr& arg, Scope scope) {
    sym::Graph& g = model_.graph;
    Value inner = translate(arg, scope);
    if (inner.type != BaseType::Real) {
      throw ModelError(arg.loc, std::string("der() needs a Real argument, found ") + typeWord(inner.type));
    }
    Ex result = g.zero();
    for (sym::SymbolId s : g.symbols(inner.ex)) {
      if (s == kTimeSymbol) {
        result = g.add(result, g.diff(inner.ex, s));
        continue;
      }
      if (!isVarSymbol(s)) continue;
      if (isDerSymbol(s)) throw ModelError(arg.loc, "der(der(...)) is not supported: introduce a variable for the first derivative");
      const Variable& v = model_.variables[varOfSymbol(s)];
      if (v.variability == lang::Variability::Parameter || v.variability == lang::Variability::Constant) continue;
      if (v.type != BaseType::Real) throw ModelError(arg.loc, "der() of the " + std::string(typeWord(v.type)) + " variable '" + v.name + "'");
      result = g.add(result, g.mul(g.diff(inner.ex, s), g.symbol(derSymbol(varOfSymbol(s)))));
    }
    return {result, BaseType::Real, ""};
  }

  // --- Equations -----------------------------------------------------------

  void collectEquations(Instance& inst) {
    // Declaration equations of continuous and discrete variables.
    for (auto& child : inst.children) {
      if (!child->isBuiltin) continue;
      Variable& v = model_.variables[child->var];
      if (v.binding && v.variability != lang::Variability::Parameter && v.variability != lang::Variability::Constant) {
        Equation eq;
        eq.lhs = model_.graph.symbol(valueSymbol(child->var));
        eq.rhs = *v.binding;
        eq.loc = child->mod.loc;
        eq.origin = inst.path;
        eq.kind = "declaration";
        model_.equations.push_back(eq);
        v.topLevelInput = false;
      }
    }
    for (const auto& [eq, cls] : inst.equations) addEquation(*eq, Scope{&inst, cls}, model_.equations, false);
    for (const auto& [eq, cls] : inst.initialEquations) addEquation(*eq, Scope{&inst, cls}, model_.initialEquations, true);
    for (auto& child : inst.children) {
      if (!child->isBuiltin) collectEquations(*child);
    }
  }

  void addEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out, bool initial) {
    switch (eq.kind) {
      case EquationKind::Simple: {
        Value l = translate(*eq.lhs, scope);
        if (!eq.rhs) throw ModelError(eq.loc, "expected '=' in the equation");
        Value r = translate(*eq.rhs, scope);
        bool ok = (isNumeric(l.type) && isNumeric(r.type)) || (l.type == r.type && l.enumName == r.enumName);
        if (!ok) {
          throw ModelError(eq.loc, std::string("type mismatch: the left side is ") + typeWord(l.type) +
                                       " and the right side is " + typeWord(r.type));
        }
        out.push_back(Equation{l.ex, r.ex, eq.loc, scope.inst->path, ""});
        return;
      }
      case EquationKind::Connect:
        if (initial) throw ModelError(eq.loc, "connect() is not allowed in an initial equation section");
        connects_.push_back({eq.a, eq.b, scope, eq.loc});
        return;
      case EquationKind::If:
        addIfEquation(eq, scope, out, initial);
        return;
      case EquationKind::For:
        throw ModelError(eq.loc, "for-equations are not supported yet (they arrive with arrays)");
      case EquationKind::When:
        if (initial) throw ModelError(eq.loc, "a when-equation cannot be an initial equation");
        if (&out != &model_.equations) throw ModelError(eq.loc, "a when-equation cannot be nested in an if-equation or another when-equation");
        addWhen(eq, scope);
        return;
      case EquationKind::Call: {
        std::string fn = eq.lhs->ref.str();
        if (fn == "assert") {
          addAssertion(*eq.lhs, scope);
          return;
        }
        if (fn == "terminate" || fn == "reinit") {
          throw ModelError(eq.loc, fn + "() is only allowed inside a when-equation");
        }
        throw ModelError(eq.loc, "'" + fn + "(...)' cannot stand alone as an equation; write 'lhs = rhs'");
      }
    }
  }

  void addWhen(const lang::Equation& eq, Scope scope) {
    sym::Graph& g = model_.graph;
    WhenClause clause;
    clause.loc = eq.loc;
    clause.origin = scope.inst->path;
    std::set<int> firstAssigned;
    for (std::size_t i = 0; i < eq.conditions.size(); ++i) {
      WhenBranch branch;
      branch.loc = eq.conditions[i]->loc;
      // A condition {a, b} fires when any of its components becomes true.
      std::vector<const Expr*> parts;
      if (eq.conditions[i]->kind == ExprKind::Array) {
        for (const ExprPtr& p : eq.conditions[i]->args) parts.push_back(p.get());
      } else {
        parts.push_back(eq.conditions[i].get());
      }
      for (const Expr* p : parts) {
        Value c = translate(*p, scope);
        requireType(c, BaseType::Boolean, p->loc, "a when-condition");
        branch.conditions.push_back(c.ex);
      }
      std::set<int> assigned;
      for (const EquationPtr& inner : eq.branches[i]) {
        branch.actions.push_back(whenAction(*inner, scope));
        const WhenAction& a = branch.actions.back();
        if (a.kind == WhenAction::Kind::Assign && !assigned.insert(a.var).second) {
          throw ModelError(inner->loc, "'" + model_.variables[a.var].name + "' is assigned twice in this when-branch");
        }
      }
      // Every branch must assign the same variables (Modelica's rule for elsewhen).
      if (i == 0) {
        firstAssigned = assigned;
      } else if (assigned != firstAssigned) {
        throw ModelError(branch.loc, "each branch of a when-equation must assign the same variables");
      }
      clause.branches.push_back(std::move(branch));
    }
    (void)g;
    model_.whenClauses.push_back(std::move(clause));
  }

  WhenAction whenAction(const lang::Equation& eq, Scope scope) {
    WhenAction action;
    action.loc = eq.loc;
    if (eq.kind == EquationKind::Simple) {
      std::size_t consumed = 0;
      Instance* inst = eq.lhs->kind == ExprKind::Ref ? resolveInstance(eq.lhs->ref, scope, &consumed) : nullptr;
      if (!inst || !inst->isBuiltin) {
        throw ModelError(eq.loc, "inside a when-equation the left side must be a variable: write 'v = expression;'");
      }
      Variable& v = model_.variables[inst->var];
      if (v.variability == lang::Variability::Parameter || v.variability == lang::Variability::Constant) {
        throw ModelError(eq.loc, "the parameter '" + v.name + "' cannot be assigned in a when-equation");
      }
      // Inside a when-branch relations are plain values computed at the event instant.
      Value value = withoutEvents([&] { return translate(*eq.rhs, scope); });
      checkAssignable(*inst, value, eq.rhs->loc);
      action.kind = WhenAction::Kind::Assign;
      action.var = inst->var;
      action.value = value.ex;
      return action;
    }
    if (eq.kind == EquationKind::Call) {
      const Expr& call = *eq.lhs;
      std::string fn = call.ref.str();
      if (fn == "reinit") {
        if (call.args.size() != 2) throw ModelError(call.loc, "reinit() takes a state and its new value");
        std::size_t consumed = 0;
        Instance* inst = call.args[0]->kind == ExprKind::Ref ? resolveInstance(call.args[0]->ref, scope, &consumed) : nullptr;
        if (!inst || !inst->isBuiltin || inst->builtin != BaseType::Real) {
          throw ModelError(call.args[0]->loc, "reinit() needs a Real state as its first argument");
        }
        Value value = withoutEvents([&] { return translate(*call.args[1], scope); });
        requireNumeric(value, call.args[1]->loc, "reinit()");
        action.kind = WhenAction::Kind::Reinit;
        action.var = inst->var;
        action.value = value.ex;
        return action;
      }
      if (fn == "assert") {
        if (call.args.size() < 2 || call.args[1]->kind != ExprKind::String) throw ModelError(call.loc, "assert() needs a condition and a message string");
        Value c = withoutEvents([&] { return translate(*call.args[0], scope); });
        requireType(c, BaseType::Boolean, call.args[0]->loc, "assert()");
        action.kind = WhenAction::Kind::Assert;
        action.value = c.ex;
        action.message = call.args[1]->text;
        return action;
      }
      if (fn == "terminate") {
        if (call.args.size() != 1 || call.args[0]->kind != ExprKind::String) throw ModelError(call.loc, "terminate() takes a message string");
        action.kind = WhenAction::Kind::Terminate;
        action.message = call.args[0]->text;
        return action;
      }
      throw ModelError(eq.loc, "'" + fn + "(...)' is not allowed inside a when-equation; use v = expression, reinit(), assert() or terminate()");
    }
    throw ModelError(eq.loc, "only assignments 'v = expression', reinit(), assert() and terminate() are supported inside a when-equation");
  }

  void addAssertion(const Expr& call, Scope scope) {
    if (call.args.empty() || call.args.size() > 3) throw ModelError(call.loc, "assert() takes a condition and a message");
    Value c = withoutEvents([&] { return translate(*call.args[0], scope); });
    requireType(c, BaseType::Boolean, call.args[0]->loc, "assert()");
    std::string message;
    const Expr* msg = call.args.size() >= 2 ? call.args[1].get() : nullptr;
    for (const auto& na : call.namedArgs) {
      if (na.name == "message") msg = na.value.get();
    }
    if (!msg || msg->kind != ExprKind::String) throw ModelError(call.loc, "assert() needs a message string as its second argument");
    message = msg->text;
    model_.assertions.push_back({c.ex, message, call.loc, scope.inst->path});
  }

  void addIfEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out, bool initial) {
    sym::Graph& g = model_.graph;
    std::vector<Value> conds;
    bool structural = true;
    for (const ExprPtr& c : eq.conditions) {
      Value v = translate(*c, scope);
      requireType(v, BaseType::Boolean, c->loc, "an if-equation condition");
      conds.push_back(v);
      for (sym::SymbolId s : g.symbols(v.ex)) {
        if (!isParameterSymbol(s)) {
          structural = false;
        }
      }
    }
    bool hasElse = eq.branches.size() > eq.conditions.size();
    if (structural) {
      // Parameter conditions select one branch now.
      for (std::size_t i = 0; i < conds.size(); ++i) {
        if (evaluateStructural(conds[i].ex, eq.conditions[i]->loc, "the if-equation condition") != 0.0) {
          for (const EquationPtr& inner : eq.branches[i]) addEquation(*inner, scope, out, initial);
          return;
        }
      }
      if (hasElse) {
        for (const EquationPtr& inner : eq.branches.back()) addEquation(*inner, scope, out, initial);
      }
      return;
    }
    // Variable conditions: each branch gives the same number of equations, selected pointwise.
    std::vector<std::vector<Equation>> branches(eq.branches.size());
    for (std::size_t i = 0; i < eq.branches.size(); ++i) {
      for (const EquationPtr& inner : eq.branches[i]) {
        if (inner->kind == EquationKind::Connect) {
          throw ModelError(inner->loc, "connect() inside an if-equation needs a parameter condition");
        }
        addEquation(*inner, scope, branches[i], initial);
      }
    }
    if (!hasElse) throw ModelError(eq.loc, "an if-equation with a non-parameter condition needs an 'else' branch");
    std::size_t n = branches[0].size();
    for (std::size_t i = 1; i < branches.size(); ++i) {
      if (branches[i].size() != n) {
        throw ModelError(eq.loc, "the branches of this if-equation have different numbers of equations (" +
                                     std::to_string(n) + " and " + std::to_string(branches[i].size()) +
                                     "); with a non-parameter condition they must match");
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      Ex residual = g.sub(branches.back()[k].lhs, branches.back()[k].rhs);
      for (std::size_t i = conds.size(); i-- > 0;) {
        residual = g.ifElse(conds[i].ex, g.sub(branches[i][k].lhs, branches[i][k].rhs), residual);
      }
      out.push_back(Equation{residual, g.zero(), eq.loc, scope.inst->path, ""});
    }
  }

  // --- Connections -----------------------------------------------------------

  // The scalar leaves of a connector, with their names relative to it.
  void connectorLeaves(Instance& c, const std::string& prefix, std::vector<std::pair<std::string, Instance*>>& out) {
    if (c.isBuiltin) {
      out.push_back({prefix, &c});
      return;
    }
    for (auto& child : c.children) {
      connectorLeaves(*child, prefix.empty() ? child->name : prefix + "." + child->name, out);
    }
  }

  Instance* connectorOf(const ComponentRef& ref, Scope scope, bool* outside) {
    std::size_t consumed = 0;
    Instance* inst = resolveInstance(ref, scope, &consumed);
    if (!inst) {
      throw ModelError(ref.loc, "unknown connector '" + ref.str() + "' in connect(); components here are: " +
                                    scope.inst->childNames());
    }
    if (!inst->isConnector) {
      throw ModelError(ref.loc, "'" + ref.str() + "' is not a connector (" + (inst->isBuiltin ? std::string(typeWord(inst->builtin)) : inst->typeName) +
                                    "); connect() joins connectors such as port_a or flange");
    }
    Instance* first = scope.inst->find(ref.parts[0].name);
    *outside = first->isConnector;
    return inst;
  }

  std::size_t findSet(std::size_t k) {
    while (parentSet_[k] != k) {
      parentSet_[k] = parentSet_[parentSet_[k]];
      k = parentSet_[k];
    }
    return k;
  }

  void generateConnections() {
    std::size_t n = model_.variables.size() * 2;
    parentSet_.resize(n);
    std::iota(parentSet_.begin(), parentSet_.end(), 0);
    std::vector<bool> inSet(n, false);
    std::vector<SourceLoc> setLoc(n);
    std::vector<std::string> setOrigin(n);
    for (const PendingConnect& pc : connects_) {
      bool outA = false, outB = false;
      Instance* a = connectorOf(pc.a, pc.scope, &outA);
      Instance* b = connectorOf(pc.b, pc.scope, &outB);
      if (a == b) throw ModelError(pc.loc, "connect() joins '" + pc.a.str() + "' to itself");
      std::vector<std::pair<std::string, Instance*>> la, lb;
      connectorLeaves(*a, "", la);
      connectorLeaves(*b, "", lb);
      auto describe = [](Instance* c) { return c->isBuiltin ? std::string(typeWord(c->builtin)) : c->typeName; };
      bool compatible = la.size() == lb.size();
      for (std::size_t i = 0; compatible && i < la.size(); ++i) {
        const Variable& va = model_.variables[la[i].second->var];
        const Variable& vb = model_.variables[lb[i].second->var];
        compatible = la[i].first == lb[i].first && va.isFlow == vb.isFlow && va.isStream == vb.isStream &&
                     (isNumeric(va.type) == isNumeric(vb.type));
      }
      if (!compatible) {
        throw ModelError(pc.loc, "connect(" + pc.a.str() + ", " + pc.b.str() + "): incompatible connectors: '" + pc.a.str() + "' is " +
                                     describe(a) + " and '" + pc.b.str() + "' is " + describe(b) + "; both sides need the same variables with the same flow prefixes");
      }
      if (a->isBuiltin && b->isBuiltin && !outA && !outB && a->causality == lang::Causality::Output &&
          b->causality == lang::Causality::Output) {
        throw ModelError(pc.loc, "connect(" + pc.a.str() + ", " + pc.b.str() + ") joins two outputs; connect an output to an input");
      }
      for (std::size_t i = 0; i < la.size(); ++i) {
        std::size_t ka = static_cast<std::size_t>(la[i].second->var) * 2 + (outA ? 1 : 0);
        std::size_t kb = static_cast<std::size_t>(lb[i].second->var) * 2 + (outB ? 1 : 0);
        inSet[ka] = inSet[kb] = true;
        std::size_t ra = findSet(ka), rb = findSet(kb);
        if (ra != rb) parentSet_[std::max(ra, rb)] = std::min(ra, rb);
        if (!setLoc[ka].valid()) setLoc[ka] = pc.loc, setOrigin[ka] = pc.scope.inst->path;
        if (!setLoc[kb].valid()) setLoc[kb] = pc.loc, setOrigin[kb] = pc.scope.inst->path;
      }
    }
    // Group the elements of each set, in variable order for determinism.
    std::map<std::size_t, std::vector<std::size_t>> sets;
    for (std::size_t k = 0; k < n; ++k) {
      if (inSet[k]) sets[findSet(k)].push_back(k);
    }
    sym::Graph& g = model_.graph;
    streamSets_.clear();
    for (const auto& [root, elems] : sets) {
      for (std::size_t k : elems) streamSetOf_[k] = root;
    }
    streamSets_ = sets;
    for (const auto& [root, elems] : sets) {
      std::size_t first = elems.front() / 2;
      const Variable& v0 = model_.variables[first];
      SourceLoc loc = setLoc[elems.front()];
      std::string origin = setOrigin[elems.front()];
      if (v0.isStream) {
        // Stream variables are related through inStream(); only the stream variable of an
        // outside connector gets an equation: the mix of what the rest of the set sends out
        // (Modelica spec 15.2).
        for (std::size_t k : elems) {
          if (k % 2 == 1) outsideStreams_.push_back({k, loc, origin});
        }
        continue;
      }
      if (v0.isFlow) {
        // Flows sum to zero: + for inside connectors, - for outside ones.
        Ex sum = g.zero();
        for (std::size_t k : elems) {
          Ex term = g.symbol(valueSymbol(k / 2));
          sum = (k % 2 == 0) ? g.add(sum, term) : g.sub(sum, term);
        }
        model_.equations.push_back(Equation{sum, g.zero(), loc, origin, "connect"});
      } else {
        // Potentials are equal.
        std::vector<std::size_t> vars;
        for (std::size_t k : elems) {
          if (std::find(vars.begin(), vars.end(), k / 2) == vars.end()) vars.push_back(k / 2);
        }
        for (std::size_t i = 1; i < vars.size(); ++i) {
          model_.equations.push_back(Equation{g.symbol(valueSymbol(vars[0])), g.symbol(valueSymbol(vars[i])),
                                              setLoc[elems[i < elems.size() ? i : 0]], origin, "connect"});
        }
      }
    }
    // A flow variable of an inside connector that is connected nowhere is zero.
    for (Instance* leaf : leaves_) {
      const Variable& v = model_.variables[leaf->var];
      if (!v.isFlow) continue;
      std::size_t k = static_cast<std::size_t>(leaf->var) * 2;
      if (inSet[k]) continue;
      model_.equations.push_back(Equation{g.symbol(valueSymbol(leaf->var)), g.zero(), leaf->loc,
                                          leaf->parent->parent ? leaf->parent->parent->path : "", "unconnected flow"});
    }
  }

  // --- Stream variables --------------------------------------------------------

  // What the members of element key's connection set other than key send out, mixed by
  // Modelica's rule with the flows regularised so that it stays defined at zero flow:
  // the single value itself for a two-member set, nullopt when key is alone.
  std::optional<Ex> mixOfOthers(std::size_t key, int depth) {
    sym::Graph& g = model_.graph;
    std::vector<std::pair<Ex, Ex>> others;  // (outflow rate into the node, stream value)
    for (std::size_t k : streamSets_.at(streamSetOf_.at(key))) {
      if (k == key) continue;
      std::size_t v = k / 2;
      Ex flow = g.symbol(valueSymbol(flowOfStream(v)));
      if (k % 2 == 0) {
        // An inside connector sends out its h_outflow when its flow is negative.
        others.push_back({g.neg(flow), g.symbol(valueSymbol(v))});
      } else {
        // An outside connector passes on what enters the enclosing model from further out.
        others.push_back({flow, inStreamValue(v, depth + 1)});
      }
    }
    if (others.empty()) return std::nullopt;
    if (others.size() == 1) return others[0].second;
    Ex num = g.zero(), den = g.zero();
    Ex eps = g.constant(1e-7);
    for (const auto& [rate, value] : others) {
      // w = (rate + sqrt(rate^2 + eps^2))/2, a smooth max(rate, 0), one op (engine/sym/expr.h):
      // where the member draws from the node (rate < 0) it is computed without the sum's
      // cancellation, whose finite differences would drown in rounding.
      Ex w = g.make(Op::PositiveMax, rate, eps);
      num = g.add(num, g.mul(w, value));
      den = g.add(den, w);
    }
    return g.div(num, den);
  }

  // inStream(v) for the stream variable v of a connector: the mix over its connection set
  // (the connector as an inside element, seen from above), or its own value when unconnected.
  Ex inStreamValue(std::size_t var, int depth) {
    if (depth > 100) throw ModelError(model_.variables[var].loc, "inStream() of '" + model_.variables[var].name + "' recurses without end");
    auto memo = inStreamMemo_.find(var);
    if (memo != inStreamMemo_.end()) return memo->second;
    std::size_t key = var * 2;
    std::optional<Ex> mix = streamSetOf_.count(key) ? mixOfOthers(key, depth) : std::nullopt;
    return inStreamMemo_[var] = mix ? *mix : model_.graph.symbol(valueSymbol(var));
  }

  // The stream value that an outside connector (element key) passes into its enclosing
  // model's connection set.
  Ex outsideStreamValue(std::size_t key) {
    std::optional<Ex> mix = mixOfOthers(key, 0);
    return mix ? *mix : model_.graph.symbol(inStreamSymbol(key / 2));
  }

  void addOutsideStreamEquations() {
    sym::Graph& g = model_.graph;
    for (const auto& o : outsideStreams_) {
      std::size_t v = o.key / 2;
      model_.equations.push_back(Equation{g.symbol(valueSymbol(v)), outsideStreamValue(o.key), o.loc, o.origin, "connect (stream)"});
    }
  }

  // The flow variable in the same connector as stream variable v.
  std::size_t flowOfStream(std::size_t v) {
    Instance* leaf = leaves_[v];
    for (auto& sibling : leaf->parent->children) {
      if (sibling->isBuiltin && sibling->connector == ConnectorKind::Flow) return static_cast<std::size_t>(sibling->var);
    }
    throw ModelError(leaf->loc, "the connector of stream variable '" + model_.variables[v].name + "' has no flow variable");
  }

  void resolveInStreams() {
    sym::Graph& g = model_.graph;
    std::unordered_map<sym::SymbolId, Ex> map;
    for (std::size_t v = 0; v < model_.variables.size(); ++v) {
      if (model_.variables[v].isStream) map[inStreamSymbol(v)] = g.symbol(inStreamSymbol(v));
    }
    if (map.empty()) return;
    // Only the placeholders that occur need values.
    bool any = false;
    auto uses = [&](Ex e) {
      for (sym::SymbolId s : g.symbols(e)) {
        if (isInStreamSymbol(s)) return true;
      }
      return false;
    };
    for (const Equation& eq : model_.equations) any = any || uses(eq.lhs) || uses(eq.rhs);
    for (const Equation& eq : model_.initialEquations) any = any || uses(eq.lhs) || uses(eq.rhs);
    if (!any) return;
    for (auto& [s, e] : map) e = inStreamValue(s - kInStreamBase, 0);
    auto apply = [&](Ex& e) { e = g.substitute(e, map); };
    for (Equation& eq : model_.equations) apply(eq.lhs), apply(eq.rhs);
    for (Equation& eq : model_.initialEquations) apply(eq.lhs), apply(eq.rhs);
    for (Relation& r : model_.relations) apply(r.a), apply(r.b);
    for (Assertion& a : model_.assertions) apply(a.condition);
    for (WhenClause& w : model_.whenClauses) {
      for (WhenBranch& b : w.branches) {
        for (Ex& c : b.conditions) apply(c);
        for (WhenAction& a : b.actions) apply(a.value);
      }
    }
  }

  // --- Annotations -----------------------------------------------------------

  void readExperiment() {
    for (const lang::ElementModifier& arg : topClass_->annotation.args) {
      if (arg.path.size() != 1 || arg.path[0] != "experiment") continue;
      for (const lang::ElementModifier& setting : arg.mod->args) {
        const std::string& key = setting.path[0];
        if (!setting.mod->value) continue;
        Value v = translate(*setting.mod->value, Scope{nullptr, topClass_});
        double value = 0.0;
        if (!model_.graph.isConst(v.ex, &value)) {
          throw ModelError(setting.loc, "experiment(" + key + ") must be a number");
        }
        if (key == "StartTime") model_.experiment.startTime = value;
        else if (key == "StopTime") model_.experiment.stopTime = value;
        else if (key == "Interval") model_.experiment.interval = value;
        else if (key == "Tolerance") model_.experiment.tolerance = value;
      }
    }
  }

  // --- Optimization problems (Optimica) ---------------------------------------

  // x(finalTime) or x(startTime): the value of variable x at the end or start of the horizon.
  std::optional<Value> pointValue(const Expr& e, Scope scope) {
    const Expr& arg = *e.args[0];
    bool at = arg.kind == ExprKind::Ref && arg.ref.parts.size() == 1 && arg.ref.parts[0].subscripts.empty() &&
              (arg.ref.parts[0].name == "finalTime" || arg.ref.parts[0].name == "startTime");
    std::size_t consumed = 0;
    Instance* inst = resolveInstance(e.ref, scope, &consumed);
    if (!inst) return std::nullopt;
    if (!at) {
      throw ModelError(arg.loc, "'" + e.ref.str() + "(...)' is a variable at a point in time: write " + e.ref.str() +
                                    "(finalTime) or " + e.ref.str() + "(startTime)");
    }
    if (!inst->isBuiltin) {
      throw ModelError(e.loc, "'" + e.ref.str() + "' is a component (" + inst->typeName + "), not a variable; refer to one of its variables: " + inst->childNames());
    }
    Value v = leafValue(*inst, e.loc);
    if (model_.graph.node(v.ex).op != Op::Symbol) return v;  // a constant is the same at every time
    std::size_t var = static_cast<std::size_t>(inst->var);
    if (model_.variables[var].variability == lang::Variability::Parameter) return v;
    bool final = arg.ref.parts[0].name == "finalTime";
    return Value{model_.graph.symbol(final ? atFinalSymbol(var) : atStartSymbol(var)), v.type, v.enumName};
  }

  // A numeric expression of the optimization's class modification or constraint section.
  Ex optimizationExpr(const Expr& e, Scope scope, const std::string& what) {
    optimizationContext_ = true;
    Value v = withoutEvents([&] { return translate(e, scope); });
    optimizationContext_ = false;
    requireNumeric(v, e.loc, what);
    return v.ex;
  }

  // A parameter expression (startTime, finalTime and its attributes).
  Ex optimizationParameter(const Expr& e, const std::string& what) {
    Ex ex = optimizationExpr(e, Scope{&root_, topClass_}, what);
    for (sym::SymbolId s : model_.graph.symbols(ex)) {
      if (!isParameterSymbol(s)) {
        throw ModelError(e.loc, what + " must be a parameter expression, but it depends on " + model_.symbolName(s));
      }
    }
    return ex;
  }

  void readOptimization() {
    if (topClass_->restriction != lang::Restriction::Optimization) return;
    Optimization& opt = model_.optimization;
    opt.present = true;
    Scope top{&root_, topClass_};
    for (const lang::ElementModifier& arg : topClass_->classModification.args) {
      const std::string key = arg.path.size() == 1 ? arg.path[0] : "";
      const lang::Modification& m = *arg.mod;
      if (key == "objective" || key == "objectiveIntegrand") {
        if (!m.value || !m.args.empty()) throw ModelError(arg.loc, key + " takes an expression: " + key + " = ...");
        Ex ex = optimizationExpr(*m.value, top, key);
        (key == "objective" ? opt.objective : opt.objectiveIntegrand) = ex;
        (key == "objective" ? opt.objectiveLoc : opt.integrandLoc) = m.value->loc;
      } else if (key == "startTime") {
        if (!m.value || !m.args.empty()) throw ModelError(arg.loc, "startTime takes a value: startTime = 0 (a free start time is not supported)");
        opt.startTime = optimizationParameter(*m.value, "startTime");
        opt.startTimeLoc = m.value->loc;
      } else if (key == "finalTime") {
        opt.finalTimeLoc = arg.loc;
        if (m.value) opt.finalTime = optimizationParameter(*m.value, "finalTime");
        for (const lang::ElementModifier& a : m.args) {
          const std::string attr = a.path.size() == 1 ? a.path[0] : "";
          if (!a.mod->value || !a.mod->args.empty()) throw ModelError(a.loc, "finalTime(" + attr + " = ...) takes a value");
          if (attr == "free") {
            Value v = translate(*a.mod->value, top);
            if (v.type != BaseType::Boolean) throw ModelError(a.mod->value->loc, "finalTime(free = ...) must be true or false");
            opt.finalTimeFree = evaluateStructural(v.ex, a.mod->value->loc, "finalTime(free = ...)") != 0.0;
          } else if (attr == "initialGuess") {
            opt.finalTimeGuess = optimizationParameter(*a.mod->value, "finalTime(initialGuess = ...)");
          } else if (attr == "min") {
            opt.finalTimeMin = optimizationParameter(*a.mod->value, "finalTime(min = ...)");
          } else if (attr == "max") {
            opt.finalTimeMax = optimizationParameter(*a.mod->value, "finalTime(max = ...)");
          } else if (attr != "start" && attr != "nominal") {
            throw ModelError(a.loc, "finalTime has no attribute '" + attr + "'; its attributes are free, initialGuess, min, max");
          }
        }
      } else {
        throw ModelError(arg.loc, "'" + key + "' is not an attribute of an optimization; they are objective, objectiveIntegrand, startTime, finalTime");
      }
    }
    for (const auto& [eq, cls] : constraints_) {
      Scope scope{&root_, cls};
      if (eq->kind != EquationKind::Simple) {
        throw ModelError(eq->loc, "a constraint is 'a = b', 'a <= b' or 'a >= b' (no if, for, when or connect in a constraint section)");
      }
      OptimizationConstraint c;
      c.loc = eq->loc;
      c.origin = Library::fullName(cls);
      const Expr* lhs = eq->lhs.get();
      const Expr* rhs = eq->rhs.get();
      if (!rhs) {
        bool inequality = lhs->kind == ExprKind::Binary &&
                          (lhs->binaryOp == lang::BinaryOp::Le || lhs->binaryOp == lang::BinaryOp::Ge ||
                           lhs->binaryOp == lang::BinaryOp::Lt || lhs->binaryOp == lang::BinaryOp::Gt);
        if (!inequality) throw ModelError(eq->loc, "a constraint is 'a = b', 'a <= b' or 'a >= b'");
        c.op = lhs->binaryOp == lang::BinaryOp::Le || lhs->binaryOp == lang::BinaryOp::Lt ? Op::Le : Op::Ge;
        rhs = lhs->args[1].get();
        lhs = lhs->args[0].get();
      }
      c.lhs = optimizationExpr(*lhs, scope, "a constraint");
      c.rhs = optimizationExpr(*rhs, scope, "a constraint");
      opt.constraints.push_back(c);
    }
    // The optimiser's settings, annotation(__pneumo(...)), are checked where they are used.
    for (const lang::ElementModifier& arg : topClass_->annotation.args) {
      if (arg.path.size() == 1 && arg.path[0] == "__pneumo") opt.settings = arg.mod->args;
    }
  }

  Library& lib_;
  ClassDef* topClass_;
  Model model_;
  Instance root_;
  std::vector<Instance*> leaves_;
  std::vector<PendingConnect> connects_;
  std::vector<std::size_t> parentSet_;
  std::unordered_map<int, Value> bindingCache_;
  std::unordered_set<int> bindingInProgress_;
  std::unordered_set<std::size_t> evalGuard_;
  std::map<std::string, Value> constantCache_;
  std::set<std::string> constantGuard_;
  int inheritDepth_ = 0;
  int noEventDepth_ = 0;
  // Set while translating an optimization's objective and constraints (finalTime, x(finalTime)).
  bool optimizationContext_ = false;
  std::vector<std::pair<EquationPtr, ClassDef*>> constraints_;
  std::map<Ex, std::size_t> relationIndex_;
  std::map<std::size_t, std::vector<std::size_t>> streamSets_;
  std::unordered_map<std::size_t, std::size_t> streamSetOf_;
  std::unordered_map<std::size_t, Ex> inStreamMemo_;
  struct OutsideStream {
    std::size_t key;
    SourceLoc loc;
    std::string origin;
  };
  std::vector<OutsideStream> outsideStreams_;
  std::map<std::string, std::uint32_t> tableIds_;
};

}  // namespace

Model flatten(Library& library, lang::ClassDef* top) { return Flattener(library, top).run(); }

}  // namespace pneumo::flat
