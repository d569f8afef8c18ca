// The solve of SUNDIALS' KLU linear solver, on KLU's own factors, with less overhead per call.
//
// SUNLinSolSolve_KLU copies b into x through the vector's operation table and calls klu_l_solve,
// whose general code (right-hand sides in chunks of four, a switch per block and per column)
// costs about a thousand instructions per solve on the knee rig's 12 unknowns, as much as a
// sixth of a residual. useDirectKluSolve() points a KLU linear solver's solve at the same
// triangular solves written for one right-hand side: the row scaling and permutation, the
// forward and back substitution of each diagonal block from the last to the first, the
// off-diagonal blocks, the column permutation, each with the same operations in the same order
// as KLU's, so the solution is the same bit for bit (tests/sim/klu_solve_test.cpp compares it
// with SUNLinSolSolve_KLU's on matrices with several blocks and pivoting).
#pragma once

#include <sunlinsol/sunlinsol_klu.h>

namespace pneumo::sim {

// Replaces the solve of the KLU linear solver ls (SUNLinSol_KLU on a CSC matrix); its setup,
// initialisation and factors stay SUNDIALS' and KLU's.
void useDirectKluSolve(SUNLinearSolver ls);

// x = A^-1 b with the factors of ls (after a successful setup); x and b may be the same
// vector. The body of the solve useDirectKluSolve() installs.
int directKluSolve(SUNLinearSolver ls, SUNMatrix a, N_Vector x, N_Vector b, double tol);

}  // namespace pneumo::sim
