// Arrays in functions: the sizes of a function's array variables in one call (from the
// arguments, the declared sizes and the declaration values), element selection by subscripts,
// slices and 'end', reads of whole arrays and slices, calls whose result is an array (or that
// take arrays), and the reads of model arrays inside a model's algorithm section. An array of a
// function is held element by element in the frame ("x[2,1]"), as the scalars are.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

// The function variable an array reference names, when a function is being executed.
const FunctionVar* Flattener::frameArrayVar(const ComponentRef& ref, Scope scope) const {
  if (!frame_ || !frame_->function || scope.inst || ref.global || boundName(ref)) return nullptr;
  if (!frame_->function->classes.count(scope.lexical)) return nullptr;
  const FunctionVar* v = frame_->function->find(ref.parts[0].name);
  if (v && v->record && ref.parts.size() > 1) {
    // p.c[i]: an array field of a record variable (subscripts on its last part only).
    std::string path = v->name;
    for (std::size_t i = 1; i < ref.parts.size(); ++i) {
      if (!ref.parts[i - 1].subscripts.empty()) return nullptr;
      path += "." + ref.parts[i].name;
    }
    const FieldArray* a = frame_->function->findFieldArray(path);
    return a ? &a->var : nullptr;
  }
  return v && !v->dims.empty() ? v : nullptr;
}

// The sizes of a function array in this call: each declared size evaluated in the frame (it
// may use the inputs and size() of other arrays), ':' taken from the argument or value.
std::vector<int> Flattener::functionVarDims(const FunctionVar& v, const ArrayValue* value) {
  sym::Graph& g = model_.graph;
  const std::string fn = frame_->function->name;
  std::vector<int> dims;
  for (std::size_t d = 0; d < v.dims.size(); ++d) {
    const Expr& e = *v.dims[d];
    if (e.kind == ExprKind::Colon) {
      if (!value || value->dims.size() != v.dims.size()) {
        throw ModelError(e.loc, "the size of '" + v.name + "' of '" + fn +
                                    "' is given as ':', which needs an array value of " +
                                    std::to_string(v.dims.size()) +
                                    " dimension(s) to take it from; give the size, e.g. " + v.name +
                                    "[3]");
      }
      dims.push_back(value->dims[d]);
      continue;
    }
    const std::string what = "the size of '" + v.name + "' of '" + fn + "'";
    Value n = translate(e, Scope{nullptr, v.declaredIn});
    requireNumeric(n, e.loc, what);
    double x = 0;
    if (!g.isConst(n.ex, &x)) {
      if (isTimeVarying(n.ex)) {
        throw ModelError(e.loc, what +
                                    " must be known before simulation, but it depends on "
                                    "time-varying values" +
                                    (frame_->where.empty() ? "" : " (in '" + frame_->where + "')"));
      }
      x = evaluateStructural(n.ex, e.loc, what);
    }
    if (x != std::floor(x) || x < 0)
      throw ModelError(e.loc, what + " must be a non-negative Integer, found " + formatNumber(x));
    dims.push_back(static_cast<int>(x));
  }
  checkArraySize(dims, v.loc);
  return dims;
}

// The elements of a function array that ref selects (keys into the frame, row-major) and the
// dimensions its slices keep (none for a single element).
std::vector<std::string> Flattener::frameSelection(const ComponentRef& ref, const FunctionVar& v,
                                                   Scope scope, std::vector<int>* keptDims) {
  const std::string fn = frame_->function->name;
  // The parts the array's name takes: one, or those of a record's field path ("p.c").
  const std::size_t depth =
      static_cast<std::size_t>(std::count(v.name.begin(), v.name.end(), '.')) + 1;
  if (ref.parts.size() > depth) {
    throw ModelError(ref.loc, "'" + ref.str() + "': '" + v.name + "' of '" + fn +
                                  "' is an array of " + typeWord(v.type) + " and has no fields");
  }
  auto it = frame_->dims.find(v.name);
  if (it == frame_->dims.end()) {
    throw UnsizedArray(ref.loc, "the size of '" + v.name + "' of '" + fn +
                                    "' is used before it is known (its size is declared from "
                                    "arrays that have no size yet)");
  }
  const std::vector<int> dims = it->second;
  const auto& subs = ref.parts[depth - 1].subscripts;
  if (subs.size() > dims.size()) {
    throw ModelError(ref.loc, "'" + v.name + "' of '" + fn + "' has " +
                                  std::to_string(dims.size()) + " dimension(s) (" + sizeText(dims) +
                                  ") but " + std::to_string(subs.size()) + " subscripts");
  }
  std::vector<std::vector<int>> chosen;
  keptDims->clear();
  for (std::size_t d = 0; d < dims.size(); ++d) {
    bool sliced = true;
    if (d < subs.size()) {
      chosen.push_back(subscriptIndices(*subs[d], dims[d], scope, &sliced, v.name));
    } else {
      chosen.emplace_back();
      for (int k = 1; k <= dims[d]; ++k) chosen.back().push_back(k);
    }
    if (sliced) keptDims->push_back(static_cast<int>(chosen.back().size()));
  }
  std::vector<int> counts;
  for (const auto& c : chosen) counts.push_back(static_cast<int>(c.size()));
  std::vector<std::string> keys;
  for (const std::vector<int>& pos : allIndices(counts)) {
    std::vector<int> idx;
    for (std::size_t d = 0; d < pos.size(); ++d)
      idx.push_back(chosen[d][static_cast<std::size_t>(pos[d]) - 1]);
    keys.push_back(v.name + indexText(idx));
  }
  return keys;
}

// The current value of a function array, or of the slice or element ref selects.
ArrayValue Flattener::frameArray(const ComponentRef& ref, const FunctionVar& v, Scope scope) {
  ArrayValue out;
  for (const std::string& key : frameSelection(ref, v, scope, &out.dims)) {
    auto it = frame_->env.find(key);
    if (it == frame_->env.end()) {
      throw ModelError(ref.loc, "'" + key + "' of '" + frame_->function->name +
                                    "' is used before it is assigned");
    }
    out.elems.push_back(it->second);
  }
  return out;
}

// The user function a call names (null for built-in and table functions).
ClassDef* Flattener::userFunctionOf(const Expr& call, Scope scope) {
  if (call.kind != ExprKind::Call || call.ref.parts.empty()) return nullptr;
  // Names the translation of calls takes as built-ins before any lookup (builtins.cpp).
  static const std::set<std::string> kBuiltins = {
      "sqrt",        "exp",      "log",          "log10",   "sin",
      "cos",         "tan",      "asin",         "acos",    "atan",
      "sinh",        "cosh",     "tanh",         "abs",     "sign",
      "floor",       "ceil",     "atan2",        "min",     "max",
      "div",         "mod",      "rem",          "Integer", "noEvent",
      "smooth",      "inStream", "actualStream", "pre",     "edge",
      "change",      "initial",  "terminal",     "sample",  "homotopy",
      "der",         "integer",  "reinit",       "delay",   "spatialDistribution",
      "cardinality", "assert",   "terminate"};
  if (call.ref.parts.size() == 1 && kBuiltins.count(call.ref.parts[0].name)) return nullptr;
  std::vector<std::string> parts;
  for (const auto& p : call.ref.parts) parts.push_back(p.name);
  ClassDef* cls = lib_.lookup(scope.lexical, parts);
  if (!cls || cls->restriction != lang::Restriction::Function || !builtinName(*cls).empty())
    return nullptr;
  return cls;
}

bool Flattener::returnsArray(ClassDef* fn, const SourceLoc& loc) {
  const FunctionInfo& info = functionInfo(fn, loc);
  return !info.outputs.empty() && !info.vars[info.outputs[0]].dims.empty();
}

// A call in an array expression: the first output as it is (an array or a scalar); a call
// that gives arrays to scalar inputs is applied element by element (a vectorised call).
ArrayValue Flattener::arrayCall(const Expr& call, Scope scope, ClassDef* fn) {
  const FunctionInfo& info = functionInfo(fn, call.loc);
  bool vectorised = false, arrayInputs = false;
  for (std::size_t i = 0; i < call.args.size() && i < info.inputs.size(); ++i) {
    const FunctionVar& v = info.vars[info.inputs[i]];
    if (!v.dims.empty()) arrayInputs = true;
    if (v.dims.empty() && !v.record && mayBeArray(*call.args[i], scope) &&
        !knownScalar(*call.args[i], scope))
      vectorised = true;
  }
  if (vectorised) {
    if (arrayInputs || !call.namedArgs.empty()) {
      throw ModelError(call.loc, "'" + info.name +
                                     "' is given an array for a scalar input; such a vectorised "
                                     "call is supported only with positional scalar inputs");
    }
    return applyElementwise(call, scope);
  }
  std::vector<LocalValue> outs = callFunction(call, scope, fn);
  if (outs.empty())
    throw ModelError(call.loc, "'" + info.name + "' has no output, so it gives no value here");
  if (outs[0].isArray) return outs[0].array;
  const Value* v = selectedOutput(outs[0], call);
  if (!v) {
    throw ModelError(call.loc, "'" + info.name +
                                   "' gives a record; use it where a record is expected, e.g. "
                                   "r = " +
                                   info.name + "(...)");
  }
  return {{}, {*v}};
}

// A model variable read inside the model's algorithm section: its value so far there.
Value Flattener::algorithmLeafValue(Instance& leaf, const SourceLoc& loc) {
  if (frame_ && !frame_->function && leaf.isBuiltin) {
    if (auto it = frame_->env.find(leaf.path); it != frame_->env.end()) return it->second;
    if (frame_->inWhen && frame_->targets.count(leaf.path)) {
      // In a when-statement a variable not yet assigned there has its value before the event.
      const Variable& var = model_.variables[leaf.var];
      return Value{model_.graph.symbol(preSymbol(static_cast<std::size_t>(leaf.var))), var.type,
                   var.enumName};
    }
    if (frame_->targets.count(leaf.path)) {
      throw ModelError(loc, "the algorithm reads '" + leaf.path +
                                "' before it assigns it; assign it first (pneumo does not "
                                "start algorithm variables from their start values yet)");
    }
  }
  return leafValue(leaf, loc);
}

}  // namespace pneumo::flat::detail
