// Numbers as text, one way per purpose: shortNumber in messages (six significant digits,
// 0.003 rather than 0.0030000000000000001; NaN and Inf spelled so), roundTripNumber wherever
// the text must read back as the same double (generated code, LIN.json, FMU descriptions).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace pneumo::lang {

inline std::string shortNumber(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Inf" : "-Inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

inline std::string roundTripNumber(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace pneumo::lang
