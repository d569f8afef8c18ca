// `pneumo codegen`: the generated folder (and the FMU), with what the user should know.
#include <cstdio>

#include "engine/cli/commands.h"

namespace pneumo::cli {

int runCodegen(const Arguments& args, const Model& model) {
  if (args.output == "-") throw UsageError("codegen needs -o DIR, the folder to write");
  CodegenOptions options = args.codegen;
  if (!args.scheme.empty()) {
    const std::string& s = args.scheme;
    if (s == "sdirk3")
      options.scheme = CodegenScheme::Sdirk3;
    else if (s == "sdirk2")
      options.scheme = CodegenScheme::Sdirk2;
    else if (s == "bdf2")
      options.scheme = CodegenScheme::Bdf2;
    else if (s == "euler")
      options.scheme = CodegenScheme::Euler;
    else
      throw UsageError("--scheme must be 'sdirk3', 'sdirk2', 'bdf2' or 'euler', got '" + s + "'");
  }
  if (options.controller.empty() != options.plant.empty()) {
    throw UsageError("--controller and --plant go together: name both components of the split");
  }
  if (!options.plant.empty() && options.fmu)
    throw UsageError("--fmu does not go with --controller/--plant");
  // Files and targets are named after the output folder (-o gen/knee gives knee_sil, knee_rt).
  CodegenResult result = model.generateCode(args.output, options);
  std::printf("codegen: model %s -> %s (%zu files), fixed step %g s\n", model.name().c_str(),
              args.output.c_str(), result.files.size(), result.step);
  for (const std::string& note : result.notes) std::printf("  %s\n", note.c_str());
  if (options.fmu) {
    std::printf("  FMU: %s\n", result.fmu.c_str());
  } else {
    std::printf("  build: cmake -S %s -B %s/build && cmake --build %s/build\n", args.output.c_str(),
                args.output.c_str(), args.output.c_str());
  }
  return kExitOk;
}

}  // namespace pneumo::cli
