// Parameter values of a run (parameters.h).
#include "engine/sim/parameters.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <unordered_map>

#include "engine/lang/diagnostics.h"
#include "engine/sim/run_messages.h"

namespace pneumo::sim {

using lang::ModelError;
using structure::VarRole;

namespace {

// Why a structural parameter cannot be set for a run, and the variant model that changes it:
// model Variant extends M(d(useHeatPort = true)); end Variant;
std::string structuralRefusal(const flat::Model& fm, const flat::Variable& v,
                              const std::string& name, double value) {
  std::string text = v.type == flat::BaseType::Boolean ? (value != 0.0 ? "true" : "false") : "";
  if (text.empty()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", value);
    text = buf;
  }
  std::string modifier, closing;
  for (std::size_t start = 0;;) {
    std::size_t dot = name.find('.', start);
    if (dot == std::string::npos) {
      modifier += name.substr(start) + " = " + text;
      break;
    }
    modifier += name.substr(start, dot - start) + "(";
    closing += ")";
    start = dot + 1;
  }
  std::string simple = fm.name.substr(fm.name.rfind('.') + 1);
  return "--set " + name + ": '" + name + "' " + v.structuralUse +
         ", so it is structural: fixed when the model is translated, not settable for a run; "
         "write a variant of the model instead: model " +
         simple + "Variant extends " + fm.name + "(" + modifier + closing + "); end " + simple +
         "Variant;";
}

}  // namespace

double evalWithParameters(const structure::CompiledModel& model, sym::Ex e,
                          const std::vector<double>& params) {
  return model.flat.graph.evaluate(e, [&](sym::SymbolId s) -> double {
    if (!flat::isVarSymbol(s)) return 0.0;
    const structure::VarInfo& info = model.varInfo[flat::varOfSymbol(s)];
    if (info.parameter < 0) return 0.0;
    return params[info.parameter];
  });
}

std::vector<double> parameterValues(const structure::CompiledModel& model,
                                    const std::vector<std::pair<std::string, double>>& overrides) {
  const flat::Model& fm = model.flat;
  std::size_t n = model.parameterVar.size();
  std::vector<double> values(n, 0.0);
  std::vector<int> state(n, 0);  // 0 = todo, 1 = in progress, 2 = done
  std::unordered_map<int, double> overridden;
  for (const auto& [name, value] : overrides) {
    int var = fm.find(name);
    if (var < 0) {
      std::vector<std::string> params;
      for (int p : model.parameterVar) params.push_back(fm.variables[p].name);
      std::string near = closestNames(params, name);
      throw ModelError({}, "--set " + name + ": the model has no parameter '" + name + "'" +
                               (near.empty() ? "" : "; did you mean: " + near + "?"));
    }
    const flat::Variable& v = fm.variables[var];
    if (model.varInfo[var].parameter < 0) {
      throw ModelError(v.loc, "--set " + name + ": '" + name +
                                  "' is a variable, not a parameter; set the parameter that gives "
                                  "its start value instead");
    }
    if (v.variability == flat::Variability::Constant) {
      throw ModelError(v.loc,
                       "--set " + name + ": '" + name + "' is a constant and cannot be changed");
    }
    if (v.structural && !v.structuralUse.empty()) {
      throw ModelError(v.loc, structuralRefusal(fm, v, name, value));
    }
    if (v.structural) {
      throw ModelError(v.loc, "--set " + name + ": '" + name +
                                  "' selects equations of the model (a structural parameter); "
                                  "change it in the model file instead");
    }
    if (model.initial.isDependent(model.varInfo[var].parameter)) {
      throw ModelError(v.loc, "--set " + name + ": '" + name +
                                  "' is computed from a parameter with fixed = false by the "
                                  "initialisation; set that parameter's start value instead");
    }
    overridden[var] = value;
  }
  // Each slot from its override or its binding, dependencies first.
  std::function<double(int)> valueOf = [&](int slot) -> double {
    if (state[slot] == 2) return values[slot];
    int var = model.parameterVar[slot];
    const flat::Variable& v = fm.variables[var];
    if (state[slot] == 1)
      throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
    state[slot] = 1;
    double value = 0.0;
    if (v.type == flat::BaseType::String) {
      // Strings (file names) are used when the model is compiled; they have no numeric value.
      state[slot] = 2;
      return 0.0;
    }
    if (auto it = overridden.find(var); it != overridden.end()) {
      value = it->second;
    } else if (v.binding) {
      value = fm.graph.evaluate(*v.binding, [&](sym::SymbolId s) -> double {
        if (!flat::isVarSymbol(s) || model.varInfo[flat::varOfSymbol(s)].parameter < 0 ||
            model.varInfo[flat::varOfSymbol(s)].role == VarRole::Discrete) {
          throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on a variable");
        }
        const structure::VarInfo& info = model.varInfo[flat::varOfSymbol(s)];
        if (info.parameter < 0) {
          throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on a variable");
        }
        return valueOf(info.parameter);
      });
    } else if (model.varInfo[var].role == VarRole::Input ||
               model.varInfo[var].role == VarRole::Discrete) {
      value = v.start ? evalWithParameters(model, *v.start, values) : 0.0;
    } else if (v.fixed && !*v.fixed) {
      value = 0.0;  // fixed = false without start: the initialisation's guess
    } else {
      throw ModelError(v.loc,
                       "parameter '" + v.name +
                           "' has no value: give it one in the model ('= value') or with --set " +
                           v.name + "=VALUE");
    }
    if (!std::isfinite(value))
      throw ModelError(
          v.bindingLoc.valid() ? v.bindingLoc : v.loc,
          "parameter '" + v.name + "' evaluates to " + shortNumber(value) +
              ": check its expression for a division by zero, or sqrt or log of a negative number");
    values[slot] = value;
    state[slot] = 2;
    return value;
  };
  for (std::size_t slot = 0; slot < n; ++slot) valueOf(static_cast<int>(slot));
  // Discrete variables that an initial equation sets start from its value.
  for (const structure::DiscreteStart& d : model.initial.discreteStarts)
    values[d.slot] = evalWithParameters(model, d.value, values);
  // Declared bounds of parameters: the message points at the value that breaks them.
  for (std::size_t slot = 0; slot < n; ++slot) {
    int var = model.parameterVar[slot];
    const flat::Variable& v = fm.variables[var];
    if (!v.min && !v.max) continue;
    if (model.initial.isDependent(static_cast<int>(slot))) continue;
    bool fromSet = overridden.count(var) > 0;
    lang::SourceLoc where = !fromSet && v.bindingLoc.valid() ? v.bindingLoc : v.loc;
    std::string what =
        (fromSet ? "--set " + v.name + "=" + shortNumber(values[slot]) + ": " : std::string()) +
        "parameter '" + v.name + "' = " + shortNumber(values[slot]);
    std::vector<lang::Note> notes;
    if (where.file != v.loc.file || where.line != v.loc.line || where.col != v.loc.col) {
      notes.push_back({v.loc, "'" + v.name + "' declared here" +
                                  (v.unit.empty() ? "" : " (unit " + v.unit + ")")});
    }
    if (v.min) {
      double lo = evalWithParameters(model, *v.min, values);
      if (values[slot] < lo) {
        throw ModelError(where,
                         what + " is below its minimum " + shortNumber(lo) +
                             ": give it a value of at least " + shortNumber(lo),
                         notes);
      }
    }
    if (v.max) {
      double hi = evalWithParameters(model, *v.max, values);
      if (values[slot] > hi) {
        throw ModelError(where,
                         what + " is above its maximum " + shortNumber(hi) +
                             ": give it a value of at most " + shortNumber(hi),
                         notes);
      }
    }
  }
  // Assertions on parameters alone fail before any computation (in `check` too).
  for (const flat::Assertion& a : fm.assertions) {
    bool parametersOnly = true;
    std::vector<int> used;
    double holds = fm.graph.evaluate(a.condition, [&](sym::SymbolId s) -> double {
      if (!flat::isVarSymbol(s) || flat::isDerSymbol(s)) {
        parametersOnly = false;
        return 0.0;
      }
      const structure::VarInfo& info = model.varInfo[flat::varOfSymbol(s)];
      if (info.parameter < 0 || info.role != VarRole::Parameter ||
          model.initial.isDependent(info.parameter)) {
        parametersOnly = false;
        return 0.0;
      }
      if (std::find(used.begin(), used.end(), info.parameter) == used.end())
        used.push_back(info.parameter);
      return values[info.parameter];
    });
    if (parametersOnly && holds == 0.0) {
      // Notes: the value of each parameter the condition reads, where it was set.
      std::vector<lang::Note> notes;
      for (int slot : used) {
        const flat::Variable& p = fm.variables[model.parameterVar[slot]];
        if (p.name.empty() || p.name[0] == '$' || notes.size() == 4) continue;
        notes.push_back({p.bindingLoc.valid() ? p.bindingLoc : p.loc,
                         "'" + p.name + "' = " + shortNumber(values[slot])});
      }
      throw ModelError(a.loc,
                       "assertion failed for the parameters" +
                           (a.origin.empty() ? "" : " of " + a.origin) + ": " + a.message,
                       notes);
    }
  }
  return values;
}

}  // namespace pneumo::sim
