// Optimised kernels for SUNDIALS' serial N_Vector with the library's special cases and
// operation order, so that every result equals SUNDIALS' own bit for bit.
#include "engine/sim/serial_kernels.h"

#include <cmath>
#include <span>

namespace pneumo::sim {
namespace {

// The data of a serial vector as a span.
std::span<double> data(N_Vector v) {
  return {NV_DATA_S(v), static_cast<std::size_t>(NV_LENGTH_S(v))};
}

// y += a x, with a = 1 and a = -1 as an addition and a subtraction (SUNDIALS' axpy).
void axpy(double a, const double* x, double* y, std::size_t n) {
  if (a == 1.0) {
    for (std::size_t i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (std::size_t i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (std::size_t i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

// z = a x + b y with the library's cases: axpy when z is x or y with a unit coefficient, sums
// and differences for unit coefficients, a (x + y) and a (x - y) for a = b and a = -b.
void linearSum(double a, const double* x, double b, const double* y, double* z, std::size_t n) {
  if (b == 1.0 && z == y) return axpy(a, x, z, n);
  if (a == 1.0 && z == x) return axpy(b, y, z, n);
  if (a == 1.0 && b == 1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = x[i] + y[i];
  } else if (a == 1.0 && b == -1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = x[i] - y[i];
  } else if (a == -1.0 && b == 1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = y[i] - x[i];
  } else if (a == 1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = b * y[i] + x[i];
  } else if (b == 1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = a * x[i] + y[i];
  } else if (a == -1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = b * y[i] - x[i];
  } else if (b == -1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = a * x[i] - y[i];
  } else if (a == b) {
    for (std::size_t i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
  } else if (a == -b) {
    for (std::size_t i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
  }
}

// z = c x: in place, a copy for c = 1, a negation for c = -1.
void scale(double c, const double* x, double* z, std::size_t n) {
  if (z == x) {
    for (std::size_t i = 0; i < n; ++i) z[i] *= c;
  } else if (c == 1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = x[i];
  } else if (c == -1.0) {
    for (std::size_t i = 0; i < n; ++i) z[i] = -x[i];
  } else {
    for (std::size_t i = 0; i < n; ++i) z[i] = c * x[i];
  }
}

// Sum of (x w)^2, in index order, over all entries or those whose mask entry is positive.
double weightedSquareSum(const double* x, const double* w, std::size_t n) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double product = x[i] * w[i];
    sum += product * product;
  }
  return sum;
}
double weightedSquareSumMasked(const double* x, const double* w, const double* mask,
                               std::size_t n) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask[i] > 0.0) {
      const double product = x[i] * w[i];
      sum += product * product;
    }
  }
  return sum;
}

// The standard operations.
void opLinearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  linearSum(a, NV_DATA_S(x), b, NV_DATA_S(y), NV_DATA_S(z), data(x).size());
}
void opConst(double c, N_Vector z) {
  for (double& v : data(z)) v = c;
}
void opProd(N_Vector x, N_Vector y, N_Vector z) {
  const auto xd = data(x), yd = data(y), zd = data(z);
  for (std::size_t i = 0; i < xd.size(); ++i) zd[i] = xd[i] * yd[i];
}
void opDiv(N_Vector x, N_Vector y, N_Vector z) {
  const auto xd = data(x), yd = data(y), zd = data(z);
  for (std::size_t i = 0; i < xd.size(); ++i) zd[i] = xd[i] / yd[i];
}
void opScale(double c, N_Vector x, N_Vector z) {
  scale(c, NV_DATA_S(x), NV_DATA_S(z), data(x).size());
}
void opAbs(N_Vector x, N_Vector z) {
  const auto xd = data(x), zd = data(z);
  for (std::size_t i = 0; i < xd.size(); ++i) zd[i] = std::fabs(xd[i]);
}
void opInv(N_Vector x, N_Vector z) {
  const auto xd = data(x), zd = data(z);
  for (std::size_t i = 0; i < xd.size(); ++i) zd[i] = 1.0 / xd[i];
}
void opAddConst(N_Vector x, double b, N_Vector z) {
  const auto xd = data(x), zd = data(z);
  for (std::size_t i = 0; i < xd.size(); ++i) zd[i] = xd[i] + b;
}
double opDotProd(N_Vector x, N_Vector y) {
  const auto xd = data(x), yd = data(y);
  double sum = 0.0;
  for (std::size_t i = 0; i < xd.size(); ++i) sum += xd[i] * yd[i];
  return sum;
}
double opMaxNorm(N_Vector x) {
  double max = 0.0;
  for (const double v : data(x)) {
    if (std::fabs(v) > max) max = std::fabs(v);
  }
  return max;
}
double opWSqrSumLocal(N_Vector x, N_Vector w) {
  return weightedSquareSum(NV_DATA_S(x), NV_DATA_S(w), data(x).size());
}
double opWSqrSumMaskLocal(N_Vector x, N_Vector w, N_Vector id) {
  return weightedSquareSumMasked(NV_DATA_S(x), NV_DATA_S(w), NV_DATA_S(id), data(x).size());
}
double opWrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(opWSqrSumLocal(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}
double opWrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(opWSqrSumMaskLocal(x, w, id) / static_cast<double>(NV_LENGTH_S(x)));
}
double opMin(N_Vector x) {
  const auto xd = data(x);
  double min = xd[0];
  for (std::size_t i = 1; i < xd.size(); ++i) {
    if (xd[i] < min) min = xd[i];
  }
  return min;
}
double opWL2Norm(N_Vector x, N_Vector w) { return std::sqrt(opWSqrSumLocal(x, w)); }
double opL1Norm(N_Vector x) {
  double sum = 0.0;
  for (const double v : data(x)) sum += std::fabs(v);
  return sum;
}

// The fused operations. z = sum c_i X_i, accumulated in the order of the vectors.
int opLinearCombination(int nvec, double* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    opScale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    opLinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const auto zd = data(z);
  if (X[0] != z) {
    const double* x0 = NV_DATA_S(X[0]);
    for (std::size_t j = 0; j < zd.size(); ++j) zd[j] = c[0] * x0[j];
  } else if (c[0] != 1.0) {
    for (double& v : zd) v *= c[0];
  }
  for (int i = 1; i < nvec; ++i) {
    const double* xi = NV_DATA_S(X[i]);
    const double ci = c[i];
    for (std::size_t j = 0; j < zd.size(); ++j) zd[j] += ci * xi[j];
  }
  return 0;
}
int opScaleAddMulti(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    opLinearSum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const auto xd = data(x);
  for (int i = 0; i < nvec; ++i) {
    double* yd = NV_DATA_S(Y[i]);
    if (Y == Z) {
      for (std::size_t j = 0; j < xd.size(); ++j) yd[j] += a[i] * xd[j];
    } else {
      double* zd = NV_DATA_S(Z[i]);
      for (std::size_t j = 0; j < xd.size(); ++j) zd[j] = a[i] * xd[j] + yd[j];
    }
  }
  return 0;
}
int opDotProdMulti(int nvec, N_Vector x, N_Vector* Y, double* dotprods) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) dotprods[i] = opDotProd(x, Y[i]);
  return 0;
}

// The vector-array operations: each vector of the arrays as the single-vector operation does it.
int opLinearSumVectorArray(int nvec, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) opLinearSum(a, X[i], b, Y[i], Z[i]);
  return 0;
}
int opScaleVectorArray(int nvec, double* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    opScale(c[0], X[0], Z[0]);
    return 0;
  }
  for (int i = 0; i < nvec; ++i) {
    const auto xd = data(X[i]);
    double* zd = NV_DATA_S(Z[i]);
    // Unlike N_VScale, the array form multiplies even for c = 1 and c = -1.
    for (std::size_t j = 0; j < xd.size(); ++j) zd[j] = c[i] * xd[j];
  }
  return 0;
}
int opConstVectorArray(int nvec, double c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) opConst(c, Z[i]);
  return 0;
}
int opWrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, double* norms) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) norms[i] = opWrmsNorm(X[i], W[i]);
  return 0;
}
int opWrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, double* norms) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) norms[i] = opWrmsNormMask(X[i], W[i], id);
  return 0;
}

// The data pointer, as N_VGetArrayPointer_Serial (which IDA and the callbacks call at every
// step; the library's unoptimised build takes a dozen instructions for the one load).
double* opGetArrayPointer(N_Vector v) { return NV_DATA_S(v); }

}  // namespace

void useOptimizedSerialKernels(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvgetarraypointer = opGetArrayPointer;
  ops->nvlinearsum = opLinearSum;
  ops->nvconst = opConst;
  ops->nvprod = opProd;
  ops->nvdiv = opDiv;
  ops->nvscale = opScale;
  ops->nvabs = opAbs;
  ops->nvinv = opInv;
  ops->nvaddconst = opAddConst;
  ops->nvdotprod = opDotProd;
  ops->nvmaxnorm = opMaxNorm;
  ops->nvwrmsnorm = opWrmsNorm;
  ops->nvwrmsnormmask = opWrmsNormMask;
  ops->nvmin = opMin;
  ops->nvwl2norm = opWL2Norm;
  ops->nvl1norm = opL1Norm;
  ops->nvlinearcombination = opLinearCombination;
  ops->nvscaleaddmulti = opScaleAddMulti;
  ops->nvdotprodmulti = opDotProdMulti;
  ops->nvlinearsumvectorarray = opLinearSumVectorArray;
  ops->nvscalevectorarray = opScaleVectorArray;
  ops->nvconstvectorarray = opConstVectorArray;
  ops->nvwrmsnormvectorarray = opWrmsNormVectorArray;
  ops->nvwrmsnormmaskvectorarray = opWrmsNormMaskVectorArray;
  ops->nvdotprodlocal = opDotProd;
  ops->nvmaxnormlocal = opMaxNorm;
  ops->nvminlocal = opMin;
  ops->nvl1normlocal = opL1Norm;
  ops->nvwsqrsumlocal = opWSqrSumLocal;
  ops->nvwsqrsummasklocal = opWSqrSumMaskLocal;
  ops->nvdotprodmultilocal = opDotProdMulti;
}

bool usesOptimizedSerialKernels(N_Vector v) {
  return v->ops->nvlinearsum == opLinearSum && v->ops->nvwrmsnormmask == opWrmsNormMask &&
         v->ops->nvlinearcombination == opLinearCombination;
}

}  // namespace pneumo::sim
