// The SUNDIALS IDA driver: RAII ownership of the SUNDIALS objects, the C callbacks into the
// DaeSystem, and failure messages a user can act on.
#include "engine/sim/ida_solver.h"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <numeric>
#include <type_traits>
#include <utility>

#include "engine/lang/number_text.h"
#include "engine/sim/serial_kernels.h"

namespace pneumo::sim {
namespace {

static_assert(std::is_same_v<realtype, double>, "pneumo needs SUNDIALS in double precision");

// Consecutive non-finite residuals tolerated (IDA cuts the step) before giving up for good.
constexpr int kMaxConsecutiveNonFinite = 50;
// Warnings kept for warnings().
constexpr std::size_t kMaxWarnings = 100;
// Names listed in one part of a message.
constexpr std::size_t kMaxNamesListed = 5;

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

// A number in messages: compact, 6 significant digits.
// A time in messages: enough digits to tell close event times apart.
std::string timeText(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", t);
  return buf;
}

// IDA's name of a return flag (IDAGetReturnFlagName returns malloc'ed memory).
std::string idaFlagName(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string result = name != nullptr ? name : "IDA flag " + std::to_string(flag);
  std::free(name);
  return result;
}

// IDA's name of a linear-solver-interface return flag (also malloc'ed).
std::string idaLsFlagName(int flag) {
  char* name = IDAGetLinReturnFlagName(flag);
  std::string result = name != nullptr ? name : "IDALS flag " + std::to_string(flag);
  std::free(name);
  return result;
}

// Joins up to kMaxNamesListed items with ", ", noting how many more there are.
std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < kMaxNamesListed; ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  if (names.size() > kMaxNamesListed) {
    out += " and " + std::to_string(names.size() - kMaxNamesListed) + " more";
  }
  return out;
}

// Maximum matching of equations (rows) to unknowns (columns) of a pattern; fills the unknowns
// and equations left unmatched. Iterative augmenting paths, so deep models cannot overflow.
void structuralDeficiency(const SparsePattern& p, std::vector<int>& freeColumns,
                          std::vector<int>& freeRows) {
  const int n = p.n;
  std::vector<int> rowMatch(n, -1);
  std::vector<int> rowStamp(n, -1);
  // One frame per column on the current path: the column, its next entry, and the row that led
  // to it (-1 for the root).
  struct Frame {
    int column;
    int next;
    int via;
  };
  std::vector<Frame> path;
  for (int c = 0; c < n; ++c) {
    path.assign(1, Frame{c, p.colPtr[c], -1});
    bool augmented = false;
    while (!path.empty() && !augmented) {
      Frame& top = path.back();
      if (top.next >= p.colPtr[top.column + 1]) {
        path.pop_back();
        continue;
      }
      const int r = p.rowIdx[top.next++];
      if (rowStamp[r] == c) continue;
      rowStamp[r] = c;
      if (rowMatch[r] < 0) {
        // Flip the matching along the path: each row gets the column that discovered it.
        rowMatch[r] = path.back().column;
        for (std::size_t k = path.size() - 1; k > 0; --k) {
          rowMatch[path[k].via] = path[k - 1].column;
        }
        augmented = true;
      } else {
        const int next = rowMatch[r];
        path.push_back(Frame{next, p.colPtr[next], r});
      }
    }
    if (!augmented) freeColumns.push_back(c);
  }
  for (int r = 0; r < n; ++r) {
    if (rowMatch[r] < 0) freeRows.push_back(r);
  }
}

// Checks a pattern's shape against the system size.
void validatePattern(const SparsePattern& p, int n) {
  if (p.n != n || static_cast<int>(p.colPtr.size()) != n + 1 || p.colPtr.front() != 0) {
    throw std::invalid_argument("IdaSolver: the Jacobian pattern does not match the system size");
  }
  for (int j = 0; j < n; ++j) {
    if (p.colPtr[j + 1] < p.colPtr[j]) {
      throw std::invalid_argument("IdaSolver: the Jacobian pattern's colPtr decreases");
    }
  }
  if (static_cast<int>(p.rowIdx.size()) < p.nonZeros()) {
    throw std::invalid_argument("IdaSolver: the Jacobian pattern has fewer row indices than nnz");
  }
  for (int k = 0; k < p.nonZeros(); ++k) {
    if (p.rowIdx[k] < 0 || p.rowIdx[k] >= n) {
      throw std::invalid_argument("IdaSolver: a Jacobian pattern row index is out of range");
    }
  }
}

}  // namespace

SolverError::SolverError(std::string msg, double time)
    : std::runtime_error(std::move(msg)), time_(time) {}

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

  // Throws SolverError when a setup call of IDA failed.
  void checkSetup(int flag, const char* call) const;
  void checkLsSetup(int flag, const char* call) const;
  // y at tt from IDA's interpolating polynomial of the last step; y' there on demand
  // (ensureYp), as most output rows read values only.
  void interpolate(double tt);
  void ensureYp();
  bool ypStale = false;
  double ypTime = 0.0;
  // Sets IDA's id vector (1 for differential unknowns) and differentialCount from the system.
  void setDifferential();
  int differentialCount = 0;
  // Clears the per-call diagnostics before an IDA call aiming at time target.
  void beginCall(double target);
  // Rethrows an exception a callback caught.
  void rethrowCallbackError();
  // Builds the failure message and throws SolverError.
  [[noreturn]] void fail(int flag, double t, bool initial) const;
  std::string largestLocalErrors() const;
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

IdaSolver::Impl::Impl(DaeSystem& sys, double t0, std::span<const double> y0,
                      std::span<const double> yp0, const IdaOptions& opts)
    : system(sys),
      pattern(sys.jacobianPattern()),
      options(opts),
      n(sys.size()),
      t(t0),
      checkedTo(t0) {
  // Validate the inputs before touching SUNDIALS.
  if (n <= 0) throw std::invalid_argument("IdaSolver: the system has no unknowns");
  if (static_cast<int>(y0.size()) != n || static_cast<int>(yp0.size()) != n) {
    throw std::invalid_argument("IdaSolver: y0 and yp0 need one entry per unknown");
  }
  if (!options.atolPerVariable.empty() && static_cast<int>(options.atolPerVariable.size()) != n) {
    throw std::invalid_argument("IdaSolver: atolPerVariable needs one entry per unknown");
  }
  validatePattern(pattern, n);

  // Context and vectors.
  SUNContext rawCtx = nullptr;
  if (SUNContext_Create(nullptr, &rawCtx) != 0 || rawCtx == nullptr) {
    throw SolverError("could not create the SUNDIALS context", t0);
  }
  ctx.reset(rawCtx);
  const auto makeVector = [&]() {
    VectorPtr v(N_VNew_Serial(n, ctx.get()));
    if (!v) throw SolverError("could not allocate a SUNDIALS vector", t0);
    // Fused operations (one pass for IDA's linear combinations of its history vectors).
    N_VEnableFusedOps_Serial(v.get(), SUNTRUE);
    if (options.optimizedVectorKernels) useOptimizedSerialKernels(v.get());
    return v;
  };
  yy = makeVector();
  yp = makeVector();
  id = makeVector();
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(yy.get()));
  std::copy(yp0.begin(), yp0.end(), N_VGetArrayPointer(yp.get()));
  setDifferential();
  // Without states there is nothing left to test: all unknowns are tested then.
  if (differentialCount == 0) options.errorTest = ErrorTest::All;

  // IDA memory; the error handler goes first so that nothing is ever printed.
  mem.reset(IDACreate(ctx.get()));
  if (!mem) throw SolverError("could not create the IDA solver memory", t0);
  checkSetup(IDASetErrHandlerFn(mem.get(), &Impl::errorFn, this), "IDASetErrHandlerFn");
  checkSetup(IDAInit(mem.get(), &Impl::residualFn, t0, yy.get(), yp.get()), "IDAInit");
  checkSetup(IDASetUserData(mem.get(), this), "IDASetUserData");
  numRoots = sys.numRoots();
  if (numRoots > 0) {
    const auto roots = static_cast<std::size_t>(numRoots);
    rootsFound.assign(roots, 0);
    gLo.assign(roots, 0.0);
    gEnd.assign(roots, 0.0);
    rootActive.assign(roots, 0);
    rootY = makeVector();
    rootYp = makeVector();
  }

  // Tolerances, scalar or per unknown; with the algebraic unknowns out of the error test the
  // weights come from weightFn.
  if ((options.errorTest == ErrorTest::States)) {
    checkSetup(IDAWFtolerances(mem.get(), &Impl::weightFn), "IDAWFtolerances");
  } else if (options.atolPerVariable.empty()) {
    checkSetup(IDASStolerances(mem.get(), options.rtol, options.atol), "IDASStolerances");
  } else {
    atol = makeVector();
    std::copy(options.atolPerVariable.begin(), options.atolPerVariable.end(),
              N_VGetArrayPointer(atol.get()));
    checkSetup(IDASVtolerances(mem.get(), options.rtol, atol.get()), "IDASVtolerances");
  }

  // Optional inputs.
  checkSetup(IDASetId(mem.get(), id.get()), "IDASetId");
  if ((options.errorTest == ErrorTest::States)) {
    checkSetup(IDASetSuppressAlg(mem.get(), SUNTRUE), "IDASetSuppressAlg");
  }
  checkSetup(IDASetMaxNumSteps(mem.get(), options.maxSteps), "IDASetMaxNumSteps");
  if (options.maxStep > 0.0) checkSetup(IDASetMaxStep(mem.get(), options.maxStep), "IDASetMaxStep");
  if (options.initialStep > 0.0) {
    checkSetup(IDASetInitStep(mem.get(), options.initialStep), "IDASetInitStep");
  }

  // Sparse Jacobian and KLU; the setup is wrapped to report singular factorizations.
  const sunindextype nnz = std::max(pattern.nonZeros(), 1);
  jac.reset(SUNSparseMatrix(n, n, nnz, CSC_MAT, ctx.get()));
  if (!jac) throw SolverError("could not allocate the sparse Jacobian", t0);
  ls.reset(SUNLinSol_KLU(yy.get(), jac.get(), ctx.get()));
  if (!ls) throw SolverError("could not create the KLU linear solver", t0);
  ls->ops->setup = &Impl::kluSetupFn;
  ls->ops->initialize = &Impl::kluInitializeFn;
  // KLU's user data (for a user ordering function; COLAMD ignores it) finds the solver.
  SUNLinSol_KLUGetCommon(ls.get())->user_data = this;
  checkLsSetup(IDASetLinearSolver(mem.get(), ls.get(), jac.get()), "IDASetLinearSolver");
  checkLsSetup(IDASetJacFn(mem.get(), &Impl::jacobianFn), "IDASetJacFn");
}

int IdaSolver::Impl::residualFn(realtype tt, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto& self = *static_cast<Impl*>(user);
  try {
    double* r = N_VGetArrayPointer(rr);
    self.system.residual(tt, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), r);
    for (int i = 0; i < self.n; ++i) {
      if (!std::isfinite(r[i])) {
        // Recoverable at first: IDA retries with a smaller step.
        self.nonFiniteResidual = true;
        self.nonFiniteEquation = i;
        self.nonFiniteTime = tt;
        return ++self.consecutiveNonFinite > kMaxConsecutiveNonFinite ? -1 : 1;
      }
    }
    self.consecutiveNonFinite = 0;
    return 0;
  } catch (...) {
    self.callbackError = std::current_exception();
    return -1;
  }
}

// Error weights 1 / (rtol |y| + atol), those of the differential unknowns times
// sqrt(n / differential count): IDA's masked error norm still divides by all n unknowns, so
// without the factor leaving the algebraic unknowns out would loosen the differential test.
int IdaSolver::Impl::weightFn(N_Vector yy, N_Vector ewt, void* user) {
  auto& self = *static_cast<Impl*>(user);
  const double* y = N_VGetArrayPointer(yy);
  const double* idData = N_VGetArrayPointer(self.id.get());
  double* w = N_VGetArrayPointer(ewt);
  const int nd = self.differentialCount;
  const double scale = nd > 0 ? std::sqrt(static_cast<double>(self.n) / nd) : 1.0;
  for (int i = 0; i < self.n; ++i) {
    const double a =
        self.options.atolPerVariable.empty() ? self.options.atol : self.options.atolPerVariable[i];
    const double tol = self.options.rtol * std::abs(y[i]) + a;
    if (!(tol > 0.0)) return -1;
    w[i] = (idData[i] > 0.0 ? scale : 1.0) / tol;
  }
  return 0;
}

int IdaSolver::Impl::jacobianFn(realtype tt, realtype cj, N_Vector yy, N_Vector yp, N_Vector,
                                SUNMatrix jac, void* user, N_Vector, N_Vector, N_Vector) {
  auto& self = *static_cast<Impl*>(user);
  try {
    // IDA zeroes the whole sparse matrix (pattern included) before each call: copy it back.
    const SparsePattern& p = self.pattern;
    const int nnz = p.nonZeros();
    if (SUNSparseMatrix_NNZ(jac) < std::max(nnz, 1)) {
      throw std::logic_error("DaeSystem: the Jacobian pattern grew after the solver was set up");
    }
    sunindextype* colPtr = SUNSparseMatrix_IndexPointers(jac);
    sunindextype* rowIdx = SUNSparseMatrix_IndexValues(jac);
    std::copy(p.colPtr.begin(), p.colPtr.end(), colPtr);
    std::copy(p.rowIdx.begin(), p.rowIdx.begin() + nnz, rowIdx);
    double* values = SUNSparseMatrix_Data(jac);
    self.system.jacobian(tt, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), cj, values);
    for (int j = 0; j < self.n; ++j) {
      for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) {
        if (!std::isfinite(values[k])) {
          self.nonFiniteJacobian = true;
          self.nonFiniteRow = p.rowIdx[k];
          self.nonFiniteColumn = j;
          self.nonFiniteJacobianTime = tt;
          return 1;
        }
      }
    }
    return 0;
  } catch (...) {
    self.callbackError = std::current_exception();
    return -1;
  }
}

void IdaSolver::Impl::errorFn(int code, const char*, const char*, char* msg, void* user) {
  auto& self = *static_cast<Impl*>(user);
  std::string text = msg != nullptr ? msg : "";
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  // Some IDA texts print an empty field as ", ,".
  for (auto pos = text.find(", ,"); pos != std::string::npos; pos = text.find(", ,", pos)) {
    text.erase(pos, 2);
  }
  if (code == IDA_WARNING) {
    ++self.warningsInCall;
    if (self.warnings.size() < kMaxWarnings) self.warnings.push_back(std::move(text));
  } else {
    self.lastIdaMessage = std::move(text);
  }
}

// IDA initialises its linear solver at every IDAReInit (each event's restart), and KLU's own
// initialisation then analyses the pattern and factors from scratch at the next setup. The
// pattern never changes, so a solver that has factors keeps them and the next setup refactors
// with their pivot order (SUNLinSolSetup_KLU factors afresh when the result looks
// ill-conditioned; after a failure kluSetupFn starts afresh, and first_factorize stays set).
int IdaSolver::Impl::kluInitializeFn(SUNLinearSolver ls) {
  if (SUNLinSol_KLUGetSymbolic(ls) == nullptr || SUNLinSol_KLUGetNumeric(ls) == nullptr)
    return SUNLinSolInitialize_KLU(ls);
  static_cast<SUNLinearSolverContent_KLU>(ls->content)->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

int IdaSolver::Impl::kluSetupFn(SUNLinearSolver ls, SUNMatrix jac) {
  Impl& self = *static_cast<Impl*>(SUNLinSol_KLUGetCommon(ls)->user_data);
  const auto* content = static_cast<SUNLinearSolverContent_KLU>(ls->content);
  if (content->first_factorize != 0) ++self.luFactorizations;
  const int flag = SUNLinSolSetup_KLU(ls, jac);
  // KLU may report a zero pivot only as a warning status, leaving a partial factorization.
  const bool singular = flag == 0 && SUNLinSol_KLUGetCommon(ls)->status == KLU_SINGULAR;
  if (flag == 0 && !singular) return 0;
  // After a failed (re)factorization KLU's numeric factors are unusable: start afresh next time.
  SUNLinSolInitialize_KLU(ls);
  // A singular matrix is recoverable: IDA retries with a smaller step (another cj); if it stays
  // singular, IDA ends with a convergence failure that fail() reports as a singular Jacobian.
  if (singular || flag == SUNLS_PACKAGE_FAIL_UNREC) return SUNLS_PACKAGE_FAIL_REC;
  return flag;
}

void IdaSolver::Impl::checkSetup(int flag, const char* call) const {
  if (flag >= 0) return;
  std::string msg = "could not set up IDA (" + std::string(call) + "): " + idaFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  throw SolverError(msg, t);
}

void IdaSolver::Impl::checkLsSetup(int flag, const char* call) const {
  if (flag >= 0) return;
  std::string msg = "could not set up IDA (" + std::string(call) + "): " + idaLsFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  throw SolverError(msg, t);
}

void IdaSolver::Impl::interpolate(double tt) {
  checkSetup(IDAGetDky(mem.get(), tt, 0, yy.get()), "IDAGetDky");
  ypStale = true;
  ypTime = tt;
}

void IdaSolver::Impl::setDifferential() {
  double* idData = N_VGetArrayPointer(id.get());
  differentialCount = 0;
  for (int i = 0; i < n; ++i) {
    idData[i] = system.isDifferential(i) ? 1.0 : 0.0;
    differentialCount += system.isDifferential(i) ? 1 : 0;
  }
}

void IdaSolver::Impl::ensureYp() {
  if (!ypStale) return;
  ypStale = false;
  checkSetup(IDAGetDky(mem.get(), ypTime, 1, yp.get()), "IDAGetDky");
}

void IdaSolver::Impl::beginCall(double target) {
  callStart = t;
  callTarget = target;
  warningsInCall = 0;
  lastIdaMessage.clear();
  nonFiniteResidual = false;
  nonFiniteJacobian = false;
  consecutiveNonFinite = 0;
  callbackError = nullptr;
}

void IdaSolver::Impl::rethrowCallbackError() {
  if (callbackError) {
    std::exception_ptr error = std::exchange(callbackError, nullptr);
    std::rethrow_exception(error);
  }
}

std::string IdaSolver::Impl::equationText(int row) const {
  // The unknowns appearing in the equation, from the pattern.
  std::vector<std::string> names;
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.colPtr[j]; k < pattern.colPtr[j + 1]; ++k) {
      if (pattern.rowIdx[k] == row) {
        names.push_back(system.variableName(j));
        break;
      }
    }
  }
  const std::string source = system.equationDescription(row);
  std::string text = source.empty() ? "equation " + std::to_string(row) : "equation " + source;
  if (!names.empty()) text += " (involving " + joinNames(names) + ")";
  return text;
}

std::string IdaSolver::Impl::largestLocalErrors() const {
  VectorPtr ele(N_VClone(yy.get()));
  VectorPtr ewt(N_VClone(yy.get()));
  if (!ele || !ewt) return "";
  if (IDAGetEstLocalErrors(mem.get(), ele.get()) != IDA_SUCCESS) return "";
  if (IDAGetErrWeights(mem.get(), ewt.get()) != IDA_SUCCESS) return "";
  const double* e = N_VGetArrayPointer(ele.get());
  const double* w = N_VGetArrayPointer(ewt.get());
  const double* y = N_VGetArrayPointer(yy.get());
  // Weighted errors; NaN ranks first since it is the most telling.
  std::vector<double> weighted(n);
  for (int i = 0; i < n; ++i) {
    const double v = std::abs(e[i] * w[i]);
    weighted[i] = std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  const auto count = std::min<std::size_t>(3, order.size());
  std::partial_sort(order.begin(), order.begin() + count, order.end(),
                    [&](int a, int b) { return weighted[a] > weighted[b]; });
  std::string out;
  for (std::size_t k = 0; k < count; ++k) {
    const int i = order[k];
    // Zero estimates (e.g. after a failed residual) say nothing.
    if (!(weighted[i] > 0.0)) break;
    if (k > 0) out += ", ";
    out += system.variableName(i) + " (value " + lang::shortNumber(y[i]) + ", weighted error " +
           lang::shortNumber(std::abs(e[i] * w[i])) + ")";
  }
  return out;
}

std::string IdaSolver::Impl::singularCause() const {
  std::string cause = "the Jacobian is singular: check for a variable that no equation determines";
  // A structural defect names the unknowns and equations directly.
  std::vector<int> freeColumns;
  std::vector<int> freeRows;
  structuralDeficiency(pattern, freeColumns, freeRows);
  if (!freeColumns.empty()) {
    std::vector<std::string> names;
    for (int c : freeColumns) names.push_back(system.variableName(c));
    std::vector<std::string> rows;
    for (int r : freeRows) rows.push_back(equationText(r));
    return cause + " (structurally singular: no equation is left to determine " + joinNames(names) +
           ", while " + joinNames(rows) + (rows.size() == 1 ? " has" : " have") +
           " no unknown of its own left)";
  }
  // Otherwise KLU's first zero pivot points at an unknown.
  const auto* common = SUNLinSol_KLUGetCommon(ls.get());
  if (common->status == KLU_SINGULAR && common->singular_col >= 0 && common->singular_col < n) {
    cause += " (numerically singular here; the factorization found no pivot for " +
             system.variableName(static_cast<int>(common->singular_col)) + ")";
  } else {
    cause += " (numerically singular here)";
  }
  return cause + ", or for an equation whose dependence on the unknowns vanishes at this point";
}

std::string IdaSolver::Impl::likelyCause(int flag, double tt, bool initial) const {
  // Causes the callbacks observed come first; several may apply.
  std::vector<std::string> causes;
  long linFlag = 0;
  if (IDAGetLastLinFlag(mem.get(), &linFlag) != IDALS_SUCCESS) linFlag = 0;
  if (flag == IDA_LSETUP_FAIL || flag == IDA_LSOLVE_FAIL || linFlag != 0) {
    causes.push_back(singularCause());
  }
  if (nonFiniteResidual) {
    causes.push_back(
        "a residual evaluated to NaN or Inf (division by zero, sqrt or log of a negative "
        "number?): " +
        equationText(nonFiniteEquation) + " at t = " + timeText(nonFiniteTime));
  }
  if (nonFiniteJacobian) {
    causes.push_back("the Jacobian entry of " + equationText(nonFiniteRow) + " with respect to " +
                     system.variableName(nonFiniteColumn) +
                     " evaluated to NaN or Inf at t = " + timeText(nonFiniteJacobianTime));
  }
  if (!causes.empty()) {
    std::string out = causes.front();
    for (std::size_t i = 1; i < causes.size(); ++i) out += "; also " + causes[i];
    return out;
  }
  const std::string near = " near t = " + timeText(tt);
  switch (flag) {
    case IDA_TOO_MUCH_WORK: {
      // A collapsed step size points at a discontinuity or singularity, not at a long run.
      double h = 0.0;
      if (IDAGetCurrentStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
      const double span = std::max(std::abs(callTarget - callStart), std::abs(tt));
      const std::string steps = "more than " + std::to_string(options.maxSteps) +
                                " steps were needed before the next output time";
      if (warningsInCall > 0 || std::abs(h) <= 1e-12 * span) {
        return steps + " because the step size collapsed to h = " + lang::shortNumber(h) +
               ": the model may have a singularity or a discontinuity not handled as an "
               "event" +
               near;
      }
      return steps + " (last step size h = " + lang::shortNumber(h) +
             "): the model may chatter, oscillate fast or be very stiff" + near +
             "; if it is just a long interval, request outputs more often or raise the step "
             "limit";
    }
    case IDA_TOO_MUCH_ACC:
      return "the tolerances are too tight for double precision" + near +
             ": loosen the relative or absolute tolerance";
    case IDA_ERR_FAIL:
      return "the step size fell below the minimum: the model may have a singularity or a "
             "discontinuity not handled as an event" +
             near;
    case IDA_CONV_FAIL:
    case IDA_NLS_FAIL:
      if (initial) {
        return "Newton's method did not converge: the start values may be too far from a "
               "consistent solution (give better start values for the algebraic variables), or "
               "the DAE may be of higher index";
      }
      return "Newton's method failed to converge even with tiny steps: the model may have a "
             "singularity or a discontinuity not handled as an event" +
             near + ", or its Jacobian may be wrong";
    case IDA_LINESEARCH_FAIL:
      return "the line search could not reduce the residuals: the start values are too far from "
             "a consistent solution; give better start values for the algebraic variables";
    case IDA_NO_RECOVERY:
      return "the residual or Jacobian kept failing recoverably while searching for consistent "
             "values; check the start values";
    case IDA_BAD_EWT:
      return "an error weight became non-positive: an unknown became NaN or Inf, or an absolute "
             "tolerance is zero for an unknown that is zero";
    case IDA_RES_FAIL:
    case IDA_REP_RES_ERR:
    case IDA_FIRST_RES_FAIL:
      return "the residual function failed repeatedly";
    case IDA_ILL_INPUT:
    case IDA_BAD_T:
      return "an input to the solver was rejected (see IDA's message)";
    default:
      return "an internal solver failure (see IDA's message)";
  }
}

void IdaSolver::Impl::fail(int flag, double tt, bool initial) const {
  std::string msg = initial ? "could not find consistent initial values at t = " + timeText(tt)
                            : "IDA failed at t = " + timeText(tt);
  msg += ": " + idaFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  // The local errors tell which unknowns limit the step, unless the linear solver failed.
  long linFlag = 0;
  if (IDAGetLastLinFlag(mem.get(), &linFlag) != IDALS_SUCCESS) linFlag = 0;
  if (!initial && linFlag == 0 &&
      (flag == IDA_ERR_FAIL || flag == IDA_CONV_FAIL || flag == IDA_TOO_MUCH_WORK ||
       flag == IDA_TOO_MUCH_ACC)) {
    const std::string errors = largestLocalErrors();
    if (!errors.empty()) msg += "; largest local errors: " + errors;
  }
  msg += "; likely cause: " + likelyCause(flag, tt, initial);
  throw SolverError(msg, tt);
}

IdaStats IdaSolver::Impl::currentStats() const {
  IdaStats s;
  void* m = mem.get();
  IDAGetNumSteps(m, &s.steps);
  IDAGetNumResEvals(m, &s.residualEvals);
  IDAGetNumJacEvals(m, &s.jacobianEvals);
  IDAGetNumNonlinSolvIters(m, &s.nonlinIters);
  IDAGetNumNonlinSolvConvFails(m, &s.nonlinConvFails);
  IDAGetNumErrTestFails(m, &s.errTestFails);
  IDAGetLastOrder(m, &s.lastOrder);
  IDAGetLastStep(m, &s.lastStep);
  return s;
}

// Newton iterations of one projection with the matrix of an earlier output, and with a fresh one.
constexpr int kStaleProjectionIterations = 3;
constexpr int kProjectionIterations = 10;
// Converged when the weighted norm of a Newton update is below this (IDA's weights; y' scaled
// by the last step size), i.e. well inside the local error test.
constexpr double kProjectionTolerance = 1e-2;

bool IdaSolver::Impl::factorProjection(double tt) {
  const double* yv = N_VGetArrayPointer(yy.get());
  const double* ypv = N_VGetArrayPointer(yp.get());
  const int nnz = pattern.nonZeros();
  if (!projectionMatrix) {
    projectionMatrix.reset(SUNSparseMatrix(n, n, std::max(nnz, 1), CSC_MAT, ctx.get()));
    if (!projectionMatrix) return false;
    projectionSolver.reset(SUNLinSol_KLU(yy.get(), projectionMatrix.get(), ctx.get()));
    if (!projectionSolver || SUNLinSolInitialize(projectionSolver.get()) != 0) return false;
    delta.reset(N_VClone(yy.get()));
    rhs.reset(N_VClone(yy.get()));
    weights.reset(N_VClone(yy.get()));
    jacobianAt0.resize(std::max(nnz, 1));
    jacobianAt1.resize(std::max(nnz, 1));
    if (!delta || !rhs || !weights) return false;
  }
  // Columns of algebraic unknowns are dF/dy (they have no y'), of differential ones dF/dy'.
  system.jacobian(tt, yv, ypv, 0.0, jacobianAt0.data());
  system.jacobian(tt, yv, ypv, 1.0, jacobianAt1.data());
  SUNMatrix m = projectionMatrix.get();
  std::copy(pattern.colPtr.begin(), pattern.colPtr.end(), SUNSparseMatrix_IndexPointers(m));
  std::copy(pattern.rowIdx.begin(), pattern.rowIdx.begin() + nnz, SUNSparseMatrix_IndexValues(m));
  double* values = SUNSparseMatrix_Data(m);
  const double* idData = N_VGetArrayPointer(id.get());
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.colPtr[j]; k < pattern.colPtr[j + 1]; ++k) {
      values[k] = idData[j] > 0.0 ? jacobianAt1[k] - jacobianAt0[k] : jacobianAt0[k];
      if (!std::isfinite(values[k])) return false;
    }
  }
  const int flag = SUNLinSolSetup(projectionSolver.get(), m);
  if (flag != 0 || SUNLinSol_KLUGetCommon(projectionSolver.get())->status == KLU_SINGULAR) {
    SUNLinSolInitialize(projectionSolver.get());
    return false;
  }
  return true;
}

bool IdaSolver::Impl::projectionNewton(double tt, double stepScale, int maxIterations) {
  double* yv = N_VGetArrayPointer(yy.get());
  double* ypv = N_VGetArrayPointer(yp.get());
  const double* idData = N_VGetArrayPointer(id.get());
  const double* w = N_VGetArrayPointer(weights.get());
  double* d = N_VGetArrayPointer(delta.get());
  double* r = N_VGetArrayPointer(rhs.get());
  for (int iteration = 0; iteration < maxIterations; ++iteration) {
    system.residual(tt, yv, ypv, r);
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(r[i])) return false;
    }
    if (SUNLinSolSolve(projectionSolver.get(), projectionMatrix.get(), delta.get(), rhs.get(),
                       0.0) != 0) {
      return false;
    }
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const bool differential = idData[i] > 0.0;
      double& v = differential ? ypv[i] : yv[i];
      v -= d[i];
      const double scaled = d[i] * w[i] * (differential ? stepScale : 1.0);
      sum += scaled * scaled;
    }
    const double norm = std::sqrt(sum / n);
    if (!std::isfinite(norm)) return false;
    if (norm <= kProjectionTolerance) return true;
  }
  return false;
}

void IdaSolver::Impl::projectAlgebraic(double tt) {
  ensureYp();
  // At a step IDA's corrector has already solved the equations.
  double tn = tt;
  if (IDAGetCurrentTime(mem.get(), &tn) != IDA_SUCCESS || tn == tt) return;
  if (differentialCount == n) return;
  ++projections;
  double h = 0.0;
  if (IDAGetLastStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
  double* yv = N_VGetArrayPointer(yy.get());
  double* ypv = N_VGetArrayPointer(yp.get());
  interpolatedY.assign(yv, yv + n);
  interpolatedYp.assign(ypv, ypv + n);
  const auto restore = [&]() {
    std::copy(interpolatedY.begin(), interpolatedY.end(), yv);
    std::copy(interpolatedYp.begin(), interpolatedYp.end(), ypv);
  };
  // Newton from the current values with the current factorisation, IDA's weights.
  const auto converges = [&](int iterations) {
    return projectionFactored && IDAGetErrWeights(mem.get(), weights.get()) == IDA_SUCCESS &&
           projectionNewton(tt, std::abs(h), iterations);
  };
  // The factorisation is kept between outputs and re-evaluated only when Newton stalls.
  if (converges(kStaleProjectionIterations)) return;
  restore();
  projectionFactored = factorProjection(tt);
  if (converges(kProjectionIterations)) return;
  // Far from consistent (a steep algebraic transition inside the step): start the algebraic
  // unknowns from their values at the end of the step, which solve the equations there.
  N_Vector atStep = nullptr;
  if (IDAGetCurrentY(mem.get(), &atStep) == IDA_SUCCESS && atStep != nullptr) {
    restore();
    const double* ys = N_VGetArrayPointer(atStep);
    const double* idData = N_VGetArrayPointer(id.get());
    for (int i = 0; i < n; ++i) {
      if (idData[i] == 0.0) yv[i] = ys[i];
    }
    projectionFactored = factorProjection(tt);
    if (converges(kProjectionIterations)) return;
  }
  // Not solvable here (e.g. at a kink): the interpolated values stand.
  restore();
}

IdaSolver::IdaSolver(DaeSystem& system, double t0, std::span<const double> y0,
                     std::span<const double> yp0, const IdaOptions& options)
    : impl_(std::make_unique<Impl>(system, t0, y0, yp0, options)) {}

IdaSolver::~IdaSolver() = default;

void IdaSolver::calcConsistentInitialConditions(double tout1) {
  Impl& s = *impl_;
  s.beginCall(tout1);
  const int flag = IDACalcIC(s.mem.get(), IDA_YA_YDP_INIT, tout1);
  s.rethrowCallbackError();
  if (flag < 0) s.fail(flag, s.t, true);
  s.checkSetup(IDAGetConsistentIC(s.mem.get(), s.yy.get(), s.yp.get()), "IDAGetConsistentIC");
}

void IdaSolver::Impl::rootsOnInterpolant(double tt, std::vector<double>& g) {
  checkSetup(IDAGetDky(mem.get(), tt, 0, rootY.get()), "IDAGetDky");
  checkSetup(IDAGetDky(mem.get(), tt, 1, rootYp.get()), "IDAGetDky");
  system.roots(tt, N_VGetArrayPointer(rootY.get()), N_VGetArrayPointer(rootYp.get()), g.data());
}

void IdaSolver::Impl::startRootSearch() {
  ensureYp();
  system.roots(checkedTo, N_VGetArrayPointer(yy.get()), N_VGetArrayPointer(yp.get()), gLo.data());
  for (std::size_t i = 0; i < gLo.size(); ++i) rootActive[i] = gLo[i] != 0.0;
  stepEnd = checkedTo;
  gLoStale = false;
}

void IdaSolver::Impl::searchRoots() {
  const std::size_t m = gLo.size();
  // A sign change, or reaching zero, of an active root function between lo and hi.
  const auto crossed = [&](std::size_t i, const std::vector<double>& lo,
                           const std::vector<double>& hi) {
    return rootActive[i] && hi[i] != lo[i] && (hi[i] == 0.0 || (lo[i] < 0.0) != (hi[i] < 0.0));
  };
  bool any = false;
  for (std::size_t i = 0; i < m && !any; ++i) any = crossed(i, gLo, gEnd);
  if (!any) {
    // No root: a function that was zero at the start takes part again once it is not.
    std::swap(gLo, gEnd);
    for (std::size_t i = 0; i < m; ++i) rootActive[i] = rootActive[i] || gLo[i] != 0.0;
    checkedTo = stepEnd;
    return;
  }
  // Illinois iteration on the step's interpolant, as IDA's IDARootfind: the bracket (lo, hi]
  // shrinks to the time tolerance around the first root of the functions that change sign.
  double lo = checkedTo, hi = stepEnd, h = 0.0;
  if (IDAGetLastStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
  const double ttol =
      (std::abs(stepEnd) + std::abs(h)) * std::numeric_limits<double>::epsilon() * 100.0;
  std::vector<double> gAtLo = gLo, gHi = gEnd, gMid(m);
  // The function whose linear estimate puts its root first.
  const auto leading = [&]() {
    std::size_t best = m;
    double bestFraction = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      if (!crossed(i, gAtLo, gHi)) continue;
      const double fraction = std::abs(gHi[i] / (gHi[i] - gAtLo[i]));
      if (best == m || fraction > bestFraction) {
        best = i;
        bestFraction = fraction;
      }
    }
    return best;
  };
  std::size_t lead = leading();
  int side = 0, previousSide = 0;
  double alpha = 1.0;
  while (std::abs(hi - lo) > ttol && gHi[lead] != 0.0) {
    alpha = side == previousSide && side != 0 ? (side == 2 ? alpha * 2.0 : alpha * 0.5) : 1.0;
    double mid = hi - (hi - lo) * gHi[lead] / (gHi[lead] - alpha * gAtLo[lead]);
    // Keep the trial point off the ends of the bracket.
    const double span = std::abs(hi - lo);
    const double fraction = span / ttol > 5.0 ? 0.1 : 0.5 / (span / ttol);
    if (std::abs(mid - lo) < 0.5 * ttol) mid = lo + fraction * (hi - lo);
    if (std::abs(hi - mid) < 0.5 * ttol) mid = hi - fraction * (hi - lo);
    rootsOnInterpolant(mid, gMid);
    previousSide = side;
    bool left = false;
    for (std::size_t i = 0; i < m && !left; ++i) left = crossed(i, gAtLo, gMid);
    if (left) {
      // A root in (lo, mid].
      hi = mid;
      gHi = gMid;
      side = 1;
      lead = leading();
    } else {
      lo = mid;
      gAtLo = gMid;
      side = 2;
    }
  }
  // The root is reported at hi, where the functions have crossed (or reached zero).
  for (std::size_t i = 0; i < m; ++i) {
    rootsFound[i] = crossed(i, gAtLo, gHi) ? (gHi[i] > gAtLo[i] ? 1 : -1) : 0;
  }
  rootPending = true;
  rootTime = hi;
  checkedTo = hi;
  gLo = gHi;
  // A function exactly at zero at the root takes part again once it moves off zero.
  for (std::size_t i = 0; i < m; ++i) rootActive[i] = rootActive[i] && gLo[i] != 0.0;
}

bool IdaSolver::advanceTo(double tout) { return advanceTo(tout, tout); }

const std::vector<int>& IdaSolver::rootsFound() const { return impl_->rootsFound; }

bool IdaSolver::advanceTo(double tout, double stopTime) {
  Impl& s = *impl_;
  if (!std::isfinite(tout)) throw std::invalid_argument("advanceTo: tout is not finite");
  if (tout == s.t) return false;
  const double dir = tout > s.t ? 1.0 : -1.0;
  if (s.direction != 0.0 && dir != s.direction) {
    throw std::invalid_argument("advanceTo: tout = " + timeText(tout) +
                                " is behind the current time " + timeText(s.t));
  }
  s.direction = dir;
  s.beginCall(tout);
  // The stop time keeps IDA from stepping past it (the end, or the next event); between
  // outputs IDA steps freely and interpolates at tout.
  if ((stopTime - tout) * dir < 0.0)
    throw std::invalid_argument("advanceTo: the stop time is before tout");
  if (stopTime != s.stopTime) {
    const int stopFlag = IDASetStopTime(s.mem.get(), stopTime);
    if (stopFlag < 0) s.fail(stopFlag, s.t, false);
    s.stopTime = stopTime;
  }
  // Single steps until the steps searched for roots reach tout (IDA's normal mode would search
  // and interpolate again at every output time, three interpolations and two root-function
  // evaluations per output; rows between steps then cost one interpolation).
  long steps = 0;
  if (s.numRoots > 0 && s.gLoStale) s.startRootSearch();
  // The rest of the last step beyond a root returned before is searched first, on its
  // interpolant (the event may have changed the root functions: g at its end is evaluated again).
  if (s.numRoots > 0 && !s.rootPending && (s.stepEnd - s.checkedTo) * dir > 0.0) {
    s.rootsOnInterpolant(s.stepEnd, s.gEnd);
    s.searchRoots();
  }
  while (!s.rootPending && (tout - s.checkedTo) * dir > 0.0) {
    if (steps == s.options.maxSteps) {
      s.lastIdaMessage = "At t = " + timeText(s.checkedTo) + ", " + std::to_string(steps) +
                         " steps taken before reaching tout.";
      s.t = s.checkedTo;
      s.fail(IDA_TOO_MUCH_WORK, s.t, false);
    }
    realtype tret = s.checkedTo;
    s.ypStale = false;
    const int flag = IDASolve(s.mem.get(), tout, &tret, s.yy.get(), s.yp.get(), IDA_ONE_STEP);
    s.rethrowCallbackError();
    if (flag < 0) {
      s.t = tret;
      s.fail(flag, tret, false);
    }
    ++steps;
    if (s.measureFirstStep) s.learnFromFirstStep();
    if (s.numRoots > 0) {
      // IDA returned y and y' at the step's end tret: the root functions there.
      s.system.roots(tret, N_VGetArrayPointer(s.yy.get()), N_VGetArrayPointer(s.yp.get()),
                     s.gEnd.data());
      s.stepEnd = tret;
      s.searchRoots();
    } else {
      s.checkedTo = tret;
    }
  }
  // A root at or before tout stops the integration early: the caller handles the event at time().
  if (s.rootPending && (s.rootTime - tout) * dir <= 0.0) {
    s.rootPending = false;
    s.t = s.rootTime;
    s.interpolate(s.rootTime);
    if ((s.options.errorTest == ErrorTest::States)) s.projectAlgebraic(s.rootTime);
    return true;
  }
  s.interpolate(tout);
  s.t = tout;
  if ((s.options.errorTest == ErrorTest::States) && s.options.projectOutputs) {
    s.projectAlgebraic(tout);
  }
  // IDA forgets a stop time once reached.
  if (tout == stopTime) s.stopTime = std::numeric_limits<double>::quiet_NaN();
  return false;
}

// The local error (IDA's weighted norm) a Learned restart's first step aims at: far inside the
// test (1): the first steps at order 1 err the same way at every sample, so their errors add
// up over the samples instead of averaging out (docs/architecture.md, Events).
constexpr double kRestartErrorTarget = 0.01;
// Bounds of the change of the learned first step from one restart to the next.
constexpr double kRestartStepGrowth = 2.0;
constexpr double kRestartStepShrink = 0.25;

void IdaSolver::Impl::learnFromFirstStep() {
  measureFirstStep = false;
  double h = 0.0;
  if (IDAGetLastStep(mem.get(), &h) != IDA_SUCCESS || !(std::abs(h) > 0.0)) return;
  // The first step's local error estimate in IDA's weighted norm (the algebraic unknowns left
  // out when they are out of the test; the weights then carry the sqrt(n / states) factor).
  if (!firstStepErrors) firstStepErrors.reset(N_VClone(yy.get()));
  if (!firstStepWeights) firstStepWeights.reset(N_VClone(yy.get()));
  N_Vector errors = firstStepErrors.get(), weights = firstStepWeights.get();
  if (errors == nullptr || weights == nullptr) return;
  if (IDAGetEstLocalErrors(mem.get(), errors) != IDA_SUCCESS) return;
  if (IDAGetErrWeights(mem.get(), weights) != IDA_SUCCESS) return;
  const double norm = (options.errorTest == ErrorTest::States)
                          ? N_VWrmsNormMask(errors, weights, id.get())
                          : N_VWrmsNorm(errors, weights);
  if (!std::isfinite(norm)) return;
  // Order 1: the local error grows with h^2.
  const double ratio = norm > 0.0 ? std::sqrt(kRestartErrorTarget / norm) : kRestartStepGrowth;
  learnedStep = std::abs(h) * std::clamp(ratio, kRestartStepShrink, kRestartStepGrowth);
}

void IdaSolver::reinit(double t, std::span<const double> y, std::span<const double> yp,
                       RestartStep firstStep) {
  Impl& s = *impl_;
  if (static_cast<int>(y.size()) != s.n || static_cast<int>(yp.size()) != s.n) {
    throw std::invalid_argument("reinit: y and yp need one entry per unknown");
  }
  // IDAReInit resets IDA's counters: keep the totals so far.
  const IdaStats current = s.currentStats();
  s.before.steps += current.steps;
  s.before.residualEvals += current.residualEvals;
  s.before.jacobianEvals += current.jacobianEvals;
  s.before.nonlinIters += current.nonlinIters;
  s.before.nonlinConvFails += current.nonlinConvFails;
  s.before.errTestFails += current.errTestFails;
  if (current.steps > 0) {
    s.before.lastOrder = current.lastOrder;
    s.before.lastStep = current.lastStep;
  }
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(s.yy.get()));
  std::copy(yp.begin(), yp.end(), N_VGetArrayPointer(s.yp.get()));
  s.t = t;
  s.checkedTo = t;
  s.rootPending = false;
  s.gLoStale = true;
  s.ypStale = false;
  s.stopTime = std::numeric_limits<double>::quiet_NaN();
  s.beginCall(t);
  s.checkSetup(IDAReInit(s.mem.get(), t, s.yy.get(), s.yp.get()), "IDAReInit");
  // IDA keeps an initial step across re-initialisations: set it (or IDA's estimate) each time.
  const bool learned = firstStep == RestartStep::Learned && s.learnedStep > 0.0;
  s.checkSetup(
      IDASetInitStep(s.mem.get(), learned ? s.learnedStep * s.direction : s.options.initialStep),
      "IDASetInitStep");
  s.measureFirstStep = firstStep == RestartStep::Learned;
  if (learned) ++s.learnedRestarts;
  // Which unknowns are differential may have changed (dynamic state selection).
  s.setDifferential();
  s.checkSetup(IDASetId(s.mem.get(), s.id.get()), "IDASetId");
  // The states or the equations may have changed: the projection's matrix is re-evaluated.
  s.projectionFactored = false;
}

double IdaSolver::time() const { return impl_->t; }

std::span<const double> IdaSolver::y() const {
  return {N_VGetArrayPointer(impl_->yy.get()), static_cast<std::size_t>(impl_->n)};
}

std::span<const double> IdaSolver::yp() const {
  impl_->ensureYp();
  return {N_VGetArrayPointer(impl_->yp.get()), static_cast<std::size_t>(impl_->n)};
}

IdaStats IdaSolver::stats() const {
  const IdaStats current = impl_->currentStats();
  IdaStats total = impl_->before;
  total.steps += current.steps;
  total.residualEvals += current.residualEvals;
  total.jacobianEvals += current.jacobianEvals;
  total.nonlinIters += current.nonlinIters;
  total.nonlinConvFails += current.nonlinConvFails;
  total.errTestFails += current.errTestFails;
  total.outputProjections = impl_->projections;
  total.luFactorizations = impl_->luFactorizations;
  total.learnedRestarts = impl_->learnedRestarts;
  if (current.steps > 0) {
    total.lastOrder = current.lastOrder;
    total.lastStep = current.lastStep;
  }
  return total;
}

const std::vector<std::string>& IdaSolver::warnings() const { return impl_->warnings; }

bool IdaSolver::usesOptimizedVectorKernels() const {
  return usesOptimizedSerialKernels(impl_->yy.get());
}

JacobianCheck checkJacobian(DaeSystem& system, double t, std::span<const double> y,
                            std::span<const double> yp, double cj) {
  const int n = system.size();
  if (static_cast<int>(y.size()) != n || static_cast<int>(yp.size()) != n) {
    throw std::invalid_argument("checkJacobian: y and yp need one entry per unknown");
  }
  const SparsePattern& p = system.jacobianPattern();
  validatePattern(p, n);
  std::vector<double> values(std::max(p.nonZeros(), 1));
  system.jacobian(t, y.data(), yp.data(), cj, values.data());

  std::vector<double> yv(y.begin(), y.end());
  std::vector<double> ypv(yp.begin(), yp.end());
  std::vector<double> plus(n), minus(n), fd(n), forward(n), backward(n), base(n), analytic(n),
      err(n);
  system.residual(t, yv.data(), ypv.data(), base.data());
  // Size of each residual's terms: its value and its entries of dF/dy times the unknowns' scale.
  // A central difference at step cbrt(eps) N cannot resolve an entry below its rounding floor,
  // about eps^(2/3) R/N (4e-11 R/N); entries are therefore also counted relative to
  // kRowShare R/N, which keeps a 1e-5 tolerance 25 times above that floor. (A residual of
  // specific enthalpies, R = 3e5 J/kg, differentiated by a flow, N = 1e-3 kg/s, has a floor near
  // 1e-2: more than the whole of small entries such as 1e-4.)
  constexpr double kRowShare = 1e-4;
  std::vector<double> rowSize(n), values0(values.size());
  for (int i = 0; i < n; ++i) rowSize[i] = std::abs(base[i]);
  system.jacobian(t, y.data(), yp.data(), 0.0, values0.data());
  for (int j = 0; j < n; ++j) {
    const double unknownSize = std::max(system.nominal(j), std::abs(y[j]));
    for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) {
      rowSize[p.rowIdx[k]] = std::max(rowSize[p.rowIdx[k]], std::abs(values0[k]) * unknownSize);
    }
  }
  // Central differences with a step balancing truncation and rounding.
  const double rel = std::cbrt(std::numeric_limits<double>::epsilon());
  // Discrepancy above which a column's differences are retried with other steps.
  constexpr double kRefineAbove = 1e-7;
  // d(residual)/dv for the j-th entry of v (y or yp), scaled, added to fd.
  const auto difference = [&](std::vector<double>& v, int j, double scale, double factor = 1.0) {
    const double v0 = v[j];
    // The step follows the unknown's scale (its nominal value), so small flows get small steps.
    const double h = factor * rel * std::max(system.nominal(j), std::abs(v0));
    v[j] = v0 + h;
    const double up = v[j];
    system.residual(t, yv.data(), ypv.data(), plus.data());
    v[j] = v0 - h;
    const double down = v[j];
    system.residual(t, yv.data(), ypv.data(), minus.data());
    v[j] = v0;
    for (int i = 0; i < n; ++i) {
      fd[i] += scale * (plus[i] - minus[i]) / (up - down);
      forward[i] += scale * (plus[i] - base[i]) / (up - v0);
      backward[i] += scale * (base[i] - minus[i]) / (v0 - down);
    }
  };

  JacobianCheck result;
  for (int j = 0; j < n; ++j) {
    std::fill(fd.begin(), fd.end(), 0.0);
    std::fill(forward.begin(), forward.end(), 0.0);
    std::fill(backward.begin(), backward.end(), 0.0);
    difference(yv, j, 1.0);
    if (cj != 0.0) difference(ypv, j, cj);
    std::fill(analytic.begin(), analytic.end(), 0.0);
    for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) analytic[p.rowIdx[k]] += values[k];
    const double unknownScale = std::max(system.nominal(j), std::abs(y[j]));
    const auto scaleOf = [&](int i) {
      return std::max(
          {1.0, std::abs(analytic[i]), std::abs(fd[i]), kRowShare * rowSize[i] / unknownScale});
    };
    for (int i = 0; i < n; ++i) {
      const double scale = scaleOf(i);
      // At a kink (a flow reversing exactly here) the analytic derivative is one of the
      // one-sided ones, and the central difference their mean: accept the closest.
      err[i] = std::min({std::abs(analytic[i] - fd[i]), std::abs(analytic[i] - forward[i]),
                         std::abs(analytic[i] - backward[i])}) /
               scale;
    }
    // One step cannot resolve every entry: a residual whose terms are large against the
    // unknown's nominal (specific enthalpies of 3e5 J/kg against flows of 1e-3 kg/s) drowns
    // in rounding, and one curved on a scale far below the nominal (a flow regularised over
    // 1e-7 kg/s) in truncation. Where the step above misses, central differences with smaller
    // and larger steps are tried as well, and the closest counts.
    if (*std::max_element(err.begin(), err.end()) > kRefineAbove) {
      const std::vector<double> fdDefault = fd;
      for (double factor : {1e-2, 1e-1, 1e1, 1e2, 1e3}) {
        std::fill(fd.begin(), fd.end(), 0.0);
        difference(yv, j, 1.0, factor);
        if (cj != 0.0) difference(ypv, j, cj, factor);
        for (int i = 0; i < n; ++i)
          err[i] = std::min(err[i], std::abs(analytic[i] - fd[i]) / scaleOf(i));
      }
      fd = fdDefault;
    }
    for (int i = 0; i < n; ++i) {
      if (std::isnan(err[i])) err[i] = std::numeric_limits<double>::infinity();
      if (err[i] > result.maxError || result.row < 0) {
        result = JacobianCheck{err[i], i, j, analytic[i], fd[i]};
      }
    }
  }
  return result;
}

double maxJacobianError(DaeSystem& system, double t, std::span<const double> y,
                        std::span<const double> yp, double cj) {
  return checkJacobian(system, t, y, yp, cj).maxError;
}

}  // namespace pneumo::sim
