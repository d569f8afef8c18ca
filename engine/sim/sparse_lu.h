// KLU's sparse LU factorisation of one fixed sparsity pattern (RAII), for the Newton solves of
// the initialisation.
#pragma once

#include <klu.h>

#include <vector>

namespace pneumo::sim {

// KLU's LU factorisation of one sparsity pattern (RAII).
class SparseLu {
 public:
  // Analyses the pattern (CSC); throws std::runtime_error when KLU cannot.
  SparseLu(int n, std::vector<int> colPtr, std::vector<int> rowIdx);
  ~SparseLu();
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  // Factorises the values (CSC order); false when the matrix is (nearly) singular. A matrix whose
  // columns differ by many orders of magnitude (der(x) = -k*x with k = 1e15 next to x = 1) is not
  // singular: when the plain factorisation's condition estimate is too small, the matrix is
  // factorised again with every column scaled to a largest entry of 1, and judged on that.
  bool factor(std::vector<double>& values);
  // b := A^-1 b after a successful factor().
  void solve(std::vector<double>& b);
  // The column KLU found no pivot for in the last failed factor(), or -1.
  int singularColumn() const { return singularColumn_; }

 private:
  int n_;
  std::vector<int> colPtr_, rowIdx_;
  klu_common common_{};
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int singularColumn_ = -1;
  // Column scales of the last successful factor(), empty when it needed none.
  std::vector<double> columnScale_;
};

}  // namespace pneumo::sim
