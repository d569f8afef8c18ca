// The control-design commands: `pneumo linearize`, `pneumo bode` and `pneumo fit` (engine/control).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/cli/pipeline.h"
#include "engine/lang/diagnostics.h"

namespace pneumo::cli {

// A bad command line (exit code 2); main() reports it with its usage hint.
class CommandUsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// True for the commands below.
bool isControlCommand(const std::string& command);

// Runs argv[1] with the arguments after it; returns the exit code. Throws CommandUsageError,
// lang::ModelError and sim::SolverError for main() to report.
int runControlCommand(int argc, char** argv, lang::SourceManager& sources);

// The commands, with the arguments after the command name.
int runLinearize(const std::vector<std::string>& args, lang::SourceManager& sources);
int runBode(const std::vector<std::string>& args);
int runFit(const std::vector<std::string>& args, lang::SourceManager& sources);

// Shared argument helpers.
double numberArgument(const std::string& option, const std::string& text);
std::vector<std::string> listArgument(const std::string& text);
// --model NAME, -L DIR and -LDIR into load; false for any other argument a. value() takes the
// argument's value from the command line.
bool loadArgument(const std::string& a, const std::function<std::string()>& value,
                  LoadOptions& load);

}  // namespace pneumo::cli
