// The commands of `pneumo`, each a user of the public API (include/pneumo) only: main.cpp
// parses the command line and reports errors, each command_*.cpp runs one command and prints
// its results. Every command returns its exit code and throws UsageError, CommandError,
// OutputError or pneumo::Error for main() to report.
#pragma once

#include <csignal>
#include <string>
#include <vector>

#include "engine/cli/arguments.h"
#include "engine/cli/command_line.h"
#include "pneumo/model.h"

namespace pneumo::cli {

// check, flatten, simulate, codegen and optimize (arguments.h); run() loads the model for them.
int run(const Arguments& args);
int runFlatten(const Arguments& args);
int runCheck(const Arguments& args, const Model& model);
int runSimulate(const Arguments& args, Model& model, double readyMs);
int runCodegen(const Arguments& args, const Model& model);
int runOptimize(const Arguments& args, const Model& model);

// The result files of simulate and optimize -o, refused before the run when a name is empty,
// a folder, or one of the files the run reads (inputs: the model, its library classes, --guess).
void checkResultTargets(const Arguments& args, const std::vector<std::string>& inputs);

// Where optimize -o OUT.csv puts the inputs as a table: OUT_inputs.csv.
std::string inputsTablePath(const std::string& output);

// The control-design commands, with the arguments after the command name.
int runLinearize(const std::vector<std::string>& args);
int runBode(const std::vector<std::string>& args);
int runFit(const std::vector<std::string>& args);
// `pneumo regress LIBDIR --reference REFDIR ...` (regress_command.cpp).
int runRegress(const std::vector<std::string>& args);

// The signal that stopped `simulate` (0 when none did).
int interruptingSignal();
// "SIGINT", "SIGTERM", "SIGHUP" or "a signal".
const char* signalName(int signal);

}  // namespace pneumo::cli
