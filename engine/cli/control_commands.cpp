#include "engine/cli/control_commands.h"

#include <cmath>
#include <sstream>

namespace pneumo::cli {

bool isControlCommand(const std::string& command) {
  return command == "linearize" || command == "bode" || command == "fit";
}

int runControlCommand(int argc, char** argv, lang::SourceManager& sources) {
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (command == "linearize") return runLinearize(args, sources);
  if (command == "fit") return runFit(args, sources);
  return runBode(args);
}

bool loadArgument(const std::string& a, const std::function<std::string()>& value,
                  LoadOptions& load) {
  if (a == "--model")
    load.modelName = value();
  else if (a == "-L")
    load.libraryPaths.push_back(value());
  else if (a.rfind("-L", 0) == 0 && a.size() > 2)
    load.libraryPaths.push_back(a.substr(2));
  else
    return false;
  return true;
}

double numberArgument(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size())
    throw CommandUsageError(option + " needs a number, got '" + text + "'");
  if (!std::isfinite(value))
    throw CommandUsageError(option + " needs a finite number, got '" + text + "'");
  return value;
}

std::vector<std::string> listArgument(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

}  // namespace pneumo::cli
