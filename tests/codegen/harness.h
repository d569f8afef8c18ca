// Helpers of the code-generation tests: generate a model's C++, build it with the system
// compiler, run the SIL binary and compare its CSV with the interpreter (IDA).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "engine/api/initial_point.h"
#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::cgtest {

namespace fs = std::filesystem;
inline const std::string kSource = PNEUMO_SOURCE_DIR;
inline const fs::path kWork = PNEUMO_CODEGEN_WORK;

// Results as columns by name.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

class TableSink : public sim::RowSink {
 public:
  Table table;
  void header(const std::vector<std::string>& names) override {
    table.names = {"time"};
    table.names.insert(table.names.end(), names.begin(), names.end());
  }
  void row(double time, const std::vector<double>& values) override {
    std::vector<double> r = {time};
    r.insert(r.end(), values.begin(), values.end());
    table.rows.push_back(r);
  }
};

inline Table readCsv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) t.names.push_back(name);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream fields(line);
    // strtod, not stod: subnormal values (a cable force of 1e-320 N) are read, not thrown at.
    for (std::string f; std::getline(fields, f, ',');) r.push_back(std::strtod(f.c_str(), nullptr));
    t.rows.push_back(r);
  }
  return t;
}

// The compiled model of an example (sources live as long as the test binary); asFlattened, when
// given, receives the flat model before index reduction (compileStructure).
inline structure::CompiledModel compileExample(
    const std::string& relative, std::shared_ptr<const flat::Model>* asFlattened = nullptr) {
  static lang::SourceManager sources;
  return structure::compileStructure(flattenFile(sources, kSource + "/" + relative, LoadOptions{}),
                                     asFlattened);
}

inline Table interpret(const structure::CompiledModel& model, double rtol) {
  sim::SimulationOptions options;
  options.rtol = rtol;
  options.atol = rtol;
  TableSink sink;
  sim::simulate(model, options, sink);
  return sink.table;
}

// Runs a shell command; returns its exit status and fills output.
inline int shell(const std::string& command, std::string* output = nullptr) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  const int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string q(const fs::path& p) { return std::string("'").append(p.string()).append("'"); }

// Generated folder for a model under the work directory.
inline codegen::Result generate(const structure::CompiledModel& model, const std::string& folder,
                                codegen::Options options = {}) {
  // One folder per test, so tests run in parallel (ctest -j) never share one.
  const fs::path dir =
      kWork / ::testing::UnitTest::GetInstance()->current_test_info()->name() / folder;
  fs::remove_all(dir);
  return codegen::generate(model, options, dir.string(),
                           pneumo::api::initialPointForCodegen(model));
}

// Compiles the model with one main source (the SIL, or a harness) into an executable.
inline fs::path build(const codegen::Result& r, const std::string& mainSource,
                      const std::string& exe, const std::string& defines = "") {
  const fs::path dir = r.directory;
  const fs::path out = dir / exe;
  std::string log;
  const std::string cmd = std::string(PNEUMO_CXX) + " -std=c++20 -O1 -Wall -Wextra -Werror " +
                          defines + " -I " + q(dir) + " " + q(dir / (r.name + "_model.cpp")) + " " +
                          q(mainSource) + " -o " + q(out);
  EXPECT_EQ(shell(cmd, &log), 0) << cmd << "\n" << log;
  return out;
}

inline Table runSil(const fs::path& exe, const std::string& args, const std::string& csv) {
  const fs::path out = exe.parent_path() / csv;
  std::string log;
  EXPECT_EQ(shell(q(exe) + " " + args + " -o " + q(out), &log), 0) << log;
  return readCsv(out);
}

// Largest |a - b| of one column over the rows of a whose time b also has (b's last row at a time).
inline double maxDiff(const Table& a, const Table& b, const std::string& column) {
  std::map<long long, const std::vector<double>*> byTime;
  for (const auto& r : b.rows) byTime[std::llround(r[0] * 1e9)] = &r;
  const int ia = a.col(column), ib = b.col(column);
  double worst = 0.0;
  int matched = 0;
  for (const auto& r : a.rows) {
    auto it = byTime.find(std::llround(r[0] * 1e9));
    if (it == byTime.end()) continue;
    ++matched;
    worst = std::max(worst, std::abs(r[ia] - (*it->second)[ib]));
  }
  EXPECT_GT(matched, 10) << "too few common output times for " << column;
  return worst;
}

// The SIL binary of an example, generated and built once per test binary.
struct Built {
  structure::CompiledModel model;
  codegen::Result result;
  fs::path sil;
};
inline Built& example(const std::string& relative, const std::string& folder) {
  static std::map<std::string, Built> cache;
  auto it = cache.find(folder);
  if (it != cache.end()) return it->second;
  Built b{compileExample(relative), {}, {}};
  b.result = generate(b.model, folder);
  b.sil = build(b.result, b.result.directory + "/" + b.result.name + "_sil.cpp",
                b.result.name + "_sil");
  return cache.emplace(folder, std::move(b)).first->second;
}

inline std::string stepArg(double h) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "--step %.17g", h);
  return buf;
}

}  // namespace pneumo::cgtest
