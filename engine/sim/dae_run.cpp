// One run's data of a compiled model as the DAE IDA integrates (dae_run.h).
#include "engine/sim/dae_run.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "engine/sim/parameters.h"
#include "engine/sim/simulate.h"

namespace pneumo::sim {
namespace {

// A discrete-state version no other bank has had (DaeRun::discreteStateVersion).
std::uint64_t newDiscreteStateVersion() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}

}  // namespace

DaeRun::DaeRun(const structure::CompiledModel& model, std::vector<double> parameters)
    : model_(model),
      discreteState_(std::move(parameters)),
      discreteStateVersion_(newDiscreteStateVersion()),
      pre_(model.flat.variables.size(), 0.0),
      relations_(model.flat.relations.size(), 0.0),
      samples_(model.flat.samples.size(), 0.0),
      differential_(model.differential),
      outputTape_(&model.outputTape) {
  const structure::CompiledModel::Events& ev = model.events;
  // The shared work array fits every tape of the simulation.
  std::size_t work = 1;
  for (const sym::Tape* tape : model.simulationTapes()) work = std::max(work, tape->workSize());
  work_.resize(work);
  for (auto [tape, caches] : {std::pair{&model.residualTape, &residualCache_},
                              std::pair{&model.jacobianTape, &jacobianCache_},
                              std::pair{&ev.crossingTape, &rootsCache_}}) {
    tape->prepare(caches->interpreted);
    tape->prepare(caches->native);
  }
  model.outputTape.prepare(outputsCache_);
  model.preTape.prepare(preCache_);
  preValues_.resize(model.preRead.size());
}

void DaeRun::refreshPre(double t, const double* y, const double* yp, bool all) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  if (all) {
    std::vector<double> values(model_.outputTape.numOutputs());
    model_.outputTape.eval(banks.data(), values.data(), work_.data());
    std::copy(values.begin(), values.begin() + static_cast<long>(pre_.size()), pre_.begin());
    return;
  }
  model_.preTape.evalCached(banks.data(), preValues_.data(), preCache_, discreteStateVersion_);
  for (std::size_t k = 0; k < model_.preRead.size(); ++k) pre_[model_.preRead[k]] = preValues_[k];
}

void DaeRun::setDiscreteState(std::vector<double> values) {
  discreteState_ = std::move(values);
  discreteStateVersion_ = newDiscreteStateVersion();
}

void DaeRun::setDiscreteValue(std::size_t slot, double value) {
  discreteState_.at(slot) = value;
  discreteStateVersion_ = newDiscreteStateVersion();
}

void DaeRun::residual(double t, const double* y, const double* yp, double* r) {
  if (interrupt_ && *interrupt_) throw Interrupted(t, static_cast<int>(*interrupt_));
  scalars_[0] = t;
  evalHot(model_.residualTape, native_.residual, residualCache_, banksAt(y, yp), r);
}

void DaeRun::jacobian(double t, const double* y, const double* yp, double cj, double* values) {
  scalars_[0] = t;
  scalars_[1] = cj;
  evalHot(model_.jacobianTape, native_.jacobian, jacobianCache_, banksAt(y, yp), values);
}

void DaeRun::evalHot(const sym::Tape& tape, NativeFn native, HotCaches& caches, const Banks& banks,
                     double* out) {
  if (native) {
    const bool recompute =
        tape.refreshInvariants(banks.data(), caches.native, discreteStateVersion_);
    native(banks.data(), out, caches.native.work.data(), recompute ? 1 : 0);
  } else {
    tape.evalCached(banks.data(), out, caches.interpreted, discreteStateVersion_);
  }
}

void DaeRun::eval(const sym::Tape& tape, double t, const double* y, const double* yp, double* out) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  tape.eval(banks.data(), out, work_.data());
}

void DaeRun::roots(double t, const double* y, const double* yp, double* g) {
  scalars_[0] = t;
  evalHot(model_.events.crossingTape, native_.roots, rootsCache_, banksAt(y, yp), g);
}

double DaeRun::nominal(int i) const {
  const flat::Variable& v = model_.flat.variables[model_.unknownVar[i]];
  double n = v.nominal ? std::abs(evalParameterExpr(*v.nominal)) : 1.0;
  return n > 0.0 && std::isfinite(n) ? n : 1.0;
}

std::string DaeRun::variableName(int i) const {
  return model_.flat.variables[model_.unknownVar[i]].name;
}

std::string DaeRun::equationDescription(int i) const {
  if (i < 0 || static_cast<std::size_t>(i) >= model_.residualOrigin.size()) return "";
  int origin = model_.residualOrigin[i];
  if (origin < 0 || static_cast<std::size_t>(origin) >= model_.flat.equations.size()) return "";
  const flat::Equation& e = model_.flat.equations[origin];
  auto name = [this](sym::SymbolId s) { return model_.flat.symbolName(s); };
  std::string text =
      model_.flat.graph.toString(e.lhs, name) + " = " + model_.flat.graph.toString(e.rhs, name);
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return "'" + text + "'" + (e.loc.valid() ? " at " + e.loc.str() : "") +
         (e.origin.empty() ? "" : " in " + e.origin);
}

double DaeRun::evalParameterExpr(sym::Ex e) const {
  return evalWithParameters(model_, e, discreteState_);
}

std::vector<double> DaeRun::initialY() const {
  std::vector<double> y(model_.unknownVar.size(), 0.0);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const flat::Variable& v = model_.flat.variables[model_.unknownVar[k]];
    if (v.start) y[k] = evalParameterExpr(*v.start);
  }
  return y;
}

std::vector<double> DaeRun::absoluteTolerances(double atol) const {
  std::vector<double> tol(model_.unknownVar.size(), atol);
  for (std::size_t k = 0; k < tol.size(); ++k) {
    const flat::Variable& v = model_.flat.variables[model_.unknownVar[k]];
    if (v.nominal) tol[k] = atol * std::abs(evalParameterExpr(*v.nominal));
    if (!(tol[k] > 0.0)) tol[k] = atol;
  }
  return tol;
}

void DaeRun::selectOutputs(const std::vector<int>& vars) {
  std::vector<sym::Ex> roots;
  for (int v : vars) roots.push_back(model_.outputExpr[v]);
  std::size_t numVars = model_.flat.variables.size();
  for (std::size_t a = numVars; a < model_.outputExpr.size(); ++a)
    roots.push_back(model_.outputExpr[a]);
  selectedOutputs_ = sym::Tape::lower(
      model_.flat.graph, roots, [this](sym::SymbolId s) { return structure::slotOf(model_, s); },
      structure::kInvariantBanks);
  outputTape_ = &selectedOutputs_;
  outputTape_->prepare(outputsCache_);
}

void DaeRun::outputs(double t, const double* y, const double* yp, std::vector<double>& out) {
  scalars_[0] = t;
  const Banks banks = banksAt(y, yp);
  out.resize(outputTape_->numOutputs());
  outputTape_->evalCached(banks.data(), out.data(), outputsCache_, discreteStateVersion_);
}

}  // namespace pneumo::sim
