// `pneumo optimize`: Ipopt's log, the sizes and timing, then `objective = <value>` last; -o
// writes the trajectory and OUT_inputs.csv.
#include <algorithm>
#include <cstdio>

#include "engine/cli/commands.h"
#include "engine/cli/csv_writer.h"

namespace pneumo::cli {

namespace {

// A table as CSV: time, then the named columns. A table that cannot be written whole is kept
// as PATH.part, ending with its "# incomplete" line.
void writeTable(const std::string& path, const Table& t) {
  CsvWriter csv(path);
  try {
    csv.header(t.names);
    std::vector<double> row(t.names.size());
    for (std::size_t r = 0; r < t.rows(); ++r) {
      for (std::size_t k = 0; k < row.size(); ++k) row[k] = t.columns[k][r];
      csv.row(t.time[r], row);
    }
    csv.commit();
  } catch (const OutputError& e) {
    if (csv.rows() == 0) {
      csv.discard();
    } else {
      csv.markIncomplete(e.what());
      if (csv.rows() > 0 && !csv.partialPath().empty()) {
        std::fprintf(stderr, "pneumo: the rows until t = %g are in '%s' (incomplete)\n",
                     csv.lastTime(), csv.partialPath().c_str());
      }
    }
    throw;
  }
}

}  // namespace

std::string inputsTablePath(const std::string& output) {
  const bool csv = output.size() > 4 && output.substr(output.size() - 4) == ".csv";
  return (csv ? output.substr(0, output.size() - 4) : output) + "_inputs.csv";
}

int runOptimize(const Arguments& args, const Model& model) {
  OptimizeOptions options = args.optim;
  if (!args.scheme.empty()) {
    if (args.scheme == "radau")
      options.scheme = CollocationScheme::Radau;
    else if (args.scheme == "trapezoidal")
      options.scheme = CollocationScheme::Trapezoidal;
    else
      throw UsageError("--scheme must be 'radau' or 'trapezoidal' for optimize, got '" +
                       args.scheme + "'");
  }
  if (args.sim.interval) options.interval = args.sim.interval;
  // Ipopt's own log, as its default print level gives it.
  options.printLevel = 5;
  const std::string name = model.name();
  options.onStart = [&](const CollocationPlan& plan) {
    std::printf(
        "optimize: %s, %s collocation, %d intervals\n", name.c_str(),
        plan.scheme == CollocationScheme::Radau
            ? ("Radau IIA with " + std::to_string(plan.order) + " points per interval").c_str()
            : "trapezoidal",
        plan.intervals);
    std::fflush(stdout);
  };
  options.log = [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  };
  OptimizationResult r = model.optimize(options);
  for (const std::string& note : r.notes) std::printf("  %s\n", note.c_str());
  std::printf("  Ipopt: %s in %d iterations\n", r.status.c_str(), r.iterations);
  int iterations = std::max(r.iterations, 1);
  std::printf(
      "  time: setup %.1f ms, solve %.1f ms wall, %.1f ms CPU: model functions %.1f ms, Ipopt %.1f "
      "ms; "
      "per iteration %.2f ms CPU (functions %.2f ms)\n",
      r.setupMs, r.solveMs, r.solveCpuMs, r.functionMs, r.solveCpuMs - r.functionMs,
      r.solveCpuMs / iterations, r.functionMs / iterations);
  if (r.coarseIterations > 0) {
    std::printf("  with the coarse solve: %d iterations, %.1f ms CPU in all\n",
                r.coarseIterations + r.iterations, r.coarseCpuMs + r.solveCpuMs);
  }
  std::printf(
      "  accuracy: collocation equations %.2e, DAE residuals %.2e (largest at the solution)\n",
      r.maxCollocationDefect, r.maxResidual);
  std::printf("  finalTime = %.10g\n", r.finalTime);
  for (const auto& [pname, value] : r.freeParameters)
    std::printf("  %s = %.10g\n", pname.c_str(), value);
  if (args.output != "-") {
    writeTable(args.output, r.trajectory);
    const std::string inputsPath = inputsTablePath(args.output);
    writeTable(inputsPath, r.inputs);
    std::printf("  trajectory: %s (%zu rows); inputs as a table: %s\n", args.output.c_str(),
                r.trajectory.rows(), inputsPath.c_str());
  }
  std::printf("objective = %.10g\n", r.objective);
  return kExitOk;
}

}  // namespace pneumo::cli
