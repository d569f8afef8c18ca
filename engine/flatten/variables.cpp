// The flat model's scalar variables: one per leaf of the instance tree, with
// their attributes (start, fixed, min, max, nominal, unit, stateSelect) and bindings.
#include <cmath>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

// StateSelect.never ... StateSelect.always (the builtin enumeration, written as a literal).
flat::StateSelect stateSelectValue(const lang::Expr& e) {
  static const std::map<std::string, flat::StateSelect> kLiterals = {
      {"never", flat::StateSelect::Never},
      {"avoid", flat::StateSelect::Avoid},
      {"default", flat::StateSelect::Default},
      {"prefer", flat::StateSelect::Prefer},
      {"always", flat::StateSelect::Always}};
  if (e.kind == ExprKind::Ref && e.ref.parts.size() == 2 && e.ref.parts[0].name == "StateSelect" &&
      e.ref.parts[1].subscripts.empty() && kLiterals.count(e.ref.parts[1].name)) {
    return kLiterals.at(e.ref.parts[1].name);
  }
  throw ModelError(e.loc,
                   "attribute 'stateSelect' must be one of StateSelect.never, StateSelect.avoid, "
                   "StateSelect.default, StateSelect.prefer or StateSelect.always");
}

}  // namespace

void Flattener::createVariables(Instance& inst) {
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
      // (Array nodes are transparent: the elements of u[3] belong to u's parent.)
      auto up = [](const Instance* i) {
        const Instance* p = i->parent;
        return p && p->isArray ? p->parent : p;
      };
      const Instance* owner = up(child.get());
      bool top = owner == &root_ || (owner->isConnector && up(owner) == &root_);
      v.topLevelInput = top && child->causality == lang::Causality::Input;
      if (v.type == BaseType::String && v.variability != lang::Variability::Parameter &&
          v.variability != lang::Variability::Constant) {
        throw ModelError(child->loc,
                         "String variables are only supported as parameters or constants");
      }
      child->var = static_cast<int>(model_.variables.size());
      model_.variables.push_back(std::move(v));
      leaves_.push_back(child.get());
    } else {
      createVariables(*child);
    }
  }
}

void Flattener::translateAttributes() {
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
        const Expr* text = m.value.get();
        // unit = {"m", "s"} split over an array: the element's string.
        for (std::size_t d = 0; d < m.pick.size() && text->kind == ExprKind::Array; ++d) {
          std::size_t k = static_cast<std::size_t>(m.pick[d]) - 1;
          if (k >= text->args.size()) break;
          text = text->args[k].get();
        }
        if (text->kind != ExprKind::String) {
          throw ModelError(m.value->loc,
                           "attribute '" + name + "' must be a string, e.g. " + name + " = \"Pa\"");
        }
        if (name == "unit") v.unit = text->text;
        if (name == "displayUnit") v.displayUnit = text->text;
        continue;
      }
      if (name == "stateSelect") {
        const Expr& e = *m.value;
        if (e.kind == ExprKind::Ref && e.ref.parts.size() == 2 &&
            e.ref.parts[0].name == "StateSelect") {
          v.stateSelect = stateSelectValue(e);
          continue;
        }
        // stateSelect = a parameter of type StateSelect: its value, now (it becomes structural).
        Value val = modValue(m, "attribute 'stateSelect' of '" + v.name + "'");
        if (val.type != BaseType::Enumeration || val.enumName != "StateSelect") stateSelectValue(e);
        static const flat::StateSelect kByOrdinal[] = {
            flat::StateSelect::Never, flat::StateSelect::Avoid, flat::StateSelect::Default,
            flat::StateSelect::Prefer, flat::StateSelect::Always};
        double k = evaluateStructural(val.ex, e.loc, "the 'stateSelect' attribute");
        if (k < 1 || k > 5 || k != std::floor(k)) stateSelectValue(e);
        v.stateSelect = kByOrdinal[static_cast<int>(k) - 1];
        continue;
      }
      if (name == "unbounded") continue;
      // Attributes of a String (start = "Y") are carried for documentation only, as its value.
      if (v.type == BaseType::String) continue;
      Value val = modValue(m, "attribute '" + name + "' of '" + v.name + "'");
      if (name == "fixed") {
        if (val.type != BaseType::Boolean)
          throw ModelError(m.value->loc, "attribute 'fixed' must be true or false");
        v.fixed = evaluateStructural(val.ex, m.value->loc, "the 'fixed' attribute") != 0.0;
        continue;
      }
      if (name == "free") {
        if (val.type != BaseType::Boolean)
          throw ModelError(m.value->loc, "attribute 'free' must be true or false");
        v.free = evaluateStructural(val.ex, m.value->loc, "the 'free' attribute") != 0.0;
        if (v.free && v.variability != lang::Variability::Parameter) {
          throw ModelError(m.value->loc,
                           "'free = true' makes a parameter a decision variable, but '" + v.name +
                               "' is not a parameter; declare it 'parameter Real " + leaf->name +
                               "(free = true)'");
        }
        continue;
      }
      if (val.type == BaseType::Boolean && v.type != BaseType::Boolean) {
        throw ModelError(m.value->loc, "type mismatch: attribute '" + name + "' of " +
                                           typeWord(v.type) + " '" + v.name +
                                           "' cannot be a Boolean");
      }
      if (!model_.graph.symbols(val.ex).empty()) {
        for (sym::SymbolId s : model_.graph.symbols(val.ex)) {
          if (!isParameterSymbol(s)) {
            throw ModelError(m.value->loc, "attribute '" + name + "' of '" + v.name +
                                               "' must be a parameter expression");
          }
        }
      }
      if (name == "start") v.start = val.ex;
      if (name == "min") v.min = val.ex;
      if (name == "max") v.max = val.ex;
      if (name == "nominal") v.nominal = val.ex;
      if (name == "initialGuess") v.initialGuess = val.ex;
    }
    if ((v.variability == lang::Variability::Parameter ||
         v.variability == lang::Variability::Constant) &&
        !v.binding && v.type != BaseType::String) {
      if (v.variability == lang::Variability::Constant) {
        throw ModelError(leaf->loc,
                         "constant '" + v.name + "' has no value: give it one with '= value'");
      }
      // A parameter without a value takes its start value (Modelica tools warn; we accept).
      if (v.start) v.binding = v.start;
    }
  }
}

// The declaration equation of a leaf, translated once (constants and parameters are used by
// others).
Value Flattener::bindingValue(Instance& leaf) {
  auto it = bindingCache_.find(leaf.var);
  if (it != bindingCache_.end()) return it->second;
  if (bindingInProgress_.count(leaf.var)) {
    throw ModelError(leaf.mod.loc, "the value of '" + leaf.path + "' depends on itself");
  }
  bindingInProgress_.insert(leaf.var);
  Value val = modValue(leaf.mod, "'" + leaf.path + "'");
  checkAssignable(leaf, val, leaf.mod.value->loc);
  bindingInProgress_.erase(leaf.var);
  bindingCache_[leaf.var] = val;
  return val;
}

void Flattener::checkAssignable(const Instance& leaf, const Value& val, const SourceLoc& loc) {
  const Variable& v = model_.variables[leaf.var];
  bool ok = (isNumeric(v.type) && isNumeric(val.type)) || v.type == val.type;
  if (v.type == BaseType::Enumeration && val.type == BaseType::Enumeration &&
      v.enumName != val.enumName)
    ok = false;
  if (v.type == BaseType::Integer && val.type == BaseType::Real &&
      v.variability != lang::Variability::Continuous) {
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

}  // namespace pneumo::flat::detail
