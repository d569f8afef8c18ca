// Collocation schemes on one mesh interval of unit length: where the points
// lie, how the state at each point follows from the derivatives, and the
// quadrature weights of an integral over the interval.
#pragma once

#include <string>
#include <vector>

namespace pneumo::optim {

// Point 0 is the start of the interval (the end of the previous one); points
// 1..K are the collocation points c_1 < ... < c_K = 1. On an interval of
// length h:  x_j = x_0 + h * sum_k A[j][k] x'_k  (k = 0..K, j = 1..K), and
// the integral of f is h * sum_k b[k] f_k.
struct CollocationScheme {
  std::string name;                    // "radau" or "trapezoidal"
  int points = 1;                      // K, the collocation points per interval
  int order = 1;                       // order of accuracy of the states at the mesh points
  std::vector<double> c;               // c[0] = 0, c[1..K]
  std::vector<std::vector<double>> A;  // A[j][k], j = 1..K (row 0 unused)
  std::vector<double> b;               // b[0..K]
};

// Radau IIA with K = 1..5 points (Legendre-Gauss-Radau, right end included): order 2K-1;
// K = 1 is the implicit Euler method.
CollocationScheme radauScheme(int points);
// The trapezoidal rule (Lobatto IIIA with two points): order 2.
CollocationScheme trapezoidalScheme();

}  // namespace pneumo::optim
