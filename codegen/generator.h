// The generator's state, shared by the files that implement it (internal to codegen/):
// analysis.cpp decides what is generated (times, parameter kinds, the consistent point, the
// initialisation system, mode relations, the event iteration's shortcuts, the LU choices);
// emit_support.cpp, emit_header.cpp, emit_source.cpp, emit_events.cpp and emit_init.cpp print
// the model's C++ from those decisions; emit_programs.cpp fills the templates of the programs
// (templates.h); codegen.cpp runs the steps in order and writes the folder.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/lu_program.h"
#include "codegen/tape_printer.h"
#include "engine/lang/diagnostics.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/initial_problem.h"

namespace pneumo::codegen::detail {

using lang::ModelError;
using structure::CompiledModel;
using structure::VarRole;

// Relations are evaluated this fraction of a step after the step's end, so
// a relation of time alone takes its value just after an instant, as the
// interpreter's exact time events do.
constexpr double kTimeNudge = 1e-6;
// Sample intervals and starts must be multiples of the step to this relative precision.
constexpr double kMultipleTolerance = 1e-6;

class Generator {
 public:
  Generator(const CompiledModel& cm, const Options& options, std::string directory,
            const InitialPoint& point)
      : cm_(cm),
        fm_(cm.flat),
        opt_(options),
        dir_(std::move(directory)),
        point_(point),
        printer_(tables_, &functions_) {}

  // Analyses the model, then writes the folder (codegen.cpp).
  Result run();

 private:
  enum class ParamKind { Field, Fixed, Computed, Input, Discrete };
  using VarInfo = structure::VarInfo;

  // ---- Analysis (analysis.cpp) ---------------------------------------------

  void checkSupported();

  void chooseTimes();

  // Settable fields, fixed values and bindings computed from other parameters.
  void classifyParameters();

  // The interpreter's consistent initial point: samples of the Newton matrices for the sparse LU's
  // pivots.
  void consistentPoint();

  // Mode relations: crossing relations (of the state) that the residual reads. A step in
  // which one changes is taken again with its value at the step's end.
  void findModeRelations();

  // What the event iteration can leave out: pre() of the variables that nothing reads, the
  // confirming round when the relations and when-conditions read nothing that the when-clauses
  // assign or reinit, the relations' second evaluation when they read no pre().
  void analyzeEvents();

  // Every sample() must fall on steps: interval and start multiples of the step.
  void checkSamples();

  // The initialisation as a compact square system (as sim/initialization.cpp builds it).
  void buildInitSystem();

  double paramValue(sym::SymbolId s) const;

  // The step's Newton matrix (and the projection's, of the same pattern): dense up to the
  // threshold, unless the sparse elimination with its fixed pivots needs fewer than half the
  // multiply-adds of the dense one (n^3/3), as for the knee rig's 22 unknowns and 98 entries.
  void chooseStepLu();

  // ---- Printing helpers (emit_support.cpp) ---------------------------------

  // How tapes read the banks in a given function.
  struct Banks {
    std::string y = "y_", yp = "yp_", cj = "cj";
  };

  BankReader reader(const Banks& b);

  std::string unknownName(std::uint32_t k) const { return fm_.variables[cm_.unknownVar[k]].name; }

  // Statements of a tape whose outputs are assigned by assign(i, expr).
  // With a shared scope, expressions printed before in the scope are reused (tape_printer.h).
  std::string printTape(const sym::Tape& tape, const Banks& banks, const std::string& indent,
                        const std::function<std::string(std::size_t, const std::string&)>& assign,
                        SharedScope* shared = nullptr);

  // A tape of expressions of the flat graph (start values, bindings).
  sym::Tape tapeOf(const std::vector<sym::Ex>& roots) const;

  bool dense(int size) const { return size <= opt_.denseThreshold; }

  std::vector<int> logColumns() const;
  std::vector<int> topLevel(flat::Causality c) const;
  static std::string intList(const std::vector<int>& v);

  std::string stepLuType() const;
  std::string initLuType() const;

  // ---- The model's C++ -----------------------------------------------------

  // NAME_model.h: Parameters, the Model class and its sizes (emit_header.cpp).
  void emitHeader();
  // NAME_model.cpp (emit_source.cpp, with the parts below).
  void emitSource();

  // pre(v) := v for the variables whose pre() some equation reads (the others' pre() is never
  // read), and the top-level outputs that step() computes.
  std::string emitPreAndOutputs(const std::vector<int>& outputs);

  // The events (emit_events.cpp). When-clauses: branches that fire run their actions in order.
  std::string emitWhen();

  // The event iteration of the interpreter (engine/sim/simulate.cpp, handleEvent).
  std::string emitEvent();

  // After an event, y' of the states and the algebraic unknowns consistent with the new
  // discrete state, the states held (as the interpreter's restart of IDA does).
  std::string emitProjection();

  // Parameter bindings, start values, sample schedules and the initialisation (emit_init.cpp).
  std::string emitParameters();
  std::string emitStarts();
  std::string emitSamples();
  std::string emitInit();

  // ---- Programs and build, from the templates (emit_programs.cpp) ----------

  void emitSil();
  void emitRt();
  void emitCmake();
  void emitFmu();

  // The values of the templates' placeholders (templates.h).
  std::vector<std::pair<std::string, std::string>> placeholders() const;

  // Writes DIR/relative and lists it in the result (codegen.cpp).
  void put(const std::string& relative, const std::string& text);

  const CompiledModel& cm_;
  const flat::Model& fm_;
  Options opt_;
  std::string dir_;
  // The initialisation's solution, computed by the caller (codegen.h).
  const InitialPoint& point_;
  TableRegistry tables_;
  FunctionRegistry functions_;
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
  // The step's Newton matrix uses the dense LU (chooseStepLu).
  bool stepDense_ = true;
  int numReinits_ = 0;
  // The event iteration's shortcuts (analyzeEvents): variables whose pre() is read, whether a
  // confirming round can find something new, whether the relations read pre().
  std::vector<int> preVars_;
  bool confirmRound_ = true, relationsReadPre_ = true;
};

}  // namespace pneumo::codegen::detail
