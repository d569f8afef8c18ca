#include "run_pneumo.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace pneumo_bad {

namespace fs = std::filesystem;

ScratchDir::ScratchDir(const std::string& name) {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() / ("pneumo_bad_" + std::to_string(::getpid()) + "_" +
                                       std::to_string(counter++) + "_" + name);
  fs::remove_all(path_);
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

RunResult runPneumo(const fs::path& dir, const std::string& args) {
  std::string cmd = "cd " + shellQuote(dir.string()) + " && " + shellQuote(PNEUMO_EXE) + " " +
                    args + " >" + shellQuote((dir / "stdout.txt").string()) + " 2>" +
                    shellQuote((dir / "stderr.txt").string());
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

}  // namespace pneumo_bad
