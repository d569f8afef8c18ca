// Numbers and names in the messages of a run: numbers as a user writes them, and the names
// closest to a misspelt one.
#pragma once

#include <string>
#include <vector>

#include "engine/lang/number_text.h"

namespace pneumo::sim {

// A number as a user would write it (6 significant digits, no trailing zeros).
using lang::shortNumber;

// Up to eight names closest to the wanted one, nearest first.
std::string closestNames(const std::vector<std::string>& names, const std::string& wanted);

}  // namespace pneumo::sim
