// What every command of the `pneumo` command line shares: its exit codes, its two errors of
// its own (the model's errors come as pneumo::Error from the API), and the parsing of option
// values.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "pneumo/options.h"

namespace pneumo::cli {

constexpr int kExitOk = 0;
constexpr int kExitModelError = 1;
constexpr int kExitUsage = 2;
// An interrupted run exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP).
constexpr int kExitSignalBase = 128;

// A bad command line (exit code 2): main() prints it with its usage hint.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command's input is wrong where no model location applies (exit code 1): main() prints
// "pneumo: error: " and the message.
class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A finite number (no option takes inf or nan); else a UsageError naming option.
double numberArgument(const std::string& option, const std::string& text);
// A finite number above zero (and below limit when given): intervals, steps, tolerances.
double positiveArgument(const std::string& option, const std::string& text, double limit = 0.0);
// A whole number from low to high; else the UsageError refusal.
int countArgument(const std::string& option, const std::string& text, int low, int high,
                  const std::string& refusal);
// A comma-separated list, without empty items.
std::vector<std::string> listArgument(const std::string& text);
// NAME=VALUE of --set (a finite number), into parameters.
void parameterArgument(const std::string& text,
                       std::vector<std::pair<std::string, double>>& parameters);

// Walks a command's arguments in order; an option's value is the argument after it.
class ArgumentReader {
 public:
  // Reads arguments from index first on (the command's name comes before).
  explicit ArgumentReader(std::vector<std::string> arguments, std::size_t first = 0);
  // Moves to the next argument; false after the last.
  bool next();
  // The argument next() moved to.
  const std::string& current() const { return arguments_[at_]; }
  // The current option's value, the argument after it; a UsageError when there is none.
  std::string value();
  // The current argument as the command's one positional argument, put into `into`; a
  // UsageError for an option `command` does not know or for a second positional argument
  // (`what` says what the one is, e.g. "model file").
  void positional(std::string& into, const std::string& command, const std::string& what);

 private:
  std::vector<std::string> arguments_;
  std::size_t at_;
  bool started_ = false;
};

// --model NAME, -L DIR and -LDIR into load; false for any other current argument.
bool loadArgument(ArgumentReader& reader, ModelOptions& load);

}  // namespace pneumo::cli
