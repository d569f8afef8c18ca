// libFuzzer target: the lexer and the parser on arbitrary text. A syntax error is a
// ModelError; anything else (a crash, a sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/lang/diagnostics.h"
#include "engine/lang/parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pneumo::lang::SourceFile file("fuzz.mo", std::string(reinterpret_cast<const char*>(data), size));
  try {
    pneumo::lang::StoredDefinition def = pneumo::lang::parseFile(file);
    (void)def;
  } catch (const pneumo::lang::ModelError& e) {
    // The message must be printable: location, source line and caret.
    (void)e.format();
  }
  return 0;
}
