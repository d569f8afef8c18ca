// A damped Newton method with a bounded number of iterations and line-search
// halvings, for the initialisation of generated models (not the real-time
// path: step() uses fixed_step.h). Allocation-free: work arrays have sizes
// fixed at compile time.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_NEWTON_H_
#define PNEUMO_RUNTIME_NEWTON_H_

#include <cmath>

namespace pneumo::rt {

struct NewtonResult {
  bool converged = false;
  int iterations = 0;
  // Largest row-scaled residual at the last point.
  double residual = 0.0;
};

// Solves G(z) = 0 for M unknowns. residual(z, r) fills r; jacobian(z, values)
// fills the NNZ CSC values whose rows are rowIdx. Rows are scaled by their
// largest entry times the unknowns' nominal sizes (scale), so tol is in
// units of the unknowns' nominal values.
template <int M, int NNZ, class Lu, class Residual, class Jacobian>
NewtonResult dampedNewton(Lu& lu, const int* rowIdx, const int* colOf, const double* scale,
                          double* z, int maxIterations, double tol, Residual&& residual,
                          Jacobian&& jacobian) {
  constexpr int kM = M > 0 ? M : 1;
  constexpr int kNnz = NNZ > 0 ? NNZ : 1;
  constexpr int kMaxHalvings = 30;
  double r[kM], w[kM], dz[kM], trial[kM], rTrial[kM], values[kNnz];
  NewtonResult result;
  residual(z, r);
  for (int it = 0; it <= maxIterations; ++it) {
    result.iterations = it;
    jacobian(z, values);
    // Row weights: 1 / largest |J_ij scale_j| of each row.
    for (int i = 0; i < M; ++i) w[i] = 0.0;
    for (int k = 0; k < NNZ; ++k) {
      const double v = std::fabs(values[k] * scale[colOf[k]]);
      if (std::isfinite(v) && v > w[rowIdx[k]]) w[rowIdx[k]] = v;
    }
    double phi = 0.0, worst = 0.0;
    bool finite = true;
    for (int i = 0; i < M; ++i) {
      w[i] = w[i] > 0.0 ? 1.0 / w[i] : 1.0;
      const double s = w[i] * r[i];
      finite = finite && std::isfinite(s);
      phi += 0.5 * s * s;
      if (std::fabs(s) > worst) worst = std::fabs(s);
    }
    result.residual = worst;
    if (!finite) return result;
    if (worst <= tol) {
      result.converged = true;
      return result;
    }
    if (it == maxIterations || !lu.factor(values)) return result;
    for (int i = 0; i < M; ++i) dz[i] = -r[i];
    lu.solve(dz);
    // Backtrack until the scaled residual norm decreases.
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < kMaxHalvings && !accepted; ++halving) {
      for (int j = 0; j < M; ++j) trial[j] = z[j] + alpha * dz[j];
      residual(trial, rTrial);
      double phiTrial = 0.0;
      bool ok = true;
      for (int i = 0; i < M; ++i) {
        const double s = w[i] * rTrial[i];
        ok = ok && std::isfinite(s);
        phiTrial += 0.5 * s * s;
      }
      if (ok && phiTrial <= (1.0 - 2e-4 * alpha) * phi) {
        accepted = true;
      } else {
        alpha *= 0.5;
      }
    }
    if (!accepted) {
      residual(z, r);
      return result;
    }
    for (int j = 0; j < M; ++j) z[j] = trial[j];
    for (int i = 0; i < M; ++i) r[i] = rTrial[i];
  }
  return result;
}

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_NEWTON_H_
