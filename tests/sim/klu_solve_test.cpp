// The direct KLU solve (klu_solve.h) against SUNLinSolSolve_KLU, bit for bit: on matrices whose
// block triangular form has singletons and larger blocks (so the off-diagonal part is used),
// whose diagonal blocks need row pivoting, with and without KLU's row scaling, after the first
// factorisation and after refactorisations with new values.
#include "engine/sim/klu_solve.h"

#include <gtest/gtest.h>
#include <klu.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <type_traits>
#include <vector>

namespace pneumo::sim {
namespace {

struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverFree {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
using Vector = std::unique_ptr<_generic_N_Vector, VectorFree>;
using Matrix = std::unique_ptr<_generic_SUNMatrix, MatrixFree>;
using Solver = std::unique_ptr<_generic_SUNLinearSolver, SolverFree>;

// A 12 x 12 pattern, upper block triangular after permutation: blocks {0..3} (dense, a zero
// first pivot), {4} (singleton), {5..8} (a ring: sparse, needs fill), {9}, {10, 11}, with
// couplings from later blocks to earlier ones; rows and columns then shuffled.
struct Pattern {
  int n = 12;
  std::vector<std::vector<bool>> at;
};
Pattern blockPattern() {
  Pattern p;
  p.at.assign(12, std::vector<bool>(12, false));
  const auto block = [&](int from, int to) {
    for (int i = from; i < to; ++i)
      for (int j = from; j < to; ++j) p.at[i][j] = true;
  };
  block(0, 4);
  p.at[0][0] = false;
  p.at[4][4] = true;
  for (int i = 5; i < 9; ++i) {
    p.at[i][i] = true;
    p.at[i][5 + (i - 5 + 1) % 4] = true;
  }
  p.at[9][9] = true;
  block(10, 12);
  // Later columns feed earlier rows (the off-diagonal blocks of the upper block form).
  for (auto [i, j] : {std::pair{0, 4}, {2, 7}, {4, 9}, {6, 11}, {1, 10}, {8, 9}, {3, 5}})
    p.at[i][j] = true;
  // Shuffle rows and columns so that KLU finds the blocks itself.
  const int rows[12] = {7, 2, 11, 0, 5, 9, 3, 10, 1, 8, 4, 6};
  const int cols[12] = {3, 10, 6, 1, 8, 0, 11, 4, 9, 2, 7, 5};
  Pattern shuffled;
  shuffled.at.assign(12, std::vector<bool>(12, false));
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) shuffled.at[rows[i]][cols[j]] = p.at[i][j];
  return shuffled;
}

class DirectKluSolve : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    SUNContext raw = nullptr;
    ASSERT_EQ(SUNContext_Create(nullptr, &raw), 0);
    ctx_.reset(raw);
    pattern_ = blockPattern();
    int nnz = 0;
    for (const auto& row : pattern_.at)
      for (bool b : row) nnz += b ? 1 : 0;
    x_.reset(N_VNew_Serial(12, ctx_.get()));
    for (Matrix* m : {&libraryMatrix_, &ourMatrix_}) {
      m->reset(SUNSparseMatrix(12, 12, nnz, CSC_MAT, ctx_.get()));
    }
    library_.reset(SUNLinSol_KLU(x_.get(), libraryMatrix_.get(), ctx_.get()));
    ours_.reset(SUNLinSol_KLU(x_.get(), ourMatrix_.get(), ctx_.get()));
    ASSERT_TRUE(library_ && ours_);
    // KLU's scale option: 0 none, 1 sum, 2 max (SUNDIALS' default).
    SUNLinSol_KLUGetCommon(library_.get())->scale = GetParam();
    SUNLinSol_KLUGetCommon(ours_.get())->scale = GetParam();
    useDirectKluSolve(ours_.get());
    ASSERT_EQ(SUNLinSolInitialize(library_.get()), 0);
    ASSERT_EQ(SUNLinSolInitialize(ours_.get()), 0);
  }

  // Fills both matrices with the same random values on the pattern.
  void fill(std::mt19937& rng) {
    std::uniform_real_distribution<double> value(-3.0, 3.0);
    std::vector<double> entries;
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i)
        if (pattern_.at[i][j]) entries.push_back(value(rng) * (i == j ? 0.1 : 1.0));
    for (SUNMatrix m : {libraryMatrix_.get(), ourMatrix_.get()}) {
      sunindextype* colPtr = SUNSparseMatrix_IndexPointers(m);
      sunindextype* rowIdx = SUNSparseMatrix_IndexValues(m);
      double* data = SUNSparseMatrix_Data(m);
      int k = 0;
      colPtr[0] = 0;
      for (int j = 0; j < 12; ++j) {
        for (int i = 0; i < 12; ++i) {
          if (!pattern_.at[i][j]) continue;
          rowIdx[k] = i;
          data[k] = entries[k];
          ++k;
        }
        colPtr[j + 1] = k;
      }
    }
  }

  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree> ctx_;
  Pattern pattern_;
  Vector x_;
  Matrix libraryMatrix_, ourMatrix_;
  Solver library_, ours_;
};

TEST_P(DirectKluSolve, EqualsSunLinSolSolveKluBitForBit) {
  EXPECT_EQ(ours_->ops->solve, &directKluSolve);
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> value(-5.0, 5.0);
  Vector b(N_VNew_Serial(12, ctx_.get())), xLibrary(N_VNew_Serial(12, ctx_.get())),
      xOurs(N_VNew_Serial(12, ctx_.get()));
  // The first setup factors (and finds the blocks), the later ones refactor.
  for (int setup = 0; setup < 4; ++setup) {
    fill(rng);
    ASSERT_EQ(SUNLinSolSetup(library_.get(), libraryMatrix_.get()), 0);
    ASSERT_EQ(SUNLinSolSetup(ours_.get(), ourMatrix_.get()), 0);
    if (setup == 0) {
      EXPECT_GE(SUNLinSol_KLUGetSymbolic(ours_.get())->nblocks, 4);
    }
    for (int rhs = 0; rhs < 5; ++rhs) {
      for (int i = 0; i < 12; ++i) NV_Ith_S(b.get(), i) = value(rng);
      ASSERT_EQ(SUNLinSolSolve(library_.get(), libraryMatrix_.get(), xLibrary.get(), b.get(), 0.0),
                0);
      ASSERT_EQ(SUNLinSolSolve(ours_.get(), ourMatrix_.get(), xOurs.get(), b.get(), 0.0), 0);
      for (int i = 0; i < 12; ++i) {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(NV_Ith_S(xOurs.get(), i)),
                  std::bit_cast<std::uint64_t>(NV_Ith_S(xLibrary.get(), i)))
            << "setup " << setup << ", right-hand side " << rhs << ", entry " << i;
      }
      // In place: x is b.
      N_VScale(1.0, b.get(), xOurs.get());
      ASSERT_EQ(SUNLinSolSolve(ours_.get(), ourMatrix_.get(), xOurs.get(), xOurs.get(), 0.0), 0);
      for (int i = 0; i < 12; ++i) EXPECT_EQ(NV_Ith_S(xOurs.get(), i), NV_Ith_S(xLibrary.get(), i));
    }
  }
  // The residual of the solution is small: the solve is a solve, not only KLU's twin.
  double worst = 0.0;
  SUNMatrix m = ourMatrix_.get();
  std::vector<double> ax(12, 0.0);
  for (int j = 0; j < 12; ++j)
    for (sunindextype k = SUNSparseMatrix_IndexPointers(m)[j];
         k < SUNSparseMatrix_IndexPointers(m)[j + 1]; ++k)
      ax[SUNSparseMatrix_IndexValues(m)[k]] +=
          SUNSparseMatrix_Data(m)[k] * NV_Ith_S(xOurs.get(), j);
  for (int i = 0; i < 12; ++i) worst = std::max(worst, std::abs(ax[i] - NV_Ith_S(b.get(), i)));
  EXPECT_LT(worst, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Scalings, DirectKluSolve, ::testing::Values(0, 1, 2));

}  // namespace
}  // namespace pneumo::sim
