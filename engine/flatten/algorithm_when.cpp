// When-statements of a model's algorithm: each branch executed on its own, its final values the
// branch's when-actions; a later when-statement that assigns the same variables merged into the
// earlier one's when-clause.
#include <functional>

#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

// Every scalar variable an assignment to ref may write: all elements and record fields of the
// whole array (a subscript is known only when the statement runs).
void Flattener::insertAssignedPaths(const ComponentRef& ref, Scope scope,
                                    std::set<std::string>& paths) {
  ComponentRef whole = ref;
  for (auto& p : whole.parts) p.subscripts.clear();
  for (Instance* inst : resolveArrayRef(whole, scope).elems) {
    std::vector<std::pair<std::string, Instance*>> leaves;
    if (inst->isBuiltin)
      leaves.push_back({"", inst});
    else
      instanceFields(*inst, "", leaves);
    for (const auto& l : leaves) paths.insert(l.second->path);
  }
}

// when c then ... elsewhen d then ... end when; in a model's algorithm: each branch executed on
// its own (a variable not yet assigned in it reads its value before the event), its final
// values the branch's when-actions, as a when-equation's.
void Flattener::executeWhen(const lang::Statement& st, Scope scope, Ex alive) {
  sym::Graph& g = model_.graph;
  FunctionFrame& f = *frame_;
  if (f.function) {
    throw ModelError(st.loc, "a when-statement is not allowed in a function ('" + f.function->name +
                                 "'); put it in an algorithm section of a model");
  }
  if (!isOne(g, alive)) {
    throw ModelError(st.loc,
                     "a when-statement cannot be nested in an if-statement or a loop "
                     "whose condition changes during the simulation");
  }
  WhenClause clause;
  clause.loc = st.loc;
  clause.origin = f.where;
  std::set<int> firstAssigned;
  for (std::size_t i = 0; i < st.conditions.size(); ++i) {
    WhenBranch branch;
    branch.loc = st.conditions[i]->loc;
    std::vector<const Expr*> parts;
    if (st.conditions[i]->kind == ExprKind::Array) {
      for (const ExprPtr& p : st.conditions[i]->args) parts.push_back(p.get());
    } else {
      parts.push_back(st.conditions[i].get());
    }
    for (const Expr* p : parts) {
      for (const Value& c : translateArray(*p, scope).elems) {
        requireType(c, BaseType::Boolean, p->loc, "a when-condition");
        branch.conditions.push_back(c.ex);
      }
    }
    // The branch's own frame: what the algorithm computed so far, its targets read as pre().
    FunctionFrame inner = f;
    inner.inWhen = true;
    inner.order.clear();
    inner.whenChecks.clear();
    std::function<void(const std::vector<lang::StatementPtr>&)> mark =
        [&](const std::vector<lang::StatementPtr>& stmts) {
          for (const lang::StatementPtr& s : stmts) {
            if (s->kind == lang::StatementKind::Assign && s->lhs->kind == ExprKind::Ref) {
              insertAssignedPaths(s->lhs->ref, scope, inner.targets);
            }
            for (const auto& b : s->branches) mark(b);
          }
        };
    mark(st.branches[i]);
    frame_ = &inner;
    try {
      Ex a = g.one();
      withoutEvents([&] {
        execute(st.branches[i], scope, a, nullptr);
        return Value{};
      });
    } catch (...) {
      frame_ = &f;
      throw;
    }
    frame_ = &f;
    std::set<int> assigned;
    branch.actions = inner.whenChecks;
    for (const std::string& path : inner.order) {
      Instance* leaf = inner.leafOf.at(path);
      const Value& v = inner.env.at(path);
      checkAssignable(*leaf, v, inner.firstAssigned.at(path));
      WhenAction action;
      action.kind = WhenAction::Kind::Assign;
      action.var = leaf->var;
      action.value = v.ex;
      action.loc = inner.firstAssigned.at(path);
      branch.actions.push_back(action);
      assigned.insert(leaf->var);
      f.whenAssigned.insert(path);
    }
    if (i == 0) {
      firstAssigned = assigned;
    } else if (assigned != firstAssigned) {
      throw ModelError(branch.loc,
                       "each branch of a when-statement must assign the same variables");
    }
    clause.branches.push_back(std::move(branch));
  }
  mergeWhenStatement(std::move(clause), firstAssigned, f);
}

// Modelica 3.6, 11.2.7: when-statements of one algorithm may assign the same variable; they run
// in order, so at an event where both fire the later one's value stands. That is the earlier
// clause with the later one's branches put first (an elsewhen chain takes its first firing
// branch), as long as the later statement assigns every variable the earlier one does.
void Flattener::mergeWhenStatement(WhenClause clause, const std::set<int>& assigned,
                                   FunctionFrame& f) {
  std::set<std::size_t> earlier;
  for (int var : assigned) {
    auto it = f.whenClauseOf.find(var);
    if (it != f.whenClauseOf.end()) earlier.insert(it->second);
  }
  if (earlier.empty()) {
    for (int var : assigned) f.whenClauseOf[var] = model_.whenClauses.size();
    model_.whenClauses.push_back(std::move(clause));
    return;
  }
  const std::size_t target = *earlier.begin();
  WhenClause& before = model_.whenClauses[target];
  if (earlier.size() > 1) {
    throw ModelError(clause.loc,
                     "this when-statement assigns variables of several earlier when-statements "
                     "of the algorithm; merging them is not supported: combine them with "
                     "elsewhen",
                     {{before.loc, "one of the earlier when-statements"}});
  }
  for (const WhenAction& a : before.branches.front().actions) {
    if (a.kind != WhenAction::Kind::Assign || assigned.count(a.var)) continue;
    const std::string& name = model_.variables[a.var].name;
    throw ModelError(clause.loc,
                     "this when-statement assigns a variable of an earlier when-statement of the "
                     "algorithm but not '" +
                         name +
                         "', which that one also assigns; merging "
                         "them is not supported: assign '" +
                         name + "' here too, or use elsewhen",
                     {{before.loc, "the earlier when-statement"}});
  }
  for (WhenBranch& b : before.branches) clause.branches.push_back(std::move(b));
  clause.loc = before.loc;
  before = std::move(clause);
  for (int var : assigned) f.whenClauseOf[var] = target;
}

}  // namespace pneumo::flat::detail
