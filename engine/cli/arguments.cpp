#include "engine/cli/arguments.h"

#include "engine/cli/command_line.h"

namespace pneumo::cli {

namespace {

// One of the names, as the enum value at the same place; else the UsageError refusal.
template <typename Enum>
Enum choice(const std::string& text, const std::vector<std::pair<const char*, Enum>>& names,
            const std::string& refusal) {
  for (const auto& [name, value] : names) {
    if (text == name) return value;
  }
  throw UsageError(refusal + ", got '" + text + "'");
}

}  // namespace

Arguments parseArguments(int argc, char** argv) {
  Arguments args;
  std::vector<std::string> rest(argv + 1, argv + argc);
  if (rest.empty()) throw UsageError("missing command");
  if (rest[0].size() > 1 && rest[0][0] == '-') throw UsageError("unknown option '" + rest[0] + "'");
  args.command = rest[0];
  ArgumentReader reader(rest, 1);
  while (reader.next()) {
    const std::string& a = reader.current();
    if (loadArgument(reader, args.load)) continue;
    if (a == "--start")
      args.sim.start = numberArgument(a, reader.value());
    else if (a == "--stop")
      args.sim.stop = numberArgument(a, reader.value());
    else if (a == "--interval")
      args.sim.interval = positiveArgument(a, reader.value());
    else if (a == "--rtol")
      args.sim.rtol = positiveArgument(a, reader.value(), 1.0);
    else if (a == "--atol")
      args.sim.atol = positiveArgument(a, reader.value());
    else if (a == "--set")
      parameterArgument(reader.value(), args.sim.parameters);
    else if (a == "--vars") {
      for (const std::string& name : listArgument(reader.value()))
        args.sim.variables.push_back(name);
    } else if (a == "-o")
      args.output = reader.value();
    else if (a == "--stats")
      args.stats = true;
    else if (a == "--compile")
      args.compileNative = true;
    else if (a == "--error-test") {
      args.sim.errorTest = choice<ErrorTest>(
          reader.value(), {{"states", ErrorTest::States}, {"all", ErrorTest::All}},
          "--error-test must be 'states' or 'all'");
    } else if (a == "--vector-kernels") {
      args.sim.vectorKernels = choice<VectorKernels>(
          reader.value(),
          {{"pneumo", VectorKernels::Pneumo}, {"sundials", VectorKernels::Sundials}},
          "--vector-kernels must be 'pneumo' or 'sundials'");
    } else if (a == "--restart") {
      args.sim.restart = choice<RestartStep>(
          reader.value(), {{"learned", RestartStep::Learned}, {"ida", RestartStep::Ida}},
          "--restart must be 'learned' or 'ida'");
    } else if (a == "--init") {
      args.sim.init = choice<InitMode>(reader.value(),
                                       {{"start", InitMode::Start}, {"steady", InitMode::Steady}},
                                       "--init must be 'start' or 'steady'");
    } else if (a == "--strict-units")
      args.strictUnits = true;
    else if (a == "--step")
      args.codegen.step = args.sim.step = positiveArgument(a, reader.value());
    else if (a == "--solver") {
      args.sim.solver = choice<Solver>(reader.value(),
                                       {{"ida", Solver::Ida},
                                        {"sdirk2", Solver::Sdirk2},
                                        {"sdirk3", Solver::Sdirk3},
                                        {"bdf2", Solver::Bdf2},
                                        {"euler", Solver::Euler}},
                                       "--solver must be ida, sdirk2, sdirk3, bdf2 or euler");
    } else if (a == "--scheme")
      args.scheme = reader.value();
    else if (a == "--order")
      args.optim.order = countArgument(a, reader.value(), 1, 5,
                                       "--order takes 1 to 5 collocation points per interval");
    else if (a == "--intervals")
      args.optim.intervals = countArgument(a, reader.value(), 1, 1000000,
                                           "--intervals needs a positive number of mesh intervals");
    else if (a == "--guess")
      args.optim.guessFile = reader.value();
    else if (a == "--no-continuation")
      args.optim.meshContinuation = false;
    else if (a == "--ipopt") {
      std::string kv = reader.value();
      std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("--ipopt needs NAME=VALUE, got '" + kv + "'");
      args.optim.ipopt.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    } else if (a == "--newton")
      args.codegen.newtonIterations = countArgument(
          a, reader.value(), 1, 50, "--newton needs a number of iterations from 1 to 50");
    else if (a == "--fmu")
      args.codegen.fmu = true;
    else if (a == "--dense-max")
      args.codegen.denseThreshold =
          countArgument(a, reader.value(), 0, 1000000,
                        "--dense-max needs a number of unknowns from 0 to 1000000");
    else if (a == "--substeps")
      args.codegen.substeps = countArgument(a, reader.value(), 1, 64, "--substeps needs 1 to 64");
    else if (a == "--force")
      args.codegen.force = true;
    else if (a == "--controller")
      args.codegen.controller = reader.value();
    else if (a == "--plant")
      args.codegen.plant = reader.value();
    else
      reader.positional(args.file, "", "model file");
  }
  // --model A.B.C alone names a library class (found through -L).
  if (args.file.empty() && args.load.modelName.empty()) throw UsageError("missing model file");
  return args;
}

}  // namespace pneumo::cli
