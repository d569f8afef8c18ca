// KLU's sparse LU factorisation of one fixed sparsity pattern (sparse_lu.h).
#include "engine/sim/sparse_lu.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace pneumo::sim {
namespace {

// Below this reciprocal condition number the Jacobian counts as singular.
constexpr double kMinRcond = 1e-14;

}  // namespace

SparseLu::SparseLu(int n, std::vector<int> colPtr, std::vector<int> rowIdx)
    : n_(n), colPtr_(std::move(colPtr)), rowIdx_(std::move(rowIdx)) {
  klu_defaults(&common_);
  symbolic_ = klu_analyze(n_, colPtr_.data(), rowIdx_.data(), &common_);
  if (!symbolic_) {
    throw std::runtime_error("KLU could not analyse the initialisation Jacobian (status " +
                             std::to_string(common_.status) + ")");
  }
}

SparseLu::~SparseLu() {
  if (numeric_) klu_free_numeric(&numeric_, &common_);
  if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
}

bool SparseLu::factor(std::vector<double>& values) {
  if (numeric_) klu_free_numeric(&numeric_, &common_);
  singularColumn_ = -1;
  columnScale_.clear();
  numeric_ = klu_factor(colPtr_.data(), rowIdx_.data(), values.data(), symbolic_, &common_);
  if (!numeric_) {
    if (common_.status == KLU_SINGULAR && common_.singular_col < n_)
      singularColumn_ = common_.singular_col;
    return false;
  }
  klu_rcond(symbolic_, numeric_, &common_);
  if (common_.rcond > kMinRcond) return true;
  // KLU scales the rows; scaling the columns too makes the estimate independent of the units.
  std::vector<double> scale(static_cast<std::size_t>(n_), 1.0), scaled(values);
  for (int j = 0; j < n_; ++j) {
    double largest = 0.0;
    for (int p = colPtr_[j]; p < colPtr_[j + 1]; ++p)
      largest = std::max(largest, std::abs(values[p]));
    if (largest > 0.0 && std::isfinite(largest)) scale[j] = 1.0 / largest;
    for (int p = colPtr_[j]; p < colPtr_[j + 1]; ++p) scaled[p] = values[p] * scale[j];
  }
  klu_free_numeric(&numeric_, &common_);
  numeric_ = klu_factor(colPtr_.data(), rowIdx_.data(), scaled.data(), symbolic_, &common_);
  if (!numeric_) return false;
  klu_rcond(symbolic_, numeric_, &common_);
  if (!(common_.rcond > kMinRcond)) return false;
  columnScale_ = std::move(scale);
  return true;
}

void SparseLu::solve(std::vector<double>& b) {
  klu_solve(symbolic_, numeric_, n_, 1, b.data(), &common_);
  // (A C)^-1 b = y gives A^-1 b = C y.
  for (std::size_t j = 0; j < columnScale_.size(); ++j) b[j] *= columnScale_[j];
}

}  // namespace pneumo::sim
