// The nonzero pattern of a sparse square matrix in compressed sparse column form:
// the structure stage computes the DAE Jacobian's pattern, the solvers use it.
#pragma once

#include <vector>

namespace pneumo::sym {

// Compressed sparse column pattern of an n x n matrix.
struct SparsePattern {
  int n = 0;
  // colPtr has n + 1 entries; rows of column j are rowIdx[colPtr[j] .. colPtr[j+1]).
  std::vector<int> colPtr;
  std::vector<int> rowIdx;
  int nonZeros() const { return colPtr.empty() ? 0 : colPtr.back(); }
};

}  // namespace pneumo::sym
