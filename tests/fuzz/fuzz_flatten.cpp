// libFuzzer target: parse and flatten arbitrary text against the bundled component
// library. Model errors are expected; crashes, sanitizer reports and other exceptions are bugs.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pneumo::lang::SourceManager sources;
  try {
    pneumo::flat::Model model = pneumo::flattenText(
        sources, "fuzz.mo", std::string(reinterpret_cast<const char*>(data), size),
        pneumo::LoadOptions{});
    (void)model.toText();
  } catch (const pneumo::lang::ModelError& e) {
    (void)e.format();
  }
  return 0;
}
