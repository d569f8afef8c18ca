// `pneumo linearize FILE.mo [--at T | --init steady] [--inputs ..] [--outputs ..] -o LIN.json`.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>

#include "engine/cli/commands.h"
#include "pneumo/control.h"

namespace pneumo::cli {

namespace {

struct LinearizeArguments {
  std::string file;
  ModelOptions load;
  LinearizeOptions point;
  std::string output;
  std::string format = "json";
};

LinearizeArguments parseLinearize(const std::vector<std::string>& rest) {
  LinearizeArguments args;
  ArgumentReader reader(rest);
  while (reader.next()) {
    const std::string& a = reader.current();
    if (loadArgument(reader, args.load))
      continue;
    else if (a == "--at")
      args.point.at = numberArgument(a, reader.value());
    else if (a == "--init") {
      const std::string init = reader.value();
      if (init != "start" && init != "steady")
        throw UsageError("--init must be 'start' or 'steady', got '" + init + "'");
      args.point.init = init == "steady" ? InitMode::Steady : InitMode::Start;
    } else if (a == "--set")
      parameterArgument(reader.value(), args.point.parameters);
    else if (a == "--inputs")
      args.point.inputs = listArgument(reader.value());
    else if (a == "--outputs")
      args.point.outputs = listArgument(reader.value());
    else if (a == "--rtol")
      args.point.rtol = positiveArgument(a, reader.value(), 1.0);
    else if (a == "--interval")
      args.point.interval = positiveArgument(a, reader.value());
    else if (a == "-o")
      args.output = reader.value();
    else if (a == "--format") {
      args.format = reader.value();
      if (args.format != "json" && args.format != "modelica") {
        throw UsageError("--format must be 'json' or 'modelica', got '" + args.format + "'");
      }
    } else
      reader.positional(args.file, "linearize", "model file");
  }
  if (args.file.empty()) throw UsageError("missing model file");
  if (args.point.at && args.point.init == InitMode::Steady) {
    throw UsageError(
        "--at and --init steady exclude each other: linearise after a run to T, or at a steady "
        "state");
  }
  if (args.format == "modelica" && args.output.empty()) {
    throw UsageError("--format modelica needs -o LIN.json (the model goes next to it, as LIN.mo)");
  }
  return args;
}

// LIN.json -> LIN.mo; the class name from the model's (a Modelica identifier).
std::string modelicaPath(const std::string& jsonPath) {
  const std::size_t slash = jsonPath.find_last_of('/');
  const std::size_t dot = jsonPath.find_last_of('.');
  const bool hasExtension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (hasExtension ? jsonPath.substr(0, dot) : jsonPath) + ".mo";
}

std::string className(const std::string& modelName) {
  std::string id;
  for (char c : modelName) id += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "M" + id;
  return id + "Linear";
}

void printList(const char* label, const std::vector<std::string>& names) {
  std::printf("  %s (%zu):", label, names.size());
  for (const std::string& n : names) std::printf(" %s", n.c_str());
  std::printf("\n");
}

}  // namespace

int runLinearize(const std::vector<std::string>& rest) {
  LinearizeArguments args = parseLinearize(rest);
  FlatModel flat = FlatModel::fromFile(args.file, args.load);
  for (const Diagnostic& issue : flat.unitIssues()) std::fputs(issue.formatted.c_str(), stderr);
  Model model = Model::fromFlat(std::move(flat));
  LinearModel lin = model.linearize(args.point);
  // Files first, so that a failure to write leaves nothing half done behind the summary.
  if (!args.output.empty()) {
    writeFileAtomically(args.output, linearModelJson(lin));
    if (args.format == "modelica") {
      writeFileAtomically(modelicaPath(args.output),
                          linearModelModelica(lin, className(lin.model)));
    }
  }
  std::printf("linearize: %s at t = %g (%s): %zu states, %zu inputs, %zu outputs\n",
              lin.model.c_str(), lin.time,
              args.point.at                         ? "after a simulation"
              : args.point.init == InitMode::Steady ? "steady state"
                                                    : "initial values",
              lin.states.size(), lin.inputs.size(), lin.outputs.size());
  printList("states", lin.states);
  printList("inputs", lin.inputs);
  printList("outputs", lin.outputs);
  if (!args.point.outputs && lin.outputs.empty())
    std::printf("  (the model has no top-level outputs: name some with --outputs)\n");
  double largestRate = 0.0;
  for (double d : lin.stateDerivatives) largestRate = std::max(largestRate, std::abs(d));
  std::printf("  largest |der(x)| at the point: %g%s\n", largestRate,
              largestRate == 0.0 ? " (an equilibrium)" : "");
  std::printf("  eigenvalues of A (1/s):\n");
  for (const std::string& line : describeEigenvalues(lin)) std::printf("    %s\n", line.c_str());
  if (!args.output.empty()) {
    std::printf("  written: %s%s\n", args.output.c_str(),
                args.format == "modelica" ? (" and " + modelicaPath(args.output)).c_str() : "");
  }
  return kExitOk;
}

}  // namespace pneumo::cli
