// Projection of IDA's interpolated outputs when the algebraic unknowns are out of the error
// test: Newton on F = 0 for the algebraic y and the states' y', the states held.
#include <algorithm>
#include <cmath>

#include "engine/sim/ida_impl.h"
#include "engine/sim/klu_solve.h"

namespace pneumo::sim {
namespace {

// Newton iterations of one projection with the matrix of an earlier output, and with a fresh one.
constexpr int kStaleProjectionIterations = 3;
constexpr int kProjectionIterations = 10;
// Converged when the weighted norm of a Newton update is below this (IDA's weights; y' scaled
// by the last step size), i.e. well inside the local error test.
constexpr double kProjectionTolerance = 1e-2;

// Keeps y and y' (n values each) in keptY and keptYp; the function returned puts them back.
auto keptForRestore(double* y, double* yp, int n, std::vector<double>& keptY,
                    std::vector<double>& keptYp) {
  keptY.assign(y, y + n);
  keptYp.assign(yp, yp + n);
  return [y, yp, &keptY, &keptYp]() {
    std::copy(keptY.begin(), keptY.end(), y);
    std::copy(keptYp.begin(), keptYp.end(), yp);
  };
}

}  // namespace

bool IdaSolver::Impl::factorProjection(double tt) {
  const double* yv = N_VGetArrayPointer(yy.get());
  const double* ypv = N_VGetArrayPointer(yp.get());
  const int nnz = pattern.nonZeros();
  if (!projectionMatrix) {
    projectionMatrix.reset(SUNSparseMatrix(n, n, std::max(nnz, 1), CSC_MAT, ctx.get()));
    if (!projectionMatrix) return false;
    projectionSolver.reset(SUNLinSol_KLU(yy.get(), projectionMatrix.get(), ctx.get()));
    if (!projectionSolver || SUNLinSolInitialize(projectionSolver.get()) != 0) return false;
    if (options.optimizedVectorKernels) useDirectKluSolve(projectionSolver.get());
    delta.reset(N_VClone(yy.get()));
    rhs.reset(N_VClone(yy.get()));
    weights.reset(N_VClone(yy.get()));
    jacobianAt0.resize(std::max(nnz, 1));
    jacobianAt1.resize(std::max(nnz, 1));
    if (!delta || !rhs || !weights) return false;
  }
  // Columns of algebraic unknowns are dF/dy (they have no y'), of differential ones dF/dy'.
  system.jacobian(tt, yv, ypv, 0.0, jacobianAt0.data());
  system.jacobian(tt, yv, ypv, 1.0, jacobianAt1.data());
  SUNMatrix m = projectionMatrix.get();
  std::copy(pattern.colPtr.begin(), pattern.colPtr.end(), SUNSparseMatrix_IndexPointers(m));
  std::copy(pattern.rowIdx.begin(), pattern.rowIdx.begin() + nnz, SUNSparseMatrix_IndexValues(m));
  double* values = SUNSparseMatrix_Data(m);
  const double* idData = N_VGetArrayPointer(id.get());
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.colPtr[j]; k < pattern.colPtr[j + 1]; ++k) {
      values[k] = idData[j] > 0.0 ? jacobianAt1[k] - jacobianAt0[k] : jacobianAt0[k];
      if (!std::isfinite(values[k])) return false;
    }
  }
  const int flag = SUNLinSolSetup(projectionSolver.get(), m);
  if (flag != 0 || SUNLinSol_KLUGetCommon(projectionSolver.get())->status == KLU_SINGULAR) {
    SUNLinSolInitialize(projectionSolver.get());
    return false;
  }
  return true;
}

bool IdaSolver::Impl::projectionNewton(double tt, double stepScale, int maxIterations) {
  double* yv = N_VGetArrayPointer(yy.get());
  double* ypv = N_VGetArrayPointer(yp.get());
  const double* idData = N_VGetArrayPointer(id.get());
  const double* w = N_VGetArrayPointer(weights.get());
  double* d = N_VGetArrayPointer(delta.get());
  double* r = N_VGetArrayPointer(rhs.get());
  for (int iteration = 0; iteration < maxIterations; ++iteration) {
    system.residual(tt, yv, ypv, r);
    ++projectionResiduals;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(r[i])) return false;
    }
    if (SUNLinSolSolve(projectionSolver.get(), projectionMatrix.get(), delta.get(), rhs.get(),
                       0.0) != 0) {
      return false;
    }
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const bool differential = idData[i] > 0.0;
      double& v = differential ? ypv[i] : yv[i];
      v -= d[i];
      const double scaled = d[i] * w[i] * (differential ? stepScale : 1.0);
      sum += scaled * scaled;
    }
    const double norm = std::sqrt(sum / n);
    if (!std::isfinite(norm)) return false;
    if (norm <= kProjectionTolerance) return true;
  }
  return false;
}

void IdaSolver::Impl::projectAlgebraic(double tt) {
  ensureYp();
  // At a step IDA's corrector has already solved the equations.
  double tn = tt;
  if (IDAGetCurrentTime(mem.get(), &tn) != IDA_SUCCESS || tn == tt) return;
  if (differentialCount == n) return;
  ++projections;
  double h = 0.0;
  if (IDAGetLastStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
  double* yv = N_VGetArrayPointer(yy.get());
  double* ypv = N_VGetArrayPointer(yp.get());
  const auto restore = keptForRestore(yv, ypv, n, interpolatedY, interpolatedYp);
  // Newton from the current values with the current factorisation, IDA's weights.
  const auto converges = [&](int iterations) {
    return projectionFactored && IDAGetErrWeights(mem.get(), weights.get()) == IDA_SUCCESS &&
           projectionNewton(tt, std::abs(h), iterations);
  };
  // The factorisation is kept between outputs and re-evaluated only when Newton stalls.
  if (converges(kStaleProjectionIterations)) return;
  restore();
  projectionFactored = factorProjection(tt);
  if (converges(kProjectionIterations)) return;
  // Far from consistent (a steep algebraic transition inside the step): start the algebraic
  // unknowns from their values at the end of the step, which solve the equations there.
  N_Vector atStep = nullptr;
  if (IDAGetCurrentY(mem.get(), &atStep) == IDA_SUCCESS && atStep != nullptr) {
    restore();
    const double* ys = N_VGetArrayPointer(atStep);
    const double* idData = N_VGetArrayPointer(id.get());
    for (int i = 0; i < n; ++i) {
      if (idData[i] == 0.0) yv[i] = ys[i];
    }
    projectionFactored = factorProjection(tt);
    if (converges(kProjectionIterations)) return;
  }
  // Not solvable here (e.g. at a kink): the interpolated values stand.
  restore();
}

bool IdaSolver::Impl::consistentAfterSample() {
  // y' is weighted by the first step to come: the error it makes over that step.
  const double h = learnedStep;
  if (!(h > 0.0)) return false;
  double* yv = N_VGetArrayPointer(yy.get());
  double* ypv = N_VGetArrayPointer(yp.get());
  const auto restore = keptForRestore(yv, ypv, n, interpolatedY, interpolatedYp);
  // Its residuals count with IDA's (IdaStats::residualEvals).
  const long residualsBefore = projectionResiduals;
  struct Count {
    Impl& s;
    long from;
    ~Count() { s.before.residualEvals += s.projectionResiduals - from; }
  } count{*this, residualsBefore};
  // The factorisation of an earlier sample first, then a fresh one; the weights of the last
  // step before the restart.
  const bool stale = projectionFactored;
  if (!projectionFactored) projectionFactored = factorProjection(t);
  if (!projectionFactored || IDAGetErrWeights(mem.get(), weights.get()) != IDA_SUCCESS)
    return false;
  if (projectionNewton(t, h, stale ? kStaleProjectionIterations : kProjectionIterations))
    return true;
  restore();
  if (!stale) return false;
  projectionFactored = factorProjection(t);
  if (projectionFactored && projectionNewton(t, h, kProjectionIterations)) return true;
  restore();
  return false;
}

}  // namespace pneumo::sim
