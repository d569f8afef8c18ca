// Building the initialisation problem (initial_problem.h): its rows (initial equations, fixed
// start values), free and dependent parameters, and the tapes with and without homotopy.
#include "engine/structure/initial_problem.h"

#include <algorithm>
#include <functional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "engine/structure/blt.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/matching.h"
#include "engine/structure/pass_names.h"

namespace pneumo::structure {

namespace {

// Rewrites homotopy(a, b) as lambda a + (1 - lambda) b below the roots.
std::vector<Ex> blendHomotopy(sym::Graph& g, std::span<const Ex> roots, Ex lambda) {
  std::unordered_map<Ex, Ex> image;
  for (Ex x : g.topoOrder(roots)) {
    const sym::Node n = g.node(x);
    Ex r = x;
    if (n.op == sym::Op::Homotopy) {
      Ex a = image.at(n.a), b = image.at(n.b);
      Ex blend = g.add(g.mul(lambda, a), g.mul(g.sub(g.one(), lambda), b));
      // The ends are exact, so a NaN in the expression weighted by zero does no harm.
      r = g.ifElse(g.make(sym::Op::Eq, lambda, g.zero()), b,
                   g.ifElse(g.make(sym::Op::Eq, lambda, g.one()), a, blend));
    } else if (n.op != sym::Op::Const && n.op != sym::Op::Symbol) {
      const int k = sym::arity(n.op);
      const Ex a = image.at(n.a);
      const Ex b = k >= 2 ? image.at(n.b) : 0;
      const Ex c = k >= 3 ? image.at(n.c) : 0;
      if (a != n.a || b != n.b || c != n.c) {
        // Table lookups and calls carry more than their operands.
        if (sym::isTableOp(n.op) || sym::isCallOp(n.op)) {
          throw std::invalid_argument(std::string("homotopy() inside '") + sym::opName(n.op) +
                                      "' cannot be blended by the initialisation");
        }
        r = k == 1 ? g.make(n.op, a) : k == 2 ? g.make(n.op, a, b) : g.ifElse(a, b, c);
      }
    }
    image.emplace(x, r);
  }
  std::vector<Ex> out;
  for (Ex root : roots) out.push_back(image.at(root));
  return out;
}

class Builder {
 public:
  explicit Builder(CompiledModel& cm)
      : cm_(cm), fm_(cm.flat), g_(cm.flat.graph), ip_(cm.initial), n_(cm.pattern.n) {}

  void run() {
    ip_ = InitialProblem{};
    if (static_cast<int>(cm_.residualExpr.size()) != n_) {
      ip_.unsupported =
          "pneumo internal error: the compiled model lacks its residual expressions, so the "
          "initialisation cannot be built";
      ip_.unsupportedLoc = fm_.loc;
      return;
    }
    findFreeParameters();
    findDependentParameters();
    classifyDiscreteEquations();
    std::vector<Ex> rows;
    for (Ex r : cm_.residualExpr) rows.push_back(withParameters(withPre(r)));
    addInitialEquations();
    addFixedStarts();
    for (const InitialResidual& r : ip_.residuals) rows.push_back(r.expr);
    compileTapes(rows);
  }

 private:
  const flat::Variable& variable(int var) const { return fm_.variables[var]; }
  bool isOwnVar(SymbolId s) const {
    return isVarSymbol(s) && varOfSymbol(s) < fm_.variables.size();
  }

  // Real parameters with fixed = false become unknowns of the initialisation.
  void findFreeParameters() {
    freeIndex_.assign(cm_.parameterVar.size(), -1);
    for (std::size_t slot = 0; slot < cm_.parameterVar.size(); ++slot) {
      const flat::Variable& v = variable(cm_.parameterVar[slot]);
      if (v.variability != flat::Variability::Parameter || !v.fixed || *v.fixed) continue;
      if (v.type != flat::BaseType::Real) {
        throw ModelError(v.loc, "parameter '" + v.name +
                                    "' has fixed = false, which only Real parameters may have "
                                    "(the initialisation computes it by Newton's method)");
      }
      if (v.structural) {
        throw ModelError(
            v.loc,
            "parameter '" + v.name +
                "' has fixed = false but selects equations of the model "
                "(a structural parameter), so its value must be known before the initialisation");
      }
      freeIndex_[slot] = static_cast<int>(ip_.freeParameters.size());
      ip_.freeParameters.push_back(static_cast<int>(slot));
    }
  }

  // Parameters bound to expressions of free ones follow them: their symbols are replaced.
  void findDependentParameters() {
    if (ip_.freeParameters.empty()) return;
    std::size_t np = cm_.parameterVar.size();
    std::vector<int> state(np, 0);  // 0 todo, 1 in progress, 2 independent, 3 dependent
    std::vector<Ex> value(np, 0);
    std::function<bool(int)> dependent = [&](int slot) -> bool {
      if (state[slot] >= 2) return state[slot] == 3;
      const flat::Variable& v = variable(cm_.parameterVar[slot]);
      VarRole role = cm_.varInfo[cm_.parameterVar[slot]].role;
      if (freeIndex_[slot] >= 0 || !v.binding || role != VarRole::Parameter) {
        state[slot] = 2;
        return false;
      }
      if (state[slot] == 1)
        throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
      state[slot] = 1;
      bool dep = false;
      std::unordered_map<SymbolId, Ex> map;
      for (SymbolId s : g_.symbols(*v.binding)) {
        if (!isOwnVar(s)) continue;
        int p = cm_.varInfo[varOfSymbol(s)].parameter;
        if (p < 0) continue;
        if (freeIndex_[p] >= 0) {
          dep = true;
        } else if (dependent(p)) {
          dep = true;
          map[s] = value[p];
        }
      }
      if (dep) value[slot] = map.empty() ? *v.binding : g_.substitute(*v.binding, map);
      state[slot] = dep ? 3 : 2;
      return dep;
    };
    for (std::size_t slot = 0; slot < np; ++slot) {
      if (!dependent(static_cast<int>(slot))) continue;
      ip_.dependentSlots.push_back(static_cast<int>(slot));
      ip_.dependentValues.push_back(value[slot]);
      parameterMap_[valueSymbol(cm_.parameterVar[slot])] = value[slot];
    }
  }

  Ex withParameters(Ex e) { return parameterMap_.empty() ? e : g_.substitute(e, parameterMap_); }

  // d/dt of an expression in (t, y, p): the chain rule through the states' derivatives.
  Ex timeDerivative(Ex e, const flat::Equation& eq, int var) {
    Ex d = g_.diff(e, kTimeSymbol);
    for (SymbolId s : g_.symbols(e)) {
      if (!isOwnVar(s)) continue;
      const VarInfo& info = cm_.varInfo[varOfSymbol(s)];
      if (info.role != VarRole::Unknown) continue;
      const flat::Variable& u = variable(static_cast<int>(varOfSymbol(s)));
      if (isDerSymbol(s) || !cm_.differential[info.unknown]) {
        throw ModelError(
            eq.loc,
            "der(" + variable(var).name + ") in an initial equation depends on " +
                (isDerSymbol(s) ? "der(" + u.name + ")"
                                : "the algebraic variable '" + u.name + "'") +
                ", whose derivative is not part of the initialisation; write the initial equation "
                "for a state instead");
      }
      d = g_.add(d, g_.mul(g_.diff(e, s), g_.symbol(derSymbol(varOfSymbol(s)))));
    }
    return d;
  }

  // An initial equation v = e or pre(v) = e (either way round) for a variable v assigned in a
  // when-clause: v, e, and whether e involves only fixed parameters.
  struct DiscreteTarget {
    int var = -1;
    Ex value = 0;
    bool ofParameters = false;
  };
  DiscreteTarget discreteTarget(const flat::Equation& eq) const {
    for (auto [side, other] : {std::pair{eq.lhs, eq.rhs}, std::pair{eq.rhs, eq.lhs}}) {
      const sym::Node& node = g_.node(side);
      if (node.op != sym::Op::Symbol) continue;
      SymbolId s = node.symbol;
      std::size_t var = fm_.variables.size();
      if (flat::isPreSymbol(s)) var = s - flat::kPreBase;
      if (isOwnVar(s) && !isDerSymbol(s)) var = varOfSymbol(s);
      if (var >= fm_.variables.size() || cm_.varInfo[var].role != VarRole::Discrete) continue;
      bool parameters = true;
      for (SymbolId x : g_.symbols(other)) {
        parameters = parameters && isOwnVar(x) && !isDerSymbol(x) &&
                     cm_.varInfo[varOfSymbol(x)].role == VarRole::Parameter &&
                     freeIndex_[cm_.varInfo[varOfSymbol(x)].parameter] < 0;
      }
      return {static_cast<int>(var), other, parameters};
    }
    return {};
  }

  // Modelica 3.6, 8.6: a when-clause that is not active at the initialisation holds v = pre(v),
  // so an initial equation on v (or pre(v)) determines v. A single one of fixed parameters gives
  // v's value before the initialisation (a DiscreteStart); otherwise v is an unknown of the
  // initial system, solved in causal order with the others, and pre(v) reads v.
  void classifyDiscreteEquations() {
    const std::size_t count = fm_.initialEquations.size();
    discreteStart_.assign(count, false);
    discreteIndex_.assign(cm_.parameterVar.size(), -1);
    std::vector<DiscreteTarget> targets(count);
    std::unordered_map<int, int> equationsOf;
    for (std::size_t i = 0; i < count; ++i) {
      targets[i] = discreteTarget(fm_.initialEquations[i]);
      if (targets[i].var >= 0) ++equationsOf[targets[i].var];
    }
    classifyPreStarts(targets);
    for (std::size_t i = 0; i < count; ++i) {
      const DiscreteTarget& t = targets[i];
      if (t.var < 0) continue;
      const int slot = cm_.varInfo[t.var].parameter;
      if (equationsOf[t.var] == 1 && t.ofParameters) {
        ip_.discreteStarts.push_back({slot, t.value, static_cast<int>(i)});
        discreteStart_[i] = true;
      } else if (discreteIndex_[slot] < 0) {
        discreteIndex_[slot] = static_cast<int>(ip_.discreteUnknowns.size());
        ip_.discreteUnknowns.push_back(slot);
        preMap_[flat::preSymbol(static_cast<std::size_t>(t.var))] =
            g_.symbol(valueSymbol(static_cast<std::size_t>(t.var)));
      }
    }
  }
  // pre(v) = e of fixed parameters, once, for a discrete-valued v that an equation computes
  // (PreStart): not a row; the initialisation reads e for pre(v).
  void classifyPreStarts(const std::vector<DiscreteTarget>& targets) {
    std::unordered_map<int, int> equationOf, equationsOf;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      if (targets[i].var >= 0) continue;
      const flat::Equation& eq = fm_.initialEquations[i];
      for (auto [side, other] : {std::pair{eq.lhs, eq.rhs}, std::pair{eq.rhs, eq.lhs}}) {
        const sym::Node& node = g_.node(side);
        if (node.op != sym::Op::Symbol || !flat::isPreSymbol(node.symbol)) continue;
        const std::size_t var = node.symbol - flat::kPreBase;
        if (var >= fm_.variables.size()) continue;
        const flat::Variable& v = fm_.variables[var];
        VarRole role = cm_.varInfo[var].role;
        if (role != VarRole::Unknown && role != VarRole::Alias && role != VarRole::Eliminated)
          continue;
        if (v.type == flat::BaseType::Real && v.variability != flat::Variability::Discrete)
          continue;
        bool parameters = true;
        for (SymbolId x : g_.symbols(other)) {
          parameters = parameters && isOwnVar(x) && !isDerSymbol(x) &&
                       cm_.varInfo[varOfSymbol(x)].role == VarRole::Parameter &&
                       freeIndex_[cm_.varInfo[varOfSymbol(x)].parameter] < 0;
        }
        if (!parameters) continue;
        ++equationsOf[static_cast<int>(var)];
        equationOf[static_cast<int>(var)] = static_cast<int>(i);
        break;
      }
    }
    for (std::size_t i = 0; i < targets.size(); ++i) {
      if (targets[i].var >= 0) continue;
      for (const auto& [var, eq] : equationOf) {
        if (eq != static_cast<int>(i) || equationsOf[var] != 1) continue;
        const flat::Equation& e = fm_.initialEquations[i];
        const sym::Node& lhs = g_.node(e.lhs);
        bool onLeft = lhs.op == sym::Op::Symbol && lhs.symbol == flat::preSymbol(var);
        ip_.preStarts.push_back({var, onLeft ? e.rhs : e.lhs, static_cast<int>(i)});
        discreteStart_[i] = true;
      }
    }
  }
  Ex withPre(Ex e) { return preMap_.empty() ? e : g_.substitute(e, preMap_); }

  // Relations in an initial equation take their literal value at the initial instant.
  Ex literalRelations(Ex e) {
    std::unordered_map<SymbolId, Ex> map;
    for (SymbolId s : g_.symbols(e)) {
      if (!flat::isRelationSymbol(s)) continue;
      const flat::Relation& rel = fm_.relations[s - flat::kRelationBase];
      map[s] = g_.make(rel.op, rel.a, rel.b);
    }
    return map.empty() ? e : g_.substitute(e, map);
  }

  // Initial equations in (t, y, y', p): aliases and eliminated variables substituted.
  void addInitialEquations() {
    for (std::size_t i = 0; i < fm_.initialEquations.size(); ++i) {
      const flat::Equation& eq = fm_.initialEquations[i];
      if (discreteStart_[i]) continue;
      Ex r = literalRelations(g_.sub(eq.lhs, eq.rhs));
      std::unordered_map<SymbolId, Ex> map;
      for (SymbolId s : g_.symbols(r)) {
        if (!isOwnVar(s)) continue;
        int var = static_cast<int>(varOfSymbol(s));
        const VarInfo& info = cm_.varInfo[var];
        bool der = isDerSymbol(s);
        if (info.role == VarRole::Alias || info.role == VarRole::Eliminated) {
          map[s] = der ? timeDerivative(cm_.outputExpr[var], eq, var) : cm_.outputExpr[var];
        } else if (der && info.role != VarRole::Unknown) {
          map[s] =
              g_.zero();  // parameters, inputs and discrete variables do not change continuously
        } else if (der && !cm_.differential[info.unknown]) {
          throw ModelError(
              eq.loc,
              "der(" + variable(var).name + ") in an initial equation: '" + variable(var).name +
                  "' is an algebraic variable, whose derivative is not part of the initialisation");
        }
      }
      ip_.residuals.push_back({withParameters(withPre(map.empty() ? r : g_.substitute(r, map))),
                               InitialKind::Equation, static_cast<int>(i), -1});
    }
  }

  // var = start for every continuous Real variable with fixed = true.
  void addFixedStarts() {
    for (std::size_t var = 0; var < fm_.variables.size(); ++var) {
      const flat::Variable& v = fm_.variables[var];
      VarRole role = cm_.varInfo[var].role;
      if (!v.fixed || !*v.fixed || v.type != flat::BaseType::Real) continue;
      if (role != VarRole::Unknown && role != VarRole::Alias && role != VarRole::Eliminated)
        continue;
      Ex value = cm_.outputExpr[var];
      Ex start = v.start ? *v.start : g_.zero();
      InitialResidual r{withParameters(g_.sub(value, start)), InitialKind::FixedStart,
                        static_cast<int>(var), -1};
      // A state, or plus or minus one: the start value replaces IDA's fixed initial state.
      const sym::Node* node = &g_.node(value);
      if (node->op == sym::Op::Neg) node = &g_.node(node->a);
      if (node->op == sym::Op::Symbol && isOwnVar(node->symbol) && !isDerSymbol(node->symbol)) {
        const VarInfo& info = cm_.varInfo[varOfSymbol(node->symbol)];
        if (info.role == VarRole::Unknown && cm_.differential[info.unknown])
          r.stateUnknown = info.unknown;
      }
      ip_.residuals.push_back(r);
    }
  }

  // System column of a symbol, or -1 for time, known parameters and event symbols.
  int columnOf(SymbolId s) const {
    if (!isOwnVar(s)) return -1;
    const VarInfo& info = cm_.varInfo[varOfSymbol(s)];
    if (info.role == VarRole::Unknown) return isDerSymbol(s) ? n_ + info.unknown : info.unknown;
    if (info.role == VarRole::Parameter && !isDerSymbol(s) && freeIndex_[info.parameter] >= 0) {
      return 2 * n_ + freeIndex_[info.parameter];
    }
    if (info.role == VarRole::Discrete && !isDerSymbol(s) && discreteIndex_[info.parameter] >= 0) {
      return 2 * n_ + static_cast<int>(ip_.freeParameters.size()) + discreteIndex_[info.parameter];
    }
    return -1;
  }
  SymbolId columnSymbol(int col) const {
    if (col < n_) return valueSymbol(cm_.unknownVar[col]);
    if (col < 2 * n_) return derSymbol(cm_.unknownVar[col - n_]);
    return valueSymbol(cm_.parameterVar[ip_.slotOfColumn(n_, col)]);
  }

  // Residual and Jacobian tapes, plain and (with homotopy) blended, on one pattern.
  void compileTapes(const std::vector<Ex>& rows) {
    bool homotopy = false;
    for (Ex x : g_.topoOrder(rows)) homotopy = homotopy || g_.node(x).op == sym::Op::Homotopy;
    std::vector<Ex> blended;
    if (homotopy) {
      try {
        blended = blendHomotopy(g_, rows, g_.symbol(kLambdaSymbol));
      } catch (const std::invalid_argument&) {
        homotopy = false;  // no continuation fallback; Newton on the actual model only
      }
    }
    std::vector<Ex> entries, blendedEntries;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::vector<SymbolId> syms = g_.symbols(rows[r]);
      if (homotopy) {
        std::vector<SymbolId> more = g_.symbols(blended[r]);
        syms.insert(syms.end(), more.begin(), more.end());
      }
      std::vector<int> cols;
      for (SymbolId s : syms) {
        if (int c = columnOf(s); c >= 0) cols.push_back(c);
      }
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      for (int c : cols) {
        Ex d = g_.diff(rows[r], columnSymbol(c));
        Ex db = homotopy ? g_.diff(blended[r], columnSymbol(c)) : d;
        if (g_.isZero(d) && g_.isZero(db)) {
          ip_.readRow.push_back(static_cast<int>(r));
          ip_.readCol.push_back(c);
          continue;
        }
        ip_.entryRow.push_back(static_cast<int>(r));
        ip_.entryCol.push_back(c);
        entries.push_back(d);
        blendedEntries.push_back(db);
      }
    }
    auto slot = [this](SymbolId s) -> sym::InputSlot {
      if (s == kLambdaSymbol) return {kBankScalars, 1};
      return slotOf(cm_, s);
    };
    ip_.residualTape = sym::Tape::lower(g_, rows, slot);
    ip_.jacobianTape = sym::Tape::lower(g_, entries, slot);
    ip_.hasHomotopy = homotopy;
    if (homotopy) {
      ip_.homotopyResidualTape = sym::Tape::lower(g_, blended, slot);
      ip_.homotopyJacobianTape = sym::Tape::lower(g_, blendedEntries, slot);
    }
  }

  CompiledModel& cm_;
  flat::Model& fm_;
  sym::Graph& g_;
  InitialProblem& ip_;
  int n_;
  std::vector<int> freeIndex_;
  std::unordered_map<SymbolId, Ex> parameterMap_;
  // Per discrete-state slot: index in discreteUnknowns, or -1; pre(v) -> v for those.
  std::vector<int> discreteIndex_;
  std::unordered_map<SymbolId, Ex> preMap_;
  // Per initial equation: it is a DiscreteStart, not a row.
  std::vector<bool> discreteStart_;
};

}  // namespace

bool InitialProblem::isDependent(int slot) const {
  return std::find(dependentSlots.begin(), dependentSlots.end(), slot) != dependentSlots.end();
}

void buildInitialProblem(CompiledModel& model) { Builder(model).run(); }

}  // namespace pneumo::structure
