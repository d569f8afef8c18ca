// Values and sizes needed while the instance tree is built that plain parameter arithmetic does
// not give: parameters declared after the array that needs them (Real y[N]; parameter Integer
// N), size() of arrays not instantiated yet, the sizes of ':' dimensions from bindings that are
// not array constructors (fill(), ranges, other arrays), and reductions over arrays
// (max([size(a, 1); size(b, 1)])).
#include <algorithm>
#include <cmath>

#include "engine/flatten/arrays.h"

namespace pneumo::flat::detail {

std::optional<DeclaredElement> Flattener::declarationOf(ClassDef* cls, const std::string& name,
                                                        int depth) {
  if (!cls || depth > 50) return std::nullopt;
  for (const lang::ComponentClause& clause : cls->components) {
    for (const lang::ComponentDecl& decl : clause.decls) {
      if (decl.name == name) return DeclaredElement{&clause, &decl, cls};
    }
  }
  for (const lang::ExtendsClause& ext : cls->extends) {
    bool builtin = false;
    BaseType t;
    ClassDef* base = resolveClass(ext.base, cls, &builtin, &t);
    while (!builtin && base->isShort)
      base = resolveClass(base->shortBase.typeName, base->parent, &builtin, &t);
    if (builtin) continue;
    if (std::optional<DeclaredElement> d = declarationOf(base, name, depth + 1)) return d;
  }
  return std::nullopt;
}

// The value that element `name` of inst will get: the modification in inst's own declaration,
// then one of inst's extends clauses, then the element's declaration value.
const Expr* Flattener::elementBinding(Instance& inst, const DeclaredElement& d, Scope* where) {
  const std::string& name = d.decl->name;
  Instance* holder = inst.parent && inst.parent->isArray ? inst.parent : &inst;
  if (holder->parent && holder->declaredIn) {
    if (std::optional<DeclaredElement> own = declarationOf(holder->declaredIn, holder->name, 0)) {
      for (const lang::ElementModifier& m : own->decl->mod.args) {
        if (m.path.size() == 1 && m.path[0] == name && m.mod && m.mod->value) {
          *where = Scope{holder->parent, holder->declaredIn};
          return m.mod->value.get();
        }
      }
    }
  }
  if (inst.cls) {
    for (const lang::ExtendsClause& ext : inst.cls->extends) {
      for (const lang::ElementModifier& m : ext.mod.args) {
        if (m.path.size() == 1 && m.path[0] == name && m.mod && m.mod->value) {
          *where = Scope{&inst, inst.cls};
          return m.mod->value.get();
        }
      }
    }
  }
  *where = Scope{&inst, d.owner};
  return d.decl->mod.value.get();
}

// A scalar parameter of the instance that is declared (and so instantiated) later.
std::optional<double> Flattener::laterElementValue(const ComponentRef& ref, Scope scope,
                                                   const std::string& what, int depth) {
  if (!scope.inst || ref.global || ref.parts.size() != 1 || !ref.parts[0].subscripts.empty())
    return std::nullopt;
  std::optional<DeclaredElement> d = declarationOf(scope.inst->cls, ref.parts[0].name, 0);
  if (!d) return std::nullopt;
  const std::string path =
      scope.inst->path.empty() ? d->decl->name : scope.inst->path + "." + d->decl->name;
  if (d->clause->variability != lang::Variability::Parameter &&
      d->clause->variability != lang::Variability::Constant) {
    throw ModelError(ref.loc,
                     what + " must be a parameter expression, but '" + path + "' is a variable");
  }
  if (!d->decl->dims.empty() || !d->clause->dims.empty()) {
    throw ModelError(ref.loc,
                     what + " must be a scalar parameter expression; '" + path + "' is an array");
  }
  Scope where;
  const Expr* value = elementBinding(*scope.inst, *d, &where);
  if (!value)
    throw ModelError(ref.loc, what + " depends on parameter '" + path + "', which has no value");
  laterDimensionParams_.push_back({scope.inst, d->decl->name});
  return instantiationValue(*value, where, what, depth + 1);
}

// The sizes of an expression's value, where they can be known before the variables exist.
std::optional<std::vector<int>> Flattener::instantiationShape(const Expr& e, Scope scope,
                                                              const std::string& what, int depth) {
  if (depth > 100) throw ModelError(e.loc, what + " depends on itself");
  auto count = [&](const Expr& x) {
    double n = instantiationValue(x, scope, what, depth + 1);
    if (n != std::floor(n) || n < 0)
      throw ModelError(x.loc, what + " must be a non-negative Integer, found " + formatNumber(n));
    return static_cast<int>(n);
  };
  switch (e.kind) {
    case ExprKind::Number:
    case ExprKind::Bool:
    case ExprKind::String:
      return std::vector<int>{};
    case ExprKind::Array: {
      if (!e.iterators.empty()) {
        // {body for i in range}: the sizes of the ranges (the last iterator first), then the
        // body's, with each iterator at its first value.
        std::vector<int> dims;
        std::size_t mark = bindings_.size();
        for (std::size_t k = e.iterators.size(); k-- > 0;) {
          const Expr& range = *e.iterators[k].range;
          std::optional<std::vector<int>> n = instantiationShape(range, scope, what, depth + 1);
          if (!n || n->size() != 1 || range.kind != ExprKind::Range) {
            bindings_.resize(mark);
            return std::nullopt;
          }
          dims.push_back((*n)[0]);
          double first = instantiationValue(*range.args[0], scope, what, depth + 1);
          bindings_.push_back(
              {e.iterators[k].name, Value{model_.graph.constant(first), BaseType::Integer, ""}});
        }
        std::optional<std::vector<int>> body =
            instantiationShape(*e.args[0], scope, what, depth + 1);
        bindings_.resize(mark);
        if (!body) return std::nullopt;
        dims.insert(dims.end(), body->begin(), body->end());
        return dims;
      }
      std::vector<int> dims = {static_cast<int>(e.args.size())};
      if (!e.args.empty()) {
        std::optional<std::vector<int>> inner =
            instantiationShape(*e.args[0], scope, what, depth + 1);
        if (!inner) return std::nullopt;
        dims.insert(dims.end(), inner->begin(), inner->end());
      }
      return dims;
    }
    case ExprKind::Matrix: {
      int rows = 0, cols = -1;
      for (const auto& row : e.rows) {
        int height = -1, width = 0;
        for (const ExprPtr& x : row) {
          std::optional<std::vector<int>> s = instantiationShape(*x, scope, what, depth + 1);
          if (!s || s->size() > 2) return std::nullopt;
          while (s->size() < 2) s->push_back(1);
          if (height >= 0 && (*s)[0] != height) return std::nullopt;
          height = (*s)[0];
          width += (*s)[1];
        }
        if (cols >= 0 && width != cols) return std::nullopt;
        cols = width;
        rows += std::max(height, 0);
      }
      return std::vector<int>{rows, std::max(cols, 0)};
    }
    case ExprKind::Range: {
      double start = instantiationValue(*e.args[0], scope, what, depth + 1);
      double step = e.args.size() == 3 ? instantiationValue(*e.args[1], scope, what, depth + 1) : 1;
      double stop = instantiationValue(*e.args.back(), scope, what, depth + 1);
      if (step == 0) throw ModelError(e.loc, "the step of a range cannot be zero");
      double span = (stop - start) / step;
      return std::vector<int>{span < 0 ? 0 : static_cast<int>(std::floor(span + 1e-9)) + 1};
    }
    case ExprKind::Unary:
      return instantiationShape(*e.args[0], scope, what, depth + 1);
    case ExprKind::Binary: {
      std::optional<std::vector<int>> a = instantiationShape(*e.args[0], scope, what, depth + 1);
      std::optional<std::vector<int>> b = instantiationShape(*e.args[1], scope, what, depth + 1);
      if (!a || !b) return std::nullopt;
      if (a->empty()) return b;
      if (b->empty() || *a == *b) return a;
      return std::nullopt;
    }
    case ExprKind::If:
      // The branch the (parameter) conditions select.
      for (std::size_t i = 0; i < e.conditions.size(); ++i) {
        if (instantiationValue(*e.conditions[i], scope, what, depth + 1) != 0.0)
          return instantiationShape(*e.values[i], scope, what, depth + 1);
      }
      return instantiationShape(*e.values.back(), scope, what, depth + 1);
    case ExprKind::Call: {
      const std::string fn = e.ref.str();
      if ((fn == "fill" && !e.args.empty()) || fn == "zeros" || fn == "ones") {
        std::vector<int> dims;
        for (std::size_t i = fn == "fill" ? 1 : 0; i < e.args.size(); ++i)
          dims.push_back(count(*e.args[i]));
        if (fn == "fill") {
          std::optional<std::vector<int>> s =
              instantiationShape(*e.args[0], scope, what, depth + 1);
          if (!s) return std::nullopt;
          dims.insert(dims.end(), s->begin(), s->end());
        }
        return dims;
      }
      if (fn == "identity" && e.args.size() == 1) {
        int n = count(*e.args[0]);
        return std::vector<int>{n, n};
      }
      if (fn == "linspace" && e.args.size() == 3) return std::vector<int>{count(*e.args[2])};
      if ((fn == "vector" || fn == "matrix" || fn == "transpose") && e.args.size() == 1) {
        std::optional<std::vector<int>> s = instantiationShape(*e.args[0], scope, what, depth + 1);
        if (!s) return std::nullopt;
        int n = 1;
        for (int d : *s) n *= d;
        if (fn == "vector") return std::vector<int>{n};
        while (s->size() < 2) s->push_back(1);
        if (fn == "transpose") return std::vector<int>{(*s)[1], (*s)[0]};
        return std::vector<int>{(*s)[0], (*s)[1]};
      }
      if (fn == "size" && e.args.size() == 1 && e.args[0]->kind == ExprKind::Ref) {
        std::optional<std::vector<int>> s = instantiationShape(*e.args[0], scope, what, depth + 1);
        if (!s) return std::nullopt;
        return std::vector<int>{static_cast<int>(s->size())};
      }
      if (fn == "size" || fn == "sum" || fn == "product" || fn == "min" || fn == "max" ||
          fn == "integer" || fn == "div" || fn == "mod" || fn == "abs" || fn == "sqrt")
        return std::vector<int>{};
      return std::nullopt;
    }
    case ExprKind::Ref: {
      if (boundName(e.ref)) return std::vector<int>{};
      const ComponentRef& ref = e.ref;
      if (!scope.inst || ref.global) return std::nullopt;
      if (Instance* inst = scope.inst->find(ref.parts[0].name)) {
        if (ref.parts.size() != 1) return std::nullopt;
        if (!inst->isArray) return std::vector<int>{};
        const auto& subs = ref.parts[0].subscripts;
        if (subs.empty()) return inst->dims;
        for (const ExprPtr& s : subs) {
          if (s->kind == ExprKind::Colon || s->kind == ExprKind::Range) return std::nullopt;
        }
        return subs.size() == inst->dims.size()
                   ? std::optional<std::vector<int>>(std::vector<int>{})
                   : std::nullopt;
      }
      if (ref.parts.size() != 1 || !ref.parts[0].subscripts.empty()) return std::nullopt;
      std::optional<DeclaredElement> d = declarationOf(scope.inst->cls, ref.parts[0].name, 0);
      if (!d) return std::nullopt;
      // Declared later in the class: its declared sizes, ':' from the value it will get.
      std::vector<ExprPtr> exprs = d->decl->dims;
      exprs.insert(exprs.end(), d->clause->dims.begin(), d->clause->dims.end());
      if (exprs.empty()) return std::vector<int>{};
      std::optional<std::vector<int>> fromValue;
      bool valueTried = false;
      std::vector<int> dims;
      for (std::size_t k = 0; k < exprs.size(); ++k) {
        if (exprs[k]->kind != ExprKind::Colon) {
          dims.push_back(static_cast<int>(
              instantiationValue(*exprs[k], Scope{scope.inst, d->owner}, what, depth + 1)));
          continue;
        }
        if (!valueTried) {
          valueTried = true;
          Scope where;
          if (const Expr* value = elementBinding(*scope.inst, *d, &where))
            fromValue = instantiationShape(*value, where, what, depth + 1);
        }
        if (!fromValue || fromValue->size() != exprs.size()) return std::nullopt;
        dims.push_back((*fromValue)[k]);
      }
      return dims;
    }
    default:
      return std::nullopt;
  }
}

// The elements of an array known at instantiation (for max(), min(), sum() and product() of
// sizes), in row-major order.
std::vector<double> Flattener::instantiationElements(const Expr& e, Scope scope,
                                                     const std::string& what, int depth) {
  if (depth > 100) throw ModelError(e.loc, what + " depends on itself");
  std::vector<double> out;
  auto append = [&](const Expr& x) {
    std::vector<double> part = instantiationElements(x, scope, what, depth + 1);
    out.insert(out.end(), part.begin(), part.end());
  };
  if (e.kind == ExprKind::Array && e.iterators.empty()) {
    for (const ExprPtr& a : e.args) append(*a);
    return out;
  }
  if (e.kind == ExprKind::Matrix) {
    for (const auto& row : e.rows)
      for (const ExprPtr& x : row) append(*x);
    return out;
  }
  if (e.kind == ExprKind::Range) {
    std::optional<std::vector<int>> n = instantiationShape(e, scope, what, depth + 1);
    double start = instantiationValue(*e.args[0], scope, what, depth + 1);
    double step = e.args.size() == 3 ? instantiationValue(*e.args[1], scope, what, depth + 1) : 1;
    for (int k = 0; k < (*n)[0]; ++k) out.push_back(start + k * step);
    return out;
  }
  if (e.kind == ExprKind::Call && e.ref.str() == "size" && e.args.size() == 1) {
    std::optional<std::vector<int>> s = instantiationShape(*e.args[0], scope, what, depth + 1);
    if (!s)
      throw ModelError(e.loc, what + ": the size of '" + e.args[0]->ref.str() +
                                  "' is not known when the model is translated");
    for (int d : *s) out.push_back(d);
    return out;
  }
  if (e.kind == ExprKind::Ref && scope.inst && !e.ref.global && e.ref.parts.size() == 1 &&
      e.ref.parts[0].subscripts.empty()) {
    Instance* inst = scope.inst->find(e.ref.parts[0].name);
    if (inst && inst->isArray) {
      // An array parameter: its binding, given whole to the array and split over its elements.
      if (inst->children.empty()) return out;
      const Mod& m = inst->children[0]->mod;
      if (!m.value)
        throw ModelError(e.loc, what + " depends on '" + inst->path + "', which has no value");
      if (!m.pick.empty()) return instantiationElements(*m.value, m.scope, what, depth + 1);
      for (const auto& child : inst->children)
        out.push_back(instantiationValue(*child->mod.value, child->mod.scope, what, depth + 1));
      return out;
    }
    if (!inst) {
      if (std::optional<DeclaredElement> d = declarationOf(scope.inst->cls, e.ref.parts[0].name, 0);
          d && (!d->decl->dims.empty() || !d->clause->dims.empty())) {
        Scope where;
        const Expr* value = elementBinding(*scope.inst, *d, &where);
        if (!value)
          throw ModelError(e.loc, what + " depends on '" + d->decl->name + "', which has no value");
        return instantiationElements(*value, where, what, depth + 1);
      }
    }
  }
  out.push_back(instantiationValue(e, scope, what, depth + 1));
  return out;
}

}  // namespace pneumo::flat::detail
