// The bad-input catalogue: each tests/bad/*.mo file says in its header how to run it and
// what `pneumo` must answer, and this test runs the real binary on it:
//   // run: check                      command and options (the file name follows the command)
//   // exit: 1                         exit code
//   // stderr: FILE:L:C: error: ...     the exact first line of standard error
//   // stderr-has: TEXT                 text that must appear in standard error (repeatable)
//   // files: out.csv.part !out.csv     files that must (or, with !, must not) exist afterwards
// In expected text, $LIB stands for the bundled component folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_pneumo.h"

namespace {

namespace fs = std::filesystem;
using pneumo_bad::runPneumo;
using pneumo_bad::ScratchDir;

const std::string kCatalogue = std::string(PNEUMO_SOURCE_DIR) + "/tests/bad";
const std::string kLibrary = std::string(PNEUMO_SOURCE_DIR) + "/components";

struct Expectation {
  std::string run;
  int exit = -1;
  std::string firstLine;
  std::vector<std::string> contains;
  std::vector<std::string> files;
};

std::string withLibrary(std::string text) {
  for (std::size_t pos = text.find("$LIB"); pos != std::string::npos;
       pos = text.find("$LIB", pos)) {
    text.replace(pos, 4, kLibrary);
    pos += kLibrary.size();
  }
  return text;
}

// The header: the leading '//' comment lines of the file.
Expectation readHeader(const fs::path& file) {
  Expectation e;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line) && line.rfind("//", 0) == 0;) {
    auto field = [&](const std::string& key, std::string& out) {
      const std::string tag = "// " + key + ": ";
      if (line.rfind(tag, 0) != 0) return false;
      out = line.substr(tag.size());
      return true;
    };
    std::string value;
    if (field("run", value))
      e.run = value;
    else if (field("exit", value))
      e.exit = std::stoi(value);
    else if (field("stderr", value))
      e.firstLine = withLibrary(value);
    else if (field("stderr-has", value))
      e.contains.push_back(withLibrary(value));
    else if (field("files", value)) {
      std::istringstream list(value);
      for (std::string f; list >> f;) e.files.push_back(f);
    }
  }
  return e;
}

std::vector<std::string> catalogue() {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(kCatalogue)) {
    if (entry.path().extension() == ".mo") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class Catalogue : public testing::TestWithParam<std::string> {};

TEST_P(Catalogue, GivesTheExactMessageAndExitCode) {
  const std::string name = GetParam();
  Expectation e = readHeader(fs::path(kCatalogue) / name);
  ASSERT_FALSE(e.run.empty()) << name << ": the header needs '// run: COMMAND [OPTIONS]'";
  ASSERT_GE(e.exit, 0) << name << ": the header needs '// exit: CODE'";
  ASSERT_FALSE(e.firstLine.empty()) << name << ": the header needs '// stderr: FIRST LINE'";
  ScratchDir dir(fs::path(name).stem().string());
  fs::copy_file(fs::path(kCatalogue) / name, dir.path() / name);
  // The command, then the file, then the options.
  std::string command = e.run.substr(0, e.run.find(' '));
  std::string options = e.run.size() > command.size() ? e.run.substr(command.size()) : "";
  pneumo_bad::RunResult r = runPneumo(dir.path(), command + " " + name + options);
  SCOPED_TRACE("stderr was:\n" + r.err);
  EXPECT_EQ(r.exitCode, e.exit);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), e.firstLine);
  for (const std::string& part : e.contains) {
    EXPECT_NE(r.err.find(part), std::string::npos) << "stderr lacks: " << part;
  }
  for (const std::string& f : e.files) {
    bool absent = f[0] == '!';
    EXPECT_EQ(fs::exists(dir.path() / f.substr(absent ? 1 : 0)), !absent) << f;
  }
}

// Test names from file names: letters and digits only.
std::string testName(const testing::TestParamInfo<std::string>& info) {
  std::string out;
  for (char c : fs::path(info.param).stem().string())
    out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

INSTANTIATE_TEST_SUITE_P(BadInputs, Catalogue, testing::ValuesIn(catalogue()), testName);

// The catalogue is at least 40 inputs across the six kinds.
TEST(CatalogueSize, HasAtLeastFortyInputsOfEveryKind) {
  std::vector<std::string> names = catalogue();
  EXPECT_GE(names.size(), 40u);
  for (const char* kind : {"syntax_", "semantics_", "structure_", "units_", "init_", "numerics_"}) {
    EXPECT_TRUE(std::any_of(names.begin(), names.end(),
                            [&](const std::string& n) { return n.rfind(kind, 0) == 0; }))
        << "no input of kind " << kind;
  }
}

}  // namespace
