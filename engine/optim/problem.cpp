#include "engine/optim/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "engine/lang/number_text.h"
#include "engine/optim/optimize.h"
#include "engine/sim/simulate.h"

namespace pneumo::optim {

using lang::ModelError;
using lang::SourceLoc;
using structure::VarRole;
using sym::Ex;
using sym::Op;
using sym::SymbolId;

std::size_t LocalFunctions::workSize() const {
  return std::max({value.workSize(), jacobian.workSize(), hessian.workSize(), std::size_t{1}});
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class Builder {
 public:
  explicit Builder(structure::CompiledModel model, const FitProblemSpec* fit = nullptr)
      : fit_(fit) {
    p_.model = std::move(model);
  }

  Problem run() {
    if (fit_) return runFit();
    const flat::Model& fm = p_.model.flat;
    p_.name = fm.name;
    p_.loc = fm.loc;
    const flat::Optimization& opt = fm.optimization;
    if (!opt.present) {
      throw ModelError(fm.loc, "'" + fm.name +
                                   "' is a model, not an optimization problem; write "
                                   "'optimization Name(objective = ..., finalTime = ...) extends " +
                                   fm.name + "; ... end Name;' and optimise that");
    }
    rejectUnsupported();
    p_.parameters = sim::parameterValues(p_.model, {});
    classifyVariables();
    readHorizon();
    readSettings();
    buildSubstitution();
    buildGroups();
    return std::move(p_);
  }

 private:
  // A fit: the given free parameters and horizon, no objective, the measured variables.
  Problem runFit() {
    const flat::Model& fm = p_.model.flat;
    p_.name = fm.name;
    p_.loc = fm.loc;
    rejectUnsupported();
    p_.parameters = fit_->parameters;
    classifyVariables();
    p_.startTime = fit_->startTime;
    p_.finalTime = fit_->finalTime;
    buildSubstitution();
    buildGroups();
    for (int v : fit_->measuredVar) {
      p_.measuredVar.push_back(v);
      const flat::Variable& var = fm.variables[v];
      addRow(p_.measured, localize(g().symbol(flat::valueSymbol(v))),
             {"measured variable '" + var.name + "'", var.loc}, -kInf, kInf);
    }
    differentiate(p_.measured);
    return std::move(p_);
  }

  sym::Graph& g() { return p_.model.flat.graph; }
  const flat::Model& fm() const { return p_.model.flat; }

  std::string text(Ex e) {
    std::string s = g().toString(e, [this](SymbolId id) { return fm().symbolName(id); });
    if (s.size() > 80) s = s.substr(0, 77) + "...";
    return s;
  }

  // A parameter expression's value with the model's parameter values.
  double parameterValue(Ex e, const SourceLoc& loc, const std::string& what) {
    return fm().graph.evaluate(e, [&](SymbolId s) -> double {
      if (!flat::isVarSymbol(s) || p_.model.varInfo[flat::varOfSymbol(s)].parameter < 0) {
        throw ModelError(loc, what + " must be a parameter expression");
      }
      return p_.parameters[p_.model.varInfo[flat::varOfSymbol(s)].parameter];
    });
  }

  void rejectUnsupported() {
    const flat::Model& f = fm();
    if (!f.whenClauses.empty()) {
      throw ModelError(f.whenClauses.front().loc,
                       "when-equations are not supported by pneumo optimize: the collocation "
                       "needs smooth dynamics; replace the event by a smooth expression");
    }
    if (!f.samples.empty()) {
      throw ModelError(f.samples.front().loc,
                       "sample() is not supported by pneumo optimize (sampled systems have no "
                       "collocation form)");
    }
    if (!p_.model.stateSets.empty()) {
      throw ModelError(f.loc,
                       "pneumo optimize needs a fixed choice of states, but index reduction chose "
                       "them dynamically; "
                       "give one candidate stateSelect = StateSelect.prefer");
    }
    if (!p_.model.initial.freeParameters.empty()) {
      int var = p_.model.parameterVar[p_.model.initial.freeParameters.front()];
      throw ModelError(f.variables[var].loc,
                       "parameter '" + f.variables[var].name +
                           "' has fixed = false; in an optimization "
                           "write free = true to let the optimiser choose it");
    }
  }

  void addFree(int v) {
    const flat::Variable& var = fm().variables[v];
    if (var.structural) {
      throw ModelError(var.loc, "parameter '" + var.name +
                                    "' cannot be free: its value selects equations of the model");
    }
    p_.freeVar.push_back(v);
    p_.freeSlot.push_back(p_.model.varInfo[v].parameter);
  }

  void classifyVariables() {
    const structure::CompiledModel& cm = p_.model;
    p_.n = static_cast<int>(cm.unknownVar.size());
    derivativeOf_.assign(p_.n, -1);
    for (int k = 0; k < p_.n; ++k) {
      if (cm.differential[k]) {
        derivativeOf_[k] = static_cast<int>(p_.differentialUnknown.size());
        p_.differentialUnknown.push_back(k);
      }
    }
    p_.nd = static_cast<int>(p_.differentialUnknown.size());
    for (std::size_t v = 0; v < fm().variables.size(); ++v) {
      const flat::Variable& var = fm().variables[v];
      const structure::VarInfo& info = cm.varInfo[v];
      // A fit replays its inputs from the data; the others keep their values in the bank.
      if (!fit_ && info.role == VarRole::Input && var.type == flat::BaseType::Real) {
        p_.inputVar.push_back(static_cast<int>(v));
        p_.inputSlot.push_back(info.parameter);
      }
      if (!fit_ && var.free) addFree(static_cast<int>(v));
    }
    // A fit's free parameters in the caller's order (its estimates are read in that order).
    if (fit_) {
      for (int v : fit_->freeVar) addFree(v);
    }
    p_.nu = static_cast<int>(p_.inputVar.size());
    p_.np = static_cast<int>(p_.freeVar.size());
  }

  void readHorizon() {
    const flat::Optimization& opt = fm().optimization;
    p_.startTime =
        opt.startTime ? parameterValue(*opt.startTime, opt.startTimeLoc, "startTime") : 0.0;
    p_.freeFinalTime = opt.finalTimeFree;
    SourceLoc loc = opt.finalTimeLoc.file ? opt.finalTimeLoc : fm().loc;
    if (opt.finalTimeFree) {
      if (!opt.finalTimeMin || !opt.finalTimeMax) {
        throw ModelError(loc,
                         "finalTime is free but has no bounds: give both, e.g. finalTime(free = "
                         "true, min = 0.1, max = 10, "
                         "initialGuess = 1)");
      }
      p_.finalTimeMin = parameterValue(*opt.finalTimeMin, loc, "finalTime(min = ...)");
      p_.finalTimeMax = parameterValue(*opt.finalTimeMax, loc, "finalTime(max = ...)");
      if (!(p_.finalTimeMin > p_.startTime) || !(p_.finalTimeMax >= p_.finalTimeMin)) {
        throw ModelError(loc, "finalTime bounds must satisfy startTime < min <= max (startTime = " +
                                  lang::shortNumber(p_.startTime) +
                                  ", min = " + lang::shortNumber(p_.finalTimeMin) +
                                  ", max = " + lang::shortNumber(p_.finalTimeMax) + ")");
      }
      double guess = opt.finalTimeGuess
                         ? parameterValue(*opt.finalTimeGuess, loc, "finalTime(initialGuess = ...)")
                     : opt.finalTime ? parameterValue(*opt.finalTime, loc, "finalTime")
                                     : 0.5 * (p_.finalTimeMin + p_.finalTimeMax);
      p_.finalTime = std::clamp(guess, p_.finalTimeMin, p_.finalTimeMax);
    } else {
      if (!opt.finalTime) {
        throw ModelError(loc,
                         "the optimization needs a final time: finalTime = 1, or finalTime(free = "
                         "true, min = ..., max = ...)");
      }
      p_.finalTime = parameterValue(*opt.finalTime, loc, "finalTime");
      if (!(p_.finalTime > p_.startTime)) {
        throw ModelError(loc, "finalTime (" + lang::shortNumber(p_.finalTime) +
                                  ") must be later than startTime (" +
                                  lang::shortNumber(p_.startTime) + ")");
      }
    }
    if (p_.nu == 0 && p_.np == 0 && !p_.freeFinalTime) {
      throw ModelError(fm().loc, "optimization '" + fm().name +
                                     "' has nothing to optimise: declare an input with bounds "
                                     "(input Real u(min = -1, max = 1);), a parameter with free = "
                                     "true, or a free final time");
    }
    if (!opt.objective && !opt.objectiveIntegrand) {
      throw ModelError(
          fm().loc,
          "optimization '" + fm().name +
              "' has no objective: add objective = ... (at finalTime) or "
              "objectiveIntegrand = ... (integrated over time) to its class modification");
    }
  }

  // annotation(__pneumo(scheme = "radau", order = 3, intervals = 50)): literals only, each once.
  void readSettings() {
    ModelSettings& m = p_.settings;
    std::unordered_set<std::string> seen;
    SourceLoc orderLoc;
    const char* known =
        "the settings are intervals, scheme and order, e.g. __pneumo(intervals = "
        "100, scheme = \"radau\", order = 3)";
    for (const lang::ElementModifier& arg : fm().optimization.settings) {
      std::string key;
      for (const std::string& part : arg.path) key += (key.empty() ? "" : ".") + part;
      if (key != "intervals" && key != "scheme" && key != "order")
        throw ModelError(arg.loc, "annotation __pneumo has no setting '" + key + "'; " + known);
      if (!seen.insert(key).second)
        throw ModelError(arg.loc, "__pneumo(" + key + " = ...) is given twice; keep one");
      if (!arg.mod->args.empty() || !arg.mod->value)
        throw ModelError(arg.loc, "__pneumo(" + key + ") needs a value: " + key + " = ...");
      const lang::Expr& value = *arg.mod->value;
      if (key == "scheme") {
        if (value.kind != lang::ExprKind::String ||
            (value.text != "radau" && value.text != "trapezoidal")) {
          throw ModelError(value.loc,
                           "__pneumo(scheme = ...) takes \"radau\" or \"trapezoidal\", in quotes");
        }
        m.scheme = value.text;
        continue;
      }
      std::optional<double> number = literalNumber(value);
      bool whole = number && std::isfinite(*number) && *number == std::floor(*number);
      if (key == "intervals") {
        if (!whole || *number < 1 || *number > 1e6)
          throw ModelError(
              value.loc,
              "__pneumo(intervals = ...) takes a whole number of mesh intervals from 1 "
              "to 1000000, e.g. intervals = 100");
        m.intervals = static_cast<int>(*number);
      } else {
        if (!whole || *number < 1 || *number > 5)
          throw ModelError(value.loc,
                           "__pneumo(order = ...) takes 1 to 5 Radau collocation points per "
                           "interval, e.g. order = 3");
        m.order = static_cast<int>(*number);
        orderLoc = arg.loc;
      }
    }
    if (m.scheme == "trapezoidal" && m.order) {
      throw ModelError(orderLoc,
                       "__pneumo(order = ...) counts Radau points; the trapezoidal scheme has "
                       "none: remove order or write scheme = \"radau\"");
    }
    if (fm().experiment.interval) {
      if (!(*fm().experiment.interval > 0.0))
        throw ModelError(fm().loc, "annotation(experiment(Interval = " +
                                       lang::shortNumber(*fm().experiment.interval) +
                                       ")) must be positive");
      m.interval = fm().experiment.interval;
    }
  }

  // A number written as a literal, with an optional sign.
  static std::optional<double> literalNumber(const lang::Expr& e) {
    if (e.kind == lang::ExprKind::Number) return e.number;
    if (e.kind == lang::ExprKind::Unary && e.args.size() == 1) {
      std::optional<double> inner = literalNumber(*e.args[0]);
      if (!inner || e.unaryOp == lang::UnaryOp::Not) return std::nullopt;
      return e.unaryOp == lang::UnaryOp::Neg ? -*inner : *inner;
    }
    return std::nullopt;
  }

  // Flat symbols to the compiled DAE's (t, y, y', p), time through tau, relations as literals.
  void buildSubstitution() {
    const structure::CompiledModel& cm = p_.model;
    for (std::size_t v = 0; v < fm().variables.size(); ++v) {
      VarRole role = cm.varInfo[v].role;
      if (role == VarRole::Eliminated || role == VarRole::Alias)
        closed_[flat::valueSymbol(v)] = cm.outputExpr[v];
    }
    Ex tf = g().symbol(flat::kFinalTimeSymbol);
    Ex t0 = g().constant(p_.startTime);
    final_[flat::kTimeSymbol] = g().add(t0, g().mul(g().symbol(kTauSymbol), g().sub(tf, t0)));
    final_[flat::kStartTimeSymbol] = t0;
    final_[flat::kInitialSymbol] = g().zero();
    if (!p_.freeFinalTime) final_[flat::kFinalTimeSymbol] = g().constant(p_.finalTime);
    // Parameters computed from free ones follow them.
    std::unordered_set<SymbolId> freeSyms;
    for (int v : p_.freeVar) freeSyms.insert(flat::valueSymbol(v));
    for (bool changed = true; changed;) {
      changed = false;
      for (int v : cm.parameterVar) {
        const flat::Variable& var = fm().variables[v];
        SymbolId s = flat::valueSymbol(v);
        if (freeSyms.count(s) || !var.binding || final_.count(s)) continue;
        for (SymbolId d : g().symbols(*var.binding)) {
          if (freeSyms.count(d)) {
            freeSyms.insert(s);
            final_[s] = *var.binding;
            changed = true;
            break;
          }
        }
      }
    }
    for (auto& [s, e] : final_) {
      if (flat::isVarSymbol(s)) {
        for (int depth = 0; depth < 100; ++depth) {
          Ex next = g().substitute(e, final_);
          if (next == e) break;
          e = next;
        }
      }
    }
    // Relations in order: an inner relation comes before the one that contains it.
    for (std::size_t k = 0; k < fm().relations.size(); ++k) {
      const flat::Relation& r = fm().relations[k];
      Ex literal = g().make(r.op, close(r.a), close(r.b));
      final_[flat::relationSymbol(k)] = g().substitute(literal, final_);
    }
  }

  Ex close(Ex e) { return g().substitute(e, closed_); }
  // An expression over flat symbols (or the DAE's) in the local symbols.
  Ex localize(Ex e) {
    Ex r = g().substitute(close(e), final_);
    // Relation literals can hold relations of their own: substitute until none is left.
    for (int depth = 0; depth < 50; ++depth) {
      Ex next = g().substitute(r, final_);
      if (next == r) break;
      r = next;
    }
    return r;
  }

  // Local index of a decision symbol, or -1.
  int decisionIndex(SymbolId s) const {
    const structure::CompiledModel& cm = p_.model;
    if (s == flat::kFinalTimeSymbol) return p_.freeFinalTime ? p_.localTf() : -1;
    if (!flat::isVarSymbol(s)) return -1;
    std::size_t v = flat::varOfSymbol(s);
    const structure::VarInfo& info = cm.varInfo[v];
    if (info.role == VarRole::Unknown) {
      if (!flat::isDerSymbol(s)) return p_.localY(info.unknown);
      return derivativeOf_[info.unknown] >= 0 ? p_.localYp(derivativeOf_[info.unknown]) : -1;
    }
    if (flat::isDerSymbol(s)) return -1;
    for (int j = 0; j < p_.nu; ++j) {
      if (p_.inputVar[j] == static_cast<int>(v)) return p_.localU(j);
    }
    for (int j = 0; j < p_.np; ++j) {
      if (p_.freeVar[j] == static_cast<int>(v)) return p_.localP(j);
    }
    return -1;
  }

  sym::InputSlot slot(SymbolId s) const {
    if (s == kTauSymbol) return {kLocalScalars, 0};
    if (s == flat::kFinalTimeSymbol) return {kLocalScalars, 1};
    if (flat::isVarSymbol(s)) {
      const structure::VarInfo& info = p_.model.varInfo[flat::varOfSymbol(s)];
      if (info.role == VarRole::Unknown) {
        return {flat::isDerSymbol(s) ? kLocalYp : kLocalY,
                static_cast<std::uint32_t>(info.unknown)};
      }
      if (info.parameter >= 0 && !flat::isDerSymbol(s))
        return {kLocalParams, static_cast<std::uint32_t>(info.parameter)};
    }
    throw std::logic_error("pneumo internal error: optimisation symbol " + fm().symbolName(s) +
                           " has no slot");
  }

  // Every symbol of a local expression must be one the tapes can read.
  void requireLocal(Ex e, const SourceLoc& loc, const std::string& what) {
    for (SymbolId s : g().symbols(e)) {
      if (s == kTauSymbol || s == flat::kFinalTimeSymbol) continue;
      if (flat::isPreSymbol(s))
        throw ModelError(loc, what + " uses pre(), which pneumo optimize does not support");
      if (flat::isAtStartSymbol(s) || flat::isAtFinalSymbol(s)) {
        throw ModelError(loc,
                         what + " uses " + fm().symbolName(s) +
                             ", which is only allowed in the objective and in point constraints");
      }
      if (!flat::isVarSymbol(s))
        throw ModelError(
            loc, what + " uses " + fm().symbolName(s) + ", which pneumo optimize does not support");
      const structure::VarInfo& info = p_.model.varInfo[flat::varOfSymbol(s)];
      if (flat::isDerSymbol(s) &&
          (info.role != VarRole::Unknown || derivativeOf_[info.unknown] < 0)) {
        throw ModelError(loc, what + " uses " + fm().symbolName(s) +
                                  ", the derivative of a variable that is not a state of the "
                                  "compiled DAE; write the constraint on the states instead");
      }
      if (!flat::isDerSymbol(s) && info.role != VarRole::Unknown && info.parameter < 0) {
        throw ModelError(loc, what + " uses " + fm().symbolName(s) +
                                  ", which has no value during the optimisation");
      }
    }
  }

  // Replace x(finalTime) (or x(startTime)) by x; tells which kinds were present.
  Ex atPoint(Ex e, bool* atStart, bool* atFinal) {
    std::unordered_map<SymbolId, Ex> map;
    for (SymbolId s : g().symbols(e)) {
      if (flat::isAtStartSymbol(s)) {
        *atStart = true;
        map[s] = g().symbol(flat::valueSymbol(s - flat::kAtStartBase));
      } else if (flat::isAtFinalSymbol(s)) {
        *atFinal = true;
        map[s] = g().symbol(flat::valueSymbol(s - flat::kAtFinalBase));
      }
    }
    return map.empty() ? e : g().substitute(e, map);
  }

  void addRow(LocalFunctions& f, Ex e, RowSource source, double lower, double upper) {
    requireLocal(e, source.loc, source.what);
    f.expr.push_back(e);
    f.source.push_back(std::move(source));
    f.lower.push_back(lower);
    f.upper.push_back(upper);
  }

  void addConstraint(LocalFunctions& f, const flat::OptimizationConstraint& c, Ex lhs, Ex rhs) {
    Ex e = localize(g().sub(lhs, rhs));
    std::string what = "constraint '" + text(c.lhs) +
                       (c.op == Op::Eq   ? " = "
                        : c.op == Op::Le ? " <= "
                                         : " >= ") +
                       text(c.rhs) + "'";
    double lower = c.op == Op::Le ? -kInf : 0.0;
    double upper = c.op == Op::Ge ? kInf : 0.0;
    addRow(f, e, {what, c.loc}, lower, upper);
  }

  void buildGroups() {
    const structure::CompiledModel& cm = p_.model;
    const flat::Model& f = fm();
    // DAE residuals.
    for (std::size_t r = 0; r < cm.residualExpr.size(); ++r) {
      const flat::Equation& eq = f.equations[cm.residualOrigin[r]];
      std::string what = "equation '" + text(eq.lhs) + " = " + text(eq.rhs) + "'" +
                         (eq.origin.empty() ? "" : " in " + eq.origin);
      addRow(p_.dae, localize(cm.residualExpr[r]), {what, eq.loc}, 0.0, 0.0);
    }
    // Initial equations and fixed start values hold at the start.
    for (const structure::InitialResidual& ir : cm.initial.residuals) {
      RowSource src;
      if (ir.kind == structure::InitialKind::Equation) {
        const flat::Equation& eq = f.initialEquations[ir.index];
        src = {"initial equation '" + text(eq.lhs) + " = " + text(eq.rhs) + "'", eq.loc};
      } else {
        const flat::Variable& v = f.variables[ir.index];
        src = {"start value of '" + v.name + "' (fixed = true)", v.loc};
      }
      addRow(p_.start, localize(ir.expr), src, 0.0, 0.0);
    }
    // User constraints: at a point when they name x(startTime) or x(finalTime), else along the
    // path.
    for (const flat::OptimizationConstraint& c : f.optimization.constraints) {
      bool atStart = false, atFinal = false;
      Ex lhs = atPoint(c.lhs, &atStart, &atFinal);
      Ex rhs = atPoint(c.rhs, &atStart, &atFinal);
      if (atStart && atFinal) {
        throw ModelError(c.loc,
                         "a constraint can hold at startTime or at finalTime, not both; split it "
                         "or introduce a parameter with free = true");
      }
      addConstraint(atStart ? p_.start : atFinal ? p_.final : p_.path, c, lhs, rhs);
    }
    // Bounds of the optimization's own variables that the compiler eliminated become path
    // constraints.
    for (std::size_t v = 0; v < f.variables.size(); ++v) {
      const flat::Variable& var = f.variables[v];
      VarRole role = cm.varInfo[v].role;
      if ((role != VarRole::Eliminated && role != VarRole::Alias) ||
          var.type != flat::BaseType::Real)
        continue;
      if (!var.min && !var.max) continue;
      // Only the optimization's own variables: the ranges of library types deep inside the
      // components (min = 0 on every pressure) are validity ranges, not design limits.
      if (var.name.find('.') != std::string::npos) continue;
      double lo = var.min ? parameterValue(*var.min, var.loc, "min of " + var.name) : -kInf;
      double hi = var.max ? parameterValue(*var.max, var.loc, "max of " + var.name) : kInf;
      Ex e = localize(g().symbol(flat::valueSymbol(v)));
      if (g().isConst(e)) continue;
      addRow(p_.path, e,
             {"bounds of '" + var.name + "' (min = " + lang::shortNumber(lo) +
                  ", max = " + lang::shortNumber(hi) + ")",
              var.loc},
             lo, hi);
    }
    // Objective terms.
    const flat::Optimization& opt = f.optimization;
    if (opt.objective) {
      bool atStart = false, atFinal = false;
      Ex e = atPoint(*opt.objective, &atStart, &atFinal);
      if (atStart)
        throw ModelError(opt.objectiveLoc,
                         "the objective is evaluated at finalTime; it cannot use x(startTime)");
      addRow(p_.mayer, localize(e), {"objective", opt.objectiveLoc}, -kInf, kInf);
      p_.hasMayer = true;
    }
    if (opt.objectiveIntegrand) {
      bool atStart = false, atFinal = false;
      atPoint(*opt.objectiveIntegrand, &atStart, &atFinal);
      if (atStart || atFinal)
        throw ModelError(opt.integrandLoc,
                         "objectiveIntegrand is integrated over time; it cannot use values at "
                         "startTime or finalTime");
      Ex horizon = g().sub(g().symbol(flat::kFinalTimeSymbol), g().constant(p_.startTime));
      addRow(p_.lagrange, g().mul(horizon, localize(*opt.objectiveIntegrand)),
             {"objectiveIntegrand", opt.integrandLoc}, -kInf, kInf);
      p_.hasLagrange = true;
    }
    // Trajectory columns: every variable that changes in time.
    for (std::size_t v = 0; v < f.variables.size(); ++v) {
      const flat::Variable& var = f.variables[v];
      VarRole role = cm.varInfo[v].role;
      if (var.type == flat::BaseType::String || var.name.empty() || var.name[0] == '$') continue;
      if (role == VarRole::Parameter || role == VarRole::Discrete) continue;
      p_.outputVar.push_back(static_cast<int>(v));
      p_.outputs.expr.push_back(localize(g().symbol(flat::valueSymbol(v))));
    }
    localBounds();
    pathRowsToBounds();
    for (LocalFunctions* grp : {&p_.dae, &p_.path, &p_.start, &p_.final, &p_.mayer, &p_.lagrange})
      differentiate(*grp);
    auto slotOf = [this](SymbolId s) { return slot(s); };
    p_.outputs.value = sym::Tape::lower(g(), p_.outputs.expr, slotOf);
  }

  // A path constraint on one decision variable alone, lower <= a v + b <= upper with a and b
  // parameter expressions, is a bound of v at every point: Ipopt then needs neither a constraint
  // row nor a slack for it (the knee problems' angle and pressure limits: 2400 rows and slacks
  // at 200 intervals). Rows of any other form stay rows.
  void pathRowsToBounds() {
    LocalFunctions kept;
    for (std::size_t r = 0; r < p_.path.size(); ++r) {
      Ex e = p_.path.expr[r];
      const RowSource& source = p_.path.source[r];
      int local = -1;
      SymbolId decision = 0;
      bool affine = true;
      for (SymbolId s : g().symbols(e)) {
        int d = decisionIndex(s);
        bool parameter = d < 0 && flat::isVarSymbol(s) && !flat::isDerSymbol(s) &&
                         p_.model.varInfo[flat::varOfSymbol(s)].parameter >= 0;
        if (d >= 0 && local < 0) {
          local = d;
          decision = s;
        } else if (!parameter) {
          affine = false;
        }
      }
      Ex slope = affine && local >= 0 ? g().diff(e, decision) : e;
      for (SymbolId s : g().symbols(slope)) affine = affine && decisionIndex(s) < 0;
      double a = affine && local >= 0 ? parameterValue(slope, source.loc, source.what) : 0.0;
      if (a == 0.0 || !std::isfinite(a)) {
        kept.expr.push_back(e);
        kept.source.push_back(source);
        kept.lower.push_back(p_.path.lower[r]);
        kept.upper.push_back(p_.path.upper[r]);
        continue;
      }
      Ex offset = g().substitute(e, {{decision, g().constant(0.0)}});
      double b = parameterValue(offset, source.loc, source.what);
      double lo = (p_.path.lower[r] - b) / a, hi = (p_.path.upper[r] - b) / a;
      if (a < 0.0) std::swap(lo, hi);
      p_.localLower[local] = std::max(p_.localLower[local], lo);
      p_.localUpper[local] = std::min(p_.localUpper[local], hi);
      if (p_.localLower[local] > p_.localUpper[local]) {
        throw ModelError(source.loc, source.what + " leaves no value of " + p_.localName[local] +
                                         " within its bounds (" +
                                         lang::shortNumber(p_.localLower[local]) + " > " +
                                         lang::shortNumber(p_.localUpper[local]) +
                                         "); relax the constraint or the variable's min/max");
      }
    }
    p_.path.expr = std::move(kept.expr);
    p_.path.source = std::move(kept.source);
    p_.path.lower = std::move(kept.lower);
    p_.path.upper = std::move(kept.upper);
  }

  void localBounds() {
    const flat::Model& f = fm();
    int nl = p_.numLocal();
    p_.localLower.assign(nl, -kInf);
    p_.localUpper.assign(nl, kInf);
    p_.localNominal.assign(nl, 1.0);
    p_.localName.assign(nl, "");
    auto attr = [&](const std::optional<Ex>& a, const flat::Variable& v, const char* what,
                    double dflt) {
      return a ? parameterValue(*a, v.loc, std::string(what) + " of " + v.name) : dflt;
    };
    auto setVar = [&](int local, const flat::Variable& v) {
      p_.localLower[local] = attr(v.min, v, "min", -kInf);
      p_.localUpper[local] = attr(v.max, v, "max", kInf);
      double nominal = std::fabs(attr(v.nominal, v, "nominal", 1.0));
      p_.localNominal[local] = nominal > 0.0 ? nominal : 1.0;
      p_.localName[local] = v.name;
    };
    double horizon = p_.finalTime - p_.startTime;
    for (int k = 0; k < p_.n; ++k) setVar(p_.localY(k), f.variables[p_.model.unknownVar[k]]);
    for (int d = 0; d < p_.nd; ++d) {
      int k = p_.differentialUnknown[d];
      p_.localNominal[p_.localYp(d)] = p_.localNominal[p_.localY(k)] / horizon;
      p_.localName[p_.localYp(d)] = "der(" + p_.localName[p_.localY(k)] + ")";
    }
    for (int j = 0; j < p_.nu; ++j) setVar(p_.localU(j), f.variables[p_.inputVar[j]]);
    for (int j = 0; j < p_.np; ++j) {
      const flat::Variable& v = f.variables[p_.freeVar[j]];
      setVar(p_.localP(j), v);
      double value = v.initialGuess
                         ? parameterValue(*v.initialGuess, v.loc, "initialGuess of " + v.name)
                         : p_.parameters[p_.freeSlot[j]];
      p_.freeGuess.push_back(value);
      if (!v.nominal && value != 0.0) p_.localNominal[p_.localP(j)] = std::fabs(value);
    }
    if (p_.freeFinalTime) {
      p_.localLower[p_.localTf()] = p_.finalTimeMin;
      p_.localUpper[p_.localTf()] = p_.finalTimeMax;
      p_.localNominal[p_.localTf()] = std::fabs(p_.finalTime);
      p_.localName[p_.localTf()] = "finalTime";
    }
  }

  // Exact first and second derivatives of every row with respect to the local decision variables.
  void differentiate(LocalFunctions& f) {
    std::vector<Ex> jac, hess;
    for (std::size_t r = 0; r < f.expr.size(); ++r) {
      std::vector<std::pair<int, SymbolId>> vars;
      for (SymbolId s : g().symbols(f.expr[r])) {
        int idx = decisionIndex(s);
        if (idx >= 0) vars.push_back({idx, s});
      }
      std::sort(vars.begin(), vars.end());
      for (std::size_t a = 0; a < vars.size(); ++a) {
        Ex d1 = g().diff(f.expr[r], vars[a].second);
        if (g().isZero(d1)) continue;
        f.jacRow.push_back(static_cast<int>(r));
        f.jacVar.push_back(vars[a].first);
        jac.push_back(d1);
        for (std::size_t b = 0; b <= a; ++b) {
          Ex d2 = g().diff(d1, vars[b].second);
          if (g().isZero(d2)) continue;
          f.hessRow.push_back(static_cast<int>(r));
          f.hessVarA.push_back(vars[a].first);
          f.hessVarB.push_back(vars[b].first);
          hess.push_back(d2);
        }
      }
    }
    auto slotOf = [this](SymbolId s) { return slot(s); };
    f.value = sym::Tape::lower(g(), f.expr, slotOf);
    f.jacobian = sym::Tape::lower(g(), jac, slotOf);
    f.hessian = sym::Tape::lower(g(), hess, slotOf);
  }

  Problem p_;
  const FitProblemSpec* fit_ = nullptr;
  std::vector<int> derivativeOf_;
  std::unordered_map<SymbolId, Ex> closed_, final_;
};

}  // namespace

Problem buildProblem(structure::CompiledModel model) { return Builder(std::move(model)).run(); }

Problem buildFitProblem(structure::CompiledModel model, const FitProblemSpec& spec) {
  return Builder(std::move(model), &spec).run();
}

OptimizeOptions withModelSettings(const Problem& problem, OptimizeOptions options) {
  const ModelSettings& m = problem.settings;
  if (options.scheme.empty()) options.scheme = m.scheme.value_or(OptimizeOptions::kDefaultScheme);
  if (options.order == 0) options.order = m.order.value_or(OptimizeOptions::kDefaultOrder);
  if (options.intervals == 0)
    options.intervals = m.intervals.value_or(OptimizeOptions::kDefaultIntervals);
  return options;
}

}  // namespace pneumo::optim
