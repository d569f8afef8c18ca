// What every command of the `pneumo` command line shares: its exit codes, its two errors of
// its own (the model's errors come as pneumo::Error from the API), and the parsing of option
// values.
#pragma once

#include <functional>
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
// --model NAME, -L DIR and -LDIR into load; false for any other argument a. value() takes the
// argument's value from the command line.
bool loadArgument(const std::string& a, const std::function<std::string()>& value,
                  ModelOptions& load);

}  // namespace pneumo::cli
