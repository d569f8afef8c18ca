// `pneumo simulate`: the rows as CSV (standard output or -o OUT.csv, complete or kept as
// OUT.csv.part), warnings and --stats on standard error, SIGINT/SIGTERM/SIGHUP stopping the
// run cleanly.
#include <cstdio>
#include <exception>

#include "engine/cli/commands.h"
#include "engine/cli/csv_writer.h"

namespace pneumo::cli {

namespace {

// Set by SIGINT, SIGTERM or SIGHUP during `simulate`: the run stops at its next step, keeps its
// rows.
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

// One line on why a run ended early, for the last line of its incomplete CSV file.
std::string stopReason(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Stopped)
      return std::string("interrupted by ") + signalName(interruptSignal);
    if (e.file().empty()) return e.message();
    return e.file() + ":" + std::to_string(e.line()) + ":" + std::to_string(e.column()) + ": " +
           e.message();
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an unknown error";
  }
}

}  // namespace

int interruptingSignal() { return interruptSignal; }

const char* signalName(int signal) {
  return signal == SIGTERM  ? "SIGTERM"
         : signal == SIGINT ? "SIGINT"
         : signal == SIGHUP ? "SIGHUP"
                            : "a signal";
}

int runSimulate(const Arguments& args, Model& model, double readyMs) {
  SimulationOptions options = args.sim;
  // Native tapes, compiled or found in the cache; the interpreter when compiling fails.
  NativeBuild native;
  if (args.compileNative) {
    native = model.buildNative();
    if (native.built && !native.cacheNote.empty())
      std::fprintf(stderr, "pneumo: note: %s\n", native.cacheNote.c_str());
    if (!native.built) {
      std::fprintf(stderr, "pneumo: warning: %s; simulating with the tape interpreter instead\n",
                   native.failure.c_str());
    }
  }
  options.native = native.built;
  CsvWriter csv(args.output);
  options.interrupt = &interruptSignal;
  catchInterrupts();
  try {
    RunStats s = model.simulate(
        options,
        [&](double time, std::span<const double> values) {
          csv.row(time, values);
          return true;
        },
        [&](const std::vector<std::string>& names) { csv.header(names); });
    csv.commit();
    if (s.unconvergedSteps > 0) {
      std::fprintf(stderr,
                   "pneumo: warning: %ld fixed steps ended with unconverged Newton iterations "
                   "(their results stand, as in the generated code); a smaller --step may help\n",
                   s.unconvergedSteps);
    }
    for (const Diagnostic& w : s.warnings) std::fputs(w.formatted.c_str(), stderr);
    if (args.stats) {
      std::fprintf(stderr,
                   "stats: parse_to_ready_ms=%.3f simulate_ms=%.3f write_ms=%.3f steps=%ld "
                   "residuals=%ld jacobians=%ld "
                   "lu_factorizations=%ld rows=%ld dae_size=%d init_newton=%d "
                   "init_homotopy_steps=%d output_projections=%ld "
                   "native=%s native_tapes=%s compile_ms=%.3f restarts=%ld err_test_fails=%ld "
                   "conv_fails=%ld "
                   "learned_restarts=%ld jacobian_reuses=%ld direct_restarts=%ld "
                   "unconverged_steps=%ld time_events=%ld state_events=%ld\n",
                   readyMs, s.simulateMs, s.writeMs, s.steps, s.residualEvaluations,
                   s.jacobianEvaluations, s.luFactorizations, s.rows, s.daeSize, s.initIterations,
                   s.initHomotopySteps, s.outputProjections,
                   !native.built      ? "no"
                   : native.fromCache ? "cached"
                                      : "compiled",
                   native.built && !native.library.empty() ? native.library.c_str() : "none",
                   native.built ? native.buildMs : 0.0, s.restarts, s.errorTestFailures,
                   s.convergenceFailures, s.learnedRestarts, s.jacobianReuses,
                   s.directConsistentRestarts, s.unconvergedSteps, s.timeEvents, s.stateEvents);
      std::string held;
      for (const std::string& name : s.initDefaultedStates) held += " " + name;
      if (!held.empty())
        std::fprintf(stderr,
                     "init: held at their start values (no fixed = true, no initial equation):%s\n",
                     held.c_str());
    }
  } catch (...) {
    // Nothing computed (a bad option or parameter): leave no file behind.
    if (csv.rows() == 0) {
      csv.discard();
    } else {
      // Every row computed (and written) so far, then a last line that says where and why the run
      // stopped.
      csv.markIncomplete(stopReason(std::current_exception()));
      if (csv.rows() > 0 && !csv.partialPath().empty()) {
        std::fprintf(stderr,
                     "pneumo: the run stopped at t = %g; the rows computed until then are in '%s' "
                     "(incomplete%s)\n",
                     csv.lastTime(), csv.partialPath().c_str(),
                     csv.noted() ? "" : "; there was no room for its '# incomplete' line");
      } else if (csv.rows() == 0) {
        std::fprintf(stderr,
                     "pneumo: the run stopped before a row could be written: no file is left\n");
      }
    }
    throw;
  }
  return kExitOk;
}

}  // namespace pneumo::cli
