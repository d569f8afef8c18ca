// The loop of one simulation run: initialisation, integration from output to output and to the
// next event, the fixed-step variant, and the output rows with their checks.
#include "engine/sim/run.h"

#include <algorithm>
#include <cmath>

#include "engine/lang/diagnostics.h"
#include "engine/sim/parameters.h"
#include "engine/sim/run_messages.h"

namespace pneumo::sim {

using lang::ModelError;

Run::Run(const structure::CompiledModel& model, std::vector<double> parameters,
         SimulationResult& result, RowSink& sink, std::vector<int> columns)
    : model_(model),
      ev_(model.events),
      dae_(model, std::move(parameters)),
      result_(result),
      sink_(sink),
      columns_(std::move(columns)),
      selector_(model, dae_) {
  // The discrete values the integration reads (directly or through pre()): a change of any
  // other (e.g. a sampled value only written to the output) needs no restart.
  readByIntegration_.assign(model.flat.variables.size(), 0);
  for (const sym::Tape* tape :
       {&model.residualTape, &model.jacobianTape, &ev_.crossingTape, &model.stateSetTape}) {
    for (std::uint32_t v : tape->indicesRead(structure::kBankPre)) readByIntegration_[v] = 1;
    for (std::uint32_t slot : tape->indicesRead(structure::kBankDiscreteState)) {
      readByIntegration_[model.parameterVar[slot]] = 1;
    }
  }
}

void Run::execute(const IdaOptions& ida, InitOptions init,
                  const volatile std::sig_atomic_t* interrupt) {
  interrupt_ = interrupt;
  const double t0 = result_.start;
  const double span = std::max(std::abs(result_.start), std::abs(result_.stop));
  timeScale_ = span > 0.0 ? std::min(1.0, span) : 1.0;
  std::vector<double> y = dae_.initialY();
  std::vector<double> yp(y.size(), 0.0);
  evalSamples();
  // The discrete state at the start: start values, relations as they stand.
  // pre() of every variable (the initialisation reads them).
  dae_.refreshPre(t0, y.data(), yp.data(), true);
  for (const structure::PreStart& p : model_.initial.preStarts)
    dae_.preBank()[static_cast<std::size_t>(p.var)] =
        evalWithParameters(model_, p.value, dae_.discreteState());
  evaluateRelations(t0, y.data(), yp.data(), {});
  // Consistent y, y' and free parameters at t0, with the discrete state as it stands
  // (initialization.h).
  init.time = t0;
  init.eventBanks = {dae_.preBank().data(), dae_.relationBank().data(), dae_.sampleBank().data()};
  InitResult consistent = initialize(model_, dae_.discreteState(), init);
  y = consistent.y;
  yp = consistent.yp;
  dae_.setDiscreteState(consistent.parameters);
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
  const long intervals =
      !outputTimes_.empty() ? static_cast<long>(outputTimes_.size()) - 1
                            : std::lround(std::ceil((result_.stop - t0) / result_.interval - 1e-9));
  double t = t0;
  while (k <= intervals && !result_.terminated) {
    if (interrupt_ && *interrupt_) throw Interrupted(t, static_cast<int>(*interrupt_));
    double tOut = !outputTimes_.empty() ? outputTimes_[static_cast<std::size_t>(k)]
                  : k == intervals      ? result_.stop
                                        : t0 + static_cast<double>(k) * result_.interval;
    double tEvent = nextTimeEvent(t);
    bool eventFirst = tEvent <= tOut + timeTolerance(tOut);
    double target = eventFirst ? tEvent : tOut;
    bool outputToo = eventFirst && sameTime(tEvent, tOut);
    // Integrate; a root of a relation stops early.
    if (solver_) {
      // IDA never steps past the next time event, even when outputs come first.
      bool root = false;
      try {
        root = selector_.advanceTo(*solver_, target, std::min(tEvent, result_.stop));
      } catch (const SolverError& failure) {
        if (!jumpAlgebraic(failure, target)) throw;
        t = solver_->time();
        continue;
      }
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
        handleEvent(t, literalOverrides_, std::vector<bool>(model_.flat.samples.size(), false),
                    false);
        settleAtSurfaces(t);
      }
      emit(t);
      ++k;
    }
  }
  if (solver_) result_.stats = solver_->stats();
}

void Run::useFixedStep(const rt::StepOptions& options, double step) {
  fixedStep_ = std::pair{options, step};
}

double Run::elapsedMs() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin_)
      .count();
}

const double* Run::yp() const {
  return solver_ ? solver_->yp().data() : fixed_ ? fixed_->yp() : nullptr;
}

void Run::integrateFixedStep(const std::vector<double>& y0, const std::vector<double>& yp0) {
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

void Run::emit(double t) {
  dae_.outputs(t, y(), ypFor(dae_.outputTape()), out_);
  std::size_t numColumns = columns_.size();
  for (std::size_t a = numColumns; a < out_.size(); ++a) {
    if (out_[a] == 0.0) {
      const flat::Assertion& as = model_.flat.assertions[a - numColumns];
      if (as.warning) {
        if (warnedAssertions_.insert(a).second) {
          result_.warnings.push_back({as.loc, "assertion failed at t = " + shortNumber(t) +
                                                  (as.origin.empty() ? "" : " in " + as.origin) +
                                                  ": " + as.message});
        }
        continue;
      }
      throw ModelError(as.loc, "assertion failed at t = " + shortNumber(t) +
                                   (as.origin.empty() ? "" : " in " + as.origin) + ": " +
                                   as.message);
    }
  }
  row_.assign(out_.begin(), out_.begin() + static_cast<long>(numColumns));
  // A NaN or infinite value is never written as if it were a result.
  for (std::size_t c = 0; c < numColumns; ++c) {
    if (!std::isfinite(row_[c])) {
      const flat::Variable& v = model_.flat.variables[columns_[c]];
      throw ModelError(v.loc, "'" + v.name + "' is " + shortNumber(row_[c]) +
                                  " at t = " + shortNumber(t) +
                                  ": the expression that computes it divides by zero, or takes "
                                  "sqrt or log of a negative number, there");
    }
  }
  const auto written = std::chrono::steady_clock::now();
  sink_.row(t, row_);
  result_.writeMs +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - written).count();
  ++result_.rows;
}

}  // namespace pneumo::sim
