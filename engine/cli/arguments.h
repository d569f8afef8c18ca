// The command line of check, flatten, simulate, codegen and optimize: one parser for their
// shared options, into the public API's option structs.
#pragma once

#include <string>
#include <vector>

#include "pneumo/options.h"

namespace pneumo::cli {

struct Arguments {
  std::string command;
  std::string file;
  ModelOptions load;
  SimulationOptions sim;
  std::string output = "-";
  bool stats = false;
  bool strictUnits = false;
  // simulate --compile: the residual, Jacobian and root functions as native code.
  bool compileNative = false;
  // codegen: --step, --newton, --fmu, --force, ... (-o is the output folder); --scheme is
  // checked once the model is loaded, for codegen or optimize.
  CodegenOptions codegen;
  std::string scheme;
  // optimize: --order, --intervals, --guess, --ipopt, --no-continuation.
  OptimizeOptions optim;
};

// argv of check, flatten, simulate, codegen or optimize; throws UsageError.
Arguments parseArguments(int argc, char** argv);

}  // namespace pneumo::cli
