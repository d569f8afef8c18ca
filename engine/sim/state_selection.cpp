#include "engine/sim/state_selection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pneumo::sim {

using structure::SelectionPhase;
using structure::StateSet;

namespace {

// A dynamic block switches when its states are this much worse than the best choice
// (the quality is a product of determinants, so this leaves a wide hysteresis band).
constexpr double kSwitchRatio = 0.3;
// States that stay although they are this much worse than the best choice by the numbers
// count as singular (for the pendulum: |y| below 1 % of |x| with x the state).
constexpr double kSingularRatio = 1e-4;
// A solver failure with a choice this much worse than the best one is blamed on it.
constexpr double kBlameRatio = 0.05;
// Pieces of an integration before IDA has taken a step, as a fraction of the interval.
constexpr double kFirstPiece = 1e-3;

std::string timeText(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", t);
  return buf;
}

}  // namespace

StateSelector::StateSelector(const structure::CompiledModel& model, DaeRun& dae)
    : model_(model), dae_(dae) {
  for (const StateSet& set : model.stateSets) current_.push_back(set.trueDerivatives);
  values_.resize(model.stateSetTape.numOutputs());
  work_.resize(std::max<std::size_t>(model.stateSetTape.workSize(), 1));
}

void StateSelector::evaluate(double t, const double* y, const double* yp) {
  double scalars[3] = {t, 0.0, 0.0};
  const double* banks[structure::kNumBanks] = {scalars,
                                               y,
                                               yp,
                                               dae_.discreteState().data(),
                                               dae_.preBank().data(),
                                               dae_.relationBank().data(),
                                               dae_.sampleBank().data()};
  model_.stateSetTape.eval(banks, values_.data(), work_.data());
}

std::vector<int> StateSelector::currentStates() const {
  std::vector<int> states;
  for (std::size_t s = 0; s < current_.size(); ++s) {
    std::vector<int> more = structure::selectedStates(model_.stateSets[s], current_[s]);
    states.insert(states.end(), more.begin(), more.end());
  }
  return states;
}

std::string StateSelector::names(const std::vector<int>& vars) const {
  std::string out;
  for (std::size_t k = 0; k < vars.size(); ++k)
    out += (k ? ", " : "") + model_.flat.variables[vars[k]].name;
  return out.empty() ? "none" : out;
}

std::string StateSelector::blockText(std::size_t set) const {
  const flat::Model& fm = model_.flat;
  auto name = [&fm](sym::SymbolId s) { return fm.symbolName(s); };
  std::string out;
  for (int e : model_.stateSets[set].rowEquation) {
    const flat::Equation& eq = fm.equations[e];
    std::string text = fm.graph.toString(eq.lhs, name) + " = " + fm.graph.toString(eq.rhs, name);
    if (text.size() > 80) text = text.substr(0, 77) + "...";
    out += (out.empty() ? "'" : ", '") + text + "'";
  }
  return out;
}

// New coefficients, differential flags, and y' of the new states (their derivative
// variables hold the values).
void StateSelector::apply(std::size_t set, const std::vector<int>& trueDerivatives,
                          std::vector<double>& y, std::vector<double>& yp) {
  const StateSet& s = model_.stateSets[set];
  std::vector<double> p = structure::selectionCoefficients(s, trueDerivatives);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (s.coefficientSlot[i] >= 0)
      dae_.setDiscreteValue(static_cast<std::size_t>(s.coefficientSlot[i]), p[i]);
  }
  std::vector<bool>& differential = dae_.differentialFlags();
  for (auto [k, j] : s.pool) differential[model_.unknownOf(s.chain[k][j - 1])] = false;
  for (int c : structure::selectedPoolEntries(s, trueDerivatives)) {
    auto [k, j] = s.pool[c];
    int state = model_.unknownOf(s.chain[k][j - 1]);
    differential[state] = true;
    yp[state] = y[model_.unknownOf(s.chain[k][j])];
  }
  current_[set] = trueDerivatives;
  ++switches_;
}

void StateSelector::check(IdaSolver& solver, double nextTime) {
  if (!active()) return;
  double t = solver.time();
  std::vector<double> y(solver.y().begin(), solver.y().end());
  std::vector<double> yp(solver.yp().begin(), solver.yp().end());
  evaluate(t, y.data(), yp.data());
  bool changed = false;
  for (std::size_t s = 0; s < current_.size(); ++s) {
    const StateSet& set = model_.stateSets[s];
    double quality = structure::selectionQuality(set, values_, current_[s]);
    // A dynamic block switches to the best choice (stateSelect respected) when it is much better.
    structure::StateChoice best = structure::chooseStates(set, values_, SelectionPhase::Running);
    if (set.dynamic && best.ok && best.trueDerivatives != current_[s] &&
        quality < kSwitchRatio * best.quality) {
      apply(s, best.trueDerivatives, y, yp);
      changed = true;
      continue;
    }
    // States that stay (a static choice, or stateSelect holding them) must not become singular.
    bool held = !set.dynamic || !best.ok || best.trueDerivatives == current_[s];
    structure::StateChoice numeric = structure::chooseStates(set, values_, SelectionPhase::Numeric);
    if (!held || !numeric.ok || !(quality < kSingularRatio * numeric.quality)) continue;
    std::string hint =
        set.dynamic ? "stateSelect keeps them (StateSelect.always or prefer); relax it"
                    : "the block has too many candidates for dynamic state selection; give states "
                      "that stay valid over the whole run stateSelect = StateSelect.prefer";
    throw SolverError(
        "at t = " + timeText(t) + " the states of the constraint equations " + blockText(s) + " (" +
            names(structure::selectedStates(set, current_[s])) + ", chosen among " +
            names(structure::stateCandidates(set)) +
            ") have become singular: the Jacobian of the constraints with respect to the dummy "
            "derivatives has (nearly) lost its rank; states that would work here: " +
            names(structure::selectedStates(set, numeric.trueDerivatives)) + "; " + hint,
        t);
  }
  if (!changed) return;
  // Restart IDA with the new states from the current point.
  solver.reinit(t, y, yp);
  if (nextTime > t) solver.calcConsistentInitialConditions(nextTime);
}

std::string StateSelector::diagnosis(IdaSolver& solver) {
  evaluate(solver.time(), solver.y().data(), solver.yp().data());
  std::string out;
  for (std::size_t s = 0; s < current_.size(); ++s) {
    const StateSet& set = model_.stateSets[s];
    // Against the best choice by numbers alone: stateSelect may be what holds the states here.
    structure::StateChoice best = structure::chooseStates(set, values_, SelectionPhase::Numeric);
    double quality = structure::selectionQuality(set, values_, current_[s]);
    if (best.ok && !(quality < kBlameRatio * best.quality)) continue;
    out += "; the states of the constraint equations " + blockText(s) + " (" +
           names(structure::selectedStates(set, current_[s])) + ", chosen among " +
           names(structure::stateCandidates(set)) + ") are nearly singular here" +
           (best.ok ? " (" + names(structure::selectedStates(set, best.trueDerivatives)) +
                          " would do; check stateSelect)"
                    : ", and so is every other choice: the constraints are not independent here");
  }
  return out;
}

bool StateSelector::advanceTo(IdaSolver& solver, double tout, double stop) {
  if (!active()) return solver.advanceTo(tout, stop);
  for (;;) {
    double t = solver.time();
    double h = std::abs(solver.stats().lastStep);
    double piece = h > 0.0 ? h : kFirstPiece * std::abs(tout - t);
    double next = t + piece < tout ? t + piece : tout;
    bool root = false;
    try {
      root = solver.advanceTo(next, stop);
    } catch (const SolverError& e) {
      std::string more = diagnosis(solver);
      if (more.empty()) throw;
      throw SolverError(e.what() + more, e.time());
    }
    if (root) return true;
    check(solver, tout);
    if (next == tout) return false;
  }
}

}  // namespace pneumo::sim
