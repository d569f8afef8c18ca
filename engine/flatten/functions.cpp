// User functions: what a function declares, the binding of a call's arguments (positional, named,
// default values), the run of its algorithm, external "builtin" functions and calls in
// expressions. A call is inlined: its algorithm is executed symbolically (algorithms.cpp) on the
// arguments' expressions, so the outputs are expressions of the graph that derivatives, tapes,
// codegen and the optimiser take as they are. Records of functions are in function_records.cpp.
#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

namespace {

std::string inWhere(const std::string& where) {
  return where.empty() ? "" : " (in '" + where + "')";
}

// Restores the flattener's frame and call depth when a call ends (also by an exception).
struct FrameGuard {
  FunctionFrame*& slot;
  FunctionFrame* saved;
  int& depth;
  FrameGuard(FunctionFrame*& s, FunctionFrame* f, int& d) : slot(s), saved(s), depth(d) {
    slot = f;
    ++depth;
  }
  ~FrameGuard() {
    slot = saved;
    --depth;
  }
  FrameGuard(const FrameGuard&) = delete;
  FrameGuard& operator=(const FrameGuard&) = delete;
};

}  // namespace

// The built-in type of a declared type (following short classes), or the record class.
ClassDef* Flattener::resolveValueType(const ComponentRef& typeName, ClassDef* scope, BaseType* type,
                                      std::string* enumName) {
  bool builtin = false;
  ClassDef* cls = resolveClass(typeName, scope, &builtin, type);
  while (!builtin && cls->isShort)
    cls = resolveClass(cls->shortBase.typeName, cls->parent, &builtin, type);
  if (builtin) return nullptr;
  if (cls->isEnumeration) {
    *type = BaseType::Enumeration;
    *enumName = Library::fullName(cls);
    return nullptr;
  }
  if (cls->restriction == lang::Restriction::Record) return cls;
  if (Library::nativeExternalObject(*cls) || Library::compiledExternalObject(*cls)) {
    *type = BaseType::Integer;
    return nullptr;
  }
  throw ModelError(typeName.loc, "'" + typeName.str() + "' is a " +
                                     lang::restrictionName(cls->restriction) +
                                     "; a function's variables are Real, Integer, Boolean, "
                                     "enumerations or records");
}

const FunctionInfo& Flattener::functionInfo(ClassDef* fn, const SourceLoc& loc) {
  if (auto it = functions_.find(fn); it != functions_.end()) return *it->second;
  auto info = std::make_shared<FunctionInfo>();
  info->cls = fn;
  info->name = Library::fullName(fn);
  const bool isRecord = fn->restriction == lang::Restriction::Record;
  std::function<void(ClassDef*, int)> collect = [&](ClassDef* c, int depth) {
    if (depth > 50) throw ModelError(loc, "'" + info->name + "' extends itself");
    info->classes.insert(c);
    // extends Base(x = value), or function F = Base(x = value): a new default or declaration
    // value of an inherited variable.
    auto inherit = [&](const ComponentRef& baseName, ClassDef* lookupScope,
                       const lang::Modification& mod, const SourceLoc& at) {
      bool builtin = false;
      BaseType t;
      ClassDef* base = resolveClass(baseName, lookupScope, &builtin, &t);
      if (builtin) throw ModelError(at, "a function cannot extend a built-in type");
      const std::size_t first = info->vars.size();
      collect(base, depth + 1);
      for (const lang::ElementModifier& m : mod.args) {
        if (m.path.size() != 1 || !m.mod || !m.mod->value) continue;
        for (std::size_t k = first; k < info->vars.size(); ++k) {
          if (info->vars[k].name != m.path[0]) continue;
          info->vars[k].binding = m.mod->value;
          info->vars[k].declaredIn = c;
        }
      }
    };
    if (c->isShort) {
      // function F = G(k = 2): G's variables and algorithm, with the given defaults.
      if (!c->shortBase.dims.empty())
        throw ModelError(c->loc, "a short function definition cannot have array dimensions");
      inherit(c->shortBase.typeName, c->parent, c->shortBase.decls[0].mod, c->loc);
      return;
    }
    for (const lang::ExtendsClause& ext : c->extends) inherit(ext.base, c, ext.mod, ext.loc);
    for (const lang::ComponentClause& clause : c->components) {
      // A record constructor's inputs are the record's public, non-constant fields.
      if (isRecord && (clause.isProtected || clause.variability == lang::Variability::Constant))
        continue;
      for (const lang::ComponentDecl& decl : clause.decls) {
        FunctionVar v;
        v.dims = decl.dims;
        v.dims.insert(v.dims.end(), clause.dims.begin(), clause.dims.end());
        v.name = decl.name;
        v.causality = isRecord ? lang::Causality::Input : clause.causality;
        v.binding = decl.mod.value;
        v.declaredIn = c;
        v.loc = decl.loc;
        v.record = resolveValueType(clause.typeName, c, &v.type, &v.enumName);
        v.externalObject = v.type == BaseType::Integer && isExternalObjectType(clause.typeName, c);
        if (v.record && !v.dims.empty()) {
          throw ModelError(decl.loc, "arrays of records in functions are not supported yet ('" +
                                         decl.name + "' of '" + info->name + "')");
        }
        if (v.record) {
          recordFields(v.record, "", v.fields);
          addFieldArrays(*info, v);
        }
        if (v.causality == lang::Causality::Input) info->inputs.push_back(info->vars.size());
        if (v.causality == lang::Causality::Output) info->outputs.push_back(info->vars.size());
        info->vars.push_back(std::move(v));
      }
    }
    for (const auto& body : c->algorithms) info->algorithms.push_back({&body, c});
    if (c->external) info->external = &*c->external;
  };
  collect(fn, 0);
  return *(functions_[fn] = info);
}

// A call's outputs: bind the arguments in the caller's scope, then run the function on them.
std::vector<LocalValue> Flattener::callFunction(const Expr& call, Scope scope, ClassDef* fn) {
  const FunctionInfo& info = functionInfo(fn, call.loc);
  const std::string where =
      scope.inst ? scope.inst->path : (frame_ ? frame_->where : std::string());
  const char* what =
      fn->restriction == lang::Restriction::Record ? "record constructor" : "function";
  if (call.args.size() > info.inputs.size()) {
    throw ModelError(call.loc, std::string(what) + " '" + info.name + "' takes " +
                                   std::to_string(info.inputs.size()) + " input" +
                                   (info.inputs.size() == 1 ? "" : "s") + " (" +
                                   names(info, info.inputs) + "), found " +
                                   std::to_string(call.args.size()) + " positional arguments" +
                                   inWhere(where));
  }
  std::vector<std::optional<LocalValue>> args(info.inputs.size());
  auto bind = [&](std::size_t k, const Expr& a) {
    const FunctionVar& v = info.vars[info.inputs[k]];
    auto typeOk = [&](const Value& x) {
      return v.type == BaseType::Real ? isNumeric(x.type)
                                      : x.type == v.type && x.enumName == v.enumName;
    };
    if (!v.dims.empty() || mayBeArray(a, scope)) {
      // An array input takes an array of the same number of dimensions (sizes checked when
      // the call runs, against the declared sizes).
      ArrayValue x = translateArray(a, scope);
      if (x.dims.size() != v.dims.size()) {
        throw ModelError(
            a.loc, "dimension mismatch: input '" + v.name + "' of '" + info.name + "' is " +
                       (v.dims.empty()
                            ? std::string("a scalar")
                            : "an array of " + std::to_string(v.dims.size()) + " dimension(s)") +
                       ", the argument is " + sizeText(x.dims) + inWhere(where));
      }
      for (const Value& el : x.elems) {
        if (!typeOk(el)) {
          throw ModelError(a.loc, std::string("type mismatch: input '") + v.name + "' of '" +
                                      info.name + "' is " + typeWord(v.type) +
                                      ", the argument is " + typeWord(el.type) + inWhere(where));
        }
      }
      LocalValue lv;
      if (v.dims.empty()) {
        lv.fields[""] = x.elems[0];
      } else {
        lv.isArray = true;
        lv.array = std::move(x);
      }
      args[k] = std::move(lv);
      return;
    }
    if (v.record) {
      FieldValues r = recordValue(a, scope);
      for (const auto& [field, type] : v.fields) {
        if (!r.count(field)) {
          throw ModelError(a.loc, "the argument for input '" + v.name + "' of '" + info.name +
                                      "' has no field '" + field + "' (the input is a " +
                                      Library::fullName(v.record) + ")");
        }
      }
      args[k] = LocalValue{std::move(r), false, {}, {}};
      return;
    }
    // A String input takes the string the argument has when the model is translated; one
    // whose text is not known then stays as before (usable only where no text is needed).
    if (v.type == BaseType::String && v.dims.empty() && isStringExpression(a, scope)) {
      std::optional<std::string> text;
      try {
        text = stringValue(a, scope).first;
      } catch (const ModelError&) {
      }
      if (text) {
        LocalValue lv;
        lv.text = std::move(text);
        Value x = a.kind == ExprKind::String || a.kind == ExprKind::Call
                      ? Value{model_.graph.zero(), BaseType::String, ""}
                      : translate(a, scope);
        lv.fields[""] = x;
        args[k] = std::move(lv);
        return;
      }
    }
    Value x = translate(a, scope);
    // An Integer, Boolean or enumeration argument that is a parameter expression is taken by
    // its value (the parameters become structural): the sizes, loops and branches it selects
    // in the function are then known, as the sizes they declare must be.
    if (x.type != BaseType::Real && x.type != BaseType::String && !model_.graph.isConst(x.ex) &&
        !isTimeVarying(x.ex)) {
      x.ex = model_.graph.constant(
          evaluateStructural(x.ex, a.loc, "the argument for input '" + v.name + "'"));
    }
    if (!typeOk(x)) {
      throw ModelError(a.loc, std::string("type mismatch: input '") + v.name + "' of '" +
                                  info.name + "' is " + typeWord(v.type) + ", the argument is " +
                                  typeWord(x.type) + inWhere(where));
    }
    args[k] = LocalValue{FieldValues{{"", x}}, false, {}, {}};
  };
  for (std::size_t i = 0; i < call.args.size(); ++i) bind(i, *call.args[i]);
  for (const lang::NamedArg& na : call.namedArgs) {
    std::size_t k = 0;
    while (k < info.inputs.size() && info.vars[info.inputs[k]].name != na.name) ++k;
    if (k == info.inputs.size()) {
      throw ModelError(na.value->loc,
                       std::string(what) + " '" + info.name + "' has no input '" + na.name +
                           "'; its inputs are: " + names(info, info.inputs) + inWhere(where));
    }
    if (args[k]) {
      throw ModelError(na.value->loc, "input '" + na.name + "' of '" + info.name +
                                          "' is given twice" + inWhere(where));
    }
    bind(k, *na.value);
  }
  for (std::size_t k = 0; k < info.inputs.size(); ++k) {
    const FunctionVar& v = info.vars[info.inputs[k]];
    if (!args[k] && !v.binding) {
      throw ModelError(call.loc, "missing input '" + v.name + "' of '" + info.name +
                                     "' (it has no default value); its inputs are: " +
                                     names(info, info.inputs) + inWhere(where));
    }
  }
  // A function that calls itself while it is compiled to a program calls that program.
  if (program_ && std::count(running_.begin(), running_.end(), fn) > 0)
    return runtimeCall(call, fn, args, where);
  const std::size_t assertionsBefore = model_.assertions.size();
  try {
    return runFunction(call, fn, args);
  } catch (const NotUnrollable& nu) {
    // Arguments that are parameter expressions are evaluated now (the parameters become
    // structural): every loop and recursion then runs on numbers.
    sym::Graph& g = model_.graph;
    bool parametersOnly = true, anyOpen = false;
    for (const auto& a : args) {
      if (!a) continue;
      for (const auto& [field, v] : a->fields) {
        if (isTimeVarying(v.ex)) parametersOnly = false;
        if (!g.isConst(v.ex)) anyOpen = true;
      }
      for (const Value& v : a->array.elems) {
        if (isTimeVarying(v.ex)) parametersOnly = false;
        if (!g.isConst(v.ex)) anyOpen = true;
      }
    }
    if (parametersOnly && anyOpen) {
      auto fold = [&](Value& v) {
        v.ex =
            g.constant(evaluateStructural(v.ex, call.loc, "the argument of '" + info.name + "'"));
      };
      for (auto& a : args) {
        if (!a) continue;
        for (auto& [field, v] : a->fields) fold(v);
        for (Value& v : a->array.elems) fold(v);
      }
      return runFunction(call, fn, args);
    }
    if (callDepth_ > 0) throw;
    // The function runs at simulation time (what the attempt to inline it left is dropped).
    model_.assertions.resize(assertionsBefore);
    std::erase_if(subscriptAssertions_, [&](std::size_t k) { return k >= assertionsBefore; });
    return runtimeCall(call, fn, args, where);
  }
}

std::vector<LocalValue> Flattener::runFunction(const Expr& call, ClassDef* fn,
                                               const std::vector<std::optional<LocalValue>>& args) {
  const FunctionInfo& info = functionInfo(fn, call.loc);
  if (callDepth_ >= 100) {
    throw NotUnrollable(call.loc, "calls of '" + info.name +
                                      "' nested more than 100 deep (a recursion whose depth "
                                      "depends on time-varying values)");
  }
  FunctionFrame frame;
  frame.function = &info;
  frame.where = frame_ ? frame_->where : std::string();
  FrameGuard guard(frame_, &frame, callDepth_);
  running_.push_back(fn);
  struct RunningRestore {
    std::vector<const ClassDef*>& r;
    ~RunningRestore() { r.pop_back(); }
  } restoreRunning{running_};
  ++noEventDepth_;  // relations inside functions generate no events
  struct EventRestore {
    int& n;
    ~EventRestore() { --n; }
  } restoreEvents{noEventDepth_};
  auto store = [&](const FunctionVar& v, const LocalValue& value) {
    if (value.text) frame.strings[v.name] = *value.text;
    for (const auto& [field, x] : value.fields)
      frame.env[field.empty() ? v.name : v.name + "." + field] = x;
    if (!value.isArray) return;
    frame.dims[v.name] = value.array.dims;
    std::vector<std::vector<int>> idx = allIndices(value.array.dims);
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const Value& x = value.array.elems[i];
      frame.env[v.name + indexText(idx[i])] = {x.ex, v.type == BaseType::Real ? v.type : x.type,
                                               x.enumName};
    }
  };
  // The declaration value of a variable: a record, an array of its declared size or a scalar.
  auto declared = [&](const FunctionVar& v) {
    Scope s{nullptr, v.declaredIn};
    if (v.record) return LocalValue{recordValue(*v.binding, s), false, {}, {}};
    if (v.dims.empty())
      return LocalValue{FieldValues{{"", translate(*v.binding, s)}}, false, {}, {}};
    LocalValue lv;
    lv.isArray = true;
    lv.array = translateArray(*v.binding, s);
    std::vector<int> want = functionVarDims(v, &lv.array);
    if (lv.array.scalar() && !want.empty()) {
      // A scalar value of an array variable: every element (as fill() would give).
      Value x = lv.array.elems[0];
      lv.array.dims = want;
      lv.array.elems.assign(elementCount(want), x);
    } else if (lv.array.dims != want) {
      throw ModelError(v.binding->loc, "dimension mismatch: '" + v.name + "' of '" + info.name +
                                           "' is declared of " + sizeText(want) +
                                           ", its value is of " + sizeText(lv.array.dims));
    }
    return lv;
  };
  for (const FieldArray& a : info.fieldArrays) frame.dims[a.var.name] = a.dims;
  for (std::size_t k = 0; k < info.inputs.size(); ++k) {
    if (args[k]) store(info.vars[info.inputs[k]], *args[k]);
  }
  // Default values of inputs and the declaration values of outputs and protected variables, in
  // the order of declaration (a default may use the inputs before it).
  for (std::size_t k = 0; k < info.inputs.size(); ++k) {
    const FunctionVar& v = info.vars[info.inputs[k]];
    if (args[k]) continue;
    store(v, declared(v));
  }
  // The sizes and declaration values of outputs and protected variables, in the order of
  // declaration; a size may use a later one's (Real c0[size(a, 1)]), so those wait a pass.
  std::vector<const FunctionVar*> pending;
  for (const FunctionVar& v : info.vars) {
    if (v.causality != lang::Causality::Input && (v.binding || !v.dims.empty()))
      pending.push_back(&v);
  }
  while (!pending.empty()) {
    std::vector<const FunctionVar*> left;
    for (const FunctionVar* v : pending) {
      try {
        if (v->binding)
          store(*v, declared(*v));
        else
          frame.dims[v->name] = functionVarDims(*v, nullptr);
      } catch (const UnsizedArray&) {
        if (pending.size() == 1) throw;
        left.push_back(v);
      }
    }
    if (left.size() == pending.size()) {
      // No progress: the sizes depend on each other; report the first.
      const FunctionVar* v = left[0];
      throw ModelError(v->loc, "the sizes of '" + v->name + "' and the other arrays of '" +
                                   info.name + "' depend on each other");
    }
    pending = std::move(left);
  }
  // The sizes of array inputs against their declarations (c1[size(c0, 1)]), once the protected
  // constants a size may name (input Real v[m]; protected constant Integer m = 3) are known.
  for (std::size_t k = 0; k < info.inputs.size(); ++k) {
    const FunctionVar& v = info.vars[info.inputs[k]];
    if (!args[k] || v.dims.empty()) continue;
    const std::vector<int>& given = frame.dims.at(v.name);
    std::vector<int> want = functionVarDims(v, &args[k]->array);
    if (want != given) {
      throw ModelError(call.loc, "dimension mismatch: input '" + v.name + "' of '" + info.name +
                                     "' is declared of " + sizeText(want) +
                                     ", the argument is of " + sizeText(given) +
                                     inWhere(frame.where));
    }
  }
  std::vector<LocalValue> outputs;
  if (fn->restriction == lang::Restriction::Record) {
    FieldValues rec;
    for (const FunctionVar& v : info.vars) {
      if (!v.dims.empty()) {
        for (const std::vector<int>& idx : allIndices(frame.dims.at(v.name)))
          rec[v.name + indexText(idx)] = frame.env.at(v.name + indexText(idx));
      } else if (!v.record) {
        rec[v.name] = frame.env.at(v.name);
      }
      for (const auto& [field, t] : v.fields)
        rec[v.name + "." + field] = frame.env.at(v.name + "." + field);
    }
    outputs.push_back(LocalValue{std::move(rec), false, {}, {}});
    return outputs;
  }
  const lang::ExternalDecl* cExt =
      info.external && info.external->language != "builtin" ? info.external : nullptr;
  // The C functions pneumo implements natively (standard_tables.cpp) set the outputs.
  const bool native =
      cExt &&
      nativeExternal(info, cExt->functionName.empty() ? fn->name : cExt->functionName, call);
  if (native) {
    // The outputs are set.
  } else if (info.external) {
    if (info.external->language == "C") {
      externalC(info, call);
    } else if (info.external->language != "builtin") {
      throw ModelError(call.loc, "'" + info.name + "' is an external \"" + info.external->language +
                                     "\" function: only external \"C\" and \"builtin\" "
                                     "functions can be called" +
                                     inWhere(frame.where));
    } else {
      externalBuiltin(info, Scope{nullptr, fn});
    }
  } else if (info.algorithms.empty()) {
    bool allBound = true;
    for (std::size_t k : info.outputs) allBound = allBound && info.vars[k].binding;
    if (!allBound) {
      throw ModelError(call.loc, "'" + info.name + "' has no algorithm section" +
                                     (fn->partial ? " (it is a partial function)" : "") +
                                     inWhere(frame.where));
    }
  }
  for (const auto& [body, cls] : info.algorithms) {
    Ex alive = model_.graph.one();
    execute(*body, Scope{nullptr, cls}, alive, nullptr);
  }
  for (std::size_t k : info.outputs) {
    const FunctionVar& v = info.vars[k];
    LocalValue out;
    auto take = [&](const std::string& key) {
      auto it = frame.env.find(key);
      if (it == frame.env.end()) {
        throw ModelError(v.loc, "the algorithm of '" + info.name +
                                    "' does not assign its output '" + key + "' (called at line " +
                                    std::to_string(call.loc.line) + inWhere(frame.where) +
                                    "); assign it on every path");
      }
      return it->second;
    };
    if (!v.dims.empty()) {
      out.isArray = true;
      out.array.dims = frame.dims.at(v.name);
      for (const std::vector<int>& idx : allIndices(out.array.dims))
        out.array.elems.push_back(take(v.name + indexText(idx)));
    } else if (!v.record) {
      out.fields[""] = take(v.name);
    }
    for (const auto& [field, t] : v.fields) out.fields[field] = take(v.name + "." + field);
    outputs.push_back(std::move(out));
  }
  return outputs;
}

// external "builtin" [y =] name(args): the C math function as the graph's op.
Value Flattener::externalBuiltin(const FunctionInfo& info, Scope scope) {
  const lang::ExternalDecl& ext = *info.external;
  std::string name = ext.functionName.empty() ? info.cls->name : ext.functionName;
  if (name == "fabs") name = "abs";
  auto call = std::make_shared<Expr>();
  call->kind = ExprKind::Call;
  call->loc = ext.loc;
  call->ref.loc = ext.loc;
  call->ref.parts.push_back({name, {}});
  if (ext.explicitCall) {
    call->args = ext.args;
  } else {
    for (std::size_t k : info.inputs) {
      auto arg = std::make_shared<Expr>();
      arg->kind = ExprKind::Ref;
      arg->loc = ext.loc;
      arg->ref.loc = ext.loc;
      arg->ref.parts.push_back({info.vars[k].name, {}});
      call->args.push_back(arg);
    }
  }
  static const std::set<std::string> known = {"sin",   "cos",  "tan",  "asin",  "acos", "atan",
                                              "atan2", "sinh", "cosh", "tanh",  "exp",  "log",
                                              "log10", "sqrt", "abs",  "floor", "ceil", "pow"};
  if (!known.count(name)) {
    throw ModelError(ext.loc, "'" + info.name + "' names the builtin function '" + name +
                                  "', which pneumo does not know; the builtin functions are the C "
                                  "math functions sin, cos, ..., atan2, exp, log, sqrt, fabs, pow");
  }
  Value v;
  if (name == "pow") {
    if (call->args.size() != 2) throw ModelError(ext.loc, "pow() takes 2 arguments");
    v = {model_.graph.pow(translate(*call->args[0], scope).ex, translate(*call->args[1], scope).ex),
         BaseType::Real, ""};
  } else {
    v = translate(*call, scope);
  }
  std::string out;
  if (ext.output) {
    if (ext.output->kind != ExprKind::Ref)
      throw ModelError(ext.output->loc, "expected an output name");
    out = joined(ext.output->ref);
  } else if (info.outputs.size() == 1) {
    out = info.vars[info.outputs[0]].name;
  } else {
    throw ModelError(ext.loc,
                     "the external call of '" + info.name + "' must say which output it sets");
  }
  frame_->env[out] = {v.ex, BaseType::Real, ""};
  return v;
}

// A call in an expression: the function's first output, which must be a scalar.
Value Flattener::userCall(const Expr& call, Scope scope, ClassDef* fn) {
  std::vector<LocalValue> outs = callFunction(call, scope, fn);
  const std::string name = Library::fullName(fn);
  if (outs.empty())
    throw ModelError(call.loc, "'" + name + "' has no output, so it gives no value here");
  if (outs[0].isArray) {
    throw ModelError(call.loc, "'" + name + "' gives an array of " + sizeText(outs[0].array.dims) +
                                   " where a scalar is expected");
  }
  const Value* v = selectedOutput(outs[0], call);
  if (!v) {
    throw ModelError(call.loc, "'" + name +
                                   "' gives a record; use it where a record is expected, "
                                   "e.g. r = " +
                                   name + "(...)");
  }
  return *v;
}

}  // namespace pneumo::flat::detail
