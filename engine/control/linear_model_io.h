// LIN.json (the linear model with its operating point) and the linear model as a Modelica
// model that pneumo simulates.
#pragma once

#include <string>

#include "engine/control/linearize.h"

namespace pneumo::control {

// {"model", "time", "states", "inputs", "outputs", "A", "B", "C", "D" (row-major lists of
// rows), "operating_point": {"states", "derivatives", "inputs", "outputs"}}; numbers with 17
// significant digits, so they read back bit for bit.
std::string linearModelJson(const LinearModel& lin);
// Reads what linearModelJson writes; throws lang::ModelError (naming the file) when the file
// is unreadable, not JSON, or its matrices do not fit the name lists.
LinearModel readLinearModel(const std::string& path);

// model NAME: deviations from the operating point, dx_i (states, start 0, fixed), du_j
// (inputs, start 0), dy_k (outputs); der(dx) = A dx + B du, dy = C dx + D du, written out.
std::string linearModelModelica(const LinearModel& lin, const std::string& name);

// Writes text to path through path.part, renamed when complete; throws lang::ModelError.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace pneumo::control
