// pneumo: check, flatten and simulate Modelica-subset models of pneumatic drives.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/native_tapes.h"
#include "codegen/output_folder.h"
#include "codegen/split.h"
#include "engine/cli/control_commands.h"
#include "engine/cli/csv_writer.h"
#include "engine/cli/pipeline.h"
#include "engine/optim/optimize.h"
#include "engine/sim/fixed_step_solver.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/unit_check.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitModelError = 1;
constexpr int kExitUsage = 2;
// An interrupted run exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP).
constexpr int kExitSignalBase = 128;

// Set by SIGINT, SIGTERM or SIGHUP during `simulate`: the run stops at its next step, keeps its rows.
volatile std::sig_atomic_t interruptSignal = 0;
void onInterrupt(int signal) { interruptSignal = signal; }

// The first SIGINT/SIGTERM/SIGHUP stops the run cleanly; a second one ends the process at once.
void catchInterrupts() {
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
}

const char* signalName(int signal) {
  return signal == SIGTERM ? "SIGTERM" : signal == SIGINT ? "SIGINT" : signal == SIGHUP ? "SIGHUP" : "a signal";
}

// One line on why a run ended early, for the last line of its incomplete CSV file.
std::string stopReason(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const pneumo::sim::Interrupted& e) {
    return std::string("interrupted by ") + signalName(e.signal());
  } catch (const pneumo::lang::ModelError& e) {
    return (e.loc().valid() ? e.loc().str() + ": " : std::string()) + e.message();
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an unknown error";
  }
}

// Everything printed reached standard output (a full device fails here, at the latest):
// else a message on standard error.
bool closeStandardOutput() {
  errno = 0;
  bool ok = std::fflush(stdout) == 0 && !std::ferror(stdout);
  int error = errno;
  if (std::fclose(stdout) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) {
    std::fprintf(stderr, "pneumo: error: cannot write to standard output: %s\n",
                 error ? std::strerror(error) : "a write failed");
  }
  return ok;
}

const char* kUsage = R"(usage: pneumo <command> FILE.mo [options]

commands:
  check     FILE.mo [--model NAME] [-L DIR]   balance, structure and sizes of a model
  flatten   FILE.mo [--model NAME] [-L DIR]   print the flat model as Modelica-like text
  simulate  FILE.mo [--model NAME] [-L DIR] [--start T0] [--stop T] [--interval DT]
            [--rtol R] [--atol A] [--set NAME=VALUE ...] [--vars A,B,...] [-o OUT.csv] [--stats]
            [--init start|steady] [--error-test states|all] [--compile] [--vector-kernels pneumo|sundials]
            [--restart learned|ida] [--solver ida|sdirk2|sdirk3|bdf2|euler] [--step DT]
  codegen   FILE.mo [--model NAME] [-L DIR] [--step DT] [--scheme sdirk3|sdirk2|bdf2|euler] [--newton N]
            [--dense-max N] -o DIR [--fmu] [--force]   fixed-step C++ for the rig (SIL and real-time
            builds), or an FMU; dense LU up to N unknowns (default 32), sparse above;
            DIR/pneumo-manifest.txt lists the files written; a folder with other files and no
            manifest is refused unless --force, and a file not in the manifest is never replaced;
            [--substeps M] integration substeps per step; [--controller C --plant P] split
            into the controller (runs on the rig) and the plant component (its SIL)
  optimize  FILE.mo [--model NAME] [-L DIR] [--scheme radau|trapezoidal] [--order K] [--intervals N]
            [--guess FILE.csv] [--no-continuation] [--ipopt NAME=VALUE ...] [--interval DT]
            [-o OUT.csv]
            optimal trajectory of an optimization class by direct collocation and Ipopt;
            -o writes the trajectory and OUT_inputs.csv, the inputs as a table
            (Radau with K = 1..5 points per interval, default 3; N intervals, default 50;
            above 50 intervals it starts from the solution on 50 unless --guess or --no-continuation)
  linearize FILE.mo [--model NAME] [-L DIR] [--at T | --init start|steady] [--set NAME=VALUE ...]
            [--inputs A,B] [--outputs Y,Z] [--rtol R] [-o LIN.json] [--format json|modelica]
            A, B, C, D at the initial point, a steady state or after a run to T (default inputs
            and outputs: the top-level ones); eigenvalues of A; modelica also writes LIN.mo
  bode      LIN.json [--input U] [--output Y] [--from F1] [--to F2] [--points N] -o BODE.csv
            [--no-plot]   frequency response (Hz, dB, unwrapped degrees) and BODE.png (gnuplot)
  fit       FILE.mo [--model NAME] [-L DIR] --data MEAS.csv[,MEAS2.csv] --params A,B [--inputs-from IN.csv,...]
            [--weights Y=W,...] [--set NAME=VALUE ...] [--rtol R] [--substeps N] -o FIT.json [--no-plot]
            least-squares parameter estimates with standard errors and correlations (single
            shooting, Levenberg-Marquardt, sensitivities from the exact linearisation along the run);
            FIT.png, measured against fitted

options:
  --model NAME     the model to use (default: the last top-level model in FILE.mo); a full
                   name such as Lib.Examples.Test needs no FILE.mo (the class is read from -L)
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
  --restart learned|ida   (simulate) the first IDA step after a sample that changed only
                   discrete values: sized from the first step after the previous sample
                   (learned, the default), or IDA's own estimate (ida, as before)
  --solver ida|sdirk2|sdirk3|bdf2|euler   (simulate) IDA (variable step and order, error
                   control; the default), or the generated code's fixed-step integrator with
                   --step DT (default: the output interval, at most 1 ms): the same steps, Newton
                   iterations and events at step ends as `codegen`'s SIL (up to 32 unknowns)
  -o OUT.csv       write the result there (default: standard output); the file appears
                   only when the run is complete (written to OUT.csv.part.XXXXXX until then);
                   a FIFO or a device is written through, a symbolic link followed; an input
                   file, a folder or '' is refused
  --stats          print timing and solver statistics on standard error (simulate_ms
                   includes write_ms, the time spent formatting and writing the rows)
  --compile        (simulate) compile the residual, Jacobian and root functions to native code
                   with the system C++ compiler ($CXX, else c++; the same values bit for bit,
                   faster), cached in $PNEUMO_CACHE, else $XDG_CACHE_HOME/pneumo or ~/.cache/pneumo
  --strict-units   (check, simulate) inconsistent units are errors (exit 1); by default
                   they are warnings on standard error
  -h, --help       show this help
  --version        show the version

exit codes: 0 success, 1 model or input error, 2 usage error, 130 (143, 129) a simulation
stopped by SIGINT (SIGTERM, SIGHUP); 1 also when a result cannot be written (a full disk); a
run that stops early keeps its rows in OUT.csv.part, whose last line "# incomplete: ..." says
where and why it stopped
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
  // codegen --force: write into a non-empty folder that has no manifest of pneumo's.
  bool force = false;
  // optimize: --scheme (when given), --order, --intervals, --guess, --ipopt, --interval.
  std::string optimScheme;
  pneumo::optim::OptimizeOptions optim;
};

// A finite number: no option takes inf or nan.
double parseNumber(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError{option + " needs a number, got '" + text + "'"};
  if (!std::isfinite(value)) throw UsageError{option + " needs a finite number, got '" + text + "'"};
  return value;
}

// A finite number above zero (and below limit when given): intervals, steps, tolerances.
double parsePositive(const std::string& option, const std::string& text, double limit = 0.0) {
  const double value = parseNumber(option, text);
  if (!(value > 0.0)) throw UsageError{option + " needs a positive number, got '" + text + "'"};
  if (limit > 0.0 && !(value < limit)) {
    throw UsageError{option + " needs a number below " + std::to_string(static_cast<int>(limit)) + ", got '" + text + "'"};
  }
  return value;
}

// A whole number from low to high; else the usage error refusal.
int parseCount(const std::string& option, const std::string& text, int low, int high, const std::string& refusal) {
  const double value = parseNumber(option, text);
  if (value != std::floor(value) || value < low || value > high) throw UsageError{refusal + ", got '" + text + "'"};
  return static_cast<int>(value);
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
    else if (a == "--interval") args.sim.interval = parsePositive(a, value(a));
    else if (a == "--rtol") args.sim.rtol = parsePositive(a, value(a), 1.0);
    else if (a == "--atol") args.sim.atol = parsePositive(a, value(a));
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
    else if (a == "--restart") {
      args.sim.restartStep = value(a);
      if (args.sim.restartStep != "learned" && args.sim.restartStep != "ida") {
        throw UsageError{"--restart must be 'learned' or 'ida', got '" + args.sim.restartStep + "'"};
      }
    }
    else if (a == "--init") {
      args.sim.init = value(a);
      if (args.sim.init != "start" && args.sim.init != "steady") {
        throw UsageError{"--init must be 'start' or 'steady', got '" + args.sim.init + "'"};
      }
    }
    else if (a == "--strict-units") args.strictUnits = true;
    else if (a == "--step") args.codegen.step = args.sim.step = parsePositive(a, value(a));
    else if (a == "--solver") {
      args.sim.solver = value(a);
      if (args.sim.solver != "ida" && !pneumo::sim::fixedStepScheme(args.sim.solver)) {
        throw UsageError{"--solver must be ida, sdirk2, sdirk3, bdf2 or euler, got '" + args.sim.solver + "'"};
      }
    }
    else if (a == "--scheme") args.optimScheme = args.codegen.scheme = value(a);
    else if (a == "--order") args.optim.order = parseCount(a, value(a), 1, 5, "--order takes 1 to 5 collocation points per interval");
    else if (a == "--intervals") args.optim.intervals = parseCount(a, value(a), 1, 1000000, "--intervals needs a positive number of mesh intervals");
    else if (a == "--guess") args.optim.guessFile = value(a);
    else if (a == "--no-continuation") args.optim.meshContinuation = false;
    else if (a == "--ipopt") {
      std::string kv = value(a);
      std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw UsageError{"--ipopt needs NAME=VALUE, got '" + kv + "'"};
      args.optim.ipopt.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    }
    else if (a == "--newton") args.codegen.newtonIterations = parseCount(a, value(a), 1, 50, "--newton needs a number of iterations from 1 to 50");
    else if (a == "--fmu") args.codegen.fmu = true;
    else if (a == "--dense-max") args.codegen.denseThreshold = parseCount(a, value(a), 0, 1000000, "--dense-max needs a number of unknowns from 0 to 1000000");
    else if (a == "--substeps") args.codegen.substeps = parseCount(a, value(a), 1, 64, "--substeps needs 1 to 64");
    else if (a == "--force") args.force = true;
    else if (a == "--controller") args.codegen.controller = value(a);
    else if (a == "--plant") args.codegen.plant = value(a);
    else if (!a.empty() && a[0] == '-' && a != "-") throw UsageError{"unknown option '" + a + "'"};
    else if (args.file.empty()) args.file = a;
    else throw UsageError{"unexpected argument '" + a + "' (only one model file is read)"};
  }
  // --model A.B.C alone names a library class (found through -L).
  if (args.file.empty() && args.load.modelName.empty()) throw UsageError{"missing model file"};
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
  if (!options.plant.empty() && options.fmu) throw UsageError{"--fmu does not go with --controller/--plant"};
  // Generated beside the folder's files, moved in when complete; no file of the user's is replaced.
  pneumo::codegen::OutputFolder folder(args.output, args.force);
  pneumo::codegen::Result result = options.plant.empty()
                                       ? pneumo::codegen::generate(model, options, folder.staging())
                                       : pneumo::codegen::generateSplit(model.flat, options, folder.staging());
  std::string fmu;
  if (options.fmu) fmu = pneumo::codegen::packageFmu(result);
  folder.commit();
  std::printf("codegen: model %s -> %s (%zu files), fixed step %g s\n", model.flat.name.c_str(), args.output.c_str(),
              result.files.size(), result.step);
  for (const std::string& note : result.notes) std::printf("  %s\n", note.c_str());
  if (options.fmu) {
    std::string dir = args.output;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    std::printf("  FMU: %s/%s\n", dir.c_str(), fmu.substr(fmu.find_last_of('/') + 1).c_str());
  } else {
    std::printf("  build: cmake -S %s -B %s/build && cmake --build %s/build\n", args.output.c_str(), args.output.c_str(),
                args.output.c_str());
  }
  return kExitOk;
}

// Where optimize -o OUT.csv puts the inputs as a table: OUT_inputs.csv.
std::string inputsTablePath(const std::string& output) {
  const bool csv = output.size() > 4 && output.substr(output.size() - 4) == ".csv";
  return (csv ? output.substr(0, output.size() - 4) : output) + "_inputs.csv";
}

// The result files of simulate and optimize -o, refused before the run when a name is empty,
// a folder, or one of the files the run reads (the model, its library classes, --guess).
void checkResultTargets(const Arguments& args, const std::vector<std::string>& inputs) {
  if (args.command != "simulate" && args.command != "optimize") return;
  std::vector<std::string> targets{args.output};
  if (args.command == "optimize" && args.output != "-") targets.push_back(inputsTablePath(args.output));
  for (const std::string& target : targets) {
    if (std::string problem = pneumo::outputTargetProblem(target, inputs); !problem.empty()) throw UsageError{problem};
  }
}

// Every file the run reads, for checkResultTargets.
std::vector<std::string> inputFiles(const Arguments& args, const pneumo::lang::SourceManager& sources) {
  std::vector<std::string> inputs = sources.loadedPaths();
  if (!args.file.empty()) inputs.push_back(args.file);
  if (!args.optim.guessFile.empty()) inputs.push_back(args.optim.guessFile);
  return inputs;
}

// A table as CSV: time, then the named columns. A table that cannot be written whole is kept
// as PATH.part, ending with its "# incomplete" line.
void writeTable(const std::string& path, const pneumo::optim::Trajectory& t) {
  pneumo::CsvWriter csv(path);
  try {
    csv.header(t.names);
    for (std::size_t r = 0; r < t.time.size(); ++r) csv.row(t.time[r], t.rows[r]);
    csv.commit();
  } catch (const pneumo::OutputError& e) {
    if (csv.rows() == 0) {
      csv.discard();
    } else {
      csv.markIncomplete(e.what());
      if (csv.rows() > 0 && !csv.partialPath().empty()) {
        std::fprintf(stderr, "pneumo: the rows until t = %g are in '%s' (incomplete)\n", csv.lastTime(),
                     csv.partialPath().c_str());
      }
    }
    throw;
  }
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
    const std::string inputsPath = inputsTablePath(args.output);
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
  // The library classes are known now: no result may overwrite one of them.
  checkResultTargets(args, inputFiles(args, sources));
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
      if (!native->cacheNote().empty()) std::fprintf(stderr, "pneumo: note: %s\n", native->cacheNote().c_str());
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
    if (result.unconvergedSteps > 0) {
      std::fprintf(stderr, "pneumo: warning: %ld fixed steps ended with unconverged Newton iterations (their results stand, as in the generated code); a smaller --step may help\n", result.unconvergedSteps);
    }
    for (const pneumo::lang::Note& w : result.initWarnings)
      std::fputs(pneumo::lang::formatDiagnostic(w.loc, "warning", w.message).c_str(), stderr);
    for (const pneumo::lang::Note& w : result.warnings)
      std::fputs(pneumo::lang::formatDiagnostic(w.loc, "warning", w.message).c_str(), stderr);
    if (args.stats) {
      std::fprintf(stderr,
                   "stats: parse_to_ready_ms=%.3f simulate_ms=%.3f write_ms=%.3f steps=%ld residuals=%ld jacobians=%ld "
                   "lu_factorizations=%ld rows=%ld dae_size=%d init_newton=%d init_homotopy_steps=%d output_projections=%ld "
                   "native=%s native_tapes=%s compile_ms=%.3f restarts=%ld err_test_fails=%ld conv_fails=%ld "
                   "learned_restarts=%ld unconverged_steps=%ld time_events=%ld state_events=%ld\n",
                   readyMs, result.simulateMs, result.writeMs, result.stats.steps, result.stats.residualEvals,
                   result.stats.jacobianEvals, result.stats.luFactorizations, result.rows, model.report.daeSize, result.initIterations,
                   result.initHomotopySteps, result.stats.outputProjections,
                   !native ? "no" : native->fromCache() ? "cached" : "compiled",
                   native && !native->compiled().empty() ? native->compiled().c_str() : "none",
                   native ? native->compileMs() : 0.0, result.restarts, result.stats.errTestFails,
                   result.stats.nonlinConvFails, result.stats.learnedRestarts, result.unconvergedSteps,
                   result.timeEvents, result.stateEvents);
      std::string held;
      for (const std::string& name : result.initDefaultedStates) held += " " + name;
      if (!held.empty()) std::fprintf(stderr, "init: held at their start values (no fixed = true, no initial equation):%s\n", held.c_str());
    }
  } catch (...) {
    // Nothing computed (a bad option or parameter): leave no file behind.
    if (csv.rows() == 0) {
      csv.discard();
    } else {
      // Every row computed (and written) so far, then a last line that says where and why the run stopped.
      csv.markIncomplete(stopReason(std::current_exception()));
      if (csv.rows() > 0 && !csv.partialPath().empty()) {
        std::fprintf(stderr, "pneumo: the run stopped at t = %g; the rows computed until then are in '%s' (incomplete%s)\n",
                     csv.lastTime(), csv.partialPath().c_str(),
                     csv.noted() ? "" : "; there was no room for its '# incomplete' line");
      } else if (csv.rows() == 0) {
        std::fprintf(stderr, "pneumo: the run stopped before a row could be written: no file is left\n");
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
      return closeStandardOutput() ? kExitOk : kExitModelError;
    }
    if (a == "--version") {
      std::puts("pneumo 0.1.0");
      return closeStandardOutput() ? kExitOk : kExitModelError;
    }
  }
  pneumo::lang::SourceManager sources;
  try {
    if (argc > 1 && pneumo::cli::isControlCommand(argv[1])) {
      try {
        return pneumo::cli::runControlCommand(argc, argv, sources);
      } catch (const pneumo::cli::CommandUsageError& e) {
        throw UsageError{e.what()};
      }
    }
    Arguments args = parseArguments(argc, argv);
    if (args.command != "check" && args.command != "flatten" && args.command != "simulate" && args.command != "codegen" &&
        args.command != "optimize") {
      throw UsageError{"unknown command '" + args.command + "'"};
    }
    // -o is checked before anything is read (and again once the library files are known).
    checkResultTargets(args, inputFiles(args, sources));
    if (args.command == "codegen" && args.output.empty()) throw UsageError{"-o needs a folder name, got ''"};
    if (args.command == "codegen" && args.output != "-") {
      if (std::string problem = pneumo::codegen::OutputFolder::problem(args.output, args.force); !problem.empty()) {
        throw UsageError{problem};
      }
    }
    const int code = run(args, sources);
    return closeStandardOutput() ? code : kExitModelError;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n%s", e.message.c_str(), "try 'pneumo --help'\n");
    return kExitUsage;
  } catch (const pneumo::lang::ModelError& e) {
    std::fputs(e.format().c_str(), stderr);
    return kExitModelError;
  } catch (const pneumo::sim::Interrupted& e) {
    std::fprintf(stderr, "pneumo: %s (%s)\n", e.what(), signalName(e.signal()));
    return kExitSignalBase + e.signal();
  } catch (const pneumo::sim::SolverError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n", e.what());
    return kExitModelError;
  } catch (const pneumo::OutputError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n", e.what());
    return kExitModelError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pneumo: internal error: %s\n", e.what());
    return kExitModelError;
  }
}
