// The SUNDIALS IDA driver: RAII ownership of the SUNDIALS objects, the C callbacks into the
// DaeSystem, stepping to output times and restarts (failure messages: ida_diagnostics.cpp).
#include "engine/sim/ida_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "engine/sim/ida_impl.h"
#include "engine/sim/klu_solve.h"
#include "engine/sim/serial_kernels.h"

namespace pneumo::sim {

namespace ida_detail {

// A time in messages: enough digits to tell close event times apart.
std::string timeText(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", t);
  return buf;
}

}  // namespace ida_detail

namespace {

// Consecutive non-finite residuals tolerated (IDA cuts the step) before giving up for good.
constexpr int kMaxConsecutiveNonFinite = 50;
// Warnings kept for warnings().
constexpr std::size_t kMaxWarnings = 100;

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
  testMask = makeVector();
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(yy.get()));
  std::copy(yp0.begin(), yp0.end(), N_VGetArrayPointer(yp.get()));
  setDifferential();
  // Without states there is nothing left to test: all unknowns are tested then.
  if (differentialCount == 0) {
    options.errorTest = ErrorTest::All;
    options.alsoTested.clear();
    setDifferential();
  }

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
  checkSetup(IDASetId(mem.get(), testMask.get()), "IDASetId");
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
  // IDA zeroes the matrix before every Jacobian call; jacobianFn writes its pattern and every
  // value anyway.
  jac->ops->zero = [](SUNMatrix) { return 0; };
  ls.reset(SUNLinSol_KLU(yy.get(), jac.get(), ctx.get()));
  if (!ls) throw SolverError("could not create the KLU linear solver", t0);
  ls->ops->setup = &Impl::kluSetupFn;
  ls->ops->initialize = &Impl::kluInitializeFn;
  if (options.optimizedVectorKernels) useDirectKluSolve(ls.get());
  // KLU's user data (for a user ordering function; COLAMD ignores it) finds the solver.
  SUNLinSol_KLUGetCommon(ls.get())->user_data = this;
  checkLsSetup(IDASetLinearSolver(mem.get(), ls.get(), jac.get()), "IDASetLinearSolver");
  checkLsSetup(IDASetJacFn(mem.get(), &Impl::jacobianFn), "IDASetJacFn");
}

int IdaSolver::Impl::residualFn(realtype tt, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto& self = *static_cast<Impl*>(user);
  try {
    // (IDA's vectors are serial: their data directly, without the library's accessor call.)
    double* r = NV_DATA_S(rr);
    self.system.residual(tt, NV_DATA_S(yy), NV_DATA_S(yp), r);
    // r - r is 0 for a finite r and NaN otherwise: one test for all before the search.
    double probe = 0.0;
    for (int i = 0; i < self.n; ++i) probe += r[i] - r[i];
    for (int i = 0; probe != 0.0 && i < self.n; ++i) {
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

// Error weights 1 / (rtol |y| + atol), those of the tested unknowns times sqrt(n / tested
// count): IDA's masked error norm still divides by all n unknowns, so without the factor
// leaving the other algebraic unknowns out would loosen the test.
int IdaSolver::Impl::weightFn(N_Vector yy, N_Vector ewt, void* user) {
  auto& self = *static_cast<Impl*>(user);
  const double* y = NV_DATA_S(yy);
  const double* idData = NV_DATA_S(self.testMask.get());
  double* w = NV_DATA_S(ewt);
  const int nd = self.testedCount;
  const double scale = nd > 0 ? std::sqrt(static_cast<double>(self.n) / nd) : 1.0;
  const double rtol = self.options.rtol, atol = self.options.atol;
  const double* atolOf =
      self.options.atolPerVariable.empty() ? nullptr : self.options.atolPerVariable.data();
  for (int i = 0; i < self.n; ++i) {
    const double a = atolOf == nullptr ? atol : atolOf[i];
    const double tol = rtol * std::abs(y[i]) + a;
    if (!(tol > 0.0)) return -1;
    w[i] = (idData[i] > 0.0 ? scale : 1.0) / tol;
  }
  return 0;
}

int IdaSolver::Impl::jacobianFn(realtype tt, realtype cj, N_Vector yy, N_Vector yp, N_Vector,
                                SUNMatrix jac, void* user, N_Vector, N_Vector, N_Vector) {
  auto& self = *static_cast<Impl*>(user);
  try {
    // The matrix starts without a pattern (and IDA would zero it before each call): copy it in.
    const SparsePattern& p = self.pattern;
    const int nnz = p.nonZeros();
    if (SUNSparseMatrix_NNZ(jac) < std::max(nnz, 1)) {
      throw std::logic_error("DaeSystem: the Jacobian pattern grew after the solver was set up");
    }
    // (Once: IDA's zeroing is a no-op, and nothing else writes the pattern.)
    if (!self.jacobianPatternSet) {
      std::copy(p.colPtr.begin(), p.colPtr.end(), SUNSparseMatrix_IndexPointers(jac));
      std::copy(p.rowIdx.begin(), p.rowIdx.begin() + nnz, SUNSparseMatrix_IndexValues(jac));
      self.jacobianPatternSet = true;
    }
    double* values = SUNSparseMatrix_Data(jac);
    if (!self.learnedSegment) {
      self.system.jacobian(tt, NV_DATA_S(yy), NV_DATA_S(yp), cj, values);
    } else if (self.usableJacobianParts()) {
      const double* a = self.jacobianDy.data();
      const double* b = self.jacobianDyp.data();
      for (int k = 0; k < nnz; ++k) values[k] = a[k] + cj * b[k];
      ++self.jacobianReuses;
    } else {
      self.evaluateJacobianParts(tt, NV_DATA_S(yy), NV_DATA_S(yp), cj, values);
    }
    double probe = 0.0;
    for (int k = 0; k < nnz; ++k) probe += values[k] - values[k];
    for (int j = 0; probe != 0.0 && j < self.n; ++j) {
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

// Steps a kept Jacobian may serve before it is evaluated afresh (as CVODE's default).
constexpr long kJacobianMaxAge = 50;

bool IdaSolver::Impl::usableJacobianParts() const {
  if (!jacobianPartsKept) return false;
  long steps = 0, convFails = 0;
  IDAGetNumSteps(mem.get(), &steps);
  IDAGetNumNonlinSolvConvFails(mem.get(), &convFails);
  // A convergence failure since the evaluation may be the kept Jacobian's fault.
  return before.steps + steps - jacobianPartsStep < kJacobianMaxAge &&
         before.nonlinConvFails + convFails == jacobianPartsConvFails;
}

void IdaSolver::Impl::evaluateJacobianParts(double tt, const double* yv, const double* ypv,
                                            double cj, double* values) {
  const int nnz = pattern.nonZeros();
  jacobianDy.resize(static_cast<std::size_t>(std::max(nnz, 1)));
  jacobianDyp.resize(jacobianDy.size());
  system.jacobian(tt, yv, ypv, 0.0, jacobianDy.data());
  system.jacobian(tt, yv, ypv, cj, values);
  // IDA's cj = alpha / h is positive.
  for (int k = 0; k < nnz; ++k) jacobianDyp[k] = (values[k] - jacobianDy[k]) / cj;
  long steps = 0, convFails = 0;
  IDAGetNumSteps(mem.get(), &steps);
  IDAGetNumNonlinSolvConvFails(mem.get(), &convFails);
  jacobianPartsStep = before.steps + steps;
  jacobianPartsConvFails = before.nonlinConvFails + convFails;
  jacobianPartsKept = true;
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

void IdaSolver::Impl::interpolate(double tt) {
  checkSetup(IDAGetDky(mem.get(), tt, 0, yy.get()), "IDAGetDky");
  ypStale = true;
  ypTime = tt;
}

void IdaSolver::Impl::setDifferential() {
  double* idData = N_VGetArrayPointer(id.get());
  double* testData = N_VGetArrayPointer(testMask.get());
  const bool extra = static_cast<int>(options.alsoTested.size()) == n;
  differentialCount = 0;
  testedCount = 0;
  for (int i = 0; i < n; ++i) {
    const bool differential = system.isDifferential(i);
    const bool tested = differential || (extra && options.alsoTested[i]);
    idData[i] = differential ? 1.0 : 0.0;
    testData[i] = tested ? 1.0 : 0.0;
    differentialCount += differential ? 1 : 0;
    testedCount += tested ? 1 : 0;
  }
}

void IdaSolver::Impl::useTrueIdInIda(bool use) {
  if (testedCount == differentialCount) return;
  checkSetup(IDASetId(mem.get(), use ? id.get() : testMask.get()), "IDASetId");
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

IdaSolver::IdaSolver(DaeSystem& system, double t0, std::span<const double> y0,
                     std::span<const double> yp0, const IdaOptions& options)
    : impl_(std::make_unique<Impl>(system, t0, y0, yp0, options)) {}

IdaSolver::~IdaSolver() = default;

void IdaSolver::calcConsistentInitialConditions(double tout1) {
  Impl& s = *impl_;
  s.beginCall(tout1);
  if (s.learnedSegment && s.consistentAfterSample()) {
    s.checkSetup(IDAReInit(s.mem.get(), s.t, s.yy.get(), s.yp.get()), "IDAReInit");
    ++s.directConsistentRestarts;
    return;
  }
  s.useTrueIdInIda(true);
  const int flag = IDACalcIC(s.mem.get(), IDA_YA_YDP_INIT, tout1);
  s.useTrueIdInIda(false);
  s.rethrowCallbackError();
  if (flag < 0) s.fail(flag, s.t, true);
  s.checkSetup(IDAGetConsistentIC(s.mem.get(), s.yy.get(), s.yp.get()), "IDAGetConsistentIC");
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
                          ? N_VWrmsNormMask(errors, weights, testMask.get())
                          : N_VWrmsNorm(errors, weights);
  if (!std::isfinite(norm)) return;
  // Order 1: the local error grows with h^2.
  const double ratio = norm > 0.0 ? std::sqrt(kRestartErrorTarget / norm) : kRestartStepGrowth;
  learnedStep = std::abs(h) * std::clamp(ratio, kRestartStepShrink, kRestartStepGrowth);
}

// IDA's bound on cj's change before a new setup (cj / cj_setup within (1 - d) / (1 + d) and
// its inverse; IDASetDeltaCjLSetup, where a negative d restores IDA's default 0.25) in segments
// after Learned restarts, where a setup costs a refactorisation only: the steps of the ramp-up
// after a sample double without a setup each (fewer steps on the knee rig, docs/PERFORMANCE.md).
constexpr double kDeltaCjLearned = 0.5;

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
  // A sample that changed only discrete inputs keeps the unknowns, the states and the
  // equations: the Jacobian's parts and the projection's factorisation serve on (ida_solver.h).
  s.learnedSegment = firstStep == RestartStep::Learned;
  if (!s.learnedSegment) s.jacobianPartsKept = false;
  if (s.learnedSegment != s.learnedDeltaCj) {
    s.checkSetup(IDASetDeltaCjLSetup(s.mem.get(), s.learnedSegment ? kDeltaCjLearned : -1.0),
                 "IDASetDeltaCjLSetup");
    s.learnedDeltaCj = s.learnedSegment;
  }
  // Which unknowns are differential may have changed (dynamic state selection).
  s.setDifferential();
  s.checkSetup(IDASetId(s.mem.get(), s.testMask.get()), "IDASetId");
  // The states or the equations may have changed: the projection's matrix is re-evaluated.
  if (!s.learnedSegment) s.projectionFactored = false;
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
  total.jacobianReuses = impl_->jacobianReuses;
  total.directConsistentRestarts = impl_->directConsistentRestarts;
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

}  // namespace pneumo::sim
