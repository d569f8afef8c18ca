// Helpers shared by the symbolic-core tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/sym/expr.h"
#include "engine/sym/tape.h"

namespace pneumo::sym::test {

// Symbol i reads x[i] from input bank 0.
inline InputSlot bankZero(SymbolId id) { return InputSlot{0, id}; }

// Value of e at x, computed by a freshly compiled tape.
inline double tapeValue(const Graph& g, Ex e, const std::vector<double>& x) {
  const Tape t = Tape::lower(g, {&e, 1}, bankZero);
  std::vector<double> work(t.workSize());
  const double* banks[] = {x.data()};
  double out = 0.0;
  t.eval(banks, &out, work.data());
  return out;
}

// Compares the symbolic df/dx[wrt] at x with a Richardson-extrapolated central
// difference of f, to 1e-6 relative.
inline ::testing::AssertionResult matchesFiniteDifference(Graph& g, Ex f, SymbolId wrt,
                                                          const std::vector<double>& x) {
  const double exact = tapeValue(g, g.diff(f, wrt), x);
  const double h = 1e-3 * std::max(1.0, std::abs(x[wrt]));
  auto at = [&](double step) {
    std::vector<double> y = x;
    y[wrt] += step;
    return tapeValue(g, f, y);
  };
  const double d1 = (at(h) - at(-h)) / (2 * h);
  const double d2 = (at(2 * h) - at(-2 * h)) / (4 * h);
  const double fd = (4 * d1 - d2) / 3;
  if (std::abs(exact - fd) <= 1e-6 * std::max(1.0, std::abs(exact))) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "d/dx" << wrt << ": symbolic " << exact << ", finite difference " << fd;
}

// Names x, y, z, w for symbols 0..3.
inline std::string symbolName(SymbolId id) {
  static const char* const kNames[] = {"x", "y", "z", "w"};
  return id < 4 ? std::string(kNames[id]) : std::string("s").append(std::to_string(id));
}

}  // namespace pneumo::sym::test
