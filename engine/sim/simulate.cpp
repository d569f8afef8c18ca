#include "engine/sim/simulate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <unordered_map>

#include "engine/lang/diagnostics.h"
#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/initialization.h"
#include "engine/sim/state_selection.h"

namespace pneumo::sim {

using lang::ModelError;
using structure::VarRole;

namespace {

// A parameter bank version no other bank has had (CompiledDae::parameterVersion).
std::uint64_t newParameterVersion() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}

// Evaluate a parameter expression given already-known parameter slots.
double evalWithParameters(const structure::CompiledModel& model, sym::Ex e,
                          const std::vector<double>& params) {
  return model.flat.graph.evaluate(e, [&](sym::SymbolId s) -> double {
    if (!flat::isVarSymbol(s)) return 0.0;
    const structure::VarInfo& info = model.varInfo[flat::varOfSymbol(s)];
    if (info.parameter < 0) return 0.0;
    return params[info.parameter];
  });
}

// Edit distance between two names (for suggestions).
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// Up to eight names closest to the wanted one, nearest first.
std::string closestNames(const std::vector<std::string>& names, const std::string& wanted) {
  std::vector<std::pair<std::size_t, std::string>> ranked;
  for (const std::string& n : names) ranked.push_back({editDistance(n, wanted), n});
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::string out;
  std::size_t limit = std::max<std::size_t>(3, wanted.size() / 2);
  for (std::size_t k = 0; k < ranked.size() && k < 8; ++k) {
    if (ranked[k].first > limit) break;
    out += (out.empty() ? "" : ", ") + ranked[k].second;
  }
  return out;
}

// A number as a user would write it (6 significant digits, no trailing zeros).
std::string shortNumber(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Inf" : "-Inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

}  // namespace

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
      throw ModelError(v.loc, "--set " + name + ": '" + name + "' is a variable, not a parameter; set the parameter that gives its start value instead");
    }
    if (v.variability == flat::Variability::Constant) {
      throw ModelError(v.loc, "--set " + name + ": '" + name + "' is a constant and cannot be changed");
    }
    if (v.structural) {
      throw ModelError(v.loc, "--set " + name + ": '" + name + "' selects equations of the model (a structural parameter); change it in the model file instead");
    }
    if (model.initial.isDependent(model.varInfo[var].parameter)) {
      throw ModelError(v.loc, "--set " + name + ": '" + name + "' is computed from a parameter with fixed = false by the initialisation; set that parameter's start value instead");
    }
    overridden[var] = value;
  }
  // Each slot from its override or its binding, dependencies first.
  std::function<double(int)> valueOf = [&](int slot) -> double {
    if (state[slot] == 2) return values[slot];
    int var = model.parameterVar[slot];
    const flat::Variable& v = fm.variables[var];
    if (state[slot] == 1) throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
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
    } else if (model.varInfo[var].role == VarRole::Input || model.varInfo[var].role == VarRole::Discrete) {
      value = v.start ? evalWithParameters(model, *v.start, values) : 0.0;
    } else if (v.fixed && !*v.fixed) {
      value = 0.0;  // fixed = false without start: the initialisation's guess
    } else {
      throw ModelError(v.loc, "parameter '" + v.name + "' has no value: give it one in the model ('= value') or with --set " + v.name + "=VALUE");
    }
    if (!std::isfinite(value)) throw ModelError(v.bindingLoc.valid() ? v.bindingLoc : v.loc, "parameter '" + v.name + "' evaluates to " + shortNumber(value) + ": check its expression for a division by zero, or sqrt or log of a negative number");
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
    std::string what = (fromSet ? "--set " + v.name + "=" + shortNumber(values[slot]) + ": " : std::string()) +
                       "parameter '" + v.name + "' = " + shortNumber(values[slot]);
    std::vector<lang::Note> notes;
    if (where.file != v.loc.file || where.line != v.loc.line || where.col != v.loc.col) {
      notes.push_back({v.loc, "'" + v.name + "' declared here" + (v.unit.empty() ? "" : " (unit " + v.unit + ")")});
    }
    if (v.min) {
      double lo = evalWithParameters(model, *v.min, values);
      if (values[slot] < lo) {
        throw ModelError(where, what + " is below its minimum " + shortNumber(lo) + ": give it a value of at least " + shortNumber(lo), notes);
      }
    }
    if (v.max) {
      double hi = evalWithParameters(model, *v.max, values);
      if (values[slot] > hi) {
        throw ModelError(where, what + " is above its maximum " + shortNumber(hi) + ": give it a value of at most " + shortNumber(hi), notes);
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
      if (info.parameter < 0 || info.role != VarRole::Parameter || model.initial.isDependent(info.parameter)) {
        parametersOnly = false;
        return 0.0;
      }
      if (std::find(used.begin(), used.end(), info.parameter) == used.end()) used.push_back(info.parameter);
      return values[info.parameter];
    });
    if (parametersOnly && holds == 0.0) {
      // Notes: the value of each parameter the condition reads, where it was set.
      std::vector<lang::Note> notes;
      for (int slot : used) {
        const flat::Variable& p = fm.variables[model.parameterVar[slot]];
        if (p.name.empty() || p.name[0] == '$' || notes.size() == 4) continue;
        notes.push_back({p.bindingLoc.valid() ? p.bindingLoc : p.loc, "'" + p.name + "' = " + shortNumber(values[slot])});
      }
      throw ModelError(a.loc, "assertion failed for the parameters" + (a.origin.empty() ? "" : " of " + a.origin) + ": " + a.message, notes);
    }
  }
  return values;
}

CompiledDae::CompiledDae(const structure::CompiledModel& model, std::vector<double> parameters)
    : model_(model),
      parameters_(std::move(parameters)),
      parameterVersion_(newParameterVersion()),
      pre_(model.flat.variables.size(), 0.0),
      relations_(model.flat.relations.size(), 0.0),
      samples_(model.flat.samples.size(), 0.0),
      differential_(model.differential),
      outputTape_(&model.outputTape) {
  const structure::CompiledModel::Events& ev = model.events;
  // Every tape of the simulation: the shared work array fits each, and their pre() reads.
  std::vector<const sym::Tape*> tapes = {&model.residualTape,  &model.jacobianTape, &model.outputTape,
                                         &model.stateSetTape,  &ev.relationTape,     &ev.crossingTape,
                                         &ev.timeRelationTape, &ev.sampleTape,       &ev.whenTape};
  for (const auto& branches : ev.clauses) {
    for (const auto& branch : branches) {
      for (const auto& action : branch.actions) tapes.push_back(&action.value);
    }
  }
  std::size_t work = 1;
  for (const sym::Tape* tape : tapes) work = std::max(work, tape->workSize());
  work_.resize(work);
  for (auto [tape, caches] : {std::pair{&model.residualTape, &residualCache_}, std::pair{&model.jacobianTape, &jacobianCache_},
                              std::pair{&ev.crossingTape, &rootsCache_}}) {
    tape->prepare(caches->interpreted);
    tape->prepare(caches->native);
  }
  model.outputTape.prepare(outputsCache_);
  // The pre() values the simulation reads: an event iteration refreshes only these.
  for (const sym::Tape* tape : tapes) {
    for (std::uint32_t v : tape->indicesRead(structure::kBankPre)) preRead_.push_back(v);
  }
  std::sort(preRead_.begin(), preRead_.end());
  preRead_.erase(std::unique(preRead_.begin(), preRead_.end()), preRead_.end());
  std::vector<sym::Ex> roots;
  for (std::uint32_t v : preRead_) roots.push_back(model.outputExpr[v]);
  preTape_ = sym::Tape::compile(
      model.flat.graph, roots, [&model](sym::SymbolId s) { return structure::slotOf(model, s); },
      structure::kInvariantBanks);
  preTape_.prepare(preCache_);
  preValues_.resize(preRead_.size());
}

void CompiledDae::refreshPre(double t, const double* y, const double* yp, bool all) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  if (all) {
    std::vector<double> values(model_.outputTape.numOutputs());
    model_.outputTape.eval(banks.data(), values.data(), work_.data());
    std::copy(values.begin(), values.begin() + static_cast<long>(pre_.size()), pre_.begin());
    return;
  }
  preTape_.evalCached(banks.data(), preValues_.data(), preCache_, parameterVersion_);
  for (std::size_t k = 0; k < preRead_.size(); ++k) pre_[preRead_[k]] = preValues_[k];
}

void CompiledDae::setParameters(std::vector<double> values) {
  parameters_ = std::move(values);
  parameterVersion_ = newParameterVersion();
}

void CompiledDae::setParameter(std::size_t slot, double value) {
  parameters_.at(slot) = value;
  parameterVersion_ = newParameterVersion();
}

Interrupted::Interrupted(double time, int signal)
    : std::runtime_error("interrupted by signal " + std::to_string(signal) + " at t = " + shortNumber(time)),
      time_(time),
      signal_(signal) {}

void CompiledDae::residual(double t, const double* y, const double* yp, double* r) {
  if (interrupt_ && *interrupt_) throw Interrupted(t, static_cast<int>(*interrupt_));
  scalars_[0] = t;
  evalHot(model_.residualTape, native_.residual, residualCache_, banksAt(y, yp), r);
}

void CompiledDae::jacobian(double t, const double* y, const double* yp, double cj, double* values) {
  scalars_[0] = t;
  scalars_[1] = cj;
  evalHot(model_.jacobianTape, native_.jacobian, jacobianCache_, banksAt(y, yp), values);
}

void CompiledDae::evalHot(const sym::Tape& tape, NativeFn native, HotCaches& caches, const Banks& banks,
                          double* out) {
  if (native) {
    const bool recompute = tape.refreshInvariants(banks.data(), caches.native, parameterVersion_);
    native(banks.data(), out, caches.native.work.data(), recompute ? 1 : 0);
  } else {
    tape.evalCached(banks.data(), out, caches.interpreted, parameterVersion_);
  }
}

void CompiledDae::eval(const sym::Tape& tape, double t, const double* y, const double* yp, double* out) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  tape.eval(banks.data(), out, work_.data());
}

void CompiledDae::roots(double t, const double* y, const double* yp, double* g) {
  scalars_[0] = t;
  evalHot(model_.events.crossingTape, native_.roots, rootsCache_, banksAt(y, yp), g);
}

double CompiledDae::nominal(int i) const {
  const flat::Variable& v = model_.flat.variables[model_.unknownVar[i]];
  double n = v.nominal ? std::abs(evalParameterExpr(*v.nominal)) : 1.0;
  return n > 0.0 && std::isfinite(n) ? n : 1.0;
}

std::string CompiledDae::variableName(int i) const {
  return model_.flat.variables[model_.unknownVar[i]].name;
}

std::string CompiledDae::equationDescription(int i) const {
  if (i < 0 || static_cast<std::size_t>(i) >= model_.residualOrigin.size()) return "";
  int origin = model_.residualOrigin[i];
  if (origin < 0 || static_cast<std::size_t>(origin) >= model_.flat.equations.size()) return "";
  const flat::Equation& e = model_.flat.equations[origin];
  auto name = [this](sym::SymbolId s) { return model_.flat.symbolName(s); };
  std::string text = model_.flat.graph.toString(e.lhs, name) + " = " + model_.flat.graph.toString(e.rhs, name);
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return "'" + text + "'" + (e.loc.valid() ? " at " + e.loc.str() : "") + (e.origin.empty() ? "" : " in " + e.origin);
}

double CompiledDae::evalParameterExpr(sym::Ex e) const { return evalWithParameters(model_, e, parameters_); }

std::vector<double> CompiledDae::initialY() const {
  std::vector<double> y(model_.unknownVar.size(), 0.0);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const flat::Variable& v = model_.flat.variables[model_.unknownVar[k]];
    if (v.start) y[k] = evalParameterExpr(*v.start);
  }
  return y;
}

std::vector<double> CompiledDae::absoluteTolerances(double atol) const {
  std::vector<double> tol(model_.unknownVar.size(), atol);
  for (std::size_t k = 0; k < tol.size(); ++k) {
    const flat::Variable& v = model_.flat.variables[model_.unknownVar[k]];
    if (v.nominal) tol[k] = atol * std::abs(evalParameterExpr(*v.nominal));
    if (!(tol[k] > 0.0)) tol[k] = atol;
  }
  return tol;
}

void CompiledDae::selectOutputs(const std::vector<int>& vars) {
  std::vector<sym::Ex> roots;
  for (int v : vars) roots.push_back(model_.outputExpr[v]);
  std::size_t numVars = model_.flat.variables.size();
  for (std::size_t a = numVars; a < model_.outputExpr.size(); ++a) roots.push_back(model_.outputExpr[a]);
  selectedOutputs_ = sym::Tape::compile(
      model_.flat.graph, roots, [this](sym::SymbolId s) { return structure::slotOf(model_, s); },
      structure::kInvariantBanks);
  outputTape_ = &selectedOutputs_;
  outputTape_->prepare(outputsCache_);
}

void CompiledDae::outputs(double t, const double* y, const double* yp, std::vector<double>& out) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  out.resize(outputTape_->numOutputs());
  outputTape_->evalCached(banks.data(), out.data(), outputsCache_, parameterVersion_);
}

namespace {

constexpr int kMaxEventIterations = 100;
// This many state events closer together than kChatterSpan * (stop - start) is chattering.
constexpr std::size_t kChatterEvents = 200;
constexpr double kChatterSpan = 1e-9;
// Sample instants must be at least this many event time resolutions apart.
constexpr double kMinSampleSeparation = 10.0;

// One simulation run: the solver, the discrete state and the event handling.
class Run {
 public:
  Run(const structure::CompiledModel& model, CompiledDae& dae, SimulationResult& result,
      RowSink& sink, std::vector<int> columns)
      : model_(model),
        ev_(model.events),
        dae_(dae),
        result_(result),
        sink_(sink),
        columns_(std::move(columns)),
        selector_(model, dae) {
    // The discrete values the integration reads (directly or through pre()): a change of any
    // other (e.g. a sampled value only written to the output) needs no restart.
    readByIntegration_.assign(model.flat.variables.size(), 0);
    for (const sym::Tape* tape :
         {&model.residualTape, &model.jacobianTape, &ev_.crossingTape, &model.stateSetTape}) {
      for (std::uint32_t v : tape->indicesRead(structure::kBankPre)) readByIntegration_[v] = 1;
      for (std::uint32_t slot : tape->indicesRead(structure::kBankParams)) {
        readByIntegration_[model.parameterVar[slot]] = 1;
      }
    }
  }

  void execute(const IdaOptions& ida, InitOptions init, const volatile std::sig_atomic_t* interrupt) {
    interrupt_ = interrupt;
    const double t0 = result_.start;
    std::vector<double> y = dae_.initialY();
    std::vector<double> yp(y.size(), 0.0);
    evalSamples();
    // The discrete state at the start: start values, relations as they stand.
    // pre() of every variable (the initialisation reads them).
    dae_.refreshPre(t0, y.data(), yp.data(), true);
    evaluateRelations(t0, y.data(), yp.data(), {});
    // Consistent y, y' and free parameters at t0, with the discrete state as it stands (initialization.h).
    init.time = t0;
    init.eventBanks = {dae_.preBank().data(), dae_.relationBank().data(), dae_.sampleBank().data()};
    InitResult consistent = initialize(model_, dae_.parameters(), init);
    y = consistent.y;
    yp = consistent.yp;
    dae_.setParameters(consistent.parameters);
    result_.initIterations = consistent.newtonIterations;
    result_.initHomotopySteps = consistent.homotopySteps;
    result_.initDefaultedStates = consistent.defaultedStates;
    result_.initWarnings = consistent.warnings;
    if (fixedStep_) {
      integrateFixedStep(y, yp);
      return;
    }
    if (dae_.size() > 0) {
      solver_ = std::make_unique<IdaSolver>(dae_, t0, y, yp, ida);
      // States chosen for the start values may not suit the consistent point (state_selection.h).
      selector_.check(*solver_, firstTarget());
      // Simulation time counts from a ready solver, as the hand-written baselines do.
      begin_ = std::chrono::steady_clock::now();
    } else {
      begin_ = std::chrono::steady_clock::now();
    }
    // Initialisation event: when-clauses with initial() (and samples due at t0) fire.
    std::vector<bool> active = samplesDueAt(t0);
    handleEvent(t0, {}, active, true);
    settleAtSurfaces(t0);
    advanceSamples(t0);
    emit(t0);
    long k = 1;
    const long intervals = std::lround(std::ceil((result_.stop - t0) / result_.interval - 1e-9));
    double t = t0;
    while (k <= intervals && !result_.terminated) {
      if (interrupt_ && *interrupt_) throw Interrupted(t, static_cast<int>(*interrupt_));
      double tOut = k == intervals ? result_.stop : t0 + static_cast<double>(k) * result_.interval;
      double tEvent = nextTimeEvent(t);
      bool eventFirst = tEvent <= tOut + 1e-12 * std::max(1.0, std::abs(tOut));
      double target = eventFirst ? tEvent : tOut;
      bool outputToo = eventFirst && std::abs(tEvent - tOut) <= 1e-12 * std::max(1.0, std::abs(tOut));
      // Integrate; a root of a relation stops early.
      if (solver_) {
        // IDA never steps past the next time event, even when outputs come first.
        bool root = selector_.advanceTo(*solver_, target, std::min(tEvent, result_.stop));
        if (root) {
          double tr = solver_->time();
          stateEvent(tr);
          t = tr;
          // An event exactly at an output time already wrote that row.
          if (sameTime(tr, tOut)) ++k;
          continue;
        }
      }
      t = target;
      if (eventFirst) {
        emit(t);
        std::vector<bool> due = samplesDueAt(t);
        std::vector<int> timeOverrides = timeRelationsDueAt(t);
        ++result_.timeEvents;
        advanceSamples(t);
        handleEvent(t, timeOverrides, due, false);
        settleAtSurfaces(t);
        emit(t);
        if (outputToo) ++k;
      } else {
        // A crossing IDA could not see (a root function starting at exactly zero, or a model
        // without states) is handled here, at output resolution.
        if (!ev_.crossingRelations.empty() && missedCrossing(t)) {
          emit(t);
          ++result_.stateEvents;
          handleEvent(t, literalOverrides_, std::vector<bool>(model_.flat.samples.size(), false), false);
          settleAtSurfaces(t);
        }
        emit(t);
        ++k;
      }
    }
    if (solver_) result_.stats = solver_->stats();
  }

  // simulate --solver SCHEME --step DT instead of IDA.
  void useFixedStep(const rt::StepOptions& options, double step) {
    fixedStep_ = std::pair{options, step};
  }

  // SimulationOptions::restartStep.
  void learnRestartStep(bool learn) { learnRestartStep_ = learn; }

  double elapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin_).count();
  }

 private:
  const double* y() const { return solver_ ? solver_->y().data() : fixed_ ? fixed_->y() : nullptr; }
  const double* yp() const {
    return solver_ ? solver_->yp().data() : fixed_ ? fixed_->yp() : nullptr;
  }

  // simulate --solver SCHEME --step DT: the generated code's loop (codegen's Model::substep, no
  // substeps and no mode redos): a step, then at its end the samples due and the relations that
  // changed are one event; a row every whole number of steps per output interval.
  void integrateFixedStep(const std::vector<double>& y0, const std::vector<double>& yp0) {
    const double t0 = result_.start;
    const double h = fixedStep_->second;
    // Sample instants fall on steps, as the generated code requires.
    for (std::size_t k = 0; k < sampleStart_.size(); ++k) {
      for (double span : {sampleInterval_[k], sampleStart_[k] - t0}) {
        const double steps = span / h;
        if (std::abs(steps - std::round(steps)) > 1e-9 * std::max(1.0, std::abs(steps))) {
          throw ModelError(model_.flat.samples[k].loc,
                           "--step " + shortNumber(h) + ": the sample() at " +
                               shortNumber(sampleStart_[k]) + " every " +
                               shortNumber(sampleInterval_[k]) +
                               " s does not fall on the steps; choose a step that divides it");
        }
      }
    }
    if (dae_.size() > 0) {
      try {
        fixed_ = std::make_unique<FixedStepSolver>(dae_, fixedStep_->first, y0, yp0);
      } catch (const std::invalid_argument& e) {
        throw ModelError({}, std::string("--solver: ") + e.what() + "; use --solver ida");
      }
    }
    begin_ = std::chrono::steady_clock::now();
    handleEvent(t0, {}, samplesDueAt(t0), true);
    advanceSamples(t0);
    emit(t0);
    const long every = std::max<long>(1, std::lround(result_.interval / h));
    const long total = std::lround((result_.stop - t0) / h);
    for (long n = 1; n <= total && !result_.terminated; ++n) {
      if (interrupt_ && *interrupt_)
        throw Interrupted(t0 + static_cast<double>(n - 1) * h, static_cast<int>(*interrupt_));
      const double t = t0 + static_cast<double>(n) * h;
      timeRelationRoots(t - h);
      if (fixed_ && !fixed_->step(t, h)) ++result_.unconvergedSteps;
      std::vector<bool> due = samplesDueAt(t);
      const bool sampled = std::find(due.begin(), due.end(), true) != due.end();
      std::vector<int> overrides = timeRelationsDueAt(t);
      const bool timeRelation =
          std::any_of(overrides.begin(), overrides.end(), [](int o) { return o != 0; });
      const bool crossed = relationsMoved(t);
      if (sampled || timeRelation || crossed) {
        ++(sampled || timeRelation ? result_.timeEvents : result_.stateEvents);
        advanceSamples(t);
        handleEvent(t, overrides, due, false);
      }
      if (n % every == 0 || n == total || result_.terminated) emit(t);
    }
    if (fixed_) {
      const rt::StepStats& st = fixed_->stats();
      result_.stats.steps = st.steps;
      result_.stats.nonlinIters = st.newtonIterations;
      result_.stats.residualEvals = st.newtonIterations;
      result_.stats.jacobianEvals = st.jacobians;
    }
  }

  // True when a relation's literal value at t differs from its held value.
  bool relationsMoved(double t) {
    std::vector<double>& rel = dae_.relationBank();
    if (rel.empty()) return false;
    literal_.resize(rel.size());
    dae_.eval(ev_.relationTape, t, y(), ypFor(ev_.relationTape), literal_.data());
    for (std::size_t k = 0; k < rel.size(); ++k) {
      if (literal_[k] != rel[k]) return true;
    }
    return false;
  }
  // y' for a tape that reads it; none otherwise (the solver interpolates y' only on demand).
  const double* ypFor(const sym::Tape& tape) const { return tape.readsBank(structure::kBankYp) ? yp() : nullptr; }
  double firstTarget() const { return std::min(result_.stop, result_.start + result_.interval); }

  // A root of a crossing relation at tr: left-limit row, event, right-limit row.
  void stateEvent(double tr) {
    emit(tr);
    std::vector<int> overrides(model_.flat.relations.size(), 0);
    const std::vector<int>& found = solver_->rootsFound();
    std::string crossed;
    for (std::size_t r = 0; r < found.size(); ++r) {
      if (found[r] == 0) continue;
      int rel = ev_.crossingRelations[r];
      overrides[rel] = afterCrossing(rel, found[r]);
      crossed += (crossed.empty() ? "" : ", ") + model_.flat.symbolName(flat::relationSymbol(rel));
    }
    ++result_.stateEvents;
    detectChattering(tr, crossed);
    handleEvent(tr, overrides, std::vector<bool>(model_.flat.samples.size(), false), false);
    settleAtSurfaces(tr);
    emit(tr);
  }

  // +1 when relation rel is true just after a crossing in direction dir, else -1.
  int afterCrossing(int rel, int dir) const {
    sym::Op op = model_.flat.relations[rel].op;
    bool greater = op == sym::Op::Gt || op == sym::Op::Ge;
    return (dir > 0) == greater ? 1 : -1;
  }

  void detectChattering(double t, const std::string& crossed) {
    recentStateEvents_.push_back(t);
    if (recentStateEvents_.size() > kChatterEvents) recentStateEvents_.pop_front();
    double span = (result_.stop - result_.start) * kChatterSpan;
    if (recentStateEvents_.size() == kChatterEvents && t - recentStateEvents_.front() <= span) {
      throw SolverError("chattering at t = " + shortNumber(t) + ": " + std::to_string(kChatterEvents) +
                            " state events within " + shortNumber(t - recentStateEvents_.front()) +
                            " s, last triggered by " + crossed +
                            "; likely cause: the model switches back and forth (add hysteresis, or use noEvent() "
                            "around a relation whose two branches join continuously)",
                        t);
    }
  }

  // After an event at t: a crossing relation whose function a - b is zero, or already past the
  // side its held value stands for, and moves (along the right limit) to the other side flips
  // now, in the event iteration: IDA sees no root that starts at zero. A relation that would
  // flip back at the same instant is a sliding mode (both sides drive a - b to zero): reported
  // where it starts.
  void settleAtSurfaces(double t) {
    const std::size_t nc = ev_.crossingRelations.size();
    if (!solver_ || nc == 0 || result_.terminated) return;
    std::vector<int> flips(nc, 0);
    std::vector<double> g0(nc), g1(nc), ya, ypa;
    const double h = 1e-8 * std::max({1.0, std::abs(t), result_.interval});
    for (std::size_t round = 0; round <= 2 * nc; ++round) {
      const std::span<const double> yv = solver_->y();
      const std::span<const double> ypv = solver_->yp();
      ya.resize(yv.size());
      for (std::size_t i = 0; i < yv.size(); ++i) ya[i] = yv[i] + h * ypv[i];
      dae_.eval(ev_.crossingTape, t, yv.data(), ypv.data(), g0.data());
      dae_.eval(ev_.crossingTape, t + h, ya.data(), ypv.data(), g1.data());
      const std::vector<double>& rel = dae_.relationBank();
      std::vector<int> overrides;
      for (std::size_t r = 0; r < nc; ++r) {
        const int k = ev_.crossingRelations[r];
        const sym::Op op = model_.flat.relations[k].op;
        const bool greater = op == sym::Op::Gt || op == sym::Op::Ge;
        // The side of a - b that the held value stands for, and where a - b is heading.
        const int held = (rel[k] != 0.0) == greater ? 1 : -1;
        const double rate = g1[r] - g0[r];
        if (!(std::abs(rate) > 1e-12 * std::max(std::abs(g0[r]), std::abs(g1[r])))) continue;
        const int heading = rate > 0.0 ? 1 : -1;
        const bool onHeldSide = held > 0 ? g0[r] > 0.0 : g0[r] < 0.0;
        if (onHeldSide || heading == held) continue;
        if (flips[r] > 0) slidingMode(t, k, g0[r], rate / h);
        ++flips[r];
        if (overrides.empty()) overrides.assign(model_.flat.relations.size(), 0);
        overrides[k] = heading == 1 ? (greater ? 1 : -1) : (greater ? -1 : 1);
      }
      if (overrides.empty()) return;
      handleEvent(t, overrides, std::vector<bool>(model_.flat.samples.size(), false), false);
    }
  }

  [[noreturn]] void slidingMode(double t, int rel, double g, double rate) const {
    const flat::Relation& r = model_.flat.relations[rel];
    auto name = [this](sym::SymbolId s) { return model_.flat.symbolName(s); };
    const std::string a = model_.flat.graph.toString(r.a, name),
                      b = model_.flat.graph.toString(r.b, name);
    const std::string function = model_.flat.graph.isZero(r.b) ? a : a + " - " + b;
    throw SolverError(
        "chattering (a sliding mode) at t = " + shortNumber(t) + ": the relation '" +
            model_.flat.symbolName(flat::relationSymbol(rel)) +
            "' switches back at once: " + function + " = " + shortNumber(g) +
            ", and on either side the model drives it back to zero (rate " + shortNumber(rate) +
            " after the last switch), so the solution would slide along " + a + " = " + b +
            ", which pneumo does not integrate; add hysteresis or a boundary layer (a continuous "
            "switch "
            "near the surface), or use noEvent() around a relation whose two branches join "
            "continuously",
        t);
  }

  // Sample instants: next index per sample, and which are due at t.
  void evalSamples() {
    std::size_t n = model_.flat.samples.size();
    sampleStart_.resize(n);
    sampleInterval_.resize(n);
    sampleNext_.assign(n, 0);
    if (n == 0) return;
    std::vector<double> parts(2 * n);
    dae_.eval(ev_.sampleTape, result_.start, nullptr, nullptr, parts.data());
    for (std::size_t k = 0; k < n; ++k) {
      sampleStart_[k] = parts[2 * k];
      sampleInterval_[k] = parts[2 * k + 1];
      if (!(sampleInterval_[k] > 0.0)) {
        throw ModelError(model_.flat.samples[k].loc, "sample() needs a positive interval, got " + shortNumber(sampleInterval_[k]));
      }
      // Instants closer than the event time resolution (sameTime) would merge: refused.
      const double resolution =
          1e-12 * std::max({1.0, std::abs(result_.start), std::abs(result_.stop)});
      if (sampleInterval_[k] < kMinSampleSeparation * resolution) {
        throw ModelError(
            model_.flat.samples[k].loc,
            "sample() interval " + shortNumber(sampleInterval_[k]) +
                " s is below what the time resolution of events (" + shortNumber(resolution) +
                " s up to t = " +
                shortNumber(std::max(std::abs(result_.start), std::abs(result_.stop))) +
                ") can separate: its instants would merge; give it an interval of at least " +
                shortNumber(kMinSampleSeparation * resolution) + " s");
      }
      // The first instant at or after the start time.
      double first = std::ceil((result_.start - sampleStart_[k]) / sampleInterval_[k] - 1e-9);
      sampleNext_[k] = static_cast<long>(std::max(0.0, first));
    }
  }
  double sampleInstant(std::size_t k) const { return sampleStart_[k] + static_cast<double>(sampleNext_[k]) * sampleInterval_[k]; }
  static bool sameTime(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }
  std::vector<bool> samplesDueAt(double t) const {
    std::vector<bool> due(sampleStart_.size(), false);
    for (std::size_t k = 0; k < due.size(); ++k) due[k] = sameTime(sampleInstant(k), t);
    return due;
  }
  void advanceSamples(double t) {
    for (std::size_t k = 0; k < sampleNext_.size(); ++k) {
      while (sampleInstant(k) <= t + 1e-12 * std::max(1.0, std::abs(t))) ++sampleNext_[k];
    }
  }

  // Roots of the relations that are linear in time, strictly after t.
  void timeRelationRoots(double t) {
    std::size_t n = ev_.timeRelations.size();
    timeRoots_.assign(n, std::numeric_limits<double>::infinity());
    if (n == 0) return;
    std::vector<double> parts(2 * n);
    dae_.eval(ev_.timeRelationTape, t, y(), ypFor(ev_.timeRelationTape), parts.data());
    for (std::size_t k = 0; k < n; ++k) {
      double slope = parts[2 * k], offset = parts[2 * k + 1];
      if (slope == 0.0) continue;
      double root = -offset / slope;
      if (root > t + 1e-12 * std::max(1.0, std::abs(t))) timeRoots_[k] = root;
    }
  }
  std::vector<int> timeRelationsDueAt(double t) {
    std::vector<int> overrides(model_.flat.relations.size(), 0);
    std::vector<double> parts(2 * ev_.timeRelations.size());
    if (!parts.empty()) dae_.eval(ev_.timeRelationTape, t, y(), ypFor(ev_.timeRelationTape), parts.data());
    for (std::size_t k = 0; k < ev_.timeRelations.size(); ++k) {
      if (sameTime(timeRoots_[k], t)) overrides[ev_.timeRelations[k]] = afterCrossing(ev_.timeRelations[k], parts[2 * k] > 0 ? 1 : -1);
    }
    return overrides;
  }
  double nextTimeEvent(double t) {
    timeRelationRoots(t);
    double next = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < sampleStart_.size(); ++k) next = std::min(next, sampleInstant(k));
    for (double r : timeRoots_) next = std::min(next, r);
    return next;
  }

  // True when a crossing relation's literal value differs from its held value; the
  // literal values are then left in literalOverrides_.
  bool missedCrossing(double t) {
    std::vector<double>& rel = dae_.relationBank();
    literal_.resize(rel.size());
    dae_.eval(ev_.relationTape, t, y(), ypFor(ev_.relationTape), literal_.data());
    bool missed = false;
    literalOverrides_.assign(rel.size(), 0);
    for (int k : ev_.crossingRelations) {
      if (literal_[k] != rel[k]) {
        missed = true;
        literalOverrides_[k] = literal_[k] != 0.0 ? 1 : -1;
      }
    }
    return missed;
  }

  // Relations take their literal values, except those that just crossed: they take their
  // post-crossing value as long as their operands have not moved since the event began
  // (at the root the literal value may still read the old side); true if any changed.
  bool evaluateRelations(double t, const double* yv, const double* ypv, const std::vector<int>& overrides,
                         bool firstIteration = true) {
    std::vector<double>& rel = dae_.relationBank();
    if (rel.empty()) return false;
    literal_.resize(rel.size());
    dae_.eval(ev_.relationTape, t, yv, ypv, literal_.data());
    if (firstIteration) literalAtStart_ = literal_;
    bool changed = false;
    for (std::size_t k = 0; k < rel.size(); ++k) {
      bool forced = !overrides.empty() && overrides[k] != 0 && literal_[k] == literalAtStart_[k];
      double v = forced ? (overrides[k] > 0 ? 1.0 : 0.0) : literal_[k];
      changed = changed || v != rel[k];
      rel[k] = v;
    }
    return changed;
  }

  // Event iteration at t until pre() values settle; then restart IDA if anything changed.
  void handleEvent(double t, const std::vector<int>& overrides, const std::vector<bool>& samplesDue, bool initial) {
    std::vector<double>& samples = dae_.sampleBank();
    for (std::size_t k = 0; k < samples.size(); ++k) samples[k] = samplesDue[k] ? 1.0 : 0.0;
    dae_.setInitial(initial);
    // Working copies of y and y', kept between events so a 1 kHz controller allocates nothing here.
    std::vector<double>& yv = yEvent_;
    std::vector<double>& ypv = ypEvent_;
    yv.assign(y(), y() + dae_.size());
    ypv.assign(yp(), yp() + dae_.size());
    if (initial) memory_.assign(static_cast<std::size_t>(ev_.numConditions), 0.0);
    bool restart = false;
    // Whether a sample's actions only changed discrete values (no reinit(), no relation).
    bool samplesOnly =
        !initial && std::find(samplesDue.begin(), samplesDue.end(), true) != samplesDue.end();
    const std::vector<double>& params = dae_.parameters();
    std::vector<std::pair<int, double>>& reinits = reinits_;
    reinits.clear();
    for (int iteration = 0;; ++iteration) {
      if (iteration == kMaxEventIterations) {
        throw SolverError("event iteration at t = " + shortNumber(t) + " did not settle after " +
                              std::to_string(kMaxEventIterations) + " rounds: " + unsettled() +
                              " keep changing; likely cause: a when-condition that its own assignments toggle",
                          t);
      }
      dae_.refreshPre(t, yv.data(), ypv.data(), false);
      bool changed = evaluateRelations(t, yv.data(), ypv.data(), overrides, iteration == 0);
      if (changed) {
        samplesOnly = false;
        restart = true;
      }
      when_.resize(ev_.whenTape.numOutputs());
      dae_.eval(ev_.whenTape, t, yv.data(), ypv.data(), when_.data());
      changedVars_.clear();
      // At initialisation the memory holds the conditions as they stand without initial() and samples.
      if (initial && iteration == 0) initialMemory(t, yv, ypv);
      for (const auto& branches : ev_.clauses) {
        for (const auto& branch : branches) {
          bool fires = false;
          for (int c = branch.firstCondition; c < branch.firstCondition + branch.numConditions; ++c) {
            fires = fires || (when_[c] != 0.0 && memory_[c] == 0.0);
          }
          if (!fires) continue;
          for (const auto& action : branch.actions) {
            // Each value sees the assignments made before it in this branch.
            double value = 0.0;
            if (action.kind != flat::WhenAction::Kind::Terminate) dae_.eval(action.value, t, yv.data(), ypv.data(), &value);
            switch (action.kind) {
              case flat::WhenAction::Kind::Assign:
                if (params[action.slot] != value) {
                  dae_.setParameter(action.slot, value);
                  changedVars_.push_back(action.var);
                }
                break;
              case flat::WhenAction::Kind::Reinit:
                reinits.push_back({action.slot, value});
                changed = true;
                restart = true;
                samplesOnly = false;
                break;
              case flat::WhenAction::Kind::Assert:
                if (value == 0.0) throw ModelError(action.loc, "assertion failed at t = " + shortNumber(t) + ": " + action.message);
                break;
              case flat::WhenAction::Kind::Terminate:
                result_.terminated = action.message;
                break;
            }
          }
          // Only the first active branch of a when/elsewhen chain fires.
          break;
        }
      }
      for (int c = 0; c < ev_.numConditions; ++c) memory_[c] = when_[c];
      // reinit() takes effect after the branch, so all values use the left limit.
      for (const auto& [slot, value] : reinits) yv[slot] = value;
      reinits.clear();
      if (!changedVars_.empty()) changed = true;
      for (int v : changedVars_) restart = restart || readByIntegration_[v] != 0 || !samplesOnly;
      if (!changed) break;
    }
    // After the instant: samples and initial() are false again; remember the conditions.
    std::fill(samples.begin(), samples.end(), 0.0);
    dae_.setInitial(false);
    if (ev_.numConditions > 0) {
      dae_.eval(ev_.whenTape, t, yv.data(), ypv.data(), when_.data());
      for (int c = 0; c < ev_.numConditions; ++c) memory_[c] = when_[c];
    }
    if (restart && solver_) {
      // After a sample that only changed discrete inputs, the first step is sized from the last
      // such restart's (IdaSolver::RestartStep), unless --restart ida.
      const bool learned = samplesOnly && learnRestartStep_;
      solver_->reinit(t, yv, ypv,
                      learned ? IdaSolver::RestartStep::Learned : IdaSolver::RestartStep::Estimate);
      if (!initial) ++result_.restarts;
      double next = std::min(result_.stop, t + result_.interval);
      if (next > t) solver_->calcConsistentInitialConditions(next);
    }
    if (restart && fixed_) {
      fixed_->restart(yv, ypv);
      if (!initial) ++result_.restarts;
    }
  }

  // Condition memory at initialisation: the conditions with initial() and samples false.
  void initialMemory(double t, const std::vector<double>& yv, const std::vector<double>& ypv) {
    std::vector<double>& samples = dae_.sampleBank();
    std::vector<double> saved = samples;
    std::fill(samples.begin(), samples.end(), 0.0);
    dae_.setInitial(false);
    std::vector<double> base(when_.size());
    dae_.eval(ev_.whenTape, t, yv.data(), ypv.data(), base.data());
    for (int c = 0; c < ev_.numConditions; ++c) memory_[c] = base[c];
    samples = saved;
    dae_.setInitial(true);
  }

  std::string unsettled() const {
    std::string names;
    for (int v : changedVars_) names += (names.empty() ? "" : ", ") + model_.flat.variables[v].name;
    return names.empty() ? "the relations" : names;
  }

  // One output row, after checking the model's assertions.
  void emit(double t) {
    dae_.outputs(t, y(), ypFor(dae_.outputTape()), out_);
    std::size_t numColumns = columns_.size();
    for (std::size_t a = numColumns; a < out_.size(); ++a) {
      if (out_[a] == 0.0) {
        const flat::Assertion& as = model_.flat.assertions[a - numColumns];
        if (as.warning) {
          if (warnedAssertions_.insert(a).second) {
            result_.warnings.push_back({as.loc, "assertion failed at t = " + shortNumber(t) + (as.origin.empty() ? "" : " in " + as.origin) + ": " + as.message});
          }
          continue;
        }
        throw ModelError(as.loc, "assertion failed at t = " + shortNumber(t) + (as.origin.empty() ? "" : " in " + as.origin) + ": " + as.message);
      }
    }
    row_.assign(out_.begin(), out_.begin() + static_cast<long>(numColumns));
    // A NaN or infinite value is never written as if it were a result.
    for (std::size_t c = 0; c < numColumns; ++c) {
      if (!std::isfinite(row_[c])) {
        const flat::Variable& v = model_.flat.variables[columns_[c]];
        throw ModelError(v.loc, "'" + v.name + "' is " + shortNumber(row_[c]) + " at t = " + shortNumber(t) +
                                    ": the expression that computes it divides by zero, or takes sqrt or log of a negative number, there");
      }
    }
    const auto written = std::chrono::steady_clock::now();
    sink_.row(t, row_);
    result_.writeMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - written).count();
    ++result_.rows;
  }

  const structure::CompiledModel& model_;
  const structure::CompiledModel::Events& ev_;
  CompiledDae& dae_;
  SimulationResult& result_;
  // Warning-level assertions already reported (each once).
  std::set<std::size_t> warnedAssertions_;
  RowSink& sink_;
  std::vector<int> columns_;
  std::unique_ptr<IdaSolver> solver_;
  // The fixed-step integration (--solver other than ida): its options and step, and solver.
  std::optional<std::pair<rt::StepOptions, double>> fixedStep_;
  std::unique_ptr<FixedStepSolver> fixed_;
  // Dynamic state selection of index-reduced models; passes straight through otherwise.
  StateSelector selector_;
  std::chrono::steady_clock::time_point begin_;
  std::vector<double> sampleStart_, sampleInterval_, timeRoots_;
  std::vector<long> sampleNext_;
  std::vector<double> literal_, literalAtStart_, when_, memory_, out_, row_;
  std::vector<int> literalOverrides_;
  std::vector<double> yEvent_, ypEvent_;
  std::vector<std::pair<int, double>> reinits_;
  std::vector<int> changedVars_;
  std::vector<char> readByIntegration_;
  bool learnRestartStep_ = true;
  std::deque<double> recentStateEvents_;
  const volatile std::sig_atomic_t* interrupt_ = nullptr;
};

}  // namespace

SimulationResult simulate(const structure::CompiledModel& model, const SimulationOptions& options,
                          RowSink& sink) {
  const flat::Model& fm = model.flat;
  SimulationResult result;
  result.start = options.start.value_or(fm.experiment.startTime.value_or(0.0));
  result.stop = options.stop.value_or(fm.experiment.stopTime.value_or(1.0));
  double span = result.stop - result.start;
  result.interval = options.interval.value_or(fm.experiment.interval.value_or(span / 500.0));
  result.rtol = options.rtol.value_or(fm.experiment.tolerance.value_or(1e-6));
  result.atol = options.atol.value_or(result.rtol);
  if (!(span > 0.0)) throw ModelError({}, "the stop time (" + shortNumber(result.stop) + ") must be after the start time (" + shortNumber(result.start) + "): set --stop or the experiment StopTime");
  if (!(result.interval > 0.0)) throw ModelError({}, "the output interval must be positive: give --interval (or the experiment Interval) a positive number of seconds");
  if (!(result.rtol > 0.0) || !(result.atol > 0.0)) throw ModelError({}, "tolerances must be positive: give --rtol and --atol (or the experiment Tolerance) a positive value, e.g. 1e-6");
  if (span / result.interval > 1e8) throw ModelError({}, "the output interval is so small that the result would have more than 1e8 rows: choose a larger --interval");

  // Columns: the requested variables, or every non-parameter variable.
  std::vector<int> columns;
  std::vector<std::string> names;
  if (options.vars.empty()) {
    for (std::size_t v = 0; v < fm.variables.size(); ++v) {
      if (model.varInfo[v].role != VarRole::Parameter) columns.push_back(static_cast<int>(v));
    }
  } else {
    std::vector<std::string> all;
    for (const flat::Variable& v : fm.variables) all.push_back(v.name);
    for (const std::string& name : options.vars) {
      int var = fm.find(name);
      if (var < 0) {
        std::string near = closestNames(all, name);
        throw ModelError({}, "--vars: the model has no variable '" + name + "'" + (near.empty() ? "" : "; did you mean: " + near + "?"));
      }
      columns.push_back(var);
    }
  }
  for (int v : columns) names.push_back(fm.variables[v].name);

  CompiledDae dae(model, parameterValues(model, options.overrides));
  dae.useNative(options.native);
  dae.selectOutputs(columns);
  IdaOptions ida;
  ida.rtol = result.rtol;
  ida.atol = result.atol;
  ida.atolPerVariable = dae.absoluteTolerances(result.atol);
  if (!options.errorTest.empty() && options.errorTest != "states" && options.errorTest != "all") {
    throw ModelError({}, "--error-test must be 'states' or 'all', not '" + options.errorTest + "'");
  }
  const bool statesOnly = options.errorTest.empty() ? model.report.index <= 1 : options.errorTest == "states";
  ida.suppressAlgebraicFromErrorTest = statesOnly;
  if (options.vectorKernels != "pneumo" && options.vectorKernels != "sundials") {
    throw ModelError({}, "--vector-kernels must be 'pneumo' or 'sundials', not '" + options.vectorKernels + "'");
  }
  ida.optimizedVectorKernels = options.vectorKernels == "pneumo";
  // Output rows between IDA's steps need the algebraic unknowns solved only when the columns,
  // the assertions or the relations checked there (crossings) read them or a derivative.
  const auto readsAlgebraic = [&dae](const sym::Tape& tape) {
    for (const sym::Instr& in : tape.instructions()) {
      if (in.op != sym::Op::Symbol) continue;
      if (in.b == structure::kBankYp) return true;
      if (in.b == structure::kBankY && !dae.isDifferential(static_cast<int>(in.c))) return true;
    }
    return false;
  };
  ida.projectOutputs = readsAlgebraic(dae.outputTape()) ||
                       (!model.events.crossingRelations.empty() && readsAlgebraic(model.events.relationTape));
  sink.header(names);
  Run run(model, dae, result, sink, columns);
  if (options.restartStep != "learned" && options.restartStep != "ida") {
    throw ModelError({}, "--restart must be 'learned' or 'ida', not '" + options.restartStep + "'");
  }
  run.learnRestartStep(options.restartStep == "learned");
  if (options.solver != "ida") {
    const std::optional<rt::Scheme> scheme = fixedStepScheme(options.solver);
    if (!scheme)
      throw ModelError(
          {}, "--solver must be ida, sdirk2, sdirk3, bdf2 or euler, not '" + options.solver + "'");
    if (model.report.index > 1)
      throw ModelError({}, "--solver " + options.solver +
                               ": the fixed-step solver takes index-1 models; this one is "
                               "index-reduced: use --solver ida");
    // The generated code's default step: the output interval, at most 1 ms.
    const double step = options.step.value_or(std::min(result.interval, 1e-3));
    if (!(step > 0.0) || !std::isfinite(step))
      throw ModelError({}, "--step must be a positive number of seconds, got " + shortNumber(step));
    if (step > span)
      throw ModelError({}, "--step " + shortNumber(step) + " is longer than the run (" +
                               shortNumber(span) + " s)");
    rt::StepOptions stepOptions;
    stepOptions.scheme = *scheme;
    run.useFixedStep(stepOptions, step);
  }
  if (options.init != "start" && options.init != "steady") {
    throw ModelError({}, "--init must be 'start' or 'steady', not '" + options.init + "'");
  }
  InitOptions init;
  init.steady = options.init == "steady";
  dae.setInterrupt(options.interrupt);
  run.execute(ida, init, options.interrupt);
  result.simulateMs = run.elapsedMs();
  return result;
}

}  // namespace pneumo::sim
