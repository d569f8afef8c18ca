#include "codegen/codegen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "codegen/fmu.h"
#include "codegen/lu_program.h"
#include "codegen/tape_printer.h"
#include "codegen/templates.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/initial_problem.h"

namespace pneumo::codegen {

using lang::ModelError;
using structure::CompiledModel;
using structure::VarRole;

namespace {

// Relations are evaluated this fraction of a step after the step's end, so
// a relation of time alone takes its value just after an instant, as the
// interpreter's exact time events do.
constexpr double kTimeNudge = 1e-6;
// Sample intervals and starts must be multiples of the step to this relative precision.
constexpr double kMultipleTolerance = 1e-6;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
// Short form for messages: 0.003, not 0.0030000000000000001.
std::string shortNum(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string str(std::size_t v) { return std::to_string(v); }
std::string str(int v) { return std::to_string(v); }
// Sizes of arrays: at least 1, so zero-sized models still compile.
std::string dim(std::size_t v) { return std::to_string(std::max<std::size_t>(v, 1)); }

// A C++ identifier from a dotted Modelica name: tank.port.p -> tank_port_p.
std::string identifier(const std::string& name) {
  std::string s;
  for (char ch : name) s += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  while (!s.empty() && s.back() == '_') s.pop_back();
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "v_" + s;
  return s;
}

// Text that is safe inside a C++ string literal or a comment.
std::string escaped(const std::string& text) {
  std::string s;
  for (char ch : text) {
    if (ch == '"' || ch == '\\') s += '\\';
    if (ch == '\n') {
      s += "\\n";
      continue;
    }
    s += ch;
  }
  return s;
}
std::string commentSafe(std::string text) {
  for (std::size_t p; (p = text.find("*/")) != std::string::npos;) text.replace(p, 2, "* /");
  for (char& ch : text) {
    if (ch == '\n') ch = ' ';
  }
  return text;
}

// The runtime's Scheme enumerator of a --scheme name (empty: not a scheme).
std::string schemeEnumerator(const std::string& scheme) {
  if (scheme == "sdirk3") return "Sdirk3";
  if (scheme == "sdirk2") return "Sdirk2";
  if (scheme == "bdf2") return "Bdf2";
  if (scheme == "euler") return "ImplicitEuler";
  return "";
}

std::string schemeDescription(const std::string& scheme) {
  if (scheme == "sdirk3") return "3-stage order-3 L-stable SDIRK (Alexander)";
  if (scheme == "sdirk2") return "2-stage order-2 L-stable SDIRK (Alexander)";
  if (scheme == "bdf2") return "BDF2 (started by implicit Euler)";
  return "implicit Euler";
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

class Generator {
 public:
  Generator(const CompiledModel& cm, const Options& options, std::string directory)
      : cm_(cm), fm_(cm.flat), opt_(options), dir_(std::move(directory)), printer_(tables_) {}

  Result run() {
    checkSupported();
    name_ = opt_.name.empty() ? identifier(fm_.name) : identifier(opt_.name);
    std::transform(name_.begin(), name_.end(), name_.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (schemeEnumerator(opt_.scheme).empty()) {
      throw ModelError({},
                       "codegen: --scheme must be 'sdirk3', 'sdirk2', 'bdf2' or 'euler', not '" +
                           opt_.scheme + "'");
    }
    n_ = cm_.pattern.n;
    nv_ = fm_.variables.size();
    np_ = cm_.parameterVar.size();
    defaults_ = sim::parameterValues(cm_, {});
    chooseTimes();
    classifyParameters();
    consistentPoint();
    checkSamples();
    buildInitSystem();
    findModeRelations();
    analyzeEvents();
    result_.name = name_;
    result_.directory = dir_;
    result_.step = step_;
    emitHeader();
    emitSource();
    emitSil();
    emitRt();
    emitCmake();
    for (const auto& [path, text] : runtimeFiles()) {
      if (path.rfind("fmi2/", 0) != 0 || opt_.fmu) put(path, text);
    }
    if (opt_.fmu) emitFmu();
    return result_;
  }

 private:
  // ---- Analysis -------------------------------------------------------------

  void checkSupported() {
    if (!cm_.stateSets.empty()) {
      throw ModelError(
          fm_.loc,
          "codegen: model '" + fm_.name +
              "' needs dynamic state selection (index reduction chose states at run time); "
              "code generation supports models with a fixed choice of states only");
    }
    if (!cm_.initial.unsupported.empty()) {
      throw ModelError(cm_.initial.unsupportedLoc, "codegen: " + cm_.initial.unsupported);
    }
  }

  void chooseTimes() {
    const flat::Experiment& ex = fm_.experiment;
    start_ = ex.startTime.value_or(0.0);
    stop_ = ex.stopTime.value_or(1.0);
    interval_ = ex.interval.value_or((stop_ - start_) / 500.0);
    step_ = opt_.step.value_or(std::min(interval_, 1e-3));
    if (!(step_ > 0.0) || !std::isfinite(step_))
      throw ModelError({}, "codegen: --step must be positive, got " + shortNum(step_));
    // Output rows every whole number of steps.
    outputEvery_ = std::max<long>(1, std::lround(interval_ / step_));
  }

  // Settable fields, fixed values and bindings computed from other parameters.
  void classifyParameters() {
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

  // The interpreter's consistent initial point: samples of the Newton matrices for the sparse LU's
  // pivots.
  void consistentPoint() {
    sim::CompiledDae dae(cm_, defaults_);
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
    try {
      sim::InitOptions init;
      init.time = start_;
      init.eventBanks = {dae.preBank().data(), dae.relationBank().data(), dae.sampleBank().data()};
      sim::InitResult r = sim::initialize(cm_, defaults_, init);
      y0_ = r.y;
      yp0_ = r.yp;
      params0_ = r.parameters;
      dae.setParameters(r.parameters);
    } catch (const std::exception& e) {
      result_.notes.push_back(
          std::string("the interpreter's initialisation failed at code generation (") + e.what() +
          "); the sparse LU pivots were chosen at the start values");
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

  // Mode relations: crossing relations (of the state) that the residual reads. A step in
  // which one changes is taken again with its value at the step's end.
  void findModeRelations() {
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

  // What the event iteration can leave out: pre() of the variables that nothing reads, the
  // confirming round when the relations and when-conditions read nothing that the when-clauses
  // assign or reinit, the relations' second evaluation when they read no pre().
  void analyzeEvents() {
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
        changeable = changeable || in.b == structure::kBankPre ||
                     (in.b == structure::kBankParams && assigned.count(static_cast<int>(in.c))) ||
                     (reinits && (in.b == structure::kBankY || in.b == structure::kBankYp));
      }
    };
    bool relationsPre = false, relationsChangeable = false, whenPre = false, whenChangeable = false;
    reads(ev.relationTape, relationsPre, relationsChangeable);
    reads(ev.whenTape, whenPre, whenChangeable);
    relationsReadPre_ = relationsPre;
    confirmRound_ = relationsChangeable || whenChangeable;
  }

  // Every sample() must fall on steps: interval and start multiples of the step.
  void checkSamples() {
    const std::size_t ns = fm_.samples.size();
    if (ns == 0) return;
    sim::CompiledDae dae(cm_, defaults_);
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
            "codegen: sample(" + shortNum(s0) + ", " + shortNum(iv) +
                ") does not fall on the fixed step " + shortNum(step_) +
                " s: its start and interval must be whole multiples of the step; choose --step " +
                shortNum(iv / std::max(1.0, std::ceil(iv / step_))) + " or another divisor of " +
                shortNum(iv));
      }
      result_.notes.push_back("sample " + str(k) + " (" + fm_.samples[k].loc.str() + "): every " +
                              str(static_cast<std::size_t>(std::lround(every))) +
                              " steps, first at step " + std::to_string(std::lround(offset)));
    }
  }

  // The initialisation as a compact square system (as sim/initialization.cpp builds it).
  void buildInitSystem() {
    const structure::InitialProblem& ip = cm_.initial;
    st_ = structure::analyzeInitial(cm_, false);
    structure::InitialPattern pattern = structure::initialPattern(cm_, st_);
    initColPtr_ = std::move(pattern.colPtr);
    initRowIdx_ = std::move(pattern.rowIdx);
    initColOf_ = std::move(pattern.colOf);
    initSource_ = std::move(pattern.source);
    // Nominal sizes of the unknowns, and the start guess.
    sim::CompiledDae dae(cm_, defaults_);
    std::vector<double> start = dae.initialY();
    for (int c : st_.columns) {
      const flat::Variable& v =
          fm_.variables[c >= 2 * n_ ? cm_.parameterVar[ip.freeParameters[c - 2 * n_]]
                                    : cm_.unknownVar[c % n_]];
      double scale = v.nominal ? std::abs(fm_.graph.evaluate(
                                     *v.nominal, [&](sym::SymbolId s) { return paramValue(s); }))
                               : 0.0;
      double base = c < 2 * n_ ? start[c % n_] : defaults_[ip.freeParameters[c - 2 * n_]];
      if (!(scale > 0.0) || !std::isfinite(scale))
        scale = std::abs(base) > 0.0 ? std::abs(base) : 1.0;
      initScale_.push_back(scale);
    }
    for (int src : initSource_) initSample_.push_back(src >= 0 ? initSampleAll_[src] : 1.0);
  }

  double paramValue(sym::SymbolId s) const {
    if (!flat::isVarSymbol(s)) return 0.0;
    const int p = cm_.varInfo[flat::varOfSymbol(s)].parameter;
    return p < 0 ? 0.0 : defaults_[p];
  }

  // ---- Printing helpers -----------------------------------------------------

  // How tapes read the banks in a given function.
  struct Banks {
    std::string y = "y_", yp = "yp_", cj = "cj";
  };

  BankReader reader(const Banks& b) {
    return [this, b](std::uint32_t bank, std::uint32_t index) -> std::string {
      switch (bank) {
        case structure::kBankScalars:
          return index == 0 ? "t" : index == 1 ? b.cj : "initial_";
        case structure::kBankY:
          return b.y + "[" + str(static_cast<std::size_t>(index)) + "] /* " +
                 commentSafe(unknownName(index)) + " */";
        case structure::kBankYp:
          return b.yp + "[" + str(static_cast<std::size_t>(index)) + "] /* der(" +
                 commentSafe(unknownName(index)) + ") */";
        case structure::kBankParams:
          return "p_[" + str(static_cast<std::size_t>(index)) + "] /* " +
                 commentSafe(fm_.variables[cm_.parameterVar[index]].name) + " */";
        case structure::kBankPre:
          return "pre_[" + str(static_cast<std::size_t>(index)) + "] /* pre(" +
                 commentSafe(fm_.variables[index].name) + ") */";
        case structure::kBankRelations:
          return "rel_[" + str(static_cast<std::size_t>(index)) + "]";
        case structure::kBankSamples:
          return "smp_[" + str(static_cast<std::size_t>(index)) + "]";
        default:
          throw std::logic_error("codegen: unknown tape bank");
      }
    };
  }

  std::string unknownName(std::uint32_t k) const { return fm_.variables[cm_.unknownVar[k]].name; }

  // Statements of a tape whose outputs are assigned by assign(i, expr).
  // With a shared scope, expressions printed before in the scope are reused (tape_printer.h).
  std::string printTape(const sym::Tape& tape, const Banks& banks, const std::string& indent,
                        const std::function<std::string(std::size_t, const std::string&)>& assign,
                        SharedScope* shared = nullptr) {
    std::string out;
    std::vector<std::string> outputs = printer_.print(tape, reader(banks), out, indent, shared);
    for (std::size_t i = 0; i < outputs.size(); ++i) out += indent + assign(i, outputs[i]) + "\n";
    return out;
  }

  // A tape of expressions of the flat graph (start values, bindings).
  sym::Tape tapeOf(const std::vector<sym::Ex>& roots) const {
    return sym::Tape::compile(fm_.graph, roots,
                              [this](sym::SymbolId s) { return structure::slotOf(cm_, s); });
  }

  void put(const std::string& relative, const std::string& text) {
    writeFile(std::filesystem::path(dir_) / relative, text);
    result_.files.push_back(relative);
  }

  bool dense(int size) const { return size <= opt_.denseThreshold; }
  bool stepDense_ = true;

  std::vector<int> logColumns() const {
    std::vector<int> cols;
    for (std::size_t v = 0; v < nv_; ++v) {
      if (cm_.varInfo[v].role != VarRole::Parameter) cols.push_back(static_cast<int>(v));
    }
    return cols;
  }
  std::vector<int> topLevel(flat::Causality c) const {
    std::vector<int> vars;
    for (std::size_t v = 0; v < nv_; ++v) {
      const flat::Variable& var = fm_.variables[v];
      if (c == flat::Causality::Input
              ? cm_.varInfo[v].role == VarRole::Input
              : var.causality == c && var.name.find('.') == std::string::npos) {
        vars.push_back(static_cast<int>(v));
      }
    }
    return vars;
  }
  static std::string intList(const std::vector<int>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return v.empty() ? "0" : s;
  }

  std::string stepLuType() const {
    return stepDense_
               ? "pneumo::rt::DenseLu<kNumUnknowns>"
               : "pneumo::rt::SparseLuDenseFallback<kNumUnknowns, " + str(stepLu_.nnzLu) + ">";
  }
  std::string initLuType() const {
    return dense(st_.size()) ? "pneumo::rt::DenseLu<kInitSize>"
                             : "pneumo::rt::SparseLu<kInitSize, " + str(initLu_.nnzLu) + ">";
  }

  // ---- The model header -----------------------------------------------------

  // The step's Newton matrix (and the projection's, of the same pattern): dense up to the
  // threshold, unless the sparse elimination with its fixed pivots needs fewer than half the
  // multiply-adds of the dense one (n^3/3), as for the knee rig's 22 unknowns and 98 entries.
  void chooseStepLu() {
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

  void emitHeader() {
    chooseStepLu();
    if (!stepDense_)
      stepLu_ = buildLuProgram(n_, cm_.pattern.colPtr, cm_.pattern.rowIdx, stepSample_);
    if (!stepDense_)
      projLu_ = buildLuProgram(n_, cm_.pattern.colPtr, cm_.pattern.rowIdx, projSample_);
    if (!dense(st_.size()))
      initLu_ = buildLuProgram(st_.size(), initColPtr_, initRowIdx_, initSample_);
    result_.notes.push_back(
        "Newton matrix: " + str(n_) + " unknowns, " + str(cm_.pattern.nonZeros()) + " entries, " +
        (stepDense_ ? "dense LU with partial pivoting"
                    : "sparse LU with fixed pivots (" + str(stepLu_.nnzLu) +
                          " entries with fill), a dense LU where a fixed pivot vanishes"));
    const std::vector<int> inputs = topLevel(flat::Causality::Input),
                           outputs = topLevel(flat::Causality::Output);
    const std::vector<int> cols = logColumns();
    int reinits = 0;
    for (const auto& clause : cm_.events.clauses) {
      for (const auto& branch : clause) {
        for (const auto& a : branch.actions) reinits += a.kind == flat::WhenAction::Kind::Reinit;
      }
    }
    numReinits_ = reinits;
    std::string h;
    h += "// " + name_ + "_model.h: model " + fm_.name + ", generated by pneumo codegen" +
         (opt_.sourceFile.empty() ? "" : " from " + commentSafe(opt_.sourceFile)) + ".\n";
    h += "// Do not edit: change the model and generate again. Needs the runtime/ headers and a "
         "C++20 compiler.\n";
    h += "//\n// Fixed step " + num(step_) + " s, " + schemeDescription(opt_.scheme) + ", " +
         str(opt_.newtonIterations) + " Newton iterations per Newton system.\n";
    h += "#pragma once\n\n#include \"runtime/fixed_step.h\"\n#include "
         "\"runtime/linear_solve.h\"\n\n";
    h += "namespace " + name_ + " {\n\n";
    // Parameters.
    h += "// Parameters of " + fm_.name +
         " that can change at run time: call Model::init() (or\n"
         "// Model::applyParameters() between steps) after changing them.\n";
    h += "struct Parameters {\n";
    for (std::size_t slot = 0; slot < np_; ++slot) {
      if (kind_[slot] != ParamKind::Field) continue;
      const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
      std::string doc = v.name + (v.unit.empty() ? "" : " [" + v.unit + "]") +
                        (v.description.empty() ? "" : ": " + v.description);
      h += "  // " + commentSafe(doc) + "\n";
      h += "  double " + field_[slot] + " = " + literal(defaults_[slot]) + ";\n";
    }
    h += "};\n\n";
    h += "// A parameter's dotted name and its field.\nstruct ParameterInfo {\n  const char* "
         "name;\n  double Parameters::*field;\n};\n\n";
    h += "// Why a model stopped.\nenum class Error : int { None = 0, SampleNotMultiple, "
         "InitFailed, EventIteration, Assertion };\n\n";
    h += "class Model {\n public:\n";
    h += "  static constexpr int kNumUnknowns = " + str(n_) + ";  // DAE unknowns\n";
    h += "  static constexpr int kNumStates = " + str(cm_.report.states) + ";\n";
    h += "  static constexpr int kNumVariables = " + str(nv_) +
         ";  // every flat variable, in variables()\n";
    h += "  static constexpr int kNumAssertions = " + str(fm_.assertions.size()) + ";\n";
    h += "  static constexpr int kNumParameterSlots = " + str(np_) +
         ";  // parameters, inputs, discrete\n";
    h += "  static constexpr int kNumParameters = " +
         str(static_cast<std::size_t>(std::count(kind_.begin(), kind_.end(), ParamKind::Field))) +
         ";  // fields of Parameters\n";
    h += "  static constexpr int kNumInputs = " + str(inputs.size()) + ";\n";
    h += "  static constexpr int kNumOutputs = " + str(outputs.size()) + ";\n";
    h += "  static constexpr int kNumLogColumns = " + str(cols.size()) +
         ";  // non-parameter variables\n";
    h += "  static constexpr int kNumRelations = " + str(fm_.relations.size()) + ";\n";
    h += "  static constexpr int kNumSamples = " + str(fm_.samples.size()) + ";\n";
    h += "  static constexpr int kNumConditions = " + str(cm_.events.numConditions) + ";\n";
    h += "  static constexpr int kNumReinits = " + str(reinits) + ";\n";
    h += "  static constexpr int kJacobianNonZeros = " + str(cm_.pattern.nonZeros()) + ";\n";
    h += "  static constexpr int kInitSize = " + str(st_.size()) + ";\n";
    h += "  static constexpr int kInitNonZeros = " + str(initRowIdx_.size()) + ";\n";
    h += "  static constexpr int kMaxEventIterations = 20;\n";
    h += "  // State relations the equations read, and how often a step is retaken for them.\n";
    h += "  static constexpr int kNumModeRelations = " + str(modeRelations_.size()) + ";\n";
    h += "  static constexpr int kMaxModeRedos = 8;\n";
    h += "  static constexpr int kMaxSubsteps = 64;\n";
    h += "  static constexpr int kInitIterations = 50;\n";
    h += "  static constexpr double kStartTime = " + literal(start_) + ";\n";
    h += "  static constexpr double kStopTime = " + literal(stop_) + ";\n";
    h += "  static constexpr double kDefaultStep = " + literal(step_) + ";\n";
    h += "  static constexpr long kOutputEvery = " + std::to_string(outputEvery_) +
         ";  // steps between output rows\n";
    h += "  static const char* const kModelName;\n";
    h += "  static const char* const kVariableNames[" + dim(nv_) + "];\n";
    h += "  static const ParameterInfo kParameters[" +
         dim(static_cast<std::size_t>(std::count(kind_.begin(), kind_.end(), ParamKind::Field))) +
         "];\n";
    h += "  static const int kLogColumns[" + dim(cols.size()) +
         "];  // variable index of each log column\n";
    h += "  static const int kInputVariables[" + dim(inputs.size()) + "];\n";
    h += "  static const int kOutputVariables[" + dim(outputs.size()) + "];\n";
    h += "  // Parameter-bank slot of each input.\n  static constexpr int kInputSlot[" +
         dim(inputs.size()) + "] = {";
    for (std::size_t k = 0; k < inputs.size(); ++k)
      h += (k ? ", " : "") + str(cm_.varInfo[inputs[k]].parameter);
    h += std::string(inputs.empty() ? "0" : "") + "};\n\n";
    h += "  Parameters par;\n\n";
    h += "  Model();\n";
    h += "  // Assignment copies the whole state (time, unknowns, discrete values, the\n"
         "  // integrator's history, parameters): a saved copy restores the model exactly.\n";
    h += "  Model(const Model&) = delete;\n  Model& operator=(const Model&) = default;\n";
    h += "  // Calls f on every value of that state (each a trivially copyable object or array; "
         "the\n"
         "  // LU factors and work arrays aside, each step recomputes them): the state as bytes.\n"
         "  template <class F>\n  void visitState(F&& f) {\n"
         "    f(par), f(y_), f(yp_), f(p_), f(pre_), f(rel_), f(smp_), f(initial_), f(outputs_);\n"
         "    f(when_), f(mem_), f(start_), f(vars_), f(relLiteral_), f(reinitSlot_);\n"
         "    f(reinitValue_), f(numPendingReinits_), f(substeps_), f(modeRedos_), "
         "f(sampleEvery_);\n"
         "    f(sampleOffset_), f(input_), f(inputSet_), f(t0_), f(t_), f(h_), f(n_), f(events_);\n"
         "    f(initIterations_), f(errorIndex_), f(error_), f(terminated_), f(offGrid_), "
         "f(restartNext_);\n"
         "    stepper_.visitState(f);\n  }\n";
    h += "  // Parameters, start values, initial equations and the initial event at startTime. "
         "False\n"
         "  // when the step does not fit the sample rates or the initialisation fails (see "
         "error()).\n";
    h += "  bool init(double step = kDefaultStep, double startTime = kStartTime);\n";
    h += "  // Advances one fixed step and handles the events at its end. False when the step's "
         "Newton\n"
         "  // iteration did not converge (see stats()) or the model stopped (error(), "
         "terminated()).\n";
    h += "  bool step();\n";
    h += "  // Advances to tEnd, at most to nextGridTime(): a tEnd short of it leaves the model "
         "between\n"
         "  // two points of its fixed grid (the next step ends on the grid again; samples fall "
         "on the\n"
         "  // grid only). For a caller whose steps are not whole multiples of the fixed step "
         "(an FMU).\n";
    h += "  bool advanceTo(double tEnd);\n";
    h += "  // The next point of the integration grid, and whether the model is on a point of "
         "the\n"
         "  // caller's step grid (where step() takes a whole fixed step).\n";
    h += "  double nextGridTime() const { return t0_ + static_cast<double>(n_ + 1) * h_; }\n";
    h += "  bool onStepGrid() const { return !offGrid_ && n_ % substeps_ == 0; }\n";
    h += "  // Copies par into the parameter bank and recomputes the parameters bound to others.\n";
    h += "  void applyParameters();\n";
    h += "  // Every flat variable at the current time (kNumVariables values); checks the "
         "assertions.\n";
    h += "  void variables(double* values);\n";
    h += "  // Top-level output k (by position in kOutputVariables) as of the last step() or "
         "init();\n"
         "  // only the outputs are computed in step(), the other variables in variables().\n";
    h += "  double output(int k) const { return k >= 0 && k < kNumOutputs ? outputs_[k] : 0.0; "
         "}\n";
    h += "  // Top-level inputs, by position in kInputVariables.\n";
    // Inline: the rig's loop sets every input in every period.
    h += "  void setInput(int k, double value) {\n"
         "    if (k < 0 || k >= kNumInputs) return;\n    input_[k] = value;\n    inputSet_[k] = "
         "true;\n";
    if (!inputs.empty()) h += "    p_[kInputSlot[k]] = value;\n";
    h += "  }\n";
    h += "  double input(int k) const;\n";
    h += "  // Retakes of a step whose mode relations changed (0 to kMaxModeRedos).\n";
    h += "  void setModeRedos(int n) {\n"
         "    modeRedos_ = n < 0 ? 0 : n > kMaxModeRedos ? kMaxModeRedos : n;\n  }\n";
    h += "  double time() const { return t_; }\n";
    h += "  long steps() const { return n_ / substeps_; }\n";
    h += "  // The caller's step (step() advances time by it) and the integration substep.\n";
    h += "  double stepSize() const { return h_ * substeps_; }\n";
    h += "  double substepSize() const { return h_; }\n";
    h += "  // Integration substeps per step() (1 to kMaxSubsteps); takes effect at init().\n";
    h += "  void setSubsteps(int m) {\n"
         "    substeps_ = m < 1 ? 1 : m > kMaxSubsteps ? kMaxSubsteps : m;\n  }\n";
    h += "  int substeps() const { return substeps_; }\n";
    h += "  long events() const { return events_; }\n";
    h += "  Error error() const { return error_; }\n";
    h += "  // The failed assertion (or -1), and its message (or \"\").\n  int errorIndex() const "
         "{ return errorIndex_; }\n";
    h += "  const char* assertionMessage() const;\n";
    h += "  bool terminated() const { return terminated_; }\n";
    h += "  const pneumo::rt::StepStats& stats() const { return stepper_.stats; }\n";
    h += "  pneumo::rt::StepOptions& stepOptions() { return stepper_.options; }\n";
    h += "  // Newton iterations of the last init().\n  int initIterations() const { return "
         "initIterations_; }\n\n";
    h += "  // F(t, y, y') and dF/dy + cj dF/dy' on the CSC pattern, for the integrator.\n";
    h += "  void residual(double t, const double* y, const double* yp, double* r);\n";
    h += "  void jacobian(double t, const double* y, const double* yp, double cj, double* "
         "values);\n\n";
    h += " private:\n";
    h += "  bool substep();\n";
    h += "  bool substepTo(double tEnd);\n";
    h += "  bool explicitSubstep(double tNext, double h, bool onGrid);\n";
    h += "  void computeVariables(double t);\n";
    h += "  // The event helpers (inline: defined and used in the model's source only).\n";
    h += "  inline void refreshPre();\n";
    h += "  inline void computeOutputs();\n";
    h += "  inline void relationValues(double t, double* out);\n";
    h += "  inline bool updateRelations(double t, bool fresh = false);\n";
    h += "  inline void conditions(double t, double* out);\n";
    h += "  inline bool fireWhen(double t);\n";
    h += "  inline bool handleEvent(bool initial, bool relationsFresh = false);\n";
    h += "  void projectConsistent(int iterations);\n";
    h += "  void startValues();\n";
    h += "  void computeParameters();\n";
    h += "  bool scheduleSamples();\n";
    h += "  bool initialize();\n";
    h += "  void initLoad(const double* z);\n";
    h += "  void initGuess(double* z) const;\n";
    h += "  void initResidual(const double* z, double* r);\n";
    h += "  void initJacobian(const double* z, double* values);\n\n";
    h += "  using StepLu = " + stepLuType() + ";\n";
    h += "  using ProjLu = " +
         std::string(stepDense_ ? "pneumo::rt::DenseLu<kNumUnknowns>"
                                : "pneumo::rt::SparseLuDenseFallback<kNumUnknowns, " +
                                      str(projLu_.nnzLu) + ">") +
         ";  // the projection after events\n";
    h += "  using InitLu = " + initLuType() + ";\n";
    h += "  // Tape banks: y, y', parameters/inputs/discrete, pre(), relations, samples.\n";
    h += "  double y_[" + dim(n_) + "] = {};\n  double yp_[" + dim(n_) + "] = {};\n";
    h += "  double p_[" + dim(np_) + "] = {};\n  double pre_[" + dim(nv_) + "] = {};\n";
    h += "  double rel_[" + dim(fm_.relations.size()) + "] = {};\n  double smp_[" +
         dim(fm_.samples.size()) + "] = {};\n";
    h += "  double initial_ = 0.0;\n";
    h += "  double outputs_[" + dim(outputs.size()) + "] = {};\n";
    h += "  // When-conditions now and at the last event; start values of the unknowns.\n";
    h += "  double when_[" + dim(static_cast<std::size_t>(cm_.events.numConditions)) + "] = {};\n";
    h += "  double mem_[" + dim(static_cast<std::size_t>(cm_.events.numConditions)) + "] = {};\n";
    h += "  double start_[" + dim(n_) + "] = {};\n";
    h += "  double vars_[" + dim(nv_ + fm_.assertions.size()) + "] = {};\n";
    h += "  double relLiteral_[" + dim(fm_.relations.size()) + "] = {};\n";
    h += "  // Work arrays of the consistent restart after an event.\n";
    h += "  double res_[" + dim(n_) + "] = {};\n";
    h += "  double jac0_[" + dim(static_cast<std::size_t>(cm_.pattern.nonZeros())) + "] = {};\n";
    h += "  double jac1_[" + dim(static_cast<std::size_t>(cm_.pattern.nonZeros())) + "] = {};\n";
    h += "  // reinit() values waiting for the end of the event iteration round.\n";
    h += "  int reinitSlot_[" + dim(static_cast<std::size_t>(reinits)) + "] = {};\n";
    h += "  double reinitValue_[" + dim(static_cast<std::size_t>(reinits)) + "] = {};\n";
    h += "  int numPendingReinits_ = 0;\n";
    h += "  int substeps_ = " + str(std::clamp(opt_.substeps, 1, 64)) + ";\n";
    h += "  int modeRedos_ = " + str(std::clamp(opt_.modeRedos, 0, 8)) + ";\n";
    h += "  // Sample k is due at step n when n >= offset and (n - offset) % every == 0.\n";
    h += "  long sampleEvery_[" + dim(fm_.samples.size()) + "] = {};\n";
    h += "  long sampleOffset_[" + dim(fm_.samples.size()) + "] = {};\n";
    h += "  double input_[" + dim(inputs.size()) + "] = {};\n";
    h += "  bool inputSet_[" + dim(inputs.size()) + "] = {};\n";
    h += "  double t0_ = kStartTime, t_ = kStartTime, h_ = kDefaultStep;\n";
    h += "  long n_ = 0, events_ = 0;\n";
    h += "  int initIterations_ = 0, errorIndex_ = -1;\n";
    h += "  Error error_ = Error::None;\n";
    h += "  bool terminated_ = false;\n";
    h += "  // Between two grid points (after advanceTo), and BDF2's history from a step of "
         "another size.\n";
    h += "  bool offGrid_ = false, restartNext_ = false;\n";
    h += "  StepLu lu_;\n  ProjLu projLu_;\n  InitLu initLu_;\n";
    h += "  pneumo::rt::FixedStepDae<kNumUnknowns, kJacobianNonZeros, StepLu> stepper_;\n";
    h += "};\n\n}  // namespace " + name_ + "\n";
    put(name_ + "_model.h", h);
  }

  // ---- The model source -----------------------------------------------------

  void emitSource() {
    const CompiledModel::Events& ev = cm_.events;
    const std::vector<int> inputs = topLevel(flat::Causality::Input),
                           outputs = topLevel(flat::Causality::Output);
    const std::vector<int> cols = logColumns();
    std::string body;
    Banks members;
    Banks args;
    args.y = "y";
    args.yp = "yp";

    // Names and tables of the model.
    body += "const char* const Model::kModelName = \"" + escaped(fm_.name) + "\";\n\n";
    body += "const char* const Model::kVariableNames[" + dim(nv_) + "] = {\n";
    for (std::size_t v = 0; v < nv_; ++v)
      body += "    \"" + escaped(fm_.variables[v].name) + "\",\n";
    if (nv_ == 0) body += "    \"\",\n";
    body += "};\n\n";
    body +=
        "const ParameterInfo Model::kParameters[" +
        dim(static_cast<std::size_t>(std::count(kind_.begin(), kind_.end(), ParamKind::Field))) +
        "] = {\n";
    bool anyField = false;
    for (std::size_t slot = 0; slot < np_; ++slot) {
      if (kind_[slot] != ParamKind::Field) continue;
      anyField = true;
      body += "    {\"" + escaped(fm_.variables[cm_.parameterVar[slot]].name) +
              "\", &Parameters::" + field_[slot] + "},\n";
    }
    if (!anyField) body += "    {\"\", nullptr},\n";
    body += "};\n\n";
    body += "const int Model::kLogColumns[" + dim(cols.size()) + "] = {" + intList(cols) + "};\n";
    body += "const int Model::kInputVariables[" + dim(inputs.size()) + "] = {" + intList(inputs) +
            "};\n";
    body += "const int Model::kOutputVariables[" + dim(outputs.size()) + "] = {" +
            intList(outputs) + "};\n\n";

    body += "Model::Model() : lu_(" +
            std::string(stepDense_ ? "kColPtr, kRowIdx" : "kStepLu, kColPtr, kRowIdx") +
            "), projLu_(" + (stepDense_ ? "kColPtr, kRowIdx" : "kProjLu, kColPtr, kRowIdx") +
            "), initLu_(" + (dense(st_.size()) ? "kInitColPtr, kInitRowIdx" : "kInitLu") +
            "), stepper_(lu_, kDifferential, kScale) {\n";
    body +=
        "  stepper_.options.scheme = pneumo::rt::Scheme::" + schemeEnumerator(opt_.scheme) + ";\n";
    body += "  stepper_.options.newtonIterations = " + str(opt_.newtonIterations) + ";\n";
    body += "  applyParameters();\n}\n\n";

    // Residual and Jacobian.
    body += "// F(t, y, y') = 0: one residual per DAE equation.\n";
    body += "void Model::residual(double t, const double* y, const double* yp, double* r) {\n";
    body += "  (void)t;\n  (void)y;\n  (void)yp;\n  (void)r;\n";
    body += printTape(cm_.residualTape, args, "  ", [](std::size_t i, const std::string& e) {
      return "r[" + str(i) + "] = " + e + ";";
    });
    body += "}\n\n";
    body += "// dF/dy + cj dF/dy' at the CSC entries of kColPtr/kRowIdx.\n";
    body +=
        "void Model::jacobian(double t, const double* y, const double* yp, double cj, double* "
        "values) {\n";
    body += "  (void)t;\n  (void)y;\n  (void)yp;\n  (void)cj;\n  (void)values;\n";
    body += printTape(cm_.jacobianTape, args, "  ", [](std::size_t i, const std::string& e) {
      return "values[" + str(i) + "] = " + e + ";";
    });
    body += "}\n\n";

    // Variables.
    body += "// Every flat variable, then the assertion conditions, at (t, y_, yp_).\n";
    body += "void Model::computeVariables(double t) {\n  (void)t;\n";
    body += printTape(cm_.outputTape, members, "  ", [](std::size_t i, const std::string& e) {
      return "vars_[" + str(i) + "] = " + e + ";";
    });
    body += "}\n\n";
    body += "void Model::variables(double* values) {\n  computeVariables(t_);\n";
    body += "  for (int k = 0; k < kNumVariables; ++k) values[k] = vars_[k];\n";
    body += "  // A failed assertion stops the model.\n";
    body += "  for (int a = 0; a < kNumAssertions; ++a) {\n";
    body += "    if (vars_[kNumVariables + a] == 0.0 && error_ == Error::None) {\n";
    body += "      error_ = Error::Assertion;\n      errorIndex_ = a;\n    }\n  }\n}\n\n";
    body += emitPreAndOutputs(outputs);

    // Relations and conditions.
    body += "// The literal value of every event relation.\n";
    body +=
        "inline void Model::relationValues(double t, double* out) {\n  (void)t;\n  (void)out;\n";
    body += printTape(ev.relationTape, members, "  ", [](std::size_t i, const std::string& e) {
      return "out[" + str(i) + "] = " + e + ";";
    });
    body += "}\n\n";
    body += "// Relations take their literal values; true when one changed.\n";
    body += "// fresh: relLiteral_ already holds the values at t.\n";
    body +=
        "inline bool Model::updateRelations(double t, bool fresh) {\n  if (!fresh) "
        "relationValues(t, "
        "relLiteral_);\n  bool changed = false;\n";
    body +=
        "  for (int k = 0; k < kNumRelations; ++k) {\n    changed = changed || relLiteral_[k] != "
        "rel_[k];\n    rel_[k] = relLiteral_[k];\n  }\n";
    body += "  return changed;\n}\n\n";
    body += "// Every when-condition component.\n";
    body += "inline void Model::conditions(double t, double* out) {\n  (void)t;\n  (void)out;\n";
    body += printTape(ev.whenTape, members, "  ", [](std::size_t i, const std::string& e) {
      return "out[" + str(i) + "] = " + e + ";";
    });
    body += "}\n\n";
    body += emitWhen();
    body += emitEvent();
    body += emitProjection();

    // Parameters and start values.
    body += emitParameters();
    body += emitStarts();
    body += emitSamples();
    body += emitInit();

    // Inputs and stepping.
    body +=
        "double Model::input(int k) const { return k >= 0 && k < kNumInputs ? input_[k] : 0.0; "
        "}\n\n";
    body +=
        "// One fixed step with the discrete state held, then the events found at its end:\n"
        "// samples due at the new step, and relations whose value changed during it.\n";
    // After a step: which samples are due at step n_ (smp_), and whether a relation changed
    // over the step (evaluated just after t_): the same in the implicit and explicit substeps.
    const std::string samplesDueAndRelationsCrossed =
        "  bool due = false;\n"
        "  for (int k = 0; k < kNumSamples; ++k) {\n"
        "    const long m = n_ - sampleOffset_[k];\n"
        "    smp_[k] = onGrid && m >= 0 && m % sampleEvery_[k] == 0 ? 1.0 : 0.0;\n"
        "    due = due || smp_[k] != 0.0;\n  }\n"
        "  relationValues(t_ + " +
        literal(kTimeNudge) +
        " * h_, relLiteral_);\n"
        "  bool crossed = false;\n"
        "  for (int k = 0; k < kNumRelations; ++k) crossed = crossed || relLiteral_[k] != "
        "rel_[k];\n";
    body +=
        "// One fixed step of the caller: substeps_ integration substeps, each with its events.\n";
    body += "bool Model::step() {\n";
    body += "  bool ok = true;\n";
    body += "  for (int s = 0; s < substeps_; ++s) ok = substep() && ok;\n";
    body += "  computeOutputs();\n";
    body += "  return ok;\n}\n\n";
    body +=
        "bool Model::advanceTo(double tEnd) {\n  const bool ok = substepTo(tEnd);\n  "
        "computeOutputs();\n  return ok;\n}\n\n";
    body +=
        "bool Model::substep() { return substepTo(t0_ + static_cast<double>(n_ + 1) * h_); }\n\n";
    body +=
        "// One substep to tEnd, at most to the next grid point: there n_ advances and the "
        "samples due\n"
        "// fire; short of it the model stays between two grid points.\n";
    body += "bool Model::substepTo(double tEnd) {\n";
    body += "  if (error_ != Error::None || terminated_) return false;\n";
    body += "  const double tGrid = t0_ + static_cast<double>(n_ + 1) * h_;\n";
    body += "  const bool onGrid = !(tEnd < tGrid);\n";
    body += "  const double tNext = onGrid ? tGrid : tEnd;\n";
    body +=
        "  // A step of another size than h_ starts the scheme afresh (BDF2 assumes equal "
        "steps).\n";
    body += "  const bool resized = !onGrid || offGrid_;\n";
    body += "  const double h = resized ? tNext - t_ : h_;\n";
    body += "  if (resized || restartNext_) stepper_.restart(true);\n";
    body += "  restartNext_ = resized;\n";
    body +=
        "  // Mode relations (relations of the state that the equations read) take the value they\n"
        "  // have at the step's end: when one changed, the step is taken again from its start\n"
        "  // with the new value (at most kMaxModeRedos times), so a cable that becomes taut or\n"
        "  // an end stop that is hit acts within the step instead of one step late.\n";
    body += "  bool switched = false;\n";
    body +=
        "  if (stepper_.options.scheme == pneumo::rt::Scheme::ExplicitEuler) return "
        "explicitSubstep(tNext, h, onGrid);\n";
    body += "  if (kNumModeRelations > 0) stepper_.checkpoint(y_, yp_);\n";
    body += "  // A model without continuous unknowns (a controller) has nothing to integrate.\n";
    body += "  bool converged = kNumUnknowns == 0 || stepper_.step(*this, tNext, h, y_, yp_);\n";
    body += "  for (int redo = 0; redo < modeRedos_ && kNumModeRelations > 0; ++redo) {\n";
    body += "    relationValues(tNext + " + literal(kTimeNudge) + " * h_, relLiteral_);\n";
    body += "    bool changed = false;\n";
    body += "    for (int q = 0; q < kNumModeRelations; ++q) {\n";
    body += "      const int k = kModeRelations[q];\n";
    body += "      changed = changed || relLiteral_[k] != rel_[k];\n";
    body += "      rel_[k] = relLiteral_[k];\n    }\n";
    body += "    if (!changed) break;\n";
    body += "    switched = true;\n";
    body += "    stepper_.rollback(y_, yp_);\n";
    body += "    converged = stepper_.step(*this, tNext, h, y_, yp_);\n  }\n";
    body += "  if (onGrid) ++n_;\n  t_ = tNext;\n  offGrid_ = !onGrid;\n";
    body += samplesDueAndRelationsCrossed;
    body +=
        "  if (due || crossed || switched) {\n    ++events_;\n    if (handleEvent(false, true)) "
        "{\n";
    body += "      projectConsistent(stepper_.options.projectionIterations);\n";
    body += "      stepper_.restart(false);\n    }\n  }\n";
    body += "  return converged && error_ == Error::None && !terminated_;\n}\n\n";
    body +=
        "// Explicit Euler (for comparison, not for the rig): the states move along y' of\n"
        "// the last point, then the algebraic unknowns and y' are made consistent.\n";
    body += "bool Model::explicitSubstep(double tNext, double h, bool onGrid) {\n";
    body += "  for (int k = 0; k < kNumUnknowns; ++k) {\n";
    body += "    if (kDifferential[k]) y_[k] += h * yp_[k];\n  }\n";
    body += "  if (onGrid) ++n_;\n  t_ = tNext;\n  offGrid_ = !onGrid;\n";
    body += "  projectConsistent(stepper_.options.newtonIterations);\n";
    body += "  bool finite = true;\n";
    body +=
        "  for (int k = 0; k < kNumUnknowns; ++k) finite = finite && std::isfinite(y_[k]) && "
        "std::isfinite(yp_[k]);\n";
    body += samplesDueAndRelationsCrossed;
    body +=
        "  if ((due || crossed) && finite) {\n    ++events_;\n    if (handleEvent(false, true)) "
        "projectConsistent(stepper_.options.newtonIterations);\n  }\n";
    body += "  return finite && error_ == Error::None && !terminated_;\n}\n\n";

    std::string s;
    s += "// " + name_ + "_model.cpp: model " + fm_.name +
         ", generated by pneumo codegen. Do not edit.\n";
    s += "#include \"" + name_ + "_model.h\"\n\n";
    s += "#include <cmath>\n#include <limits>\n\n#include \"runtime/newton.h\"\n#include "
         "\"runtime/tape_ops.h\"\n\n";
    s += "namespace " + name_ + " {\n\nnamespace {\n\n";
    s += "// CSC pattern of the Newton matrix dF/dy + cj dF/dy'.\n";
    s += "[[maybe_unused]] const int kColPtr[] = {" + intList(cm_.pattern.colPtr) + "};\n";
    s += "[[maybe_unused]] const int kRowIdx[] = {" + intList(cm_.pattern.rowIdx) + "};\n";
    s += "// Relations of the state that the residual reads (mode switches within a step).\n";
    s += "[[maybe_unused]] const int kModeRelations[] = {" + intList(modeRelations_) + "};\n";
    s += "// Which unknowns are states (y' appears), and their nominal sizes.\n";
    s += "[[maybe_unused]] const bool kDifferential[] = {";
    for (int k = 0; k < n_; ++k)
      s += std::string(k ? ", " : "") + (cm_.differential[k] ? "true" : "false");
    s += std::string(n_ == 0 ? "false" : "") + "};\n";
    s += "[[maybe_unused]] const double kScale[] = {";
    for (int k = 0; k < n_; ++k) {
      const flat::Variable& v = fm_.variables[cm_.unknownVar[k]];
      double scale = v.nominal ? std::abs(fm_.graph.evaluate(
                                     *v.nominal, [&](sym::SymbolId sy) { return paramValue(sy); }))
                               : 1.0;
      if (!(scale > 0.0) || !std::isfinite(scale)) scale = 1.0;
      s += (k ? ", " : "") + literal(scale);
    }
    s += std::string(n_ == 0 ? "1.0" : "") + "};\n";
    s += "// The initialisation's CSC pattern, the column of each entry and the unknowns' nominal "
         "sizes.\n";
    s += "[[maybe_unused]] const int kInitColPtr[] = {" + intList(initColPtr_) + "};\n";
    s += "[[maybe_unused]] const int kInitRowIdx[] = {" + intList(initRowIdx_) + "};\n";
    s += "[[maybe_unused]] const int kInitColOf[] = {" + intList(initColOf_) + "};\n";
    s += "[[maybe_unused]] const double kInitScale[] = {";
    for (std::size_t j = 0; j < initScale_.size(); ++j)
      s += (j ? ", " : "") + literal(initScale_[j]);
    s += std::string(initScale_.empty() ? "1.0" : "") + "};\n";
    if (!stepDense_) s += emitLuProgram(stepLu_, "kStepLu");
    if (!stepDense_) s += emitLuProgram(projLu_, "kProjLu");
    if (!dense(st_.size())) s += emitLuProgram(initLu_, "kInitLu");
    s += tables_.definitions();
    s += "// The message of each assert(): the equations' ones, then those in when-clauses.\n";
    s += "const char* const kAssertionMessages[] = {";
    {
      std::vector<std::string> messages;
      for (const flat::Assertion& a : fm_.assertions) messages.push_back(a.message);
      messages.insert(messages.end(), whenAssertMessages_.begin(), whenAssertMessages_.end());
      for (std::size_t k = 0; k < messages.size(); ++k)
        s += std::string(k ? ", " : "") + "\"" + escaped(messages[k]) + "\"";
      if (messages.empty()) s += "\"\"";
      s += "};\n";
      body +=
          "const char* Model::assertionMessage() const {\n  return errorIndex_ >= 0 && errorIndex_ "
          "< " +
          str(std::max<std::size_t>(messages.size(), 1)) +
          " ? kAssertionMessages[errorIndex_] : \"\";\n}\n\n";
    }
    s += "\n}  // namespace\n\n";
    s += body;
    s += "}  // namespace " + name_ + "\n";
    put(name_ + "_model.cpp", s);
  }

  // pre(v) := v for the variables whose pre() some equation reads (the others' pre() is never
  // read), and the top-level outputs that step() computes.
  std::string emitPreAndOutputs(const std::vector<int>& outputs) {
    std::string s = "// pre(v) := v for every variable whose pre() is read (" +
                    str(preVars_.size()) + " of " + str(nv_) + ").\n";
    s += "inline void Model::refreshPre() {\n";
    if (!preVars_.empty()) {
      std::vector<sym::Ex> roots;
      for (int v : preVars_) roots.push_back(cm_.outputExpr[static_cast<std::size_t>(v)]);
      s += "  const double t = t_;\n  (void)t;\n  double now[" + dim(preVars_.size()) + "];\n";
      s += printTape(tapeOf(roots), Banks{}, "  ", [](std::size_t i, const std::string& e) {
        return "now[" + str(i) + "] = " + e + ";";
      });
      for (std::size_t i = 0; i < preVars_.size(); ++i) {
        s += "  pre_[" + str(preVars_[i]) + "] = now[" + str(i) + "];  // " +
             commentSafe(fm_.variables[preVars_[i]].name) + "\n";
      }
    }
    s += "}\n\n";
    s += "// The top-level outputs at (t_, y_, yp_).\n";
    s += "inline void Model::computeOutputs() {\n";
    if (!outputs.empty()) {
      std::vector<sym::Ex> roots;
      for (int v : outputs) roots.push_back(cm_.outputExpr[static_cast<std::size_t>(v)]);
      s += "  const double t = t_;\n  (void)t;\n";
      s += printTape(tapeOf(roots), Banks{}, "  ", [&](std::size_t i, const std::string& e) {
        return "outputs_[" + str(i) + "] = " + e + ";  // " +
               commentSafe(fm_.variables[outputs[i]].name);
      });
    }
    s += "}\n\n";
    return s;
  }

  // When-clauses: branches that fire run their actions in order.
  std::string emitWhen() {
    const CompiledModel::Events& ev = cm_.events;
    std::string s =
        "// The when-clauses: a branch fires when one of its conditions became true since the "
        "last\n"
        "// event; only the first such branch of a clause. True when a value changed.\n";
    s += "inline bool Model::fireWhen(double t) {\n  (void)t;\n  bool changed = false;\n";
    int reinit = 0;
    for (std::size_t c = 0; c < ev.clauses.size(); ++c) {
      const flat::WhenClause& clause = fm_.whenClauses[c];
      s += "  // when-clause " + str(c) + " (" + commentSafe(clause.loc.str()) +
           (clause.origin.empty() ? "" : ", in " + commentSafe(clause.origin)) + ")\n";
      for (std::size_t b = 0; b < ev.clauses[c].size(); ++b) {
        const auto& branch = ev.clauses[c][b];
        std::string cond;
        for (int k = branch.firstCondition; k < branch.firstCondition + branch.numConditions; ++k) {
          cond += (cond.empty() ? "" : " || ") + std::string("(when_[") + str(k) +
                  "] != 0.0 && mem_[" + str(k) + "] == 0.0)";
        }
        if (cond.empty()) cond = "false";
        s += std::string(b == 0 ? "  if (" : "  } else if (") + cond + ") {\n";
        // The actions share one scope: what an earlier action computed (the reference, sin and
        // cos of time) is reused until a value it read is assigned.
        SharedScope scope;
        int action = 0;
        for (const auto& a : branch.actions) {
          const std::string what = a.var >= 0 ? fm_.variables[a.var].name : std::string();
          scope.prefix = std::string("a").append(str(action++)).append("_v");
          switch (a.kind) {
            case flat::WhenAction::Kind::Assign: {
              s += "    // " + commentSafe(what) + " := ...\n";
              s += printTape(
                  a.value, Banks{}, "    ",
                  [&](std::size_t, const std::string& e) {
                    return "if (p_[" + str(a.slot) + "] != " + e + ") {\n      p_[" + str(a.slot) +
                           "] = " + e + ";\n      changed = true;\n    }";
                  },
                  &scope);
              const std::string written =
                  reader(Banks{})(structure::kBankParams, static_cast<std::uint32_t>(a.slot));
              scope.forget(written);
              break;
            }
            case flat::WhenAction::Kind::Reinit:
              s += "    // reinit(" + commentSafe(what) + ", ...), applied after this round\n";
              s += printTape(
                  a.value, Banks{}, "    ",
                  [&](std::size_t, const std::string& e) {
                    return "reinitSlot_[numPendingReinits_] = " + str(a.slot) +
                           ";\n    reinitValue_[numPendingReinits_++] = " + e +
                           ";\n    changed = true;";
                  },
                  &scope);
              ++reinit;
              break;
            case flat::WhenAction::Kind::Assert:
              s += "    // assert(" + commentSafe(a.message) + ")\n";
              whenAssertMessages_.push_back(a.message);
              s += printTape(
                  a.value, Banks{}, "    ",
                  [&](std::size_t, const std::string& e) {
                    return "if (" + e +
                           " == 0.0 && error_ == Error::None) {\n      error_ = Error::Assertion;\n"
                           "      errorIndex_ = " +
                           str(fm_.assertions.size() + whenAssertMessages_.size()) + ";\n    }";
                  },
                  &scope);
              break;
            case flat::WhenAction::Kind::Terminate:
              s += "    // terminate(" + commentSafe(a.message) + ")\n    terminated_ = true;\n";
              break;
          }
        }
      }
      if (!ev.clauses[c].empty()) s += "  }\n";
    }
    s += "  return changed;\n}\n\n";
    return s;
  }

  // The event iteration of the interpreter (engine/sim/simulate.cpp, handleEvent).
  std::string emitEvent() {
    std::string s;
    s += "// Event iteration at t_: pre() := values, relations, when-clauses, until nothing "
         "changes.\n"
         "// smp_ holds the samples due now. True when the continuous integration must restart.\n";
    s += "// relationsFresh: relLiteral_ already holds the relations at this instant's "
         "tRelations.\n";
    s += "inline bool Model::handleEvent(bool initial, bool relationsFresh) {\n";
    s += "  initial_ = initial ? 1.0 : 0.0;\n";
    s += "  // At an instant after the start, relations take the values just after it.\n";
    s += "  const double tRelations = initial ? t_ : t_ + " + literal(kTimeNudge) + " * h_;\n";
    s += "  bool restart = false, settled = false;\n";
    s += "  for (int it = 0; it < kMaxEventIterations && !settled; ++it) {\n";
    s += "    refreshPre();\n";
    if (relationsReadPre_) {
      s += "    (void)relationsFresh;\n    bool changed = updateRelations(tRelations);\n";
    } else {
      s += "    // The relations read no pre(): the values the caller computed stand in round 0.\n";
      s += "    bool changed = updateRelations(tRelations, it == 0 && relationsFresh);\n";
    }
    s += "    conditions(t_, when_);\n";
    s += "    // At the initial event the memory holds the conditions without initial() and "
         "samples.\n";
    s += "    if (initial && it == 0) {\n";
    s += "      double saved[kNumSamples > 0 ? kNumSamples : 1];\n";
    s += "      for (int k = 0; k < kNumSamples; ++k) {\n        saved[k] = smp_[k];\n        "
         "smp_[k] = 0.0;\n      }\n";
    s += "      initial_ = 0.0;\n      conditions(t_, mem_);\n      initial_ = 1.0;\n";
    s += "      for (int k = 0; k < kNumSamples; ++k) smp_[k] = saved[k];\n    }\n";
    s += "    numPendingReinits_ = 0;\n";
    s += "    changed = fireWhen(t_) || changed;\n";
    s += "    for (int c = 0; c < kNumConditions; ++c) mem_[c] = when_[c];\n";
    s += "    // reinit() takes effect after the round, so every value used the left limit.\n";
    s += "    for (int q = 0; q < numPendingReinits_; ++q) y_[reinitSlot_[q]] = reinitValue_[q];\n";
    s += "    restart = restart || changed;\n";
    s += "    settled = !changed;\n";
    if (!confirmRound_) {
      s += "    // The relations and when-conditions read no pre() and nothing the when-clauses "
           "assign or\n"
           "    // reinit: a second round would find them as they are and fire nothing, so only "
           "pre() follows.\n";
      s += "    if (changed && !initial) {\n      refreshPre();\n      settled = true;\n    }\n";
    }
    s += "  }\n";
    s += "  if (!settled && error_ == Error::None) error_ = Error::EventIteration;\n";
    s +=
        "  // After the instant: samples and initial() are false again; remember the conditions.\n";
    s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = 0.0;\n";
    s += "  initial_ = 0.0;\n";
    s += "  conditions(t_, mem_);\n";
    s += "  return restart;\n}\n\n";
    return s;
  }

  // After an event, y' of the states and the algebraic unknowns consistent with the new
  // discrete state, the states held (as the interpreter's restart of IDA does).
  std::string emitProjection() {
    std::string s;
    s += "// After an event: y' of the states and the algebraic unknowns made consistent with the "
         "new\n"
         "// discrete state, the states held, by the fixed number of Newton iterations. The matrix "
         "is\n"
         "// dF/dy' in state columns and dF/dy in algebraic ones (from the Jacobian at cj = 0 and "
         "1).\n";
    s += "void Model::projectConsistent(int iterations) {\n";
    s += "  for (int it = 0; it < iterations && it < pneumo::rt::kMaxNewtonIterations; ++it) {\n";
    s += "    residual(t_, y_, yp_, res_);\n";
    s += "    jacobian(t_, y_, yp_, 0.0, jac0_);\n";
    s += "    jacobian(t_, y_, yp_, 1.0, jac1_);\n";
    s += "    for (int k = 0; k < kNumUnknowns; ++k) {\n";
    s += "      for (int q = kColPtr[k]; q < kColPtr[k + 1]; ++q) {\n";
    s += "        jac1_[q] = kDifferential[k] ? jac1_[q] - jac0_[q] : jac0_[q];\n      }\n";
    s += "    }\n";
    s += "    if (!projLu_.factor(jac1_)) return;\n";
    s += "    projLu_.solve(res_);\n";
    s += "    for (int k = 0; k < kNumUnknowns; ++k) {\n";
    s += "      if (kDifferential[k]) {\n        yp_[k] -= res_[k];\n      } else {\n        y_[k] "
         "-= res_[k];\n      }\n";
    s += "    }\n  }\n}\n\n";
    return s;
  }

  std::string emitParameters() {
    std::string s =
        "// The parameter bank from par, fixed values, and the parameters bound to others.\n";
    s += "void Model::applyParameters() {\n";
    for (std::size_t slot = 0; slot < np_; ++slot) {
      const std::string name = commentSafe(fm_.variables[cm_.parameterVar[slot]].name);
      switch (kind_[slot]) {
        case ParamKind::Field:
          s += "  p_[" + str(slot) + "] = par." + field_[slot] + ";\n";
          break;
        case ParamKind::Fixed:
          s += "  p_[" + str(slot) + "] = " + literal(defaults_[slot]) + ";  // " + name +
               " (fixed)\n";
          break;
        default:
          break;
      }
    }
    s += "  computeParameters();\n}\n\n";
    s += "// Parameters whose bindings use other parameters, in dependency order.\n";
    s += "void Model::computeParameters() {\n  const double t = t0_;\n  (void)t;\n";
    for (int slot : computedOrder_) {
      const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
      s += "  // " + commentSafe(v.name) + "\n  {\n";
      s += printTape(tapeOf({*v.binding}), Banks{}, "    ", [&](std::size_t, const std::string& e) {
        return "p_[" + str(slot) + "] = " + e + ";";
      });
      s += "  }\n";
    }
    s += "}\n\n";
    return s;
  }

  std::string emitStarts() {
    std::vector<sym::Ex> roots;
    std::vector<std::string> targets;
    for (int k = 0; k < n_; ++k) {
      const flat::Variable& v = fm_.variables[cm_.unknownVar[k]];
      roots.push_back(v.start ? *v.start : fm_.graph.zero());
      targets.push_back("start_[" + str(k) + "]");
    }
    const std::vector<int> inputs = topLevel(flat::Causality::Input);
    std::string s =
        "// Start values of the unknowns, the discrete variables and the inputs not set.\n";
    s += "void Model::startValues() {\n  const double t = t0_;\n  (void)t;\n";
    std::string after;
    for (std::size_t slot = 0; slot < np_; ++slot) {
      if (kind_[slot] != ParamKind::Discrete && kind_[slot] != ParamKind::Input) continue;
      const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
      roots.push_back(v.start ? *v.start : fm_.graph.zero());
      targets.push_back("p_[" + str(slot) + "]");
      if (kind_[slot] == ParamKind::Input) {
        const std::size_t k = static_cast<std::size_t>(
            std::find(inputs.begin(), inputs.end(), cm_.parameterVar[slot]) - inputs.begin());
        targets.back() = "startInput" + str(k);
        after += "  if (inputSet_[" + str(k) + "]) {\n    p_[" + str(slot) + "] = input_[" +
                 str(k) + "];\n  } else {\n    p_[" + str(slot) + "] = startInput" + str(k) +
                 ";\n    input_[" + str(k) + "] = startInput" + str(k) + ";\n  }\n";
      }
    }
    if (!roots.empty()) {
      s += "  double out[" + dim(roots.size()) + "];\n";
      s += printTape(tapeOf(roots), Banks{}, "  ", [](std::size_t i, const std::string& e) {
        return "out[" + str(i) + "] = " + e + ";";
      });
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (targets[i].rfind("startInput", 0) == 0) {
          s += "  const double " + targets[i] + " = out[" + str(i) + "];\n";
        } else {
          s += "  " + targets[i] + " = out[" + str(i) + "];\n";
        }
      }
    }
    s += after;
    s += "  for (int k = 0; k < kNumUnknowns; ++k) {\n    y_[k] = start_[k];\n    yp_[k] = 0.0;\n  "
         "}\n}\n\n";
    return s;
  }

  std::string emitSamples() {
    std::string s = "// Sample instants in steps; false when one does not fall on the step.\n";
    s += "bool Model::scheduleSamples() {\n  const double t = t0_;\n  (void)t;\n";
    if (!fm_.samples.empty()) {
      s += "  double parts[" + dim(2 * fm_.samples.size()) + "];\n";
      s += printTape(cm_.events.sampleTape, Banks{}, "  ", [](std::size_t i, const std::string& e) {
        return "parts[" + str(i) + "] = " + e + ";";
      });
      s += "  for (int k = 0; k < kNumSamples; ++k) {\n";
      s += "    const double every = parts[2 * k + 1] / h_, offset = (parts[2 * k] - t0_) / h_;\n";
      s += "    sampleEvery_[k] = std::lround(every);\n    sampleOffset_[k] = "
           "std::lround(offset);\n";
      s += "    const double tolEvery = " + literal(kMultipleTolerance) +
           " * (std::fabs(every) > 1.0 ? std::fabs(every) : 1.0);\n";
      s += "    const double tolOffset = " + literal(kMultipleTolerance) +
           " * (std::fabs(offset) > 1.0 ? std::fabs(offset) : 1.0);\n";
      s += "    if (!(parts[2 * k + 1] > 0.0) || sampleEvery_[k] < 1 ||\n";
      s += "        std::fabs(every - static_cast<double>(sampleEvery_[k])) > tolEvery ||\n";
      s += "        std::fabs(offset - static_cast<double>(sampleOffset_[k])) > tolOffset ||\n";
      s += "        sampleEvery_[k] % substeps_ != 0 || sampleOffset_[k] % substeps_ != 0) {\n";
      s += "      return false;\n    }\n  }\n";
    }
    s += "  return true;\n}\n\n";
    return s;
  }

  std::string emitInit() {
    const structure::InitialProblem& ip = cm_.initial;
    std::string s;
    const int m = st_.size();
    // Which bank each initialisation unknown is.
    auto target = [&](int j) {
      const int c = st_.columns[j];
      if (c < n_) return "y_[" + str(c) + "]";
      if (c < 2 * n_) return "yp_[" + str(c - n_) + "]";
      return "p_[" + str(ip.freeParameters[c - 2 * n_]) + "]";
    };
    s += "// The initialisation's unknowns: y, y' of states and parameters with fixed = false.\n";
    s += "void Model::initLoad(const double* z) {\n  (void)z;\n";
    for (int j = 0; j < m; ++j) s += "  " + target(j) + " = z[" + str(j) + "];\n";
    s += "}\n\nvoid Model::initGuess(double* z) const {\n  (void)z;\n";
    for (int j = 0; j < m; ++j) s += "  z[" + str(j) + "] = " + target(j) + ";\n";
    s += "}\n\n";
    Banks initBanks;
    initBanks.cj = "1.0";
    s += "// The initialisation's residuals: DAE and initial equations, then fixed start values.\n";
    s += "void Model::initResidual(const double* z, double* r) {\n  initLoad(z);\n  const double t "
         "= t0_;\n  (void)t;\n  (void)r;\n";
    if (ip.residualTape.numOutputs() > 0) {
      s += "  double all[" + dim(ip.residualTape.numOutputs()) + "];\n";
      s += printTape(ip.residualTape, initBanks, "  ", [](std::size_t i, const std::string& e) {
        return "all[" + str(i) + "] = " + e + ";";
      });
    }
    std::size_t i = 0;
    for (int row : st_.rows) s += "  r[" + str(i++) + "] = all[" + str(row) + "];\n";
    for (int k : st_.startRows)
      s += "  r[" + str(i++) + "] = y_[" + str(k) + "] - start_[" + str(k) + "];\n";
    for (int k : st_.steadyRows) s += "  r[" + str(i++) + "] = yp_[" + str(k) + "];\n";
    s += "}\n\n";
    s += "// The initialisation's Jacobian on kInitColPtr/kInitRowIdx.\n";
    s += "void Model::initJacobian(const double* z, double* values) {\n  initLoad(z);\n  const "
         "double t = t0_;\n  (void)t;\n  (void)values;\n";
    bool needAll =
        std::any_of(initSource_.begin(), initSource_.end(), [](int src) { return src >= 0; });
    if (ip.jacobianTape.numOutputs() > 0 && needAll) {
      s += "  double all[" + dim(ip.jacobianTape.numOutputs()) + "];\n";
      s += printTape(ip.jacobianTape, initBanks, "  ", [](std::size_t k, const std::string& e) {
        return "all[" + str(k) + "] = " + e + ";";
      });
    }
    for (std::size_t p = 0; p < initSource_.size(); ++p) {
      s += "  values[" + str(p) + "] = " +
           (initSource_[p] >= 0 ? "all[" + str(initSource_[p]) + "]" : std::string("1.0")) + ";\n";
    }
    s += "}\n\n";
    s += "// Consistent y, y' and free parameters at t0_ by a damped Newton method (bounded).\n";
    s += "bool Model::initialize() {\n";
    s += "  initial_ = 1.0;\n";
    s += "  double z[kInitSize > 0 ? kInitSize : 1];\n  initGuess(z);\n";
    s += "  const pneumo::rt::NewtonResult r = pneumo::rt::dampedNewton<kInitSize, "
         "kInitNonZeros>(\n";
    s += "      initLu_, kInitRowIdx, kInitColOf, kInitScale, z, kInitIterations, 1e-10,\n";
    s += "      [this](const double* x, double* res) { initResidual(x, res); },\n";
    s += "      [this](const double* x, double* values) { initJacobian(x, values); });\n";
    s += "  initLoad(z);\n  initial_ = 0.0;\n  initIterations_ = r.iterations;\n";
    s += "  for (int k = 0; k < kNumUnknowns; ++k) {\n    if (!kDifferential[k]) yp_[k] = 0.0;\n  "
         "}\n";
    s += "  return r.converged;\n}\n\n";
    s += "bool Model::init(double step, double startTime) {\n";
    s += "  h_ = step / substeps_;\n  t0_ = startTime;\n  t_ = startTime;\n  n_ = 0;\n  events_ = "
         "0;\n";
    s += "  error_ = Error::None;\n  errorIndex_ = -1;\n  terminated_ = false;\n";
    s += "  offGrid_ = false;\n  restartNext_ = false;\n";
    s += "  stepper_.stats = pneumo::rt::StepStats{};\n";
    s += "  applyParameters();\n  startValues();\n";
    s += "  if (!(h_ > 0.0) || !scheduleSamples()) {\n    error_ = Error::SampleNotMultiple;\n    "
         "return false;\n  }\n";
    s += "  // The discrete state at the start: pre() at the start values, relations as they "
         "stand.\n";
    s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = 0.0;\n";
    s += "  initial_ = 0.0;\n  refreshPre();\n  updateRelations(t_);\n";
    s += "  if (!initialize()) {\n    error_ = Error::InitFailed;\n    return false;\n  }\n";
    s += "  // Parameters bound to free ones follow them.\n  computeParameters();\n";
    s += "  // The initial event: initial() and the samples due at the start.\n";
    s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = sampleOffset_[k] <= 0 && "
         "(-sampleOffset_[k]) % sampleEvery_[k] == 0 ? 1.0 : 0.0;\n";
    s += "  handleEvent(true);\n";
    s += "  stepper_.reset(true);\n";
    s += "  computeOutputs();\n";
    s += "  return error_ == Error::None;\n}\n\n";
    return s;
  }

  // ---- Executables and build ------------------------------------------------

  void emitSil() { put(name_ + "_sil.cpp", filledTemplate("sil_main.cpp", placeholders())); }

  void emitRt() { put(name_ + "_rt.cpp", filledTemplate("rt_main.cpp", placeholders())); }

  void emitCmake() {
    std::string s = filledTemplate("model_cmakelists.txt", placeholders());
    if (opt_.fmu) s += filledTemplate("fmu_cmakelists.txt", placeholders());
    put("CMakeLists.txt", s);
  }

  void emitFmu() {
    FmuSpec spec;
    spec.name = name_;
    spec.modelName = fm_.name;
    spec.description = "";
    spec.step = step_;
    spec.start = start_;
    spec.stop = stop_;
    for (std::size_t v = 0; v < nv_; ++v) {
      const flat::Variable& var = fm_.variables[v];
      FmuVariable fv;
      fv.name = var.name;
      fv.description = var.description;
      fv.unit = var.unit;
      fv.type = var.type == flat::BaseType::Real      ? FmuType::Real
                : var.type == flat::BaseType::Boolean ? FmuType::Boolean
                : var.type == flat::BaseType::String  ? FmuType::String
                                                      : FmuType::Integer;
      const VarInfo& info = cm_.varInfo[v];
      const int slot = info.parameter;
      if (info.role == VarRole::Parameter) {
        if (kind_[slot] == ParamKind::Field) {
          fv.causality = "parameter";
          fv.variability = "fixed";
          fv.start = defaults_[slot];
          fv.field = field_[slot];
        } else if (var.variability == flat::Variability::Constant) {
          fv.causality = "local";
          fv.variability = "constant";
          fv.start = defaults_[slot];
        } else {
          fv.causality = "calculatedParameter";
          fv.variability = "fixed";
        }
      } else if (info.role == VarRole::Input) {
        fv.causality = "input";
        fv.variability = var.type == flat::BaseType::Real ? "continuous" : "discrete";
        fv.start = defaults_[slot];
        const std::vector<int> inputs = topLevel(flat::Causality::Input);
        fv.input = static_cast<int>(std::find(inputs.begin(), inputs.end(), static_cast<int>(v)) -
                                    inputs.begin());
      } else {
        const bool output =
            var.causality == flat::Causality::Output && var.name.find('.') == std::string::npos;
        fv.causality = output ? "output" : "local";
        fv.variability = info.role == VarRole::Discrete || var.type != flat::BaseType::Real
                             ? "discrete"
                             : "continuous";
      }
      if (fv.type == FmuType::String) fv.start.reset();
      spec.variables.push_back(fv);
    }
    for (const auto& [path, text] : fmuFiles(spec, result_.files)) put(path, text);
  }

  // The values of the templates' placeholders (templates.h).
  std::vector<std::pair<std::string, std::string>> placeholders() const {
    return {{"TEMPLATE_NAME", name_}, {"TEMPLATE_MODEL", fm_.name}};
  }

  enum class ParamKind { Field, Fixed, Computed, Input, Discrete };
  using VarInfo = structure::VarInfo;

  const CompiledModel& cm_;
  const flat::Model& fm_;
  Options opt_;
  std::string dir_;
  TableRegistry tables_;
  TapePrinter printer_;
  Result result_;
  std::string name_;
  int n_ = 0;
  std::size_t nv_ = 0, np_ = 0;
  double start_ = 0.0, stop_ = 1.0, interval_ = 0.0, step_ = 1e-3;
  long outputEvery_ = 1;
  std::vector<double> defaults_, y0_, yp0_, params0_, stepSample_, projSample_, initSampleAll_,
      initSample_, initScale_;
  std::vector<ParamKind> kind_;
  std::vector<std::string> field_;
  // The messages of the assert()s in when-clauses, in the order emitWhen prints them.
  std::vector<std::string> whenAssertMessages_;
  std::vector<int> computedOrder_;
  std::vector<int> modeRelations_;
  structure::InitialStructure st_;
  std::vector<int> initColPtr_, initRowIdx_, initColOf_, initSource_;
  LuProgram stepLu_, projLu_, initLu_;
  int numReinits_ = 0;
  // The event iteration's shortcuts (analyzeEvents): variables whose pre() is read, whether a
  // confirming round can find something new, whether the relations read pre().
  std::vector<int> preVars_;
  bool confirmRound_ = true, relationsReadPre_ = true;
};

}  // namespace

Result generate(const CompiledModel& model, const Options& options, const std::string& directory) {
  return Generator(model, options, directory).run();
}

}  // namespace pneumo::codegen
