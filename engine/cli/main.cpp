// pneumo: check, flatten and simulate Modelica-subset models of pneumatic drives.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/native_tapes.h"
#include "codegen/split.h"
#include "engine/cli/csv_writer.h"
#include "engine/cli/pipeline.h"
#include "engine/optim/optimize.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/units.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitModelError = 1;
constexpr int kExitUsage = 2;
// An interrupted run exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM).
constexpr int kExitSignalBase = 128;

// Set by SIGINT or SIGTERM during `simulate`: the run stops at its next step, keeps its rows.
volatile std::sig_atomic_t interruptSignal = 0;
void onInterrupt(int signal) { interruptSignal = signal; }

// The first SIGINT/SIGTERM stops the run cleanly; a second one ends the process at once.
void catchInterrupts() {
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// One line on why a run ended early, for the last line of its incomplete CSV file.
std::string stopReason(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const pneumo::sim::Interrupted& e) {
    return std::string("interrupted by ") + (e.signal() == SIGTERM ? "SIGTERM" : e.signal() == SIGINT ? "SIGINT" : "a signal");
  } catch (const pneumo::lang::ModelError& e) {
    return (e.loc().valid() ? e.loc().str() + ": " : std::string()) + e.message();
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an unknown error";
  }
}

const char* kUsage = R"(usage: pneumo <command> FILE.mo [options]

commands:
  check     FILE.mo [--model NAME] [-L DIR]   balance, structure and sizes of a model
  flatten   FILE.mo [--model NAME] [-L DIR]   print the flat model as Modelica-like text
  simulate  FILE.mo [--model NAME] [-L DIR] [--start T0] [--stop T] [--interval DT]
            [--rtol R] [--atol A] [--set NAME=VALUE ...] [--vars A,B,...] [-o OUT.csv] [--stats]
            [--init start|steady] [--error-test states|all] [--compile] [--vector-kernels pneumo|sundials]
  codegen   FILE.mo [--model NAME] [-L DIR] [--step DT] [--scheme sdirk3|sdirk2|bdf2|euler] [--newton N]
            [--dense-max N] -o DIR [--fmu]   fixed-step C++ for the rig (SIL and real-time
            builds), or an FMU; dense LU up to N unknowns (default 32), sparse above;
            [--substeps M] integration substeps per step; [--controller C --plant P] split
            into the controller (runs on the rig) and the plant component (its SIL)
  optimize  FILE.mo [--model NAME] [-L DIR] [--scheme radau|trapezoidal] [--order K] [--intervals N]
            [--guess FILE.csv] [--no-continuation] [--ipopt NAME=VALUE ...] [--interval DT]
            [-o OUT.csv]
            optimal trajectory of an optimization class by direct collocation and Ipopt;
            -o writes the trajectory and OUT_inputs.csv, the inputs as a table
            (Radau with K = 1..5 points per interval, default 3; N intervals, default 50;
            above 50 intervals it starts from the solution on 50 unless --guess or --no-continuation)

options:
  --model NAME     the model to use (default: the last top-level model in FILE.mo)
  -L DIR           add a library folder (searched after the bundled components/)
  --start, --stop, --interval   simulation time span and output interval in seconds
                   (default: the model's experiment annotation, else 0, 1 and (stop-start)/500)
  --rtol, --atol   relative and absolute tolerance (atol is scaled by each variable's nominal;
                   default: the experiment Tolerance, else 1e-6; atol defaults to rtol)
  --set NAME=VALUE change a parameter without editing the model (repeatable)
  --vars A,B,...   output only these variables (dotted names; default: all variables)
  --init start|steady   (check, simulate) initial values from start values with fixed = true
                   and initial equations (start, the default), or a steady state: der(x) = 0
                   for every state instead of the states' start values (steady)
  --error-test states|all   (simulate) the unknowns IDA's error test holds to the tolerances:
                   the states only (each output row's algebraic values are then solved from
                   the interpolated states), or all; default: states for index-1 models, all
                   for index-reduced ones
  --vector-kernels pneumo|sundials   (simulate) IDA's vector arithmetic: pneumo's optimised
                   kernels (the default) or SUNDIALS' own serial vector operations, which
                   give the same results bit for bit, more slowly
  -o OUT.csv       write the result there (default: standard output); the file appears
                   only when the run is complete, OUT.csv.part holds the rows until then
  --stats          print timing and solver statistics on standard error (simulate_ms
                   includes write_ms, the time spent formatting and writing the rows)
  --compile        (simulate) compile the residual, Jacobian and root functions to native code
                   with the system C++ compiler ($CXX, else c++; the same values bit for bit,
                   faster), cached in $PNEUMO_CACHE, else $XDG_CACHE_HOME/pneumo or ~/.cache/pneumo
  --strict-units   (check, simulate) inconsistent units are errors (exit 1); by default
                   they are warnings on standard error
  -h, --help       show this help
  --version        show the version

exit codes: 0 success, 1 model or input error, 2 usage error, 130 (143) a simulation stopped
by SIGINT (SIGTERM); a run that stops early keeps its rows in OUT.csv.part, whose last line
"# incomplete: ..." says where and why it stopped
)";

struct UsageError {
  std::string message;
};

struct Arguments {
  std::string command;
  std::string file;
  pneumo::LoadOptions load;
  pneumo::sim::SimulationOptions sim;
  std::string output = "-";
  bool stats = false;
  bool strictUnits = false;
  // simulate --compile: the residual, Jacobian and root functions as native code.
  bool compileNative = false;
  // codegen: --step, --scheme, --newton, --fmu (-o is the output folder).
  pneumo::codegen::Options codegen;
  // optimize: --scheme (when given), --order, --intervals, --guess, --ipopt, --interval.
  std::string optimScheme;
  pneumo::optim::OptimizeOptions optim;
};

double parseNumber(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError{option + " needs a number, got '" + text + "'"};
  return value;
}

Arguments parseArguments(int argc, char** argv) {
  Arguments args;
  std::vector<std::string> rest(argv + 1, argv + argc);
  if (rest.empty()) throw UsageError{"missing command"};
  if (rest[0].size() > 1 && rest[0][0] == '-') throw UsageError{"unknown option '" + rest[0] + "'"};
  args.command = rest[0];
  for (std::size_t i = 1; i < rest.size(); ++i) {
    const std::string& a = rest[i];
    auto value = [&](const std::string& name) -> std::string {
      if (i + 1 >= rest.size()) throw UsageError{name + " needs a value"};
      return rest[++i];
    };
    if (a == "--model") args.load.modelName = value(a);
    else if (a == "-L") args.load.libraryPaths.push_back(value(a));
    else if (a.rfind("-L", 0) == 0 && a.size() > 2) args.load.libraryPaths.push_back(a.substr(2));
    else if (a == "--start") args.sim.start = parseNumber(a, value(a));
    else if (a == "--stop") args.sim.stop = parseNumber(a, value(a));
    else if (a == "--interval") args.sim.interval = parseNumber(a, value(a));
    else if (a == "--rtol") args.sim.rtol = parseNumber(a, value(a));
    else if (a == "--atol") args.sim.atol = parseNumber(a, value(a));
    else if (a == "--set") {
      std::string kv = value(a);
      std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw UsageError{"--set needs NAME=VALUE, got '" + kv + "'"};
      args.sim.overrides.push_back({kv.substr(0, eq), parseNumber("--set " + kv.substr(0, eq), kv.substr(eq + 1))});
    } else if (a == "--vars") {
      std::stringstream list(value(a));
      for (std::string name; std::getline(list, name, ',');) {
        if (!name.empty()) args.sim.vars.push_back(name);
      }
    } else if (a == "-o") args.output = value(a);
    else if (a == "--stats") args.stats = true;
    else if (a == "--compile") args.compileNative = true;
    else if (a == "--error-test") {
      args.sim.errorTest = value(a);
      if (args.sim.errorTest != "states" && args.sim.errorTest != "all") {
        throw UsageError{"--error-test must be 'states' or 'all', got '" + args.sim.errorTest + "'"};
      }
    }
    else if (a == "--vector-kernels") {
      args.sim.vectorKernels = value(a);
      if (args.sim.vectorKernels != "pneumo" && args.sim.vectorKernels != "sundials") {
        throw UsageError{"--vector-kernels must be 'pneumo' or 'sundials', got '" + args.sim.vectorKernels + "'"};
      }
    }
    else if (a == "--init") {
      args.sim.init = value(a);
      if (args.sim.init != "start" && args.sim.init != "steady") {
        throw UsageError{"--init must be 'start' or 'steady', got '" + args.sim.init + "'"};
      }
    }
    else if (a == "--strict-units") args.strictUnits = true;
    else if (a == "--step") args.codegen.step = parseNumber(a, value(a));
    else if (a == "--scheme") args.optimScheme = args.codegen.scheme = value(a);
    else if (a == "--order") {
      args.optim.order = static_cast<int>(parseNumber(a, value(a)));
      if (args.optim.order < 1 || args.optim.order > 5) throw UsageError{"--order takes 1 to 5 collocation points per interval"};
    } else if (a == "--intervals") {
      args.optim.intervals = static_cast<int>(parseNumber(a, value(a)));
      if (args.optim.intervals < 1) throw UsageError{"--intervals needs a positive number of mesh intervals"};
    }
    else if (a == "--guess") args.optim.guessFile = value(a);
    else if (a == "--no-continuation") args.optim.meshContinuation = false;
    else if (a == "--ipopt") {
      std::string kv = value(a);
      std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw UsageError{"--ipopt needs NAME=VALUE, got '" + kv + "'"};
      args.optim.ipopt.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    }
    else if (a == "--newton") args.codegen.newtonIterations = static_cast<int>(parseNumber(a, value(a)));
    else if (a == "--fmu") args.codegen.fmu = true;
    else if (a == "--dense-max") args.codegen.denseThreshold = static_cast<int>(parseNumber(a, value(a)));
    else if (a == "--substeps") args.codegen.substeps = static_cast<int>(parseNumber(a, value(a)));
    else if (a == "--controller") args.codegen.controller = value(a);
    else if (a == "--plant") args.codegen.plant = value(a);
    else if (!a.empty() && a[0] == '-' && a != "-") throw UsageError{"unknown option '" + a + "'"};
    else if (args.file.empty()) args.file = a;
    else throw UsageError{"unexpected argument '" + a + "' (only one model file is read)"};
  }
  if (args.file.empty()) throw UsageError{"missing model file"};
  return args;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void printCheck(const pneumo::structure::CompiledModel& model) {
  const pneumo::structure::StructureReport& r = model.report;
  // Parameters of the model (not the selection coefficients index reduction adds, named $...).
  int parameters = 0;
  for (std::size_t v = 0; v < model.varInfo.size(); ++v) {
    parameters += model.varInfo[v].role == pneumo::structure::VarRole::Parameter && model.flat.variables[v].name[0] != '$';
  }
  std::printf("model %s: balanced, %d equations, %d unknowns, %d parameters\n", model.flat.name.c_str(),
              r.equations, r.variables, parameters);
  // Index reduction: the structural index, what was differentiated, the dummy derivatives and the state choice.
  auto list = [](const char* label, const std::vector<std::string>& items, const char* separator) {
    if (items.empty()) return;
    std::printf("  %s:", label);
    for (std::size_t k = 0; k < items.size(); ++k) std::printf("%s %s", k ? separator : "", items[k].c_str());
    std::printf("\n");
  };
  if (r.differentiations == 0) {
    std::printf("  index: 1 (no index reduction needed)\n");
  } else {
    std::printf("  index: %d, reduced to 1 (Pantelides: %d equation differentiation%s; dummy derivatives)\n", r.index,
                r.differentiations, r.differentiations == 1 ? "" : "s");
    list("differentiated", r.differentiatedEquations, ",");
    list("dummy derivatives", r.dummyDerivatives, "");
    for (const std::string& s : r.stateSelection) std::printf("  state selection: %s\n", s.c_str());
  }
  std::printf("  alias elimination removed %d variables; %d more were solved explicitly (%d of them inside algebraic loops)\n",
              r.aliases, r.eliminated, r.eliminatedInLoops);
  std::printf("  DAE for IDA: %d unknowns (%d states, %d algebraic), Jacobian %d non-zeros\n", r.daeSize,
              r.states, r.daeSize - r.states, r.jacobianNonZeros);
  // Tape lengths, and how many instructions depend on parameters alone (run once per parameter set).
  std::printf("  tapes: residual %zu instructions (%zu on parameters alone, computed once per parameter set), "
              "Jacobian %zu (%zu)\n",
              model.residualTape.instructions().size(), model.residualTape.numInvariant(),
              model.jacobianTape.instructions().size(), model.jacobianTape.numInvariant());
  int largest = 0;
  for (int s : r.blockSizes) largest = std::max(largest, s);
  int tears = 0;
  for (const pneumo::structure::TornBlock& b : r.tornBlocks) {
    if (!b.closedForm) tears += static_cast<int>(b.tearVariables.size());
  }
  std::printf("  BLT: %zu blocks, largest %d; algebraic loops: %zu, torn to %d iteration variable%s\n",
              r.blockSizes.size(), largest, r.tornBlocks.size(), tears, tears == 1 ? "" : "s");
  // Each loop's size and tearing variables (at most 12 loops and 8 names per loop listed).
  for (std::size_t k = 0; k < r.tornBlocks.size() && k < 12; ++k) {
    const pneumo::structure::TornBlock& b = r.tornBlocks[k];
    if (b.closedForm) {
      std::printf("    loop %zu: %d equations, linear in one variable, solved in closed form:", k + 1, b.size);
    } else if (b.torn && b.maxFill > 0) {
      std::printf("    loop %zu: %d equations, %zu solved explicitly, each from at most %d tearing variables, tearing:",
                  k + 1, b.size, b.inner.size(), b.maxFill);
    } else if (b.torn) {
      std::printf("    loop %zu: %d equations, %zu solved explicitly, tearing:", k + 1, b.size, b.inner.size());
    } else {
      std::printf("    loop %zu: %d equations, kept whole for IDA (its %zu explicit equations would couple every tearing "
                  "variable to the others), tearing:",
                  k + 1, b.size, b.inner.size());
    }
    for (std::size_t j = 0; j < b.tearVariables.size() && j < 8; ++j) {
      std::printf(" %s", model.flat.variables[b.tearVariables[j]].name.c_str());
    }
    if (b.tearVariables.size() > 8) std::printf(" ... (%zu more)", b.tearVariables.size() - 8);
    std::printf("\n");
  }
  if (r.tornBlocks.size() > 12) std::printf("    ... and %zu more loops\n", r.tornBlocks.size() - 12);
  std::printf("  states:");
  for (const std::string& s : r.stateNames) std::printf(" %s", s.c_str());
  std::printf("\n");
}

// Unit inconsistencies on stderr: warnings, or errors with --strict-units (then false).
bool reportUnits(const pneumo::flat::Model& model, bool strict) {
  std::vector<pneumo::units::UnitIssue> issues = pneumo::units::checkUnits(model);
  for (const pneumo::units::UnitIssue& issue : issues) {
    std::fputs(pneumo::lang::formatDiagnostic(issue.loc, strict ? "error" : "warning", issue.message).c_str(), stderr);
  }
  return !strict || issues.empty();
}

// `pneumo codegen`: the generated folder (and the FMU), with what the user should know.
int runCodegen(const Arguments& args, const pneumo::structure::CompiledModel& model) {
  if (args.output == "-") throw UsageError{"codegen needs -o DIR, the folder to write"};
  const std::string& scheme = args.codegen.scheme;
  if (scheme != "sdirk3" && scheme != "sdirk2" && scheme != "bdf2" && scheme != "euler") {
    throw UsageError{"--scheme must be 'sdirk3', 'sdirk2', 'bdf2' or 'euler', got '" + scheme + "'"};
  }
  if (args.codegen.newtonIterations < 1 || args.codegen.newtonIterations > 50) {
    throw UsageError{"--newton needs a number of iterations from 1 to 50"};
  }
  pneumo::codegen::Options options = args.codegen;
  options.sourceFile = args.file;
  // Files and targets are named after the output folder (-o gen/knee gives knee_sil, knee_rt).
  if (options.name.empty()) {
    std::string dir = args.output;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    std::string base = dir.substr(dir.find_last_of('/') == std::string::npos ? 0 : dir.find_last_of('/') + 1);
    if (!base.empty() && base != "." && base != "..") options.name = base;
  }
  if (options.controller.empty() != options.plant.empty()) {
    throw UsageError{"--controller and --plant go together: name both components of the split"};
  }
  if (options.substeps < 1 || options.substeps > 64) throw UsageError{"--substeps needs 1 to 64"};
  if (!options.plant.empty() && options.fmu) throw UsageError{"--fmu does not go with --controller/--plant"};
  pneumo::codegen::Result result = options.plant.empty()
                                       ? pneumo::codegen::generate(model, options, args.output)
                                       : pneumo::codegen::generateSplit(model.flat, options, args.output);
  std::printf("codegen: model %s -> %s (%zu files), fixed step %g s\n", model.flat.name.c_str(), args.output.c_str(),
              result.files.size(), result.step);
  for (const std::string& note : result.notes) std::printf("  %s\n", note.c_str());
  if (options.fmu) {
    std::string fmu = pneumo::codegen::packageFmu(result);
    std::printf("  FMU: %s\n", fmu.c_str());
  } else {
    std::printf("  build: cmake -S %s -B %s/build && cmake --build %s/build\n", args.output.c_str(), args.output.c_str(),
                args.output.c_str());
  }
  return kExitOk;
}

// A table as CSV: time, then the named columns.
void writeTable(const std::string& path, const pneumo::optim::Trajectory& t) {
  pneumo::CsvWriter csv(path);
  csv.header(t.names);
  for (std::size_t r = 0; r < t.time.size(); ++r) csv.row(t.time[r], t.rows[r]);
  csv.commit();
}

// `pneumo optimize`: Ipopt's log, the sizes and timing, then `objective = <value>` last.
int runOptimize(const Arguments& args, pneumo::structure::CompiledModel model) {
  pneumo::optim::OptimizeOptions options = args.optim;
  if (!args.optimScheme.empty()) options.scheme = args.optimScheme;
  if (args.sim.interval) options.interval = args.sim.interval;
  if (!options.scheme.empty() && options.scheme != "radau" && options.scheme != "trapezoidal") {
    throw UsageError{"--scheme must be 'radau' or 'trapezoidal' for optimize, got '" + options.scheme + "'"};
  }
  std::string name = model.flat.name;
  pneumo::optim::Problem problem = pneumo::optim::buildProblem(std::move(model));
  // What the command line leaves open comes from the model's annotations, then the defaults.
  options = pneumo::optim::withModelSettings(problem, options);
  if (!options.interval) options.interval = problem.settings.interval;
  std::printf("optimize: %s, %s collocation, %d intervals\n", name.c_str(),
              options.scheme == "radau" ? ("Radau IIA with " + std::to_string(options.order) + " points per interval").c_str()
                                        : "trapezoidal",
              options.intervals);
  options.log = [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  };
  std::fflush(stdout);
  pneumo::optim::OptimizeResult r = pneumo::optim::optimize(problem, options);
  for (const std::string& note : r.notes) std::printf("  %s\n", note.c_str());
  std::printf("  Ipopt: %s in %d iterations\n", r.status.c_str(), r.iterations);
  int iterations = std::max(r.iterations, 1);
  std::printf("  time: setup %.1f ms, solve %.1f ms wall, %.1f ms CPU: model functions %.1f ms, Ipopt %.1f ms; "
              "per iteration %.2f ms CPU (functions %.2f ms)\n",
              r.setupMs, r.solveMs, r.solveCpuMs, r.functionMs, r.solveCpuMs - r.functionMs, r.solveCpuMs / iterations,
              r.functionMs / iterations);
  if (r.coarseIterations > 0) {
    std::printf("  with the coarse solve: %d iterations, %.1f ms CPU in all\n", r.coarseIterations + r.iterations,
                r.coarseCpuMs + r.solveCpuMs);
  }
  std::printf("  accuracy: collocation equations %.2e, DAE residuals %.2e (largest at the solution)\n",
              r.maxCollocationDefect, r.maxResidual);
  std::printf("  finalTime = %.10g\n", r.finalTime);
  for (const auto& [pname, value] : r.freeParameters) std::printf("  %s = %.10g\n", pname.c_str(), value);
  if (args.output != "-") {
    writeTable(args.output, r.trajectory);
    std::string stem = args.output.size() > 4 && args.output.substr(args.output.size() - 4) == ".csv"
                           ? args.output.substr(0, args.output.size() - 4)
                           : args.output;
    std::string inputsPath = stem + "_inputs.csv";
    writeTable(inputsPath, r.inputs);
    std::printf("  trajectory: %s (%zu rows); inputs as a table: %s\n", args.output.c_str(), r.trajectory.time.size(),
                inputsPath.c_str());
  }
  std::printf("objective = %.10g\n", r.objective);
  return kExitOk;
}

// sources is owned by the caller: a ModelError escaping run() points into its files.
int run(const Arguments& args, pneumo::lang::SourceManager& sources) {
  auto t0 = std::chrono::steady_clock::now();
  if (args.command == "flatten") {
    pneumo::flat::Model model = pneumo::flattenFile(sources, args.file, args.load);
    std::fputs(model.toText().c_str(), stdout);
    return kExitOk;
  }
  pneumo::flat::Model flat = pneumo::flattenFile(sources, args.file, args.load);
  if (!reportUnits(flat, args.strictUnits)) return kExitModelError;
  pneumo::structure::CompiledModel model = pneumo::structure::compile(std::move(flat));
  double readyMs = msSince(t0);
  if (args.command == "check") {
    // Parameter values and bounds are part of a model's consistency.
    std::vector<double> values = pneumo::sim::parameterValues(model, args.sim.overrides);
    // So is a square, structurally regular initialisation problem.
    pneumo::structure::InitialStructure initial =
        pneumo::structure::analyzeInitial(model, args.sim.init == "steady");
    // Redundant initial equations must hold at the solution of the others (warnings when they do).
    if (!initial.redundantRows.empty()) {
      pneumo::sim::InitOptions init;
      init.steady = args.sim.init == "steady";
      for (const pneumo::lang::Note& w : pneumo::sim::initialize(model, values, init).warnings)
        std::fputs(pneumo::lang::formatDiagnostic(w.loc, "warning", w.message).c_str(), stderr);
    }
    printCheck(model);
    return kExitOk;
  }
  if (args.command == "codegen") return runCodegen(args, model);
  if (args.command == "optimize") return runOptimize(args, std::move(model));
  pneumo::sim::SimulationOptions options = args.sim;
  // Native tapes, compiled or found in the cache; the interpreter when compiling fails.
  std::unique_ptr<pneumo::codegen::NativeTapes> native;
  if (args.compileNative) {
    try {
      native = pneumo::codegen::NativeTapes::build(model);
      options.native = native->functions();
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "pneumo: warning: %s; simulating with the tape interpreter instead\n", e.what());
    }
  }
  pneumo::CsvWriter csv(args.output);
  options.interrupt = &interruptSignal;
  catchInterrupts();
  try {
    pneumo::sim::SimulationResult result = pneumo::sim::simulate(model, options, csv);
    csv.commit();
    for (const pneumo::lang::Note& w : result.initWarnings)
      std::fputs(pneumo::lang::formatDiagnostic(w.loc, "warning", w.message).c_str(), stderr);
    if (args.stats) {
      std::fprintf(stderr,
                   "stats: parse_to_ready_ms=%.3f simulate_ms=%.3f write_ms=%.3f steps=%ld residuals=%ld jacobians=%ld "
                   "lu_factorizations=%ld rows=%ld dae_size=%d init_newton=%d init_homotopy_steps=%d output_projections=%ld "
                   "native=%s native_tapes=%s compile_ms=%.3f time_events=%ld state_events=%ld\n",
                   readyMs, result.simulateMs, result.writeMs, result.stats.steps, result.stats.residualEvals,
                   result.stats.jacobianEvals, result.stats.luFactorizations, result.rows, model.report.daeSize, result.initIterations,
                   result.initHomotopySteps, result.stats.outputProjections,
                   !native ? "no" : native->fromCache() ? "cached" : "compiled",
                   native && !native->compiled().empty() ? native->compiled().c_str() : "none",
                   native ? native->compileMs() : 0.0, result.timeEvents, result.stateEvents);
      std::string held;
      for (const std::string& name : result.initDefaultedStates) held += " " + name;
      if (!held.empty()) std::fprintf(stderr, "init: held at their start values (no fixed = true, no initial equation):%s\n", held.c_str());
    }
  } catch (...) {
    // Nothing computed (a bad option or parameter): leave no file behind.
    if (csv.rows() == 0) {
      csv.discard();
    } else {
      // Every row computed so far, then a last line that says where and why the run stopped.
      char when[64];
      std::snprintf(when, sizeof when, "the run stopped after the row at t = %g: ", csv.lastTime());
      csv.markIncomplete(when + stopReason(std::current_exception()));
      if (!csv.partialPath().empty()) {
        std::fprintf(stderr, "pneumo: the run stopped at t = %g; the rows computed until then are in '%s' (incomplete)\n",
                     csv.lastTime(), csv.partialPath().c_str());
      }
    }
    throw;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> all(argv + 1, argv + argc);
  for (const std::string& a : all) {
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return kExitOk;
    }
    if (a == "--version") {
      std::puts("pneumo 0.1.0");
      return kExitOk;
    }
  }
  pneumo::lang::SourceManager sources;
  try {
    Arguments args = parseArguments(argc, argv);
    if (args.command != "check" && args.command != "flatten" && args.command != "simulate" && args.command != "codegen" &&
        args.command != "optimize") {
      throw UsageError{"unknown command '" + args.command + "'"};
    }
    return run(args, sources);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n%s", e.message.c_str(), "try 'pneumo --help'\n");
    return kExitUsage;
  } catch (const pneumo::lang::ModelError& e) {
    std::fputs(e.format().c_str(), stderr);
    return kExitModelError;
  } catch (const pneumo::sim::Interrupted& e) {
    std::fprintf(stderr, "pneumo: %s (%s)\n", e.what(), e.signal() == SIGTERM ? "SIGTERM" : "SIGINT");
    return kExitSignalBase + e.signal();
  } catch (const pneumo::sim::SolverError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n", e.what());
    return kExitModelError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pneumo: internal error: %s\n", e.what());
    return kExitModelError;
  }
}
