// Dimensional analysis of a flat model: the `unit` attributes checked through
// every equation, with the dimensions of unit_algebra.h parsed by unit_parser.h.
#pragma once

#include <string>
#include <vector>

#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/structure/unit_algebra.h"
#include "engine/structure/unit_parser.h"

namespace pneumo::units {

// One inconsistency found by checkUnits.
struct UnitIssue {
  lang::SourceLoc loc;   // the equation (or declaration) at fault
  std::string origin;    // instance path of the component holding it ("" for the top)
  std::string equation;  // the equation's text ("lhs = rhs"), or the declaration's
  std::string lhs, rhs;  // the two dimensions that disagree, readable ("" if not a comparison)
  std::string message;   // the complete one-line message
};

// Dimensional analysis of a flat model: every equation, initial equation,
// assertion, event relation and when-statement, each parameter's binding and
// each variable's start, min, max and nominal against its declared unit.
// Numeric literals and variables without a unit are wildcards that adapt to
// whatever they meet. Malformed unit strings, displayUnits that do not fit
// their unit, and offset units used in equations are reported too.
std::vector<UnitIssue> checkUnits(const flat::Model& model);

}  // namespace pneumo::units
