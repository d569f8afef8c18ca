// What is generated: the checks, the times, the kinds of parameters, the consistent initial
// point, the initialisation system, the mode relations, the event shortcuts and the LU choice.
#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"
#include "engine/lang/number_text.h"
#include "engine/sim/simulate.h"
#include "engine/sym/function.h"

namespace pneumo::codegen::detail {

namespace {

// The first external "C" function (a program run by loaded native code) that fn runs, itself
// or through the functions it calls, or null.
const sym::FunctionProgram* externalCallee(const sym::FunctionProgram& fn) {
  std::set<const sym::FunctionProgram*> seen = {&fn};
  std::vector<const sym::FunctionProgram*> open = {&fn};
  while (!open.empty()) {
    const sym::FunctionProgram* p = open.back();
    open.pop_back();
    if (p->native) return p;
    for (const sym::Tape& tape : p->stepTapes()) {
      for (const sym::TapeCall& call : tape.calls()) {
        if (seen.insert(call.fn.get()).second) open.push_back(call.fn.get());
      }
    }
  }
  return nullptr;
}

}  // namespace

void Generator::checkSupported() {
  if (!cm_.stateSets.empty()) {
    throw ModelError(
        fm_.loc, "codegen: model '" + fm_.name +
                     "' needs dynamic state selection (index reduction chose states at run time); "
                     "code generation supports models with a fixed choice of states only");
  }
  if (!cm_.initial.unsupported.empty()) {
    throw ModelError(cm_.initial.unsupportedLoc, "codegen: " + cm_.initial.unsupported);
  }
  if (!cm_.initial.preStarts.empty()) {
    const structure::PreStart& p = cm_.initial.preStarts.front();
    const std::string& name = fm_.variables[static_cast<std::size_t>(p.var)].name;
    throw ModelError(fm_.initialEquations[static_cast<std::size_t>(p.equation)].loc,
                     "codegen: the initial equation pre(" + name +
                         ") = ... sets the value before "
                         "the start of '" +
                         name +
                         "', which an equation computes; generated code "
                         "does not support that yet: simulate the model with pneumo simulate");
  }
  // Refused before any file is written: generated folders do not carry external C code.
  const sym::Graph& g = fm_.graph;
  for (sym::Ex e = 0; e < static_cast<sym::Ex>(g.size()); ++e) {
    const sym::Node& n = g.node(e);
    if (n.op != sym::Op::Call) continue;
    if (const sym::FunctionProgram* ext = externalCallee(*g.callTarget(n.symbol).fn)) {
      throw ModelError(fm_.loc,
                       "codegen: model '" + fm_.name + "' calls the external \"C\" function '" +
                           ext->name +
                           "' at simulation time; generated C++ and FMUs do not contain "
                           "external C code yet: simulate the model with 'pneumo simulate'");
    }
  }
}

void Generator::chooseTimes() {
  const flat::Experiment& ex = fm_.experiment;
  start_ = ex.startTime.value_or(0.0);
  stop_ = ex.stopTime.value_or(1.0);
  interval_ = ex.interval.value_or((stop_ - start_) / 500.0);
  step_ = opt_.step.value_or(std::min(interval_, 1e-3));
  if (!(step_ > 0.0) || !std::isfinite(step_))
    throw ModelError({}, "codegen: --step must be positive, got " + lang::shortNumber(step_));
  // Output rows every whole number of steps.
  outputEvery_ = std::max<long>(1, std::lround(interval_ / step_));
}

void Generator::classifyParameters() {
  kind_.assign(np_, ParamKind::Fixed);
  std::vector<bool> freeSlot(np_, false);
  for (int s : cm_.initial.freeParameters) freeSlot[s] = true;
  for (std::size_t slot = 0; slot < np_; ++slot) {
    const int var = cm_.parameterVar[slot];
    const flat::Variable& v = fm_.variables[var];
    const VarRole role = cm_.varInfo[var].role;
    if (role == VarRole::Input) {
      kind_[slot] = ParamKind::Input;
      continue;
    }
    if (role == VarRole::Discrete) {
      kind_[slot] = ParamKind::Discrete;
      continue;
    }
    if (v.type == flat::BaseType::String || v.variability == flat::Variability::Constant ||
        v.structural)
      continue;
    bool dependsOnOthers = false;
    if (v.binding && !freeSlot[slot]) {
      for (sym::SymbolId s : fm_.graph.symbols(*v.binding))
        dependsOnOthers = dependsOnOthers || flat::isVarSymbol(s);
    }
    kind_[slot] = dependsOnOthers ? ParamKind::Computed : ParamKind::Field;
  }
  // Fields get unique identifiers.
  std::set<std::string> used;
  field_.assign(np_, "");
  for (std::size_t slot = 0; slot < np_; ++slot) {
    if (kind_[slot] != ParamKind::Field) continue;
    std::string id = identifier(fm_.variables[cm_.parameterVar[slot]].name);
    std::string unique = id;
    for (int k = 2; used.count(unique); ++k) unique = id + "_" + std::to_string(k);
    used.insert(unique);
    field_[slot] = unique;
  }
  // Computed parameters in dependency order.
  std::vector<int> state(np_, 0);
  std::function<void(int)> visit = [&](int slot) {
    if (state[slot] != 0) return;
    state[slot] = 1;
    const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
    for (sym::SymbolId s : fm_.graph.symbols(*v.binding)) {
      if (!flat::isVarSymbol(s)) continue;
      const int other = cm_.varInfo[flat::varOfSymbol(s)].parameter;
      if (other >= 0 && kind_[other] == ParamKind::Computed) visit(other);
    }
    state[slot] = 2;
    computedOrder_.push_back(slot);
  };
  for (std::size_t slot = 0; slot < np_; ++slot) {
    if (kind_[slot] == ParamKind::Computed) visit(static_cast<int>(slot));
  }
}

void Generator::consistentPoint() {
  sim::DaeRun dae(cm_, defaults_);
  y0_ = dae.initialY();
  yp0_.assign(static_cast<std::size_t>(n_), 0.0);
  params0_ = defaults_;
  std::vector<double> values(cm_.outputTape.numOutputs());
  if (!values.empty()) dae.eval(cm_.outputTape, start_, y0_.data(), yp0_.data(), values.data());
  std::copy(values.begin(), values.begin() + static_cast<long>(nv_), dae.preBank().begin());
  std::vector<double> literal(cm_.events.relationTape.numOutputs());
  if (!literal.empty())
    dae.eval(cm_.events.relationTape, start_, y0_.data(), yp0_.data(), literal.data());
  dae.relationBank() = literal;
  if (point_.failure.empty()) {
    y0_ = point_.y;
    yp0_ = point_.yp;
    params0_ = point_.parameters;
    dae.setDiscreteState(point_.parameters);
  } else {
    result_.notes.push_back(
        std::string("the interpreter's initialisation failed at code generation (") +
        point_.failure + "); the sparse LU pivots were chosen at the start values");
  }
  stepSample_.assign(static_cast<std::size_t>(cm_.pattern.nonZeros()), 0.0);
  if (n_ > 0) dae.jacobian(start_, y0_.data(), yp0_.data(), 1.0 / step_, stepSample_.data());
  // The projection after events solves with dF/dy' in state columns and dF/dy in algebraic
  // ones: a matrix of its own, with its own pivots.
  projSample_.assign(stepSample_.size(), 0.0);
  if (n_ > 0) {
    std::vector<double> at0(stepSample_.size()), at1(stepSample_.size());
    dae.jacobian(start_, y0_.data(), yp0_.data(), 0.0, at0.data());
    dae.jacobian(start_, y0_.data(), yp0_.data(), 1.0, at1.data());
    for (int k = 0; k < n_; ++k) {
      for (int q = cm_.pattern.colPtr[k]; q < cm_.pattern.colPtr[k + 1]; ++q)
        projSample_[q] = cm_.differential[k] ? at1[q] - at0[q] : at0[q];
    }
  }
  dae.setInitial(true);
  initSampleAll_.assign(cm_.initial.entryRow.size(), 0.0);
  if (!initSampleAll_.empty()) {
    // The initial problem reads lambda = 1 where the DAE reads cj.
    std::vector<double> scratch(static_cast<std::size_t>(cm_.pattern.nonZeros()) + 1);
    if (n_ > 0) dae.jacobian(start_, y0_.data(), yp0_.data(), 1.0, scratch.data());
    dae.eval(cm_.initial.jacobianTape, start_, y0_.data(), yp0_.data(), initSampleAll_.data());
  }
  dae.setInitial(false);
}

void Generator::findModeRelations() {
  std::vector<bool> read(fm_.relations.size(), false);
  for (const sym::Instr& in : cm_.residualTape.instructions()) {
    if (in.op == sym::Op::Symbol && in.b == structure::kBankRelations && in.c < read.size())
      read[in.c] = true;
  }
  for (int k : cm_.events.crossingRelations) {
    if (read[static_cast<std::size_t>(k)]) modeRelations_.push_back(k);
  }
  if (!modeRelations_.empty() && opt_.modeRedos > 0)
    result_.notes.push_back(str(modeRelations_.size()) +
                            " relations of the state switch the equations: a step in which one "
                            "changes is taken again (at most " +
                            str(opt_.modeRedos) + " times)");
}

void Generator::analyzeEvents() {
  const CompiledModel::Events& ev = cm_.events;
  std::vector<const sym::Tape*> tapes = {
      &cm_.residualTape, &cm_.jacobianTape, &cm_.outputTape,           &ev.relationTape,
      &ev.whenTape,      &ev.sampleTape,    &cm_.initial.residualTape, &cm_.initial.jacobianTape};
  std::set<int> assigned;
  bool reinits = false;
  for (const auto& clause : ev.clauses) {
    for (const auto& branch : clause) {
      for (const auto& a : branch.actions) {
        if (a.kind == flat::WhenAction::Kind::Assign) assigned.insert(a.slot);
        reinits = reinits || a.kind == flat::WhenAction::Kind::Reinit;
        if (a.kind != flat::WhenAction::Kind::Terminate) tapes.push_back(&a.value);
      }
    }
  }
  std::set<int> preRead;
  for (const sym::Tape* tape : tapes) {
    for (const sym::Instr& in : tape->instructions()) {
      if (in.op == sym::Op::Symbol && in.b == structure::kBankPre && in.c < nv_)
        preRead.insert(static_cast<int>(in.c));
    }
  }
  preVars_.assign(preRead.begin(), preRead.end());
  // The banks the relations and when-conditions read.
  auto reads = [&](const sym::Tape& tape, bool& pre, bool& changeable) {
    for (const sym::Instr& in : tape.instructions()) {
      if (in.op != sym::Op::Symbol) continue;
      pre = pre || in.b == structure::kBankPre;
      changeable =
          changeable || in.b == structure::kBankPre ||
          (in.b == structure::kBankDiscreteState && assigned.count(static_cast<int>(in.c))) ||
          (reinits && (in.b == structure::kBankY || in.b == structure::kBankYp));
    }
  };
  bool relationsPre = false, relationsChangeable = false, whenPre = false, whenChangeable = false;
  reads(ev.relationTape, relationsPre, relationsChangeable);
  reads(ev.whenTape, whenPre, whenChangeable);
  relationsReadPre_ = relationsPre;
  confirmRound_ = relationsChangeable || whenChangeable;
}

void Generator::checkSamples() {
  const std::size_t ns = fm_.samples.size();
  if (ns == 0) return;
  sim::DaeRun dae(cm_, defaults_);
  std::vector<double> parts(2 * ns);
  dae.eval(cm_.events.sampleTape, start_, y0_.data(), yp0_.data(), parts.data());
  for (std::size_t k = 0; k < ns; ++k) {
    const double s0 = parts[2 * k], iv = parts[2 * k + 1];
    const double every = iv / step_, offset = (s0 - start_) / step_;
    auto whole = [](double x) {
      return std::abs(x - std::round(x)) <= kMultipleTolerance * std::max(1.0, std::abs(x));
    };
    if (!(iv > 0.0) || !whole(every) || std::lround(every) < 1 || !whole(offset)) {
      throw ModelError(
          fm_.samples[k].loc,
          "codegen: sample(" + lang::shortNumber(s0) + ", " + lang::shortNumber(iv) +
              ") does not fall on the fixed step " + lang::shortNumber(step_) +
              " s: its start and interval must be whole multiples of the step; choose --step " +
              lang::shortNumber(iv / std::max(1.0, std::ceil(iv / step_))) +
              " or another divisor of " + lang::shortNumber(iv));
    }
    result_.notes.push_back("sample " + str(k) + " (" + fm_.samples[k].loc.str() + "): every " +
                            str(static_cast<std::size_t>(std::lround(every))) +
                            " steps, first at step " + std::to_string(std::lround(offset)));
  }
}

void Generator::buildInitSystem() {
  const structure::InitialProblem& ip = cm_.initial;
  st_ = structure::analyzeInitial(cm_, false);
  structure::InitialPattern pattern = structure::initialPattern(cm_, st_);
  initColPtr_ = std::move(pattern.colPtr);
  initRowIdx_ = std::move(pattern.rowIdx);
  initColOf_ = std::move(pattern.colOf);
  initSource_ = std::move(pattern.source);
  // Nominal sizes of the unknowns, and the start guess.
  sim::DaeRun dae(cm_, defaults_);
  std::vector<double> start = dae.initialY();
  for (int c : st_.columns) {
    const flat::Variable& v = fm_.variables[c >= 2 * n_ ? cm_.parameterVar[ip.slotOfColumn(n_, c)]
                                                        : cm_.unknownVar[c % n_]];
    double scale = v.nominal ? std::abs(fm_.graph.evaluate(
                                   *v.nominal, [&](sym::SymbolId s) { return paramValue(s); }))
                             : 0.0;
    double base = c < 2 * n_ ? start[c % n_] : defaults_[ip.slotOfColumn(n_, c)];
    if (!(scale > 0.0) || !std::isfinite(scale))
      scale = std::abs(base) > 0.0 ? std::abs(base) : 1.0;
    initScale_.push_back(scale);
  }
  for (int src : initSource_) initSample_.push_back(src >= 0 ? initSampleAll_[src] : 1.0);
}

double Generator::paramValue(sym::SymbolId s) const {
  if (!flat::isVarSymbol(s)) return 0.0;
  const int p = cm_.varInfo[flat::varOfSymbol(s)].parameter;
  return p < 0 ? 0.0 : defaults_[p];
}

void Generator::chooseStepLu() {
  stepDense_ = dense(n_);
  if (!stepDense_ || n_ < 8) return;
  try {
    const LuProgram p = buildLuProgram(n_, cm_.pattern.colPtr, cm_.pattern.rowIdx, stepSample_);
    const double sparseOps = static_cast<double>(p.updateDst.size() + p.nnzLu);
    const double denseOps = static_cast<double>(n_) * n_ * n_ / 3.0;
    stepDense_ = 2.0 * sparseOps >= denseOps;
  } catch (const std::runtime_error&) {
    // A structurally singular pattern keeps the dense LU with partial pivoting.
  }
}

}  // namespace pneumo::codegen::detail
