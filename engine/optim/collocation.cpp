#include "engine/optim/collocation.h"

#include <cmath>
#include <stdexcept>

namespace pneumo::optim {

namespace {

// Legendre polynomial P_k(x) by its three-term recurrence.
double legendre(int k, double x) {
  double p0 = 1.0, p1 = x;
  if (k == 0) return p0;
  for (int j = 2; j <= k; ++j) {
    double p2 = ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

// The Radau points on (0, 1]: the roots of P_K(x) - P_{K-1}(x) on [-1, 1] mapped by (x + 1) / 2.
std::vector<double> radauPoints(int k) {
  auto f = [k](double x) { return legendre(k, x) - legendre(k - 1, x); };
  std::vector<double> roots;
  const int samples = 2000;
  double prevX = -1.0, prevF = f(-1.0);
  for (int s = 1; s < samples; ++s) {
    double x = -1.0 + 2.0 * s / samples;
    double fx = f(x);
    if (prevF == 0.0 || (prevF < 0.0) != (fx < 0.0)) {
      // Bisection down to round-off.
      double lo = prevX, hi = x, flo = prevF;
      for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
        double mid = 0.5 * (lo + hi);
        double fm = f(mid);
        if ((fm < 0.0) == (flo < 0.0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      roots.push_back(0.5 * (lo + hi));
    }
    prevX = x;
    prevF = fx;
  }
  roots.push_back(1.0);
  std::vector<double> c;
  for (double r : roots) c.push_back(0.5 * (r + 1.0));
  if (static_cast<int>(c.size()) != k)
    throw std::logic_error("pneumo internal error: Radau points not found");
  return c;
}

// Coefficients (lowest degree first) of the polynomial that is 1 at nodes[i] and 0 at the others.
std::vector<double> lagrangeBasis(const std::vector<double>& nodes, std::size_t i) {
  std::vector<double> p{1.0};
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    if (m == i) continue;
    std::vector<double> q(p.size() + 1, 0.0);
    double denom = nodes[i] - nodes[m];
    for (std::size_t d = 0; d < p.size(); ++d) {
      q[d + 1] += p[d] / denom;
      q[d] -= p[d] * nodes[m] / denom;
    }
    p = q;
  }
  return p;
}

double integrate(const std::vector<double>& p, double upper) {
  double sum = 0.0;
  for (std::size_t d = 0; d < p.size(); ++d)
    sum += p[d] * std::pow(upper, static_cast<double>(d + 1)) / (d + 1.0);
  return sum;
}

}  // namespace

CollocationScheme radauScheme(int points) {
  if (points < 1 || points > 5)
    throw std::invalid_argument("Radau collocation takes 1 to 5 points per interval");
  CollocationScheme s;
  s.name = "radau";
  s.points = points;
  s.order = 2 * points - 1;
  std::vector<double> nodes = radauPoints(points);
  s.c.push_back(0.0);
  s.c.insert(s.c.end(), nodes.begin(), nodes.end());
  // The derivative is interpolated through the K collocation points, so A[j][0] = 0.
  s.A.assign(points + 1, std::vector<double>(points + 1, 0.0));
  for (int k = 1; k <= points; ++k) {
    std::vector<double> basis = lagrangeBasis(nodes, static_cast<std::size_t>(k - 1));
    for (int j = 1; j <= points; ++j) s.A[j][k] = integrate(basis, s.c[j]);
  }
  s.b.assign(points + 1, 0.0);
  for (int k = 1; k <= points; ++k) s.b[k] = s.A[points][k];
  return s;
}

CollocationScheme trapezoidalScheme() {
  CollocationScheme s;
  s.name = "trapezoidal";
  s.points = 1;
  s.order = 2;
  s.c = {0.0, 1.0};
  s.A = {{0.0, 0.0}, {0.5, 0.5}};
  s.b = {0.5, 0.5};
  return s;
}

}  // namespace pneumo::optim
