// The numeric semantics of the engine's tape operations that are more than one C++ operation,
// for generated code and for the interpreter (engine/sym/tape.cpp, which calls these): the same
// results op for op.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_TAPE_OPS_H_
#define PNEUMO_RUNTIME_TAPE_OPS_H_

#include <cmath>

namespace pneumo::rt {

// Squares and square roots, far more common than general powers, take a fast path.
inline double tpow(double a, double b) {
  if (b == 2.0) return a * a;
  if (b == 0.5) return std::sqrt(a);
  return std::pow(a, b);
}
// Zero and NaN map to themselves.
inline double tsign(double a) { return a > 0.0 ? 1.0 : a < 0.0 ? -1.0 : a; }
// Ties pick b; a NaN in a propagates.
inline double tmin(double a, double b) { return (std::isnan(a) || a < b) ? a : b; }
inline double tmax(double a, double b) { return (std::isnan(a) || a > b) ? a : b; }
// A smooth max(a, 0) with width b: (a + sqrt(a^2 + b^2))/2, written without cancellation for
// a < 0 (the operations of the expanded form the flattener wrote before the op, bit for bit).
inline double tpositivemax(double a, double b) {
  const double eps2 = b * b;
  const double r = std::sqrt(a * a + eps2);
  return a >= 0.0 ? 0.5 * (a + r) : (0.5 * eps2) / (r - a);
}

// A linear 1-D table y(x) (n breakpoints), or a bilinear 2-D table z(x, y)
// with z stored row by row (x index major); held at the end values outside.
struct Table {
  int nx = 0, ny = 0;
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  bool twoDimensional = false;
};

// Interval i with v in [x[i], x[i+1]] (clamped), fraction and width; inside
// tells whether v lay within the breakpoints (the slope is zero outside).
struct TableCell {
  int i = 0;
  double frac = 0.0, width = 1.0;
  bool inside = true;
};

inline TableCell tableLocate(const double* x, int n, double v) {
  TableCell c;
  if (n < 2) {
    c.inside = false;
    return c;
  }
  if (v <= x[0]) {
    c.inside = v == x[0];
    c.width = x[1] - x[0];
    return c;
  }
  if (v >= x[n - 1]) {
    c.i = n - 2;
    c.frac = 1.0;
    c.width = x[n - 1] - x[c.i];
    c.inside = false;
    return c;
  }
  // Binary search for the last breakpoint <= v (bounded by log2 n rounds).
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (x[mid] <= v) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  c.i = lo;
  c.width = x[lo + 1] - x[lo];
  c.frac = (v - x[lo]) / c.width;
  return c;
}

// op: 0 value, 1 slope (1-D); 0 value, 1 d/dx, 2 d/dy, 3 d2/dxdy (2-D).
inline double tableEval(const Table& t, int op, double a, double b) {
  if (!t.twoDimensional) {
    if (t.nx == 1) return op == 0 ? t.y[0] : 0.0;
    const TableCell c = tableLocate(t.x, t.nx, a);
    const double y0 = t.y[c.i], y1 = t.y[c.i + 1];
    if (op == 0) return y0 + c.frac * (y1 - y0);
    return c.inside ? (y1 - y0) / c.width : 0.0;
  }
  const TableCell cx = tableLocate(t.x, t.nx, a), cy = tableLocate(t.y, t.ny, b);
  const int ny = t.ny;
  const double z00 = t.z[cx.i * ny + cy.i], z10 = t.z[(cx.i + 1) * ny + cy.i];
  const double z01 = t.z[cx.i * ny + cy.i + 1], z11 = t.z[(cx.i + 1) * ny + cy.i + 1];
  const double u = cx.frac, v = cy.frac;
  switch (op) {
    case 0:
      return (1 - u) * (1 - v) * z00 + u * (1 - v) * z10 + (1 - u) * v * z01 + u * v * z11;
    case 1:
      return cx.inside ? ((1 - v) * (z10 - z00) + v * (z11 - z01)) / cx.width : 0.0;
    case 2:
      return cy.inside ? ((1 - u) * (z01 - z00) + u * (z11 - z10)) / cy.width : 0.0;
    case 3:
      return cx.inside && cy.inside ? (z11 - z10 - z01 + z00) / (cx.width * cy.width) : 0.0;
    default:
      return 0.0;
  }
}

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_TAPE_OPS_H_
