// Running the system C++ compiler, for the pieces of code generation that build a shared
// object themselves (the FMU's library, the native tapes of simulate --compile).
#pragma once

#include <string>

#include "engine/lang/system_command.h"

namespace pneumo::codegen {

// $CXX when set, else c++.
std::string systemCompiler();

using lang::commandLine;
using lang::CommandResult;
using lang::fnv1a;
using lang::runCommand;

}  // namespace pneumo::codegen
