// A test utility: the analytic Jacobian of a DaeSystem against central finite differences of
// its residual (the tests of the Jacobian tapes, the index reduction and the IDA driver use it).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "engine/sim/dae_system.h"

namespace pneumo::testing {

using sim::DaeSystem;
using sim::SparsePattern;

// Where the analytic Jacobian differs most from finite differences of the residual.
struct JacobianCheck {
  // Largest discrepancy |J - FD| / max(1, |J|, |FD|, 1e-4 R/N) over all n x n entries (entries
  // outside the pattern count as analytic zeros; R is the size of the row's terms, N the
  // column unknown's scale; FD the closest of the differences tried); row/column locate it
  // (-1 when n is 0).
  double maxError = 0.0;
  int row = -1;
  int column = -1;
  double analytic = 0.0;
  double finiteDifference = 0.0;
};

// Compares system.jacobian(t, y, yp, cj) with central finite differences of system.residual,
// column by column (4 n residual evaluations, O(n) memory).
inline JacobianCheck checkJacobian(DaeSystem& system, double t, std::span<const double> y,
                                   std::span<const double> yp, double cj) {
  const int n = system.size();
  if (static_cast<int>(y.size()) != n || static_cast<int>(yp.size()) != n) {
    throw std::invalid_argument("checkJacobian: y and yp need one entry per unknown");
  }
  const SparsePattern& p = system.jacobianPattern();
  if (p.n != n || static_cast<int>(p.colPtr.size()) != n + 1) {
    throw std::invalid_argument(
        "checkJacobian: the Jacobian pattern does not match the system size");
  }
  std::vector<double> values(std::max(p.nonZeros(), 1));
  system.jacobian(t, y.data(), yp.data(), cj, values.data());

  std::vector<double> yv(y.begin(), y.end());
  std::vector<double> ypv(yp.begin(), yp.end());
  std::vector<double> plus(n), minus(n), fd(n), forward(n), backward(n), base(n), analytic(n),
      err(n);
  system.residual(t, yv.data(), ypv.data(), base.data());
  // Size of each residual's terms: its value and its entries of dF/dy times the unknowns' scale.
  // A central difference at step cbrt(eps) N cannot resolve an entry below its rounding floor,
  // about eps^(2/3) R/N (4e-11 R/N); entries are therefore also counted relative to
  // kRowShare R/N, which keeps a 1e-5 tolerance 25 times above that floor. (A residual of
  // specific enthalpies, R = 3e5 J/kg, differentiated by a flow, N = 1e-3 kg/s, has a floor near
  // 1e-2: more than the whole of small entries such as 1e-4.)
  constexpr double kRowShare = 1e-4;
  std::vector<double> rowSize(n), values0(values.size());
  for (int i = 0; i < n; ++i) rowSize[i] = std::abs(base[i]);
  system.jacobian(t, y.data(), yp.data(), 0.0, values0.data());
  for (int j = 0; j < n; ++j) {
    const double unknownSize = std::max(system.nominal(j), std::abs(y[j]));
    for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) {
      rowSize[p.rowIdx[k]] = std::max(rowSize[p.rowIdx[k]], std::abs(values0[k]) * unknownSize);
    }
  }
  // Central differences with a step balancing truncation and rounding.
  const double rel = std::cbrt(std::numeric_limits<double>::epsilon());
  // Discrepancy above which a column's differences are retried with other steps.
  constexpr double kRefineAbove = 1e-7;
  // d(residual)/dv for the j-th entry of v (y or yp), scaled, added to fd.
  const auto difference = [&](std::vector<double>& v, int j, double scale, double factor = 1.0) {
    const double v0 = v[j];
    // The step follows the unknown's scale (its nominal value), so small flows get small steps.
    const double h = factor * rel * std::max(system.nominal(j), std::abs(v0));
    v[j] = v0 + h;
    const double up = v[j];
    system.residual(t, yv.data(), ypv.data(), plus.data());
    v[j] = v0 - h;
    const double down = v[j];
    system.residual(t, yv.data(), ypv.data(), minus.data());
    v[j] = v0;
    for (int i = 0; i < n; ++i) {
      fd[i] += scale * (plus[i] - minus[i]) / (up - down);
      forward[i] += scale * (plus[i] - base[i]) / (up - v0);
      backward[i] += scale * (base[i] - minus[i]) / (v0 - down);
    }
  };

  JacobianCheck result;
  for (int j = 0; j < n; ++j) {
    std::fill(fd.begin(), fd.end(), 0.0);
    std::fill(forward.begin(), forward.end(), 0.0);
    std::fill(backward.begin(), backward.end(), 0.0);
    difference(yv, j, 1.0);
    if (cj != 0.0) difference(ypv, j, cj);
    std::fill(analytic.begin(), analytic.end(), 0.0);
    for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) analytic[p.rowIdx[k]] += values[k];
    const double unknownScale = std::max(system.nominal(j), std::abs(y[j]));
    const auto scaleOf = [&](int i) {
      return std::max(
          {1.0, std::abs(analytic[i]), std::abs(fd[i]), kRowShare * rowSize[i] / unknownScale});
    };
    for (int i = 0; i < n; ++i) {
      const double scale = scaleOf(i);
      // At a kink (a flow reversing exactly here) the analytic derivative is one of the
      // one-sided ones, and the central difference their mean: accept the closest.
      err[i] = std::min({std::abs(analytic[i] - fd[i]), std::abs(analytic[i] - forward[i]),
                         std::abs(analytic[i] - backward[i])}) /
               scale;
    }
    // One step cannot resolve every entry: a residual whose terms are large against the
    // unknown's nominal (specific enthalpies of 3e5 J/kg against flows of 1e-3 kg/s) drowns
    // in rounding, and one curved on a scale far below the nominal (a flow regularised over
    // 1e-7 kg/s) in truncation. Where the step above misses, central differences with smaller
    // and larger steps are tried as well, and the closest counts.
    if (*std::max_element(err.begin(), err.end()) > kRefineAbove) {
      const std::vector<double> fdDefault = fd;
      for (double factor : {1e-2, 1e-1, 1e1, 1e2, 1e3}) {
        std::fill(fd.begin(), fd.end(), 0.0);
        difference(yv, j, 1.0, factor);
        if (cj != 0.0) difference(ypv, j, cj, factor);
        for (int i = 0; i < n; ++i)
          err[i] = std::min(err[i], std::abs(analytic[i] - fd[i]) / scaleOf(i));
      }
      fd = fdDefault;
    }
    for (int i = 0; i < n; ++i) {
      if (std::isnan(err[i])) err[i] = std::numeric_limits<double>::infinity();
      if (err[i] > result.maxError || result.row < 0) {
        result = JacobianCheck{err[i], i, j, analytic[i], fd[i]};
      }
    }
  }
  return result;
}

// The largest discrepancy of checkJacobian(): relative for entries above 1, absolute below.
inline double maxJacobianError(DaeSystem& system, double t, std::span<const double> y,
                               std::span<const double> yp, double cj) {
  return checkJacobian(system, t, y, yp, cj).maxError;
}
}  // namespace pneumo::testing
