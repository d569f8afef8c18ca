// Unit strings: the table of named units and prefixes, the parser of Modelica
// unit strings (Modelica 3.6, section 19.1) into dimensions, and the readable
// name of a dimension ("Pa (kg.m-1.s-2)").
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/structure/unit_algebra.h"

namespace pneumo::units {

// A malformed or unknown unit string; what() names the problem and the position.
class UnitSyntaxError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Parses a Modelica unit string: products with '.', one quotient '/' per
// level, integer exponents written after the unit (m2, s-1), parentheses,
// the prefixes Y Z E P T G M k h da d c m u n p f a z y, "1" for
// dimensionless, the SI base and derived units and a few others (min, h, d,
// l, L, bar, t, deg, rev, rpm, eV, degC, degF). Offset units (degC, degF)
// must stand alone. Throws UnitSyntaxError.
Unit parseUnit(std::string_view text);

// Readable form: a named unit when one fits, with the base form after it,
// e.g. "Pa (kg.m-1.s-2)", "Pa.s-1 (kg.m-1.s-3)", "bar (1e5 kg.m-1.s-2)";
// just the base form otherwise ("kg.s-1", "m").
std::string describe(const Dimension& d);

// A named unit of the table: base-unit exponents in Base order (kg, m, s, A, K,
// mol, cd), the scale to SI, whether it takes a prefix, and the offset of
// degC-style units (SI value = scale * (value + offset)).
struct UnitDef {
  const char* symbol;
  std::array<int, kBaseCount> exps;
  double scale;
  bool prefixable;
  double offset;  // non-zero for offset units
};

// The table entry of an unprefixed unit symbol ("bar", "degC"), or nullptr.
const UnitDef* findUnit(std::string_view symbol);

}  // namespace pneumo::units
