// Record values of functions and models: the scalar fields of a record class and of a record
// instance, the array fields of a function's record variables, record-valued expressions
// (variables, constructors, calls), equations whose sides are records or output lists, and the
// binding of a record component as modifiers of its fields.
#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

// The scalar fields of a record class (with the records it extends and nested records).
void Flattener::recordFields(ClassDef* rec, const std::string& prefix,
                             std::vector<std::pair<std::string, BaseType>>& out) {
  for (const lang::ExtendsClause& ext : rec->extends) {
    bool builtin = false;
    BaseType t;
    ClassDef* base = resolveClass(ext.base, rec, &builtin, &t);
    if (!builtin) recordFields(base, prefix, out);
  }
  for (const lang::ComponentClause& clause : rec->components) {
    if (clause.variability == lang::Variability::Constant || clause.isProtected) continue;
    for (const lang::ComponentDecl& decl : clause.decls) {
      BaseType t = BaseType::Real;
      std::string enumName;
      ClassDef* sub = resolveValueType(clause.typeName, rec, &t, &enumName);
      // An array field is its elements, "c[1]", "c[2]", ... (its size known here).
      std::vector<ExprPtr> dims = decl.dims;
      dims.insert(dims.end(), clause.dims.begin(), clause.dims.end());
      std::vector<std::string> names;
      if (dims.empty()) {
        names.push_back(prefix + decl.name);
      } else {
        for (const std::vector<int>& idx : allIndices(recordFieldDims(dims, rec, decl.name)))
          names.push_back(prefix + decl.name + indexText(idx));
      }
      for (const std::string& name : names) {
        if (sub)
          recordFields(sub, name + ".", out);
        else
          out.push_back({name, t});
      }
    }
  }
}

// The sizes of an array field of record rec, which must be known before simulation.
std::vector<int> Flattener::recordFieldDims(const std::vector<ExprPtr>& dims, ClassDef* rec,
                                            const std::string& field) {
  std::vector<int> out;
  for (const ExprPtr& e : dims) {
    const std::string what =
        "the size of field '" + field + "' of record " + Library::fullName(rec);
    if (e->kind == ExprKind::Colon) {
      throw ModelError(e->loc, what +
                                   " is ':'; a record used in a function needs the sizes of "
                                   "its array fields, e.g. Real " +
                                   field + "[3]");
    }
    Value n = translate(*e, Scope{nullptr, rec});
    requireNumeric(n, e->loc, what);
    double x = 0;
    if (!model_.graph.isConst(n.ex, &x)) x = evaluateStructural(n.ex, e->loc, what);
    if (x != std::floor(x) || x < 0)
      throw ModelError(e->loc, what + " must be a non-negative Integer, found " + formatNumber(x));
    out.push_back(static_cast<int>(x));
  }
  return out;
}

// The scalar variables below a record instance of the model, by dotted suffix.
void Flattener::instanceFields(Instance& inst, const std::string& prefix,
                               std::vector<std::pair<std::string, Instance*>>& out) {
  for (auto& child : inst.children) {
    if (child->isBuiltin)
      out.push_back({prefix + child->name, child.get()});
    else if (child->isArray)
      instanceFields(*child, prefix, out);  // its elements are named c[1], c[2], ...
    else
      instanceFields(*child, prefix + child->name + ".", out);
  }
}

// The array fields of record variable v ("c[1]", "c[2]" among its fields) as arrays of the
// function, "v.c" of the fields' sizes.
void Flattener::addFieldArrays(FunctionInfo& info, const FunctionVar& v) {
  std::map<std::string, std::pair<std::vector<int>, BaseType>> arrays;
  for (const auto& [field, t] : v.fields) {
    const std::size_t open = field.rfind('[');
    if (open == std::string::npos || field.back() != ']') continue;
    if (field.find('.', open) != std::string::npos) continue;  // an element of an array of records
    std::vector<int> idx;
    std::size_t at = open + 1;
    while (at < field.size()) {
      std::size_t end = field.find_first_of(",]", at);
      idx.push_back(std::stoi(field.substr(at, end - at)));
      at = end + 1;
    }
    auto& [dims, type] = arrays[field.substr(0, open)];
    type = t;
    if (dims.size() < idx.size()) dims.resize(idx.size(), 0);
    for (std::size_t d = 0; d < idx.size(); ++d) dims[d] = std::max(dims[d], idx[d]);
  }
  for (const auto& [path, shape] : arrays) {
    FieldArray a;
    a.var = v;
    a.var.name = v.name + "." + path;
    a.var.record = nullptr;
    a.var.fields.clear();
    a.var.binding = nullptr;
    a.var.type = shape.second;
    a.var.enumName.clear();
    a.var.dims.clear();
    for (int d : shape.first) {
      auto n = std::make_shared<Expr>();
      n->kind = ExprKind::Number;
      n->number = d;
      n->isInteger = true;
      n->loc = v.loc;
      a.var.dims.push_back(n);
    }
    a.dims = shape.first;
    info.fieldArrays.push_back(std::move(a));
  }
}

// A record-valued expression: a record variable, a record constructor or a function call.
FieldValues Flattener::recordValue(const Expr& e, Scope scope) {
  if (e.kind == ExprKind::Ref) {
    const std::string key = joined(e.ref);
    if (frame_ && frame_->function && !scope.inst &&
        frame_->function->classes.count(scope.lexical)) {
      if (const FunctionVar* v = frame_->function->find(e.ref.parts[0].name); v && v->record) {
        std::string sub = joined(e.ref, 1);
        FieldValues out;
        for (const auto& [field, t] : v->fields) {
          if (!sub.empty() && field.rfind(sub + ".", 0) != 0) continue;
          std::string rest = sub.empty() ? field : field.substr(sub.size() + 1);
          auto it = frame_->env.find(v->name + "." + field);
          if (it == frame_->env.end()) {
            throw ModelError(e.loc, "'" + v->name + "." + field + "' of '" +
                                        frame_->function->name + "' is used before it is assigned");
          }
          out[rest] = it->second;
        }
        if (out.empty()) throw ModelError(e.loc, "'" + key + "' is not a record");
        return out;
      }
    }
    std::size_t consumed = 0;
    Instance* inst = resolveInstance(e.ref, scope, &consumed);
    if (inst && !inst->isBuiltin && consumed == e.ref.parts.size()) {
      std::vector<std::pair<std::string, Instance*>> leaves;
      instanceFields(*inst, "", leaves);
      FieldValues out;
      for (const auto& [field, leaf] : leaves) {
        if (model_.variables[leaf->var].type != BaseType::String)
          out[field] = leafValue(*leaf, e.loc);
      }
      return out;
    }
    throw ModelError(e.loc, "'" + key + "' is not a record; a record value is expected here");
  }
  if (e.kind == ExprKind::Call) {
    ClassDef* cls = calledFunction(e.ref, scope);
    if (cls && (cls->restriction == lang::Restriction::Record ||
                cls->restriction == lang::Restriction::Function)) {
      std::vector<LocalValue> outs = callFunction(e, scope, cls);
      if (outs.empty()) throw ModelError(e.loc, "'" + e.ref.str() + "' has no output");
      if (outs[0].isArray)
        throw ModelError(e.loc, "'" + e.ref.str() + "' gives an array, not a record");
      return outs[0].fields;
    }
  }
  throw ModelError(e.loc,
                   "expected a record value (a record variable, a record constructor "
                   "R(...) or a function returning a record)");
}

// (a, b) = f(x), and record = record: one equation per output or field. False when eq is a
// plain scalar equation.
bool Flattener::addRecordEquation(const lang::Equation& eq, Scope scope,
                                  std::vector<Equation>& out) {
  if (!eq.lhs || !eq.rhs) return false;
  const std::string origin = scope.inst ? scope.inst->path : "";
  auto equate = [&](const FieldValues& l, const FieldValues& r, const SourceLoc& loc) {
    for (const auto& [field, v] : l) {
      auto it = r.find(field);
      if (it == r.end()) {
        throw ModelError(loc, "the right side has no field '" + field +
                                  "' that the left side has; both sides must be the same record");
      }
      out.push_back(Equation{v.ex, it->second.ex, loc, origin, ""});
    }
    if (r.size() != l.size())
      throw ModelError(loc, "the two sides are records with different fields");
  };
  if (eq.lhs->kind == ExprKind::Tuple) {
    ClassDef* fn = nullptr;
    if (eq.rhs->kind == ExprKind::Call) {
      fn = calledFunction(eq.rhs->ref, scope);
    }
    if (!fn || fn->restriction != lang::Restriction::Function) {
      throw ModelError(eq.rhs->loc,
                       "an output list (a, b) needs a call of a user function on the "
                       "right side");
    }
    std::vector<LocalValue> outs = callFunction(*eq.rhs, scope, fn);
    if (eq.lhs->args.size() > outs.size()) {
      throw ModelError(eq.lhs->loc, "'" + Library::fullName(fn) + "' has " +
                                        std::to_string(outs.size()) + " outputs, the list names " +
                                        std::to_string(eq.lhs->args.size()));
    }
    for (std::size_t i = 0; i < eq.lhs->args.size(); ++i) {
      const ExprPtr& part = eq.lhs->args[i];
      if (!part) continue;
      if (outs[i].isArray) {
        // An array output: one equation per element.
        ArrayValue l = translateArray(*part, scope);
        if (l.dims != outs[i].array.dims) {
          throw ModelError(part->loc, "dimension mismatch: '" + Library::fullName(fn) +
                                          "' gives output " + std::to_string(i + 1) + " as " +
                                          sizeText(outs[i].array.dims) + ", the left side is " +
                                          sizeText(l.dims));
        }
        for (std::size_t k = 0; k < l.elems.size(); ++k)
          out.push_back(Equation{l.elems[k].ex, outs[i].array.elems[k].ex, eq.loc, origin, ""});
      } else if (outs[i].fields.count("")) {
        Value l = translate(*part, scope);
        out.push_back(Equation{l.ex, outs[i].fields.at("").ex, eq.loc, origin, ""});
      } else {
        equate(recordValue(*part, scope), outs[i].fields, eq.loc);
      }
    }
    return true;
  }
  if (eq.lhs->kind != ExprKind::Ref) return false;
  std::size_t consumed = 0;
  Instance* inst = resolveInstance(eq.lhs->ref, scope, &consumed);
  if (!inst || inst->isBuiltin || consumed != eq.lhs->ref.parts.size() || !inst->cls ||
      inst->cls->restriction != lang::Restriction::Record) {
    return false;
  }
  equate(recordValue(*eq.lhs, scope), recordValue(*eq.rhs, scope), eq.loc);
  return true;
}

// The binding of a record component, R r = R(a, b = 2), R r = other or R r = f(x), as modifiers of
// its fields (r(a = a, b = 2)), so that each field stays a parameter or variable of its own. The
// constructor of another record with the same fields (R r = R2()) also gives the defaults of R2's
// inputs that the call leaves out, read where R2 declares them.
void Flattener::recordBindingToFields(ClassDef* rec, Mod& mod, Instance* recordInst) {
  const Expr& value = *mod.value;
  std::vector<std::pair<std::string, ExprPtr>> fields;
  std::map<std::string, Scope> defaultScopes;
  // The record's top-level fields that a whole-record value sets: all but the final ones with
  // a declaration (computed from the others), as in the other record.
  auto topFields = [&] {
    std::set<std::string> top, finals;
    std::function<void(ClassDef*, int)> collect = [&](ClassDef* c, int depth) {
      if (depth > 50) return;
      for (const lang::ExtendsClause& ext : c->extends) {
        bool builtin = false;
        BaseType t;
        ClassDef* base = resolveClass(ext.base, c, &builtin, &t);
        if (!builtin) collect(base, depth + 1);
      }
      for (const lang::ComponentClause& clause : c->components) {
        if (clause.variability == lang::Variability::Constant || clause.isProtected) continue;
        for (const lang::ComponentDecl& decl : clause.decls) {
          top.insert(decl.name);
          if (clause.isFinal && decl.mod.value) finals.insert(decl.name);
        }
      }
    };
    collect(rec, 0);
    for (const std::string& f : finals) top.erase(f);
    return top;
  };
  if (value.kind == ExprKind::Call) {
    ClassDef* ctor = lookupClass(value.ref, mod.scope);
    if (ctor && ctor->restriction == lang::Restriction::Record) {
      const FunctionInfo& info = functionInfo(ctor, value.loc);
      if (value.args.size() > info.inputs.size()) {
        throw ModelError(value.loc, "record constructor '" + info.name + "' takes " +
                                        std::to_string(info.inputs.size()) + " inputs (" +
                                        names(info, info.inputs) + "), found " +
                                        std::to_string(value.args.size()));
      }
      for (std::size_t i = 0; i < value.args.size(); ++i)
        fields.push_back({info.vars[info.inputs[i]].name, value.args[i]});
      for (const lang::NamedArg& na : value.namedArgs) {
        if (!info.find(na.name)) {
          throw ModelError(na.value->loc, "record constructor '" + info.name + "' has no input '" +
                                              na.name +
                                              "'; its inputs are: " + names(info, info.inputs));
        }
        fields.push_back({na.name, na.value});
      }
      if (ctor != rec) {
        std::set<std::string> given;
        for (const auto& f : fields) given.insert(f.first);
        for (std::size_t i : info.inputs) {
          const FunctionVar& in = info.vars[i];
          if (given.count(in.name) || !in.binding) continue;
          fields.push_back({in.name, in.binding});
          defaultScopes[in.name] = Scope{recordInst, in.declaredIn ? in.declaredIn : ctor};
        }
      }
    } else if (ctor && ctor->restriction == lang::Restriction::Function) {
      // R r = f(x): each field the call's field (a Call whose text names the field of its
      // first output, see selectedOutput), so a parameter's fields stay parameters.
      for (const std::string& f : topFields()) {
        auto e = std::make_shared<Expr>(value);
        e->text = value.text.empty() ? f : value.text + "." + f;
        fields.push_back({f, e});
      }
    }
  } else if (value.kind == ExprKind::Ref) {
    for (const std::string& f : topFields()) {
      auto e = std::make_shared<Expr>(value);
      e->ref.parts.push_back({f, {}});
      fields.push_back({f, e});
    }
  }
  if (fields.empty() &&
      !(value.kind == ExprKind::Call && value.args.empty() && value.namedArgs.empty())) {
    throw ModelError(value.loc,
                     "the value of a record component must be a record constructor "
                     "call, another record or a function returning a record; give its "
                     "fields as modifiers instead");
  }
  for (const auto& [field, e] : fields) {
    if (mod.sub.count(field) && mod.sub[field].value) continue;  // r(a = 1) = R(...): a = 1 wins
    Mod& m = mod.sub[field];
    m.value = e;
    auto own = defaultScopes.find(field);
    m.scope = own == defaultScopes.end() ? mod.scope : own->second;
    m.loc = e->loc;
    if (!mod.subLoc.count(field)) mod.subLoc[field] = e->loc;
  }
  mod.value = nullptr;
}

}  // namespace pneumo::flat::detail
