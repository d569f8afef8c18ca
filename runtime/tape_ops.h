// The numeric semantics of the engine's tape operations that are more than one C++ operation,
// for generated code and for the interpreter (engine/sym/tape.cpp, which calls these): the same
// results op for op.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_TAPE_OPS_H_
#define PNEUMO_RUNTIME_TAPE_OPS_H_

#include <cfloat>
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
// A column of a Modelica Standard Tables table (CombiTimeTable, CombiTable1Ds/1Dv) has
// standard = true: abscissae x, ordinates y and, for the cubic smoothnesses, the slopes d at
// the breakpoints (standardTableEval below).
struct Table {
  int nx = 0, ny = 0;
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  bool twoDimensional = false;
  bool standard = false;
  const double* d = nullptr;
  // Modelica.Blocks.Types: Smoothness (1 LinearSegments, 2 ContinuousDerivative, 3
  // ConstantSegments, 4/5 MonotoneContinuousDerivative1/2), Extrapolation (1 HoldLastPoint,
  // 2 LastTwoPoints, 3 Periodic, 4 NoExtrapolation), TimeEvents (1 Always, 2
  // AtDiscontinuities, 3 NoTimeEvents).
  int smoothness = 1, extrapolation = 2, timeEvents = 1;
  // Output 0 before startTime; the abscissae are shifted by shiftTime (time tables).
  double startTime = -1.0e300, shiftTime = 0.0;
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

// The columns of the Modelica Standard Tables (CombiTimeTable, CombiTable1Ds, CombiTable1Dv) as
// the MSL documents them: constant, linear or cubic Hermite segments (the slopes d from Akima,
// Fritsch-Butland or Steffen, computed when the table is made), extrapolation, start and shift
// time, and the side of a discontinuity chosen by the next time event: while time has reached
// the next event that has not been handled yet, the segment left of it is used (extended
// beyond it), afterwards the segment right of it. (Here, not in a header of their own, because
// generated native tapes paste this file's text.)
// Segment i (x[i] .. x[i+1]) holding v: the last with x[i] <= v (right of a breakpoint), or
// with left, the last with x[i] < v (left of it); clamped to the first and last segment.
inline int standardSegment(const double* x, int n, double v, bool left) {
  int lo = 0, hi = n - 1;
  if (left ? v <= x[0] : v < x[0]) return 0;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (left ? x[mid] < v : x[mid] <= v) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo > n - 2 ? n - 2 : lo;
}

// Value (der 0), slope (1) or curvature (2) of segment i at v, also outside the segment.
inline double standardSegmentEval(const Table& t, int i, double v, int der) {
  const double x0 = t.x[i], x1 = t.x[i + 1], y0 = t.y[i], y1 = t.y[i + 1];
  const double h = x1 - x0;
  if (t.smoothness == 3) return der == 0 ? (h > 0.0 || v < x1 ? y0 : y1) : 0.0;
  if (h <= 0.0) return der == 0 ? y1 : 0.0;
  if (t.smoothness == 1 || !t.d) {
    const double slope = (y1 - y0) / h;
    return der == 0 ? y0 + slope * (v - x0) : der == 1 ? slope : 0.0;
  }
  // Cubic Hermite: y0 + d0 s + c2 s^2 + c3 s^3 in s = v - x0.
  const double d0 = t.d[i], d1 = t.d[i + 1], m = (y1 - y0) / h;
  const double c2 = (3.0 * m - 2.0 * d0 - d1) / h, c3 = (d0 + d1 - 2.0 * m) / (h * h);
  const double s = v - x0;
  if (der == 0) return y0 + s * (d0 + s * (c2 + s * c3));
  if (der == 1) return d0 + s * (2.0 * c2 + 3.0 * s * c3);
  return 2.0 * c2 + 6.0 * s * c3;
}

// Beyond the ends (left: below x[0]): held, or continued with the end segment (constant
// segments) or the end slope (linear and cubic).
inline double standardExtrapolate(const Table& t, double v, bool left, int der) {
  const int n = t.nx;
  const double xe = left ? t.x[0] : t.x[n - 1], ye = left ? t.y[0] : t.y[n - 1];
  if (t.extrapolation != 2 || t.smoothness == 3) return der == 0 ? ye : 0.0;
  const double slope = standardSegmentEval(t, left ? 0 : n - 2, xe, 1);
  return der == 0 ? ye + slope * (v - xe) : der == 1 ? slope : 0.0;
}

// der 0, 1, 2 of the column at scaled time a (abscissa u for CombiTable1D), with next event b.
inline double standardTableEval(const Table& t, int der, double a, double b) {
  const bool beforeEvent = b < DBL_MAX && a >= b;
  if (a < t.startTime || (beforeEvent && b <= t.startTime)) return 0.0;
  const int n = t.nx;
  if (n == 1) return der == 0 ? t.y[0] : 0.0;
  double v = a - t.shiftTime, e = b - t.shiftTime;
  const double tMin = t.x[0], tMax = t.x[n - 1];
  if (t.extrapolation == 3 && tMax > tMin) {
    // Periodic: into [tMin, tMax); before an event, the event into (tMin, tMax] and v with it.
    const double period = tMax - tMin;
    if (beforeEvent) {
      const double k = std::ceil((e - tMin) / period) - 1.0;
      v -= k * period;
      e -= k * period;
    } else {
      v -= period * std::floor((v - tMin) / period);
    }
  } else if (!beforeEvent && (v < tMin || v >= tMax)) {
    return standardExtrapolate(t, v, v < tMin, der);
  } else if (beforeEvent && (e <= tMin || e > tMax)) {
    return standardExtrapolate(t, v, e <= tMin, der);
  }
  const int i = beforeEvent ? standardSegment(t.x, n, e, true) : standardSegment(t.x, n, v, false);
  return standardSegmentEval(t, i, v, der);
}

// True when breakpoint i is a time event of the table.
inline bool standardIsEvent(const Table& t, int i) {
  if (t.timeEvents == 1) return true;
  if (t.timeEvents != 2) return false;
  return (i > 0 && t.x[i - 1] == t.x[i]) || (i + 1 < t.nx && t.x[i + 1] == t.x[i]);
}

// The first time event after scaled time a (DBL_MAX when there is none).
inline double standardTableNextEvent(const Table& t, double a) {
  if (a < t.startTime) return t.startTime;
  const int n = t.nx;
  if (n < 2 || t.timeEvents == 3) return DBL_MAX;
  double v = a - t.shiftTime, base = t.shiftTime;
  const double tMin = t.x[0], tMax = t.x[n - 1];
  const bool periodic = t.extrapolation == 3 && tMax > tMin;
  if (periodic) {
    const double k = std::floor((v - tMin) / (tMax - tMin));
    v -= k * (tMax - tMin);
    base += k * (tMax - tMin);
  }
  for (int i = 0; i < n; ++i) {
    if (t.x[i] > v && standardIsEvent(t, i)) return t.x[i] + base;
  }
  if (periodic) {
    for (int i = 0; i < n; ++i) {
      if (standardIsEvent(t, i) && t.x[i] > tMin) return t.x[i] + base + (tMax - tMin);
    }
  }
  return DBL_MAX;
}

// op: 0 value, 1 slope (1-D); 0 value, 1 d/dx, 2 d/dy, 3 d2/dxdy (2-D); 4..7 a standard
// table's value, first and second derivative at a with next event b, and its next event
// after a.
inline double tableEval(const Table& t, int op, double a, double b) {
  if (t.standard)
    return op == 7 ? standardTableNextEvent(t, a) : standardTableEval(t, op - 4, a, b);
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
