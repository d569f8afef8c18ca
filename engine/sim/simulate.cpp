// Running a compiled model (simulate.h): the run's settings from the options and the model's
// experiment annotation, its output columns and IDA's options; the run itself is run.h.
#include "engine/sim/simulate.h"

#include <algorithm>
#include <cmath>

#include "engine/lang/diagnostics.h"
#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/parameters.h"
#include "engine/sim/run.h"
#include "engine/sim/run_messages.h"

namespace pneumo::sim {

using lang::ModelError;
using structure::VarRole;

Interrupted::Interrupted(double time, int signal)
    : std::runtime_error("interrupted by signal " + std::to_string(signal) +
                         " at t = " + shortNumber(time)),
      time_(time),
      signal_(signal) {}

SimulationResult simulate(const structure::CompiledModel& model, const SimulationOptions& options,
                          RowSink& sink) {
  const flat::Model& fm = model.flat;
  SimulationResult result;
  result.start = options.start.value_or(fm.experiment.startTime.value_or(0.0));
  result.stop = options.stop.value_or(fm.experiment.stopTime.value_or(1.0));
  const std::vector<double>& times = options.outputTimes;
  if (!times.empty()) {
    if (times.size() < 2) throw ModelError({}, "output times: at least two are needed");
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1])))
        throw ModelError({}, "output times must be finite and increasing: " +
                                 shortNumber(times[k]) + " at position " + std::to_string(k + 1));
    }
    if (options.fixedStep) throw ModelError({}, "output times need --solver ida");
    result.start = times.front();
    result.stop = times.back();
  }
  double span = result.stop - result.start;
  // With output times: their mean spacing (IDA's first step after a restart is guessed from it).
  result.interval = !times.empty()
                        ? span / static_cast<double>(times.size() - 1)
                        : options.interval.value_or(fm.experiment.interval.value_or(span / 500.0));
  result.rtol = options.rtol.value_or(fm.experiment.tolerance.value_or(1e-6));
  result.atol = options.atol.value_or(result.rtol);
  if (!(span > 0.0))
    throw ModelError({}, "the stop time (" + shortNumber(result.stop) +
                             ") must be after the start time (" + shortNumber(result.start) +
                             "): set --stop or the experiment StopTime");
  if (!(result.interval > 0.0))
    throw ModelError({},
                     "the output interval must be positive: give --interval (or the experiment "
                     "Interval) a positive number of seconds");
  if (!(result.rtol > 0.0) || !(result.atol > 0.0))
    throw ModelError({},
                     "tolerances must be positive: give --rtol and --atol (or the experiment "
                     "Tolerance) a positive value, e.g. 1e-6");
  if (span / result.interval > 1e8)
    throw ModelError({},
                     "the output interval is so small that the result would have more than 1e8 "
                     "rows: choose a larger --interval");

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
    // Without subscripts: x[1], x[2] (and seg[1].p, seg[2].p for seg.p).
    auto arrayElements = [&](const std::string& name) {
      std::vector<int> found;
      for (std::size_t v = 0; v < fm.variables.size(); ++v) {
        const std::string& n = fm.variables[v].name;
        std::string plain;
        for (std::size_t i = 0; i < n.size(); ++i) {
          if (n[i] == '[')
            i = n.find(']', i);
          else
            plain += n[i];
          if (i == std::string::npos) break;
        }
        bool whole =
            n.size() > name.size() && n.compare(0, name.size(), name) == 0 && n[name.size()] == '[';
        if (plain != n && (plain == name || whole)) found.push_back(static_cast<int>(v));
      }
      return found;
    };
    for (const std::string& name : options.vars) {
      int var = fm.find(name);
      if (var < 0 && name.find('[') == std::string::npos) {
        std::vector<int> elements = arrayElements(name);
        columns.insert(columns.end(), elements.begin(), elements.end());
        if (!elements.empty()) continue;
      }
      if (var < 0) {
        std::string near = closestNames(all, name);
        throw ModelError({}, "--vars: the model has no variable '" + name + "'" +
                                 (near.empty() ? "" : "; did you mean: " + near + "?"));
      }
      columns.push_back(var);
    }
  }
  for (int v : columns) names.push_back(fm.variables[v].name);

  // The run and its data (run.h), sized for the model.
  Run run(model, parameterValues(model, options.overrides), result, sink, columns);
  DaeRun& dae = run.dae();
  dae.useNative(options.native);
  dae.selectOutputs(columns);
  IdaOptions ida;
  ida.rtol = result.rtol;
  ida.atol = result.atol;
  ida.atolPerVariable = dae.absoluteTolerances(result.atol);
  // By default the error test covers the states, and in an index-reduced model also its dummy
  // states and dummy derivatives (the constrained coordinates' motion); the other algebraic
  // unknowns (flows, enthalpies, valve paths) are left out, as their switching laws may bend
  // sharply where the states stay smooth.
  const bool statesOnly = options.errorTest.value_or(ErrorTest::States) == ErrorTest::States;
  ida.errorTest = statesOnly ? ErrorTest::States : ErrorTest::All;
  if (!options.errorTest && !model.indexReductionMotion.empty()) {
    ida.alsoTested.resize(model.unknownVar.size());
    for (std::size_t k = 0; k < model.unknownVar.size(); ++k)
      ida.alsoTested[k] = model.indexReductionMotion[model.unknownVar[k]];
  }
  ida.optimizedVectorKernels = options.vectorKernels == VectorKernels::Pneumo;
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
  ida.projectOutputs =
      readsAlgebraic(dae.outputTape()) ||
      (!model.events.crossingRelations.empty() && readsAlgebraic(model.events.relationTape));
  sink.header(names);
  run.learnRestartStep(options.restartStep == IdaSolver::RestartStep::Learned);
  if (!times.empty()) run.useOutputTimes(times);
  if (options.fixedStep) {
    // An index-reduced model runs as its reduced DAE (the dummy derivatives are algebraic
    // unknowns), as in the generated code, which has no state selection at run time either.
    if (!model.stateSets.empty())
      throw ModelError({}, std::string("--solver ") + fixedStepSchemeName(*options.fixedStep) +
                               ": the fixed-step solver takes models with a fixed choice of "
                               "states; this one needs dynamic state selection (index reduction "
                               "chose its states at run time): use --solver ida");
    // The generated code's default step: the output interval, at most 1 ms.
    const double step = options.step.value_or(std::min(result.interval, 1e-3));
    if (!(step > 0.0) || !std::isfinite(step))
      throw ModelError({}, "--step must be a positive number of seconds, got " + shortNumber(step));
    if (step > span)
      throw ModelError({}, "--step " + shortNumber(step) + " is longer than the run (" +
                               shortNumber(span) + " s)");
    rt::StepOptions stepOptions;
    stepOptions.scheme = *options.fixedStep;
    run.useFixedStep(stepOptions, step);
  }
  InitOptions init;
  init.steady = options.init == InitMode::Steady;
  dae.setInterrupt(options.interrupt);
  run.execute(ida, init, options.interrupt);
  result.simulateMs = run.elapsedMs();
  return result;
}

}  // namespace pneumo::sim