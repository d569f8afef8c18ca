// Private to engine/sim: the state of one IDA integration (IdaSolver::Impl), shared by the
// files that implement it: ida_solver.cpp (setup, callbacks, stepping), ida_diagnostics.cpp
// (failure messages), ida_projection.cpp (algebraic projection of outputs) and ida_roots.cpp.
#pragma once

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <exception>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/sim/ida_solver.h"

namespace pneumo::sim {
namespace ida_detail {

static_assert(std::is_same_v<realtype, double>, "pneumo needs SUNDIALS in double precision");

// Deleters of the SUNDIALS handles, so that a half-built solver still frees what it made.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct IdaMemDeleter {
  void operator()(void* mem) const { IDAFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using IdaMemPtr = std::unique_ptr<void, IdaMemDeleter>;

// A time in messages: enough digits to tell close event times apart.
std::string timeText(double t);

}  // namespace ida_detail

// The IDA files use these unqualified (the private header is theirs alone).
using ida_detail::ContextPtr;
using ida_detail::IdaMemPtr;
using ida_detail::LinearSolverPtr;
using ida_detail::MatrixPtr;
using ida_detail::timeText;
using ida_detail::VectorPtr;

struct IdaSolver::Impl {
  Impl(DaeSystem& sys, double t0, std::span<const double> y0, std::span<const double> yp0,
       const IdaOptions& opts);

  // C callbacks; user data is the Impl.
  static int residualFn(realtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user);
  static int weightFn(N_Vector yy, N_Vector ewt, void* user);
  static int jacobianFn(realtype t, realtype cj, N_Vector yy, N_Vector yp, N_Vector rr,
                        SUNMatrix jac, void* user, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
  static void errorFn(int code, const char* module, const char* function, char* msg, void* user);
  static int kluSetupFn(SUNLinearSolver ls, SUNMatrix jac);
  static int kluInitializeFn(SUNLinearSolver ls);
  // jacobianFn has written the pattern into the matrix.
  bool jacobianPatternSet = false;

  // Throws SolverError when a setup call of IDA failed.
  void checkSetup(int flag, const char* call) const;
  void checkLsSetup(int flag, const char* call) const;
  // y at tt from IDA's interpolating polynomial of the last step; y' there on demand
  // (ensureYp), as most output rows read values only.
  void interpolate(double tt);
  void ensureYp();
  bool ypStale = false;
  double ypTime = 0.0;
  // Sets the id vector (1 for differential unknowns) and differentialCount from the system,
  // and testMask (1 for the unknowns of the error test: the differential ones and
  // options.alsoTested) and testedCount.
  void setDifferential();
  int differentialCount = 0;
  int testedCount = 0;
  // IDA's own id vector is testMask while it integrates (its masked error test) and id in
  // IDACalcIC (which unknowns it solves for y and which for y'): true for the duration.
  void useTrueIdInIda(bool use);
  // Clears the per-call diagnostics before an IDA call aiming at time target.
  void beginCall(double target);
  // Rethrows an exception a callback caught.
  void rethrowCallbackError();
  // Builds the failure message and throws SolverError.
  [[noreturn]] void fail(int flag, double t, bool initial) const;
  std::string largestLocalErrors() const;
  // |local error estimate * error weight| per unknown (NaN as infinity); empty if unavailable.
  std::vector<double> weightedLocalErrors() const;
  // All unknowns, the largest of weighted first (index order when weighted is empty).
  std::vector<int> rankedByLocalError(const std::vector<double>& weighted) const;
  std::string likelyCause(int flag, double t, bool initial) const;
  std::string singularCause() const;
  std::string equationText(int row) const;
  IdaStats currentStats() const;
  // With the algebraic unknowns out of the error test: makes the algebraic y and the y' that
  // IDA interpolated at tt consistent with the interpolated differential y (Newton's method).
  void projectAlgebraic(double tt);
  // One Newton solve of projectAlgebraic() with the current factorisation; true if converged.
  bool projectionNewton(double tt, double stepScale, int maxIterations);
  // Evaluates and factorises the projection matrix at the current y, y'; false if singular.
  bool factorProjection(double tt);

  DaeSystem& system;
  const SparsePattern& pattern;
  IdaOptions options;
  int n;
  double t;
  // +1 or -1 once the direction of integration is known.
  double direction = 0.0;
  // Stop time currently set in IDA (NaN when none).
  double stopTime = std::numeric_limits<double>::quiet_NaN();
  // IDA takes single steps (IDA_ONE_STEP) and outputs are interpolated in between: the time up
  // to which the steps taken have been searched for roots, and a root found beyond an output
  // time, returned once the outputs before it are written.
  double checkedTo = 0.0;
  bool rootPending = false;
  double rootTime = 0.0;
  // Counters of the integrations before the last reinit().
  IdaStats before;
  // IdaSolver::RestartStep::Learned: the first step for the next such restart (0: none yet),
  // and whether the first step after the current restart is still to be measured.
  double learnedStep = 0.0;
  bool measureFirstStep = false;
  long learnedRestarts = 0;
  // After the first step of a Learned restart: the first step for the next one (its local
  // errors and weights in firstStepErrors, firstStepWeights, kept between restarts).
  void learnFromFirstStep();
  // The current integration began with a Learned restart (the restart kept the Jacobian).
  bool learnedSegment = false;
  // IDA's cj bound is kDeltaCjLearned (else IDA's default).
  bool learnedDeltaCj = false;

  // Jacobian reuse in Learned segments (IdaSolver::reinit): dF/dy and dF/dy' at the last
  // evaluation, the steps and convergence failures counted then; jacobianFn combines them
  // for a new cj while usableJacobianParts().
  bool jacobianPartsKept = false;
  std::vector<double> jacobianDy, jacobianDyp;
  long jacobianPartsStep = 0;
  long jacobianPartsConvFails = 0;
  long jacobianReuses = 0;
  bool usableJacobianParts() const;
  // Fills values with dF/dy + cj dF/dy' at (tt, y, y') and keeps its two parts.
  void evaluateJacobianParts(double tt, const double* yv, const double* ypv, double cj,
                             double* values);

  // After a Learned restart: Newton on F = 0 for the algebraic y and the states' y' with the
  // projection's factorisation (kept across such restarts); true when it converged, and IDA
  // then restarts from the solution.
  bool consistentAfterSample();
  long directConsistentRestarts = 0;
  // Residual evaluations of projectionNewton.
  long projectionResiduals = 0;

  // Diagnostics gathered by the callbacks during the current IDA call.
  double callStart = 0.0;
  double callTarget = 0.0;
  std::string lastIdaMessage;
  std::vector<std::string> warnings;
  int warningsInCall = 0;
  bool nonFiniteResidual = false;
  int nonFiniteEquation = -1;
  double nonFiniteTime = 0.0;
  int consecutiveNonFinite = 0;
  bool nonFiniteJacobian = false;
  int nonFiniteRow = -1;
  int nonFiniteColumn = -1;
  double nonFiniteJacobianTime = 0.0;
  std::exception_ptr callbackError;
  // Root functions and, after a root return, which of them crossed (+1 rising, -1 falling).
  int numRoots = 0;
  std::vector<int> rootsFound;
  // The driver searches the steps for roots itself, on IDA's y(tn) after each single step and
  // on the step's interpolant when a sign changes (IDA's own root finding interpolates the
  // solution at every step's end once more): g at checkedTo (gLo), at the end stepEnd of the
  // last step (gEnd, valid while that step's remainder beyond a root is still to be searched)
  // and the roots that are exactly zero at checkedTo, left out until they move off zero.
  std::vector<double> gLo, gEnd;
  std::vector<char> rootActive;
  bool gLoStale = true;
  double stepEnd = 0.0;
  VectorPtr rootY, rootYp;
  // Evaluates the root functions at tt on the last step's interpolant into g.
  void rootsOnInterpolant(double tt, std::vector<double>& g);
  // g at checkedTo from the current y, y'; roots at zero there are inactive.
  void startRootSearch();
  // Searches (checkedTo, stepEnd] for the first root, with gEnd the root functions at stepEnd;
  // on a root sets rootPending, rootTime, rootsFound and moves checkedTo to it.
  void searchRoots();

  // Projection of interpolated outputs (projectAlgebraic): whether its factorisation is usable,
  // the Jacobian at cj = 0 and 1, and the interpolated values to fall back to.
  bool projectionFactored = false;
  long projections = 0;
  // Setups that factored from scratch (IdaStats::luFactorizations).
  long luFactorizations = 0;
  std::vector<double> jacobianAt0, jacobianAt1, interpolatedY, interpolatedYp;

  // SUNDIALS objects, declared so that they are destroyed in the reverse order of creation.
  ContextPtr ctx;
  VectorPtr yy;
  VectorPtr yp;
  VectorPtr id;
  VectorPtr testMask;
  VectorPtr atol;
  MatrixPtr jac;
  LinearSolverPtr ls;
  IdaMemPtr mem;
  // The projection's matrix dF/d(y algebraic, y' differential), KLU solver and vectors.
  VectorPtr weights;
  VectorPtr delta;
  VectorPtr rhs;
  MatrixPtr projectionMatrix;
  LinearSolverPtr projectionSolver;
  VectorPtr firstStepErrors;
  VectorPtr firstStepWeights;
};

}  // namespace pneumo::sim
