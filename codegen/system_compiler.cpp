#include "codegen/system_compiler.h"

#include <cstdlib>

namespace pneumo::codegen {

std::string systemCompiler() {
  const char* cxx = std::getenv("CXX");
  return cxx && *cxx ? cxx : "c++";
}

}  // namespace pneumo::codegen
