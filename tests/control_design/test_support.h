// Helpers of the control-design tests: compile a model text, linearise it, run the command.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/control/linearize.h"
#include "engine/control/operating_point.h"

namespace pneumo::testing {

inline structure::CompiledModel compileText(lang::SourceManager& sources, const std::string& text,
                                            const std::string& name = "test.mo") {
  return structure::compileStructure(flattenText(sources, name, text, LoadOptions{}));
}

inline structure::CompiledModel compileFile(lang::SourceManager& sources,
                                            const std::string& relativePath,
                                            const std::string& modelName = "") {
  LoadOptions options;
  options.modelName = modelName;
  return structure::compileStructure(
      flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/" + relativePath, options));
}

inline control::LinearModel linearizeModel(structure::CompiledModel& model,
                                           const control::OperatingPointOptions& options,
                                           const std::vector<std::string>& inputs,
                                           const std::vector<std::string>& outputs) {
  control::OperatingPoint point = control::simulateToOperatingPoint(model, options);
  control::completeOperatingPoint(model, point);
  return control::linearize(model, point, control::resolveInputs(model, inputs),
                            control::resolveOutputs(model, outputs));
}

// With the default inputs and outputs: the top-level ones.
inline control::LinearModel linearizeDefaults(structure::CompiledModel& model,
                                              const control::OperatingPointOptions& options) {
  control::OperatingPoint point = control::simulateToOperatingPoint(model, options);
  control::completeOperatingPoint(model, point);
  return control::linearize(model, point, control::topLevelInputs(model),
                            control::topLevelOutputs(model));
}

// A scratch folder of the running test's own (its name and the process id), so that suites
// run at once from several build trees do not write each other's files.
inline std::string scratchDir() {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/pneumo_" + test->test_suite_name() + "_" +
                          test->name() + "_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

struct CommandResult {
  int status = 0;
  std::string output;
};

// Runs pneumo with the arguments (a shell command line), standard error included.
inline CommandResult runPneumo(const std::string& arguments) {
  CommandResult r;
  std::string cmd =
      std::string("cd '") + PNEUMO_SOURCE_DIR + "' && '" + PNEUMO_EXE + "' " + arguments + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, ""};
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.output += buf.data();
  int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace pneumo::testing
