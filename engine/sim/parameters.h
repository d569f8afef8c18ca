// Parameter values of a run: --set overrides checked and applied, bindings evaluated in
// dependency order, declared min/max and parameter-only assertions checked.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/structure/compiled_model.h"

namespace pneumo::sim {

// The parameter-bank values after overrides (throws lang::ModelError for a bad override).
std::vector<double> parameterValues(const structure::CompiledModel& model,
                                    const std::vector<std::pair<std::string, double>>& overrides);

// Evaluate a parameter expression given already-known parameter slots.
double evalWithParameters(const structure::CompiledModel& model, sym::Ex e,
                          const std::vector<double>& params);

}  // namespace pneumo::sim
