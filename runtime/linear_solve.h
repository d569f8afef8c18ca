// Allocation-free LU factorisations for the Newton matrix of a fixed-step
// integrator: a dense LU with partial pivoting for small systems and a
// sparse LU whose pivot order and fill pattern were fixed at code-generation
// time (an "elimination program" of index triples).
//
// Both read the matrix in compressed sparse column (CSC) order on the
// model's known pattern. Every loop is bounded by sizes known at compile
// time; nothing allocates, throws or locks.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_LINEAR_SOLVE_H_
#define PNEUMO_RUNTIME_LINEAR_SOLVE_H_

#include <cmath>

namespace pneumo::rt {

// Pivots smaller than this (in absolute value) count as singular.
inline constexpr double kTinyPivot = 1e-300;

// Dense LU with partial pivoting of an N x N matrix given on a CSC pattern.
template <int N>
class DenseLu {
 public:
  static constexpr int kSize = N > 0 ? N : 1;

  // colPtr (N + 1 entries) and rowIdx describe the CSC pattern of the values.
  DenseLu(const int* colPtr, const int* rowIdx) : colPtr_(colPtr), rowIdx_(rowIdx) {}

  // Factorises the CSC values; false when a pivot is (numerically) zero.
  bool factor(const double* values) {
    // Scatter the pattern into the dense row-major array.
    for (int k = 0; k < kSize * kSize; ++k) a_[k] = 0.0;
    for (int j = 0; j < N; ++j) {
      for (int p = colPtr_[j]; p < colPtr_[j + 1]; ++p) a_[rowIdx_[p] * kSize + j] += values[p];
    }
    // Gaussian elimination with row exchanges.
    for (int k = 0; k < N; ++k) {
      int best = k;
      double big = std::fabs(a_[k * kSize + k]);
      for (int i = k + 1; i < N; ++i) {
        const double v = std::fabs(a_[i * kSize + k]);
        if (v > big) {
          big = v;
          best = i;
        }
      }
      piv_[k] = best;
      if (!(big > kTinyPivot)) return false;
      if (best != k) {
        for (int j = 0; j < N; ++j) {
          const double tmp = a_[k * kSize + j];
          a_[k * kSize + j] = a_[best * kSize + j];
          a_[best * kSize + j] = tmp;
        }
      }
      const double inv = 1.0 / a_[k * kSize + k];
      for (int i = k + 1; i < N; ++i) {
        const double l = a_[i * kSize + k] * inv;
        a_[i * kSize + k] = l;
        if (l == 0.0) continue;
        for (int j = k + 1; j < N; ++j) a_[i * kSize + j] -= l * a_[k * kSize + j];
      }
    }
    return true;
  }

  // b := A^-1 b after a successful factor().
  void solve(double* b) const {
    for (int k = 0; k < N; ++k) {
      if (piv_[k] != k) {
        const double tmp = b[k];
        b[k] = b[piv_[k]];
        b[piv_[k]] = tmp;
      }
    }
    for (int i = 0; i < N; ++i) {
      double s = b[i];
      for (int j = 0; j < i; ++j) s -= a_[i * kSize + j] * b[j];
      b[i] = s;
    }
    for (int i = N - 1; i >= 0; --i) {
      double s = b[i];
      for (int j = i + 1; j < N; ++j) s -= a_[i * kSize + j] * b[j];
      b[i] = s / a_[i * kSize + i];
    }
  }

 private:
  const int* colPtr_;
  const int* rowIdx_;
  double a_[kSize * kSize] = {};
  int piv_[kSize] = {};
};

// The elimination program of a sparse LU with a pivot order fixed at code
// generation (arrays emitted by the code generator). Row i of the permuted
// matrix P A Q is row rowPerm[i] of A; column j is column colPerm[j].
// The factors L (unit lower) and U share one row-compressed pattern
// (rowStart, col), diag[i] being the position of U(i, i).
struct SparseLuProgram {
  int n = 0;
  int nnzA = 0;                   // entries of A in CSC order
  int nnzLu = 0;                  // entries of L + U with fill
  const int* scatter = nullptr;   // nnzA: position in the LU array of each CSC entry of A
  const int* rowPerm = nullptr;   // n
  const int* colPerm = nullptr;   // n
  const int* rowStart = nullptr;  // n + 1
  const int* col = nullptr;       // nnzLu
  const int* diag = nullptr;      // n
  // Elimination steps: lu[ik] /= lu[kk], then lu[dst] -= lu[ik] * lu[src] for its updates.
  int numSteps = 0;
  const int* stepIk = nullptr;         // numSteps
  const int* stepKk = nullptr;         // numSteps
  const int* stepUpdateEnd = nullptr;  // numSteps: end of its updates in updateDst/updateSrc
  const int* updateDst = nullptr;
  const int* updateSrc = nullptr;
};

// Sparse LU on a precomputed program; LuSize is the program's nnzLu.
template <int N, int LuSize>
class SparseLu {
 public:
  static constexpr int kSize = N > 0 ? N : 1;
  static constexpr int kLu = LuSize > 0 ? LuSize : 1;

  explicit SparseLu(const SparseLuProgram& program) : p_(program) {}
  SparseLu(const SparseLu&) = delete;
  // Copies the factors of another LU on the same program (the program itself is shared).
  SparseLu& operator=(const SparseLu& other) {
    if (this == &other) return *this;
    for (int k = 0; k < kLu; ++k) lu_[k] = other.lu_[k];
    for (int i = 0; i < kSize; ++i) x_[i] = other.x_[i];
    return *this;
  }

  // Factorises the CSC values with the fixed pivots; false on a tiny pivot.
  bool factor(const double* values) {
    for (int k = 0; k < p_.nnzLu; ++k) lu_[k] = 0.0;
    for (int k = 0; k < p_.nnzA; ++k) lu_[p_.scatter[k]] += values[k];
    int u = 0;
    for (int s = 0; s < p_.numSteps; ++s) {
      const double pivot = lu_[p_.stepKk[s]];
      if (!(std::fabs(pivot) > kTinyPivot)) return false;
      const double l = lu_[p_.stepIk[s]] / pivot;
      lu_[p_.stepIk[s]] = l;
      for (; u < p_.stepUpdateEnd[s]; ++u) lu_[p_.updateDst[u]] -= l * lu_[p_.updateSrc[u]];
    }
    for (int i = 0; i < N; ++i) {
      if (!(std::fabs(lu_[p_.diag[i]]) > kTinyPivot)) return false;
    }
    return true;
  }

  // b := A^-1 b after a successful factor().
  void solve(double* b) {
    for (int i = 0; i < N; ++i) x_[i] = b[p_.rowPerm[i]];
    // Forward substitution with the unit lower factor.
    for (int i = 0; i < N; ++i) {
      double s = x_[i];
      for (int q = p_.rowStart[i]; q < p_.diag[i]; ++q) s -= lu_[q] * x_[p_.col[q]];
      x_[i] = s;
    }
    // Back substitution with the upper factor.
    for (int i = N - 1; i >= 0; --i) {
      double s = x_[i];
      for (int q = p_.diag[i] + 1; q < p_.rowStart[i + 1]; ++q) s -= lu_[q] * x_[p_.col[q]];
      x_[i] = s / lu_[p_.diag[i]];
    }
    for (int j = 0; j < N; ++j) b[p_.colPerm[j]] = x_[j];
  }

 private:
  const SparseLuProgram& p_;
  double lu_[kLu] = {};
  double x_[kSize] = {};
};

// The sparse LU with its fixed pivot order, and a dense LU with partial pivoting behind it
// for the steps where a fixed pivot vanishes (the pivots were chosen at one point; a mode
// change, a muscle going limp or a cable going slack, can zero an entry the order relies on).
// The dense path costs more, but only in those steps; both are allocation-free.
template <int N, int LuSize>
class SparseLuDenseFallback {
 public:
  SparseLuDenseFallback(const SparseLuProgram& program, const int* colPtr, const int* rowIdx)
      : sparse_(program), dense_(colPtr, rowIdx) {}
  SparseLuDenseFallback(const SparseLuDenseFallback&) = delete;
  SparseLuDenseFallback& operator=(const SparseLuDenseFallback& other) {
    if (this == &other) return *this;
    sparse_ = other.sparse_;
    dense_ = other.dense_;
    useDense_ = other.useDense_;
    fallbacks_ = other.fallbacks_;
    return *this;
  }

  bool factor(const double* values) {
    useDense_ = !sparse_.factor(values);
    if (!useDense_) return true;
    ++fallbacks_;
    return dense_.factor(values);
  }
  void solve(double* b) {
    if (useDense_) {
      dense_.solve(b);
    } else {
      sparse_.solve(b);
    }
  }
  // Factorisations that needed the dense LU.
  long fallbacks() const { return fallbacks_; }

 private:
  SparseLu<N, LuSize> sparse_;
  DenseLu<N> dense_;
  bool useDense_ = false;
  long fallbacks_ = 0;
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_LINEAR_SOLVE_H_
