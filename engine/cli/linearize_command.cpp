// `pneumo linearize FILE.mo [--at T | --init steady] [--inputs ..] [--outputs ..] -o LIN.json`.
#include <cstdio>
#include <optional>

#include "engine/cli/control_commands.h"
#include "engine/cli/pipeline.h"
#include "engine/control/frequency_response.h"
#include "engine/control/linear_model_io.h"
#include "engine/control/linearize.h"
#include "engine/control/operating_point.h"
#include "engine/structure/unit_check.h"

namespace pneumo::cli {

namespace {

struct LinearizeArguments {
  std::string file;
  LoadOptions load;
  control::OperatingPointOptions point;
  std::optional<std::vector<std::string>> inputs, outputs;
  std::string output;
  std::string format = "json";
};

LinearizeArguments parseLinearize(const std::vector<std::string>& rest) {
  LinearizeArguments args;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const std::string& a = rest[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= rest.size()) throw CommandUsageError(a + " needs a value");
      return rest[++i];
    };
    if (loadArgument(a, value, args.load))
      continue;
    else if (a == "--at")
      args.point.at = numberArgument(a, value());
    else if (a == "--init") {
      args.point.init = value();
      if (args.point.init != "start" && args.point.init != "steady") {
        throw CommandUsageError("--init must be 'start' or 'steady', got '" + args.point.init +
                                "'");
      }
    } else if (a == "--set") {
      std::string kv = value();
      std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw CommandUsageError("--set needs NAME=VALUE, got '" + kv + "'");
      args.point.overrides.push_back(
          {kv.substr(0, eq), numberArgument("--set " + kv.substr(0, eq), kv.substr(eq + 1))});
    } else if (a == "--inputs")
      args.inputs = listArgument(value());
    else if (a == "--outputs")
      args.outputs = listArgument(value());
    else if (a == "--rtol")
      args.point.rtol = numberArgument(a, value());
    else if (a == "--interval")
      args.point.interval = numberArgument(a, value());
    else if (a == "-o")
      args.output = value();
    else if (a == "--format") {
      args.format = value();
      if (args.format != "json" && args.format != "modelica") {
        throw CommandUsageError("--format must be 'json' or 'modelica', got '" + args.format + "'");
      }
    } else if (!a.empty() && a[0] == '-')
      throw CommandUsageError("unknown option '" + a + "' for linearize");
    else if (args.file.empty())
      args.file = a;
    else
      throw CommandUsageError("unexpected argument '" + a + "' (only one model file is read)");
  }
  if (args.file.empty()) throw CommandUsageError("missing model file");
  if (args.point.at && args.point.init == "steady") {
    throw CommandUsageError(
        "--at and --init steady exclude each other: linearise after a run to T, or at a steady "
        "state");
  }
  if (args.format == "modelica" && args.output.empty()) {
    throw CommandUsageError(
        "--format modelica needs -o LIN.json (the model goes next to it, as LIN.mo)");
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

int runLinearize(const std::vector<std::string>& rest, lang::SourceManager& sources) {
  LinearizeArguments args = parseLinearize(rest);
  flat::Model flat = flattenFile(sources, args.file, args.load);
  for (const units::UnitIssue& issue : units::checkUnits(flat)) {
    std::fputs(lang::formatDiagnostic(issue.loc, "warning", issue.message).c_str(), stderr);
  }
  structure::CompiledModel model = structure::compile(std::move(flat));
  const std::vector<int> inputs =
      args.inputs ? control::resolveInputs(model, *args.inputs) : control::topLevelInputs(model);
  const std::vector<int> outputs = args.outputs ? control::resolveOutputs(model, *args.outputs)
                                                : control::topLevelOutputs(model);
  control::OperatingPoint point = control::simulateToOperatingPoint(model, args.point);
  control::completeOperatingPoint(model, point);
  control::LinearModel lin = control::linearize(model, point, inputs, outputs);
  // Files first, so that a failure to write leaves nothing half done behind the summary.
  if (!args.output.empty()) {
    control::writeFileAtomically(args.output, control::linearModelJson(lin));
    if (args.format == "modelica") {
      control::writeFileAtomically(modelicaPath(args.output),
                                   control::linearModelModelica(lin, className(lin.model)));
    }
  }
  std::printf("linearize: %s at t = %g (%s): %zu states, %zu inputs, %zu outputs\n",
              lin.model.c_str(), lin.time,
              args.point.at                 ? "after a simulation"
              : args.point.init == "steady" ? "steady state"
                                            : "initial values",
              lin.states.size(), lin.inputs.size(), lin.outputs.size());
  printList("states", lin.states);
  printList("inputs", lin.inputs);
  printList("outputs", lin.outputs);
  if (!args.outputs && lin.outputs.empty())
    std::printf("  (the model has no top-level outputs: name some with --outputs)\n");
  double largestRate = 0.0;
  for (double d : lin.stateDerivatives) largestRate = std::max(largestRate, std::abs(d));
  std::printf("  largest |der(x)| at the point: %g%s\n", largestRate,
              largestRate == 0.0 ? " (an equilibrium)" : "");
  std::printf("  eigenvalues of A (1/s):\n");
  for (const std::string& line : control::describeEigenvalues(lin.A))
    std::printf("    %s\n", line.c_str());
  if (!args.output.empty()) {
    std::printf("  written: %s%s\n", args.output.c_str(),
                args.format == "modelica" ? (" and " + modelicaPath(args.output)).c_str() : "");
  }
  return 0;
}

}  // namespace pneumo::cli
