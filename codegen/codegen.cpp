// generate(): the generator's steps in order (generator.h) and the writing of the folder.
#include "codegen/codegen.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"
#include "engine/sim/simulate.h"

namespace pneumo::codegen {

namespace detail {

namespace {

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
  out << text;
  // The last bytes reach the file at close: a full device shows there.
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "' (is the device full?)");
}

}  // namespace

Result Generator::run() {
  checkSupported();
  name_ = opt_.name.empty() ? identifier(fm_.name) : identifier(opt_.name);
  std::transform(name_.begin(), name_.end(), name_.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (schemeEnumerator(opt_.scheme).empty()) {
    throw ModelError({}, "codegen: --scheme must be 'sdirk3', 'sdirk2', 'bdf2' or 'euler', not '" +
                             opt_.scheme + "'");
  }
  n_ = cm_.pattern.n;
  nv_ = fm_.variables.size();
  np_ = cm_.parameterVar.size();
  defaults_ = sim::parameterValues(cm_, {});
  chooseTimes();
  classifyParameters();
  consistentPoint();
  checkSamples();
  buildInitSystem();
  findModeRelations();
  analyzeEvents();
  result_.name = name_;
  result_.directory = dir_;
  result_.step = step_;
  emitHeader();
  emitSource();
  emitSil();
  emitRt();
  emitCmake();
  for (const auto& [path, text] : runtimeFiles()) {
    if (path.rfind("fmi2/", 0) != 0 || opt_.fmu) put(path, text);
  }
  if (opt_.fmu) emitFmu();
  return result_;
}

void Generator::put(const std::string& relative, const std::string& text) {
  writeFile(std::filesystem::path(dir_) / relative, text);
  result_.files.push_back(relative);
}

}  // namespace detail

Result generate(const structure::CompiledModel& model, const Options& options,
                const std::string& directory, const InitialPoint& point) {
  return detail::Generator(model, options, directory, point).run();
}

}  // namespace pneumo::codegen
