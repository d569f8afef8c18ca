// Running a system program (no shell) and hashing text for cache keys: what the flattener
// (external "C" functions, compiled with the C compiler) and codegen (the C++ compiler) share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pneumo::lang {

struct CommandResult {
  // The exit status; -1 when the program could not be started.
  int status = -1;
  // What it wrote to standard output and standard error.
  std::string output;
};

// Runs argv (argv[0] looked up in PATH, no shell) and waits for it.
CommandResult runCommand(const std::vector<std::string>& argv);

// The command as one line, for messages.
std::string commandLine(const std::vector<std::string>& argv);

// 64-bit FNV-1a of text (a cache key or a GUID seed, not a security measure).
std::uint64_t fnv1a(const std::string& text, std::uint64_t seed = 1469598103934665603ull);

}  // namespace pneumo::lang
