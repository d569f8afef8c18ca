// KLU's sparse LU factorisation of one fixed sparsity pattern (sparse_lu.h).
#include "engine/sim/sparse_lu.h"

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
  numeric_ = klu_factor(colPtr_.data(), rowIdx_.data(), values.data(), symbolic_, &common_);
  if (!numeric_) {
    if (common_.status == KLU_SINGULAR && common_.singular_col < n_)
      singularColumn_ = common_.singular_col;
    return false;
  }
  klu_rcond(symbolic_, numeric_, &common_);
  return common_.rcond > kMinRcond;
}

}  // namespace pneumo::sim
