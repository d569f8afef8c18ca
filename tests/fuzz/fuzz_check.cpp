// libFuzzer target: the whole `pneumo check` pipeline on arbitrary text: flatten, units,
// structure (alias elimination, index reduction, BLT, tearing), parameter values and
// the initialisation structure. Only ModelError may escape; all else is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/unit_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pneumo::lang::SourceManager sources;
  try {
    pneumo::flat::Model flat = pneumo::flattenText(
        sources, "fuzz.mo", std::string(reinterpret_cast<const char*>(data), size),
        pneumo::LoadOptions{});
    (void)pneumo::units::checkUnits(flat);
    pneumo::structure::CompiledModel model = pneumo::structure::compileStructure(std::move(flat));
    (void)pneumo::sim::parameterValues(model, {});
    (void)pneumo::structure::analyzeInitial(model, false);
  } catch (const pneumo::lang::ModelError& e) {
    (void)e.format();
  }
  return 0;
}
