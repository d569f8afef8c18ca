#include "engine/cli/command_line.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace pneumo::cli {

double numberArgument(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size())
    throw UsageError(option + " needs a number, got '" + text + "'");
  if (!std::isfinite(value))
    throw UsageError(option + " needs a finite number, got '" + text + "'");
  return value;
}

double positiveArgument(const std::string& option, const std::string& text, double limit) {
  const double value = numberArgument(option, text);
  if (!(value > 0.0)) throw UsageError(option + " needs a positive number, got '" + text + "'");
  if (limit > 0.0 && !(value < limit)) {
    throw UsageError(option + " needs a number below " + std::to_string(static_cast<int>(limit)) +
                     ", got '" + text + "'");
  }
  return value;
}

int countArgument(const std::string& option, const std::string& text, int low, int high,
                  const std::string& refusal) {
  const double value = numberArgument(option, text);
  if (value != std::floor(value) || value < low || value > high)
    throw UsageError(refusal + ", got '" + text + "'");
  return static_cast<int>(value);
}

std::vector<std::string> listArgument(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

void parameterArgument(const std::string& text,
                       std::vector<std::pair<std::string, double>>& parameters) {
  std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("--set needs NAME=VALUE, got '" + text + "'");
  parameters.push_back(
      {text.substr(0, eq), numberArgument("--set " + text.substr(0, eq), text.substr(eq + 1))});
}

ArgumentReader::ArgumentReader(std::vector<std::string> arguments, std::size_t first)
    : arguments_(std::move(arguments)), at_(first) {}

bool ArgumentReader::next() {
  if (started_) ++at_;
  started_ = true;
  return at_ < arguments_.size();
}

std::string ArgumentReader::value() {
  if (at_ + 1 >= arguments_.size()) throw UsageError(current() + " needs a value");
  return arguments_[++at_];
}

void ArgumentReader::positional(std::string& into, const std::string& command,
                                const std::string& what) {
  const std::string& a = current();
  if (a.size() > 1 && a[0] == '-') {
    throw UsageError("unknown option '" + a + "'" + (command.empty() ? "" : " for " + command));
  }
  if (!into.empty())
    throw UsageError("unexpected argument '" + a + "' (only one " + what + " is read)");
  into = a;
}

bool loadArgument(ArgumentReader& reader, ModelOptions& load) {
  const std::string& a = reader.current();
  if (a == "--model")
    load.modelName = reader.value();
  else if (a == "-L")
    load.libraryPaths.push_back(reader.value());
  else if (a.rfind("-L", 0) == 0 && a.size() > 2)
    load.libraryPaths.push_back(a.substr(2));
  else
    return false;
  return true;
}

}  // namespace pneumo::cli
