// Algorithms executed symbolically: every assignment updates the current expression of its
// variable; a statement under a condition that is not known before simulation assigns
// `if guard then new else old`; for-loops are unrolled over their (known) ranges, while-loops run
// while their condition is known, break and return end the paths they are on. An algorithm
// section of a model becomes one equation per assigned variable (its final expression).
// When-statements are in algorithm_when.cpp.
#include <cmath>
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

namespace {

constexpr std::size_t kMaxIterations = 1000000;

std::string joinedName(const ComponentRef& ref) {
  std::string s;
  for (const auto& p : ref.parts) s += (s.empty() ? "" : ".") + p.name;
  return s;
}

Ex land(sym::Graph& g, Ex a, Ex b) {
  double v = 0;
  if (g.isConst(a, &v)) return v == 0.0 ? g.zero() : b;
  if (g.isConst(b, &v)) return v == 0.0 ? g.zero() : a;
  return a == b ? a : g.make(Op::And, a, b);
}

Ex lor(sym::Graph& g, Ex a, Ex b) {
  double v = 0;
  if (g.isConst(a, &v)) return v != 0.0 ? g.one() : b;
  if (g.isConst(b, &v)) return v != 0.0 ? g.one() : a;
  return a == b ? a : g.make(Op::Or, a, b);
}

Ex lnot(sym::Graph& g, Ex a) {
  double v = 0;
  if (g.isConst(a, &v)) return v == 0.0 ? g.one() : g.zero();
  return g.make(Op::Not, a);
}

// The text of a message built from string literals and String(x) with '+', as far as it is
// known before simulation (other parts shown as "...").
std::string staticMessage(const Expr& e) {
  if (e.kind == ExprKind::String) return e.text;
  if (e.kind == ExprKind::Binary && e.binaryOp == lang::BinaryOp::Add)
    return staticMessage(*e.args[0]) + staticMessage(*e.args[1]);
  return "...";
}

// An external "C" function that stops the simulation with a message (ModelicaError).
bool isModelicaError(const ClassDef& fn) {
  return fn.external && fn.external->language == "C" &&
         fn.external->functionName == "ModelicaError";
}

}  // namespace

// The current value of a name in the algorithm being executed, if the frame holds it.
std::optional<Value> Flattener::frameValue(const ComponentRef& ref, Scope scope) {
  FunctionFrame& f = *frame_;
  if (ref.global) return std::nullopt;
  if (f.function) {
    if (scope.inst || !f.function->classes.count(scope.lexical)) return std::nullopt;
    if (const FunctionVar* av = frameArrayVar(ref, scope)) {
      ArrayValue a = frameArray(ref, *av, scope);
      if (!a.scalar()) {
        throw ModelError(ref.loc, "'" + ref.str() + "' is an array of " + sizeText(a.dims) +
                                      " where a scalar is expected; choose an element, e.g. " +
                                      av->name + "[1]");
      }
      return a.elems[0];
    }
    bool subscripted = false;
    for (const auto& p : ref.parts) subscripted = subscripted || !p.subscripts.empty();
    if (subscripted) {
      if (f.function->find(ref.parts[0].name))
        throw ModelError(ref.loc, "'" + ref.parts[0].name + "' of '" + f.function->name +
                                      "' is not an array; it takes no subscripts");
      return std::nullopt;
    }
  }
  const std::string key = joinedName(ref);
  if (f.function) {
    if (auto it = f.env.find(key); it != f.env.end()) return it->second;
    const FunctionVar* v = f.function->find(ref.parts[0].name);
    if (!v) return std::nullopt;
    if (v->record) {
      if (ref.parts.size() == 1) {
        throw ModelError(ref.loc, "'" + key + "' is a record (" + Library::fullName(v->record) +
                                      "); use one of its fields here");
      }
      bool known = false;
      for (const auto& [field, t] : v->fields) known = known || v->name + "." + field == key;
      if (!known) {
        throw ModelError(ref.loc, "'" + key + "': record " + Library::fullName(v->record) +
                                      " has no such field");
      }
    }
    throw ModelError(ref.loc,
                     "'" + key + "' of '" + f.function->name + "' is used before it is assigned");
  }
  if (ref.parts.size() == 1 && ref.parts[0].subscripts.empty()) {
    if (auto it = f.env.find("for " + key); it != f.env.end()) return it->second;
  }
  if (!scope.inst) return std::nullopt;
  std::size_t consumed = 0;
  Instance* leaf = resolveInstance(ref, scope, &consumed);
  if (!leaf || !leaf->isBuiltin || consumed != ref.parts.size()) return std::nullopt;
  if (!f.env.count(leaf->path) && !f.targets.count(leaf->path)) return std::nullopt;
  return algorithmLeafValue(*leaf, ref.loc);
}

// True when an assignment's target is a whole record (or a record inside one).
bool Flattener::isRecordTarget(const ComponentRef& ref, Scope scope) {
  if (frame_->function) {
    const FunctionVar* v = frame_->function->find(ref.parts[0].name);
    if (!v || !v->record) return false;
    std::string sub;
    for (std::size_t i = 1; i < ref.parts.size(); ++i)
      sub += (sub.empty() ? "" : ".") + ref.parts[i].name;
    if (sub.empty()) return true;
    for (const auto& [field, t] : v->fields) {
      if (field == sub) return false;
    }
    return true;
  }
  std::size_t consumed = 0;
  try {
    Instance* inst = resolveInstance(ref, scope, &consumed);
    return inst && !inst->isBuiltin;
  } catch (const RuntimeSubscript& rs) {
    // x[i] with i known only at run time: its elements are all of one type, look at the first.
    return isRecordTarget(withSubscript(ref, rs.subscript, 1), scope);
  }
}

void Flattener::assignLocal(const ComponentRef& target, const LocalValue& assigned, Scope scope,
                            Ex alive, const SourceLoc& loc) {
  const FieldValues& value = assigned.fields;
  sym::Graph& g = model_.graph;
  FunctionFrame& f = *frame_;
  auto store = [&](const std::string& key, BaseType type, const std::string& enumName,
                   const Value& v, const std::string& shown) {
    bool ok = type == BaseType::Real ? isNumeric(v.type) : v.type == type && v.enumName == enumName;
    if (!ok) {
      throw ModelError(loc, std::string("type mismatch: '") + shown + "' is " + typeWord(type) +
                                ", the assigned value is " + typeWord(v.type));
    }
    Value stored{v.ex, type, enumName};
    auto it = f.env.find(key);
    if (it != f.env.end() && !isOne(g, alive)) stored.ex = g.ifElse(alive, v.ex, it->second.ex);
    f.env[key] = stored;
  };
  const std::string key = joinedName(target);
  if (f.function) {
    const FunctionVar* v = f.function->find(target.parts[0].name);
    if (!v) {
      throw ModelError(loc, "'" + key + "' is not a variable of '" + f.function->name +
                                "'; declare it, e.g. protected Real " + target.parts[0].name + ";");
    }
    if (v->causality == lang::Causality::Input) {
      throw ModelError(loc, "input '" + v->name + "' of '" + f.function->name +
                                "' cannot be assigned; copy it into a protected variable");
    }
    if (const FunctionVar* field = v->record ? frameArrayVar(target, scope) : nullptr) v = field;
    if (!v->dims.empty()) {
      // An array, one of its elements or a slice: element by element.
      std::vector<int> kept;
      std::vector<std::string> keys;
      try {
        keys = frameSelection(target, *v, scope, &kept);
      } catch (const RuntimeSubscript& rs) {
        // x[i] := ... with i known only at run time: each element under i == k.
        for (int k = 1; k <= rs.size; ++k) {
          const Ex pick = land(g, alive, g.make(Op::Eq, rs.index, g.constant(k)));
          assignLocal(withSubscript(target, rs.subscript, k), assigned, scope, pick, loc);
        }
        return;
      }
      if (assigned.isArray ? assigned.array.dims != kept : !kept.empty()) {
        throw ModelError(
            loc, "dimension mismatch: '" + target.str() + "' is " + sizeText(kept) +
                     ", the assigned value is " +
                     (assigned.isArray ? sizeText(assigned.array.dims) : std::string("a scalar")));
      }
      if (!assigned.isArray && !value.count(""))
        throw ModelError(loc, "'" + keys[0] + "' is not a record");
      for (std::size_t k = 0; k < keys.size(); ++k) {
        store(keys[k], v->type, v->enumName,
              assigned.isArray ? assigned.array.elems[k] : value.at(""), keys[k]);
      }
      return;
    }
    if (assigned.isArray) {
      throw ModelError(loc, "dimension mismatch: '" + key +
                                "' is a scalar, the assigned value is " +
                                sizeText(assigned.array.dims));
    }
    for (const auto& [field, x] : value) {
      std::string full = field.empty() ? key : key + "." + field;
      if (!v->record) {
        if (full != v->name) throw ModelError(loc, "'" + v->name + "' is not a record");
        store(full, v->type, v->enumName, x, full);
        continue;
      }
      const std::string sub =
          full.substr(v->name.size() + 1 > full.size() ? full.size() : v->name.size() + 1);
      const std::pair<std::string, BaseType>* fieldInfo = nullptr;
      for (const auto& fi : v->fields) {
        if (fi.first == sub) fieldInfo = &fi;
      }
      if (!fieldInfo) {
        throw ModelError(
            loc, "'" + full + "': record " + Library::fullName(v->record) + " has no such field");
      }
      store(full, fieldInfo->second, "", x, full);
    }
    return;
  }
  InstanceArray selected;
  try {
    selected = resolveArrayRef(target, scope);
  } catch (const RuntimeSubscript& rs) {
    assignRuntimeSubscript(rs, target, assigned, scope, alive, loc);
    return;
  }
  if (selected.elems.empty() && selected.dims.empty())
    throw ModelError(loc, "the algorithm assigns '" + key + "', which is not a variable here");
  if (assigned.isArray ? assigned.array.dims != selected.dims : !selected.dims.empty()) {
    throw ModelError(
        loc, "dimension mismatch: '" + key + "' is " + sizeText(selected.dims) +
                 ", the assigned value is " +
                 (assigned.isArray ? sizeText(assigned.array.dims) : std::string("a scalar")));
  }
  std::vector<std::pair<Instance*, Value>> leaves;
  if (assigned.isArray) {
    for (std::size_t k = 0; k < selected.elems.size(); ++k) {
      if (!selected.elems[k]->isBuiltin)
        throw ModelError(loc, "'" + selected.elems[k]->path + "' is not a variable");
      leaves.push_back({selected.elems[k], assigned.array.elems[k]});
    }
  } else {
    Instance* inst = selected.elems[0];
    std::vector<std::pair<std::string, Instance*>> fields;
    if (inst->isBuiltin)
      fields.push_back({"", inst});
    else
      instanceFields(*inst, "", fields);
    for (const auto& [field, leaf] : fields) {
      auto it = value.find(field);
      if (it == value.end())
        throw ModelError(loc, "the assigned value has no field '" + field + "'");
      leaves.push_back({leaf, it->second});
    }
  }
  for (const auto& [leaf, x] : leaves) {
    const Variable& var = model_.variables[leaf->var];
    if (var.variability == lang::Variability::Parameter ||
        var.variability == lang::Variability::Constant) {
      throw ModelError(loc,
                       "an algorithm cannot assign the parameter or constant '" + var.name + "'");
    }
    if (!f.firstAssigned.count(leaf->path)) {
      f.firstAssigned[leaf->path] = loc;
      f.order.push_back(leaf->path);
      f.leafOf[leaf->path] = leaf;
    }
    store(leaf->path, var.type, var.enumName, x, leaf->path);
  }
}

// x[i] := e in a model's algorithm with i known only at run time: every element k becomes
// `if i == k then e else x[k]`, x[k] being its value so far (before the event in a
// when-statement, pre(x[k]) for a discrete variable); an i outside 1..n stops the run.
void Flattener::assignRuntimeSubscript(const RuntimeSubscript& rs, const ComponentRef& target,
                                       const LocalValue& assigned, Scope scope, Ex alive,
                                       const SourceLoc& loc) {
  sym::Graph& g = model_.graph;
  FunctionFrame& f = *frame_;
  // The elements' values so far, for those this algorithm has not assigned yet.
  ComponentRef whole = target;
  for (auto& p : whole.parts) p.subscripts.clear();
  for (Instance* inst : resolveArrayRef(whole, scope).elems) {
    std::vector<std::pair<std::string, Instance*>> leaves;
    if (inst->isBuiltin)
      leaves.push_back({"", inst});
    else
      instanceFields(*inst, "", leaves);
    for (const auto& [field, leaf] : leaves) {
      if (f.env.count(leaf->path)) continue;
      const Variable& var = model_.variables[leaf->var];
      if (var.type == BaseType::Real && var.variability != lang::Variability::Discrete &&
          !f.inWhen) {
        throw ModelError(loc, "'" + target.str() +
                                  " := ...' with a subscript that changes during the simulation "
                                  "assigns one element of the continuous-time variable '" +
                                  leaf->path +
                                  "'; assign the whole array before it in the algorithm, or put "
                                  "the assignment in a when-statement");
      }
      f.env[leaf->path] =
          Value{g.symbol(preSymbol(static_cast<std::size_t>(leaf->var))), var.type, var.enumName};
    }
  }
  const Ex inRange = g.make(Op::And, g.make(Op::Ge, rs.index, g.one()),
                            g.make(Op::Le, rs.index, g.constant(rs.size)));
  const std::string message =
      "the subscript of '" + target.str() + "' is out of range 1.." + std::to_string(rs.size);
  if (f.inWhen) {
    WhenAction check;
    check.kind = WhenAction::Kind::Assert;
    check.value = lor(g, lnot(g, alive), inRange);
    check.message = message;
    check.loc = rs.subscript->loc;
    f.whenChecks.push_back(check);
  } else {
    model_.assertions.push_back(
        {lor(g, lnot(g, alive), inRange), message, rs.subscript->loc, f.where});
  }
  for (int k = 1; k <= rs.size; ++k) {
    const Ex pick = land(g, alive, g.make(Op::Eq, rs.index, g.constant(k)));
    assignLocal(withSubscript(target, rs.subscript, k), assigned, scope, pick, loc);
  }
}

void Flattener::executeAssign(const lang::Statement& st, Scope scope, Ex alive) {
  if (st.lhs->kind == ExprKind::Tuple) {
    ClassDef* fn = nullptr;
    if (st.rhs->kind == ExprKind::Call) {
      fn = calledFunction(st.rhs->ref, scope);
    }
    if (!fn || fn->restriction != lang::Restriction::Function) {
      throw ModelError(st.rhs->loc,
                       "an output list (a, b) := needs a call of a user function on "
                       "the right side");
    }
    std::vector<LocalValue> outs = callFunction(*st.rhs, scope, fn);
    if (st.lhs->args.size() > outs.size()) {
      throw ModelError(st.lhs->loc, "'" + Library::fullName(fn) + "' has " +
                                        std::to_string(outs.size()) + " outputs, the list names " +
                                        std::to_string(st.lhs->args.size()));
    }
    for (std::size_t i = 0; i < st.lhs->args.size(); ++i) {
      const ExprPtr& part = st.lhs->args[i];
      if (!part) continue;
      if (part->kind != ExprKind::Ref) throw ModelError(part->loc, "expected a variable name");
      assignLocal(part->ref, outs[i], scope, alive, st.loc);
    }
    return;
  }
  if (st.lhs->kind != ExprKind::Ref)
    throw ModelError(st.lhs->loc, "the left side of ':=' must be a variable");
  LocalValue value;
  if (mayBeArray(*st.lhs, scope) || mayBeArray(*st.rhs, scope)) {
    ArrayValue a = translateArray(*st.rhs, scope);
    if (a.scalar()) {
      value.fields[""] = a.elems[0];
    } else {
      value.isArray = true;
      value.array = std::move(a);
    }
  } else if (isRecordTarget(st.lhs->ref, scope)) {
    value.fields = recordValue(*st.rhs, scope);
  } else {
    value.fields[""] = translate(*st.rhs, scope);
  }
  assignLocal(st.lhs->ref, value, scope, alive, st.loc);
}

// The values a for-loop runs over: a:b, a:s:b, {v1, v2, ...} or an array, known before
// simulation when they are a range.
std::vector<Value> Flattener::loopValues(const Expr& range, Scope scope) {
  sym::Graph& g = model_.graph;
  auto number = [&](const Expr& x) {
    Value v = translate(x, scope);
    requireNumeric(v, x.loc, "a for-loop range");
    double d = 0;
    if (g.isConst(v.ex, &d)) return d;
    if (!isTimeVarying(v.ex)) return evaluateStructural(v.ex, x.loc, "the for-loop range");
    throw NotUnrollable(x.loc, "a for-loop whose range depends on time-varying values");
  };
  std::vector<Value> values;
  if (range.kind == ExprKind::Range) {
    double start = number(*range.args[0]);
    double step = range.args.size() == 3 ? number(*range.args[1]) : 1.0;
    double stop = number(*range.args.back());
    if (step == 0.0) throw ModelError(range.loc, "the step of the for-loop range is zero");
    bool integer = start == std::floor(start) && step == std::floor(step);
    for (double v = start;
         step > 0 ? v <= stop + 1e-12 * std::fabs(stop) : v >= stop - 1e-12 * std::fabs(stop);
         v += step) {
      values.push_back({g.constant(v), integer ? BaseType::Integer : BaseType::Real, ""});
      if (values.size() > kMaxIterations)
        throw ModelError(range.loc, "the for-loop range has more than 1000000 values");
    }
    return values;
  }
  // {v1, v2, ...}, a function array or any array expression: its elements as they are.
  ArrayValue av = translateArray(range, scope);
  if (av.dims.size() != 1) {
    throw ModelError(range.loc, "a for-loop runs over a range a:b, a:step:b or a vector, found " +
                                    sizeText(av.dims));
  }
  return av.elems;
}

void Flattener::execute(const std::vector<lang::StatementPtr>& body, Scope scope, Ex& alive,
                        Ex* broke) {
  sym::Graph& g = model_.graph;
  FunctionFrame& f = *frame_;
  for (const lang::StatementPtr& stp : body) {
    if (g.isZero(alive)) return;
    const lang::Statement& st = *stp;
    switch (st.kind) {
      case lang::StatementKind::Assign:
        executeAssign(st, scope, alive);
        break;
      case lang::StatementKind::Call: {
        const std::string fn = st.lhs->ref.str();
        if (fn == "assert") {
          if (st.lhs->args.empty()) throw ModelError(st.loc, "assert() needs a condition");
          // In a function run at simulation time, the assert is a condition the program keeps.
          if (program_) {
            compileAssert(st, scope, alive);
            break;
          }
          Value c = inCardinalityContext([&] { return translate(*st.lhs->args[0], scope); });
          requireType(c, BaseType::Boolean, st.lhs->args[0]->loc, "assert()");
          if (!isOne(g, c.ex)) {
            std::string message = "assertion in an algorithm failed";
            if (st.lhs->args.size() > 1 && st.lhs->args[1]->kind == ExprKind::String)
              message = st.lhs->args[1]->text;
            const Expr* level = st.lhs->args.size() > 2 ? st.lhs->args[2].get() : nullptr;
            for (const auto& na : st.lhs->namedArgs) {
              if (na.name == "level") level = na.value.get();
            }
            if (f.inWhen) {
              // In a when-statement: checked at the event, with the branch's values.
              WhenAction check;
              check.kind = WhenAction::Kind::Assert;
              check.value = lor(g, lnot(g, alive), c.ex);
              check.message = message;
              check.loc = st.loc;
              f.whenChecks.push_back(check);
            } else {
              model_.assertions.push_back({lor(g, lnot(g, alive), c.ex), message, st.loc, f.where,
                                           assertionLevelIsWarning(level)});
            }
          }
          break;
        }
        ClassDef* cls = calledFunction(st.lhs->ref, scope);
        if (!cls || cls->restriction != lang::Restriction::Function) {
          throw ModelError(st.loc, "'" + fn +
                                       "(...)' cannot stand alone as a statement here; only "
                                       "user functions and assert() can");
        }
        if (isModelicaError(*cls) && program_) break;
        if (isModelicaError(*cls)) {
          // Modelica.Utilities.Streams.error(message): fails the run where it is reached.
          std::string message = "error() was called";
          if (!st.lhs->args.empty()) message = staticMessage(*st.lhs->args[0]);
          model_.assertions.push_back({lnot(g, alive), message, st.loc, f.where});
          break;
        }
        if (!f.function && !program_) {
          // A call statement of a model's algorithm is kept for what it computes; one with a
          // String input (writing a file, printing) is done for side effects pneumo does not
          // perform, so one whose arguments it cannot translate is skipped with a warning.
          const FunctionInfo& info = functionInfo(cls, st.loc);
          bool stringInput = false;
          for (std::size_t k : info.inputs) stringInput |= info.vars[k].type == BaseType::String;
          if (stringInput) {
            try {
              callFunction(*st.lhs, scope, cls);
            } catch (const ModelError& e) {
              model_.warnings.push_back(
                  {st.loc, "the call of '" + info.name + "' in the algorithm of '" + f.where +
                               "' is skipped: it has String inputs, is called for its side "
                               "effects (files, messages), which pneumo does not perform, and " +
                               e.message()});
            }
            break;
          }
        }
        callFunction(*st.lhs, scope, cls);
        break;
      }
      case lang::StatementKind::If: {
        // In a function compiled to a program, a branch on time-varying values is a jump.
        if (program_ && f.function && !st.conditions.empty()) {
          Value c0 = translate(*st.conditions[0], scope);
          if (!g.isConst(c0.ex) && compileIf(st, scope, alive)) break;
        }
        Ex rest = alive, after = g.zero();
        bool ended = false;  // some branch ended a path (break or return)
        auto branch = [&](const std::vector<lang::StatementPtr>& stmts, Ex guard) {
          Ex a = guard;
          execute(stmts, scope, a, broke);
          if (a != guard) ended = true;
          after = lor(g, after, a);
        };
        for (std::size_t i = 0; i < st.conditions.size(); ++i) {
          Value c = inCardinalityContext([&] { return translate(*st.conditions[i], scope); });
          requireType(c, BaseType::Boolean, st.conditions[i]->loc, "an if-condition");
          branch(st.branches[i], land(g, rest, c.ex));
          rest = land(g, rest, lnot(g, c.ex));
        }
        if (st.branches.size() > st.conditions.size())
          branch(st.branches.back(), rest);
        else
          after = lor(g, after, rest);
        if (ended) alive = after;
        break;
      }
      case lang::StatementKind::For: {
        std::vector<Value> values = loopValues(*st.range, scope);
        const std::string key = f.function ? st.iterator : "for " + st.iterator;
        std::optional<Value> shadowed;
        if (auto it = f.env.find(key); it != f.env.end()) shadowed = it->second;
        Ex broken = g.zero();
        for (const Value& v : values) {
          f.env[key] = v;
          execute(st.branches[0], scope, alive, &broken);
          if (g.isZero(alive)) break;
        }
        alive = lor(g, alive, broken);
        if (shadowed)
          f.env[key] = *shadowed;
        else
          f.env.erase(key);
        break;
      }
      case lang::StatementKind::While: {
        if (program_ && f.function) {
          // In a function compiled to a program: unrolled while the condition is known,
          // else (from its start) a loop of the program.
          const FieldValues env = f.env;
          const std::size_t steps = program_->steps.size();
          const Ex entry = alive;
          try {
            Ex broken = g.zero();
            for (std::size_t n = 0;; ++n) {
              if (n >= kMaxIterations) throw NotUnrollable(st.loc, "a long while-loop");
              Value c = translate(*st.conditions[0], scope);
              requireType(c, BaseType::Boolean, st.conditions[0]->loc, "a while-condition");
              double cv = 0;
              if (!g.isConst(c.ex, &cv)) throw NotUnrollable(st.loc, "a time-varying condition");
              if (cv == 0.0) break;
              execute(st.branches[0], scope, alive, &broken);
              if (g.isZero(alive)) break;
              if (alive != entry) throw NotUnrollable(st.loc, "a time-varying end");
            }
            alive = lor(g, alive, broken);
          } catch (const NotUnrollable&) {
            f.env = env;
            program_->steps.resize(steps);
            alive = entry;
            compileWhile(st, scope, alive);
          }
          break;
        }
        Ex broken = g.zero();
        const Ex entry = alive;
        for (std::size_t n = 0;; ++n) {
          if (n >= kMaxIterations) {
            throw ModelError(st.loc, "the while-loop did not end after 1000000 iterations");
          }
          Value c = translate(*st.conditions[0], scope);
          requireType(c, BaseType::Boolean, st.conditions[0]->loc, "a while-condition");
          double cv = 0;
          if (!g.isConst(c.ex, &cv))
            throw NotUnrollable(st.loc,
                                "a while-loop whose condition depends on time-varying values");
          if (cv == 0.0) break;
          execute(st.branches[0], scope, alive, &broken);
          if (g.isZero(alive)) break;
          // A break or return under a condition not known now: the count of iterations is not.
          if (alive != entry)
            throw NotUnrollable(st.loc, "a while-loop that ends on time-varying values");
        }
        alive = lor(g, alive, broken);
        break;
      }
      case lang::StatementKind::When:
        executeWhen(st, scope, alive);
        break;
      case lang::StatementKind::Break:
        if (!broke) throw ModelError(st.loc, "'break' is only allowed inside a for- or while-loop");
        *broke = lor(g, *broke, alive);
        alive = g.zero();
        return;
      case lang::StatementKind::Return:
        if (!f.function) throw ModelError(st.loc, "'return' is only allowed in a function");
        alive = g.zero();
        return;
    }
  }
}

// An algorithm section of a model: each assigned variable equals its final expression.
void Flattener::addAlgorithm(const std::vector<lang::StatementPtr>& body, Scope scope,
                             std::vector<Equation>& out) {
  FunctionFrame frame;
  frame.where = scope.inst->path;
  // The variables the section assigns anywhere: reading one before its assignment is refused.
  std::function<void(const std::vector<lang::StatementPtr>&)> scan =
      [&](const std::vector<lang::StatementPtr>& stmts) {
        for (const lang::StatementPtr& st : stmts) {
          if (st->kind == lang::StatementKind::Assign) {
            std::vector<const Expr*> targets;
            if (st->lhs->kind == ExprKind::Tuple) {
              for (const ExprPtr& p : st->lhs->args) {
                if (p && p->kind == ExprKind::Ref) targets.push_back(p.get());
              }
            } else {
              targets.push_back(st->lhs.get());
            }
            for (const Expr* t : targets) {
              // x[i] := ... marks every element of x (i is known only when the loop runs).
              insertAssignedPaths(t->ref, scope, frame.targets);
            }
          }
          if (st->kind == lang::StatementKind::When) continue;  // their own frame
          for (const auto& b : st->branches) scan(b);
        }
      };
  scan(body);
  FunctionFrame* saved = frame_;
  frame_ = &frame;
  try {
    Ex alive = model_.graph.one();
    execute(body, scope, alive, nullptr);
  } catch (const NotUnrollable& nu) {
    frame_ = saved;
    throw ModelError(nu.loc, std::string("this algorithm needs ") + nu.what() +
                                 ", which is not supported yet: pneumo executes algorithms "
                                 "symbolically, so loops must end on values known before "
                                 "simulation");
  } catch (...) {
    frame_ = saved;
    throw;
  }
  frame_ = saved;
  for (const std::string& path : frame.order) {
    if (frame.whenAssigned.count(path)) {
      throw ModelError(frame.firstAssigned.at(path),
                       "'" + path +
                           "' is assigned both inside and outside a when-statement "
                           "of this algorithm; assign it in one place");
    }
  }
  for (const std::string& path : frame.order) {
    Instance* leaf = frame.leafOf.at(path);
    out.push_back(Equation{model_.graph.symbol(valueSymbol(static_cast<std::size_t>(leaf->var))),
                           frame.env.at(path).ex, frame.firstAssigned.at(path), scope.inst->path,
                           ""});
  }
}

}  // namespace pneumo::flat::detail
