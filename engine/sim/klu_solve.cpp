// One-right-hand-side solves on KLU's factors (klu_solve.h).
#include "engine/sim/klu_solve.h"

#include <klu.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <type_traits>

namespace pneumo::sim {
namespace {

using Int = SuiteSparse_long;
static_assert(std::is_same_v<sun_klu_numeric, klu_l_numeric>,
              "the direct KLU solve reads KLU's 64-bit factors (klu_l_*)");

// KLU packs each column of L and U in its block's array of doubles: the row indices first
// (a whole number of doubles), then the values.
struct Column {
  const Int* rows;
  const double* values;
  Int length;
};
Column columnOf(const double* lu, const Int* start, const Int* length, Int k) {
  const double* p = lu + start[k];
  const Int len = length[k];
  const Int indexUnits =
      static_cast<Int>((sizeof(Int) * len + sizeof(double) - 1) / sizeof(double));
  return {reinterpret_cast<const Int*>(p), p + indexUnits, len};
}

// Solves the factored system for one right-hand side b into x (x may be b); work is an array
// of n doubles. The operations of klu_l_solve for nrhs = 1, in its order.
void solveFactored(const klu_l_symbolic& symbolic, const klu_l_numeric& numeric, const double* b,
                   double* x, double* work) {
  const Int n = symbolic.n;
  const Int* pnum = numeric.Pnum;
  // work = P (R \ b).
  if (numeric.Rs == nullptr) {
    for (Int k = 0; k < n; ++k) work[k] = b[pnum[k]];
  } else {
    const double* rs = numeric.Rs;
    for (Int k = 0; k < n; ++k) work[k] = b[pnum[k]] / rs[k];
  }
  const double* udiag = static_cast<const double*>(numeric.Udiag);
  const double* offx = static_cast<const double*>(numeric.Offx);
  // The diagonal blocks from the last, each followed by its off-diagonal columns.
  for (Int block = symbolic.nblocks - 1; block >= 0; --block) {
    const Int k1 = symbolic.R[block], k2 = symbolic.R[block + 1];
    if (k2 - k1 == 1) {
      work[k1] = work[k1] / udiag[k1];
    } else {
      const double* lu = static_cast<const double*>(numeric.LUbx[block]);
      double* xb = work + k1;
      const Int nk = k2 - k1;
      // L (unit diagonal, not stored), then U, with the block's own column numbering.
      for (Int k = 0; k < nk; ++k) {
        const Column l = columnOf(lu, numeric.Lip + k1, numeric.Llen + k1, k);
        const double xk = xb[k];
        for (Int p = 0; p < l.length; ++p) xb[l.rows[p]] -= l.values[p] * xk;
      }
      for (Int k = nk - 1; k >= 0; --k) {
        const Column u = columnOf(lu, numeric.Uip + k1, numeric.Ulen + k1, k);
        const double xk = xb[k] / udiag[k1 + k];
        xb[k] = xk;
        for (Int p = 0; p < u.length; ++p) xb[u.rows[p]] -= u.values[p] * xk;
      }
    }
    if (block > 0) {
      for (Int k = k1; k < k2; ++k) {
        const double xk = work[k];
        for (Int p = numeric.Offp[k]; p < numeric.Offp[k + 1]; ++p)
          work[numeric.Offi[p]] -= offx[p] * xk;
      }
    }
  }
  // x = Q work.
  const Int* q = symbolic.Q;
  for (Int k = 0; k < n; ++k) x[q[k]] = work[k];
}

}  // namespace

int directKluSolve(SUNLinearSolver ls, SUNMatrix a, N_Vector x, N_Vector b, double) {
  auto* content = static_cast<SUNLinearSolverContent_KLU>(ls->content);
  const klu_l_symbolic* symbolic = content->symbolic;
  const klu_l_numeric* numeric = content->numeric;
  if (a == nullptr || x == nullptr || b == nullptr || symbolic == nullptr || numeric == nullptr ||
      SM_NP_S(a) != symbolic->n) {
    content->last_flag = SUNLS_MEM_NULL;
    return content->last_flag;
  }
  // (b is read once, into the work array, before x is written: no copy of b into x first.)
  solveFactored(*symbolic, *numeric, NV_DATA_S(b), NV_DATA_S(x),
                static_cast<double*>(numeric->Xwork));
  content->common.status = KLU_OK;
  content->last_flag = SUNLS_SUCCESS;
  return content->last_flag;
}

void useDirectKluSolve(SUNLinearSolver ls) {
  // KLU's transposed solve (a CSR matrix) stays the library's.
  if (static_cast<SUNLinearSolverContent_KLU>(ls->content)->klu_solver == &klu_l_solve)
    ls->ops->solve = &directKluSolve;
}

}  // namespace pneumo::sim
