// Running the system C++ compiler, for the pieces of code generation that build a shared
// object themselves (the FMU's library, the native tapes of simulate --compile).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pneumo::codegen {

// $CXX when set, else c++.
std::string systemCompiler();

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

}  // namespace pneumo::codegen
