// Running the `pneumo` binary in a scratch folder for the bad-input tests.
#pragma once

#include <filesystem>
#include <string>

namespace pneumo_bad {

// A fresh folder under the system temporary directory, removed when the object goes.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// What one run of the binary gave.
struct RunResult {
  int exitCode = -1;
  std::string out, err;
};

// The whole text of a file ("" if it cannot be read).
std::string slurp(const std::filesystem::path& p);

// Runs `pneumo ARGS` with the working directory dir (args as in a shell: quote yourself).
RunResult runPneumo(const std::filesystem::path& dir, const std::string& args);

// s in single quotes for the shell.
std::string shellQuote(const std::string& s);

}  // namespace pneumo_bad
