// pneumo: check, flatten and simulate Modelica-subset models of pneumatic drives; generate
// code, optimise, linearise and fit. The entry point: the command's name, help and version,
// and what every error becomes on standard error and in the exit code. Each command is a
// file of its own (commands.h), a user of the public API (include/pneumo) only.
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/cli/commands.h"
#include "engine/cli/output_file.h"
#include "pneumo/flat_model.h"

namespace pneumo::cli {

namespace {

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
            [--weights Y=W,...] [--set NAME=VALUE ...] [--method collocation|shooting]
            [--mesh N] [--order K] [--hessian gauss-newton|exact|gauss-newton-only] [--ipopt NAME=VALUE ...]
            [--max-iterations N] [--rtol R] [--substeps N] -o FIT.json [--no-plot]
            least-squares parameter estimates with standard errors and correlations: by collocation
            with Ipopt (default; Radau K points, N mesh intervals per sampling interval) or by single
            shooting (Levenberg-Marquardt, sensitivities from the exact linearisation along the run);
            statistics from the sensitivities at the estimates; FIT.png, measured against fitted
  regress   LIBDIR --reference REFDIR [--only PATTERN,...] [-j N] [--update] [-L DIR] [--timeout S]
            every example class with a reference folder in REFDIR (REFDIR/Lib/Examples/Step/
            {Step.csv, comparisonSignals.txt}) loaded from LIBDIR, simulated over the
            reference's span and compared (docs/regress.md): one line per example (match,
            differs with the worst signal, fails with the first error) and a summary; exit 1
            when one differs or fails; -j N examples at once, each in its own process, stopped
            after S seconds (default 120); --update writes pneumo's results in that layout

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
                   the interpolated states), or all; default: the states, and in index-reduced
                   models also the dummy states and dummy derivatives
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

// Every file the run reads, for checkResultTargets.
std::vector<std::string> inputFiles(const Arguments& args, std::vector<std::string> loaded) {
  if (!args.file.empty()) loaded.push_back(args.file);
  if (!args.optim.guessFile.empty()) loaded.push_back(args.optim.guessFile);
  return loaded;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void checkResultTargets(const Arguments& args, const std::vector<std::string>& inputs) {
  if (args.command != "simulate" && args.command != "optimize") return;
  std::vector<std::string> targets{args.output};
  if (args.command == "optimize" && args.output != "-")
    targets.push_back(inputsTablePath(args.output));
  for (const std::string& target : targets) {
    if (std::string problem = outputTargetProblem(target, inputs); !problem.empty())
      throw UsageError(problem);
  }
}

int run(const Arguments& args) {
  auto t0 = std::chrono::steady_clock::now();
  if (args.command == "flatten") return runFlatten(args);
  FlatModel flat = FlatModel::fromFile(args.file, args.load);
  // The library classes are known now: no result may overwrite one of them.
  checkResultTargets(args, inputFiles(args, flat.sourceFiles()));
  for (const Diagnostic& w : flat.warnings()) std::fputs(w.formatted.c_str(), stderr);
  // Unit inconsistencies on stderr: warnings, or errors with --strict-units.
  std::vector<Diagnostic> units = flat.unitIssues(args.strictUnits);
  for (const Diagnostic& issue : units) std::fputs(issue.formatted.c_str(), stderr);
  if (args.strictUnits && !units.empty()) return kExitModelError;
  Model model = Model::fromFlat(std::move(flat));
  double readyMs = msSince(t0);
  if (args.command == "check") return runCheck(args, model);
  if (args.command == "codegen") return runCodegen(args, model);
  if (args.command == "optimize") return runOptimize(args, model);
  return runSimulate(args, model, readyMs);
}

namespace {

// The commands run and their errors reported; the exit code.
int runCommandLine(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "linearize" || command == "bode" || command == "fit" || command == "regress") {
      std::vector<std::string> rest(argv + 2, argv + argc);
      const int code = command == "linearize" ? runLinearize(rest)
                       : command == "fit"     ? runFit(rest)
                       : command == "regress" ? runRegress(rest)
                                              : runBode(rest);
      return command == "regress" && !closeStandardOutput() ? kExitModelError : code;
    }
    Arguments args = parseArguments(argc, argv);
    if (args.command != "check" && args.command != "flatten" && args.command != "simulate" &&
        args.command != "codegen" && args.command != "optimize") {
      throw UsageError("unknown command '" + args.command + "'");
    }
    // -o is checked before anything is read (and again once the library files are known).
    checkResultTargets(args, inputFiles(args, {}));
    if (args.command == "codegen" && args.output.empty())
      throw UsageError("-o needs a folder name, got ''");
    if (args.command == "codegen" && args.output != "-") {
      if (std::string problem = codegenFolderProblem(args.output, args.codegen.force);
          !problem.empty()) {
        throw UsageError(problem);
      }
    }
    const int code = run(args);
    return closeStandardOutput() ? code : kExitModelError;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n%s", e.what(), "try 'pneumo --help'\n");
    return kExitUsage;
  } catch (const Error& e) {
    switch (e.kind()) {
      case ErrorKind::Stopped:
        std::fprintf(stderr, "pneumo: %s (%s)\n", e.message().c_str(),
                     signalName(interruptingSignal()));
        return kExitSignalBase + interruptingSignal();
      case ErrorKind::Solver:
        std::fprintf(stderr, "pneumo: error: %s\n", e.message().c_str());
        return kExitModelError;
      case ErrorKind::Internal:
        std::fprintf(stderr, "pneumo: internal error: %s\n", e.message().c_str());
        return kExitModelError;
      default:
        std::fprintf(stderr, "%s\n", e.formatted().c_str());
        return kExitModelError;
    }
  } catch (const CommandError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n", e.what());
    return kExitModelError;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "pneumo: error: %s\n", e.what());
    return kExitModelError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pneumo: internal error: %s\n", e.what());
    return kExitModelError;
  }
}

}  // namespace
}  // namespace pneumo::cli

int main(int argc, char** argv) {
  std::vector<std::string> all(argv + 1, argv + argc);
  for (const std::string& a : all) {
    if (a == "-h" || a == "--help") {
      std::fputs(pneumo::cli::kUsage, stdout);
      return pneumo::cli::closeStandardOutput() ? pneumo::cli::kExitOk
                                                : pneumo::cli::kExitModelError;
    }
    if (a == "--version") {
      std::puts("pneumo 0.1.0");
      return pneumo::cli::closeStandardOutput() ? pneumo::cli::kExitOk
                                                : pneumo::cli::kExitModelError;
    }
  }
  return pneumo::cli::runCommandLine(argc, argv);
}
