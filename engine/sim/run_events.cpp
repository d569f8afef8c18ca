// Events of a simulation run: state events (roots), time events and samples, the event
// iteration of when-clauses until pre() settles, chattering and sliding modes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/lang/diagnostics.h"
#include "engine/sim/run.h"
#include "engine/sim/run_messages.h"

namespace pneumo::sim {

using lang::ModelError;

namespace {

constexpr int kMaxEventIterations = 100;
// Event iteration rounds that settle mixed relations (run_mixed_relations.cpp), at most.
constexpr int kMaxMixedIterations = 20;
// This many state events closer together than kChatterSpan * (stop - start) is chattering.
constexpr std::size_t kChatterEvents = 200;
constexpr double kChatterSpan = 1e-9;
// Sample instants must be at least this many event time resolutions apart.
constexpr double kMinSampleSeparation = 10.0;

}  // namespace

bool Run::relationsMoved(double t) {
  std::vector<double>& rel = dae_.relationBank();
  if (rel.empty()) return false;
  literal_.resize(rel.size());
  dae_.eval(ev_.relationTape, t, y(), ypFor(ev_.relationTape), literal_.data());
  for (std::size_t k = 0; k < rel.size(); ++k) {
    if (literal_[k] != rel[k]) return true;
  }
  return false;
}

void Run::stateEvent(double tr) {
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

int Run::afterCrossing(int rel, int dir) const {
  sym::Op op = model_.flat.relations[rel].op;
  bool greater = op == sym::Op::Gt || op == sym::Op::Ge;
  return (dir > 0) == greater ? 1 : -1;
}

void Run::detectChattering(double t, const std::string& crossed) {
  recentStateEvents_.push_back(t);
  if (recentStateEvents_.size() > kChatterEvents) recentStateEvents_.pop_front();
  double span = (result_.stop - result_.start) * kChatterSpan;
  if (recentStateEvents_.size() == kChatterEvents && t - recentStateEvents_.front() <= span) {
    throw SolverError(
        "chattering at t = " + shortNumber(t) + ": " + std::to_string(kChatterEvents) +
            " state events within " + shortNumber(t - recentStateEvents_.front()) +
            " s, last triggered by " + crossed +
            "; likely cause: the model switches back and forth (add hysteresis, or use noEvent() "
            "around a relation whose two branches join continuously)",
        t);
  }
}

void Run::settleAtSurfaces(double t) {
  const std::size_t nc = ev_.crossingRelations.size();
  if (!solver_ || nc == 0 || result_.terminated) return;
  std::vector<int> flips(nc, 0);
  std::vector<double> g0(nc), g1(nc), ya, ypa;
  const double h = 1e-8 * std::max({timeScale_, std::abs(t), result_.interval});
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

void Run::slidingMode(double t, int rel, double g, double rate) const {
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

void Run::evalSamples() {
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
      throw ModelError(model_.flat.samples[k].loc, "sample() needs a positive interval, got " +
                                                       shortNumber(sampleInterval_[k]));
    }
    // Instants closer than the event time resolution (sameTime) would merge: refused.
    const double resolution =
        timeTolerance(std::max(std::abs(result_.start), std::abs(result_.stop)));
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

std::vector<bool> Run::samplesDueAt(double t) const {
  std::vector<bool> due(sampleStart_.size(), false);
  for (std::size_t k = 0; k < due.size(); ++k) due[k] = sameTime(sampleInstant(k), t);
  return due;
}

void Run::advanceSamples(double t) {
  for (std::size_t k = 0; k < sampleNext_.size(); ++k) {
    while (sampleInstant(k) <= t + timeTolerance(t)) ++sampleNext_[k];
  }
}

void Run::timeRelationRoots(double t) {
  std::size_t n = ev_.timeRelations.size();
  timeRoots_.assign(n, std::numeric_limits<double>::infinity());
  if (n == 0) return;
  std::vector<double> parts(2 * n);
  dae_.eval(ev_.timeRelationTape, t, y(), ypFor(ev_.timeRelationTape), parts.data());
  for (std::size_t k = 0; k < n; ++k) {
    double slope = parts[2 * k], offset = parts[2 * k + 1];
    if (slope == 0.0) continue;
    double root = -offset / slope;
    if (root > t + timeTolerance(t)) timeRoots_[k] = root;
  }
}

std::vector<int> Run::timeRelationsDueAt(double t) {
  std::vector<int> overrides(model_.flat.relations.size(), 0);
  std::vector<double> parts(2 * ev_.timeRelations.size());
  if (!parts.empty())
    dae_.eval(ev_.timeRelationTape, t, y(), ypFor(ev_.timeRelationTape), parts.data());
  for (std::size_t k = 0; k < ev_.timeRelations.size(); ++k) {
    if (sameTime(timeRoots_[k], t))
      overrides[ev_.timeRelations[k]] =
          afterCrossing(ev_.timeRelations[k], parts[2 * k] > 0 ? 1 : -1);
  }
  return overrides;
}

double Run::nextTimeEvent(double t) {
  timeRelationRoots(t);
  double next = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < sampleStart_.size(); ++k) next = std::min(next, sampleInstant(k));
  for (double r : timeRoots_) next = std::min(next, r);
  return next;
}

bool Run::missedCrossing(double t) {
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

bool Run::evaluateRelations(double t, const double* yv, const double* ypv,
                            const std::vector<int>& overrides, bool firstIteration) {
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

void Run::handleEvent(double t, const std::vector<int>& overrides,
                      const std::vector<bool>& samplesDue, bool initial) {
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
  const std::vector<double>& params = dae_.discreteState();
  std::vector<std::pair<int, double>>& reinits = reinits_;
  reinits.clear();
  for (int iteration = 0;; ++iteration) {
    if (iteration == kMaxEventIterations) {
      throw SolverError(
          "event iteration at t = " + shortNumber(t) + " did not settle after " +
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
    // The discrete state moved since y' was consistent: relations that read the mode's
    // continuous values are settled against consistent ones (the restart redoes them anyway).
    // Rounds that do not settle with it (switches whose modes chase each other through pre())
    // go on without it, as the plain event iteration.
    if (solver_ && restart && !samplesOnly && (changed || iteration > 0) &&
        iteration < kMaxMixedIterations && settleMixedRelations(t, yv, ypv, overrides)) {
      changed = true;
    }
    when_.resize(ev_.whenTape.numOutputs());
    dae_.eval(ev_.whenTape, t, yv.data(), ypv.data(), when_.data());
    changedVars_.clear();
    // At initialisation the memory holds the conditions as they stand without initial() and
    // samples.
    if (initial && iteration == 0) initialMemory(t, yv, ypv);
    for (const auto& branches : ev_.clauses) {
      for (const auto& branch : branches) {
        bool fires = false;
        for (int c = branch.firstCondition; c < branch.firstCondition + branch.numConditions; ++c) {
          fires = fires || (when_[c] != 0.0 && memory_[c] == 0.0);
        }
        if (!fires) continue;
        std::vector<double> assignValues(branch.assignValues.numOutputs());
        if (!assignValues.empty())
          dae_.eval(branch.assignValues, t, yv.data(), ypv.data(), assignValues.data());
        for (const auto& action : branch.actions) {
          // Each value sees the assignments made before it in this branch.
          double value = 0.0;
          if (action.output >= 0)
            value = assignValues[static_cast<std::size_t>(action.output)];
          else if (action.kind != flat::WhenAction::Kind::Terminate)
            dae_.eval(action.value, t, yv.data(), ypv.data(), &value);
          switch (action.kind) {
            case flat::WhenAction::Kind::Assign:
              if (params[action.slot] != value) {
                dae_.setDiscreteValue(action.slot, value);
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
              if (value == 0.0)
                throw ModelError(action.loc, "assertion failed at t = " + shortNumber(t) + ": " +
                                                 action.message);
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
    // An event a rounding error before the stop time (a sample accumulated to it) leaves IDA
    // too short a span to size its first step: one output interval ahead serves (IDACalcIC
    // only takes the step's scale from it, it does not integrate).
    const double roundoff =
        4.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(next));
    if (next > t && next - t < roundoff) next = t + result_.interval;
    if (next > t) solver_->calcConsistentInitialConditions(next);
  }
  if (restart && fixed_) {
    fixed_->restart(yv, ypv);
    if (!initial) ++result_.restarts;
  }
}

void Run::initialMemory(double t, const std::vector<double>& yv, const std::vector<double>& ypv) {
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

std::string Run::unsettled() const {
  std::string names;
  for (int v : changedVars_) names += (names.empty() ? "" : ", ") + model_.flat.variables[v].name;
  return names.empty() ? "the relations" : names;
}

}  // namespace pneumo::sim
