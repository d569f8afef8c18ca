// The SUNDIALS IDA driver: integrates a DaeSystem with IDA and the KLU sparse direct solver.
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/sim/dae_system.h"

namespace pneumo::sim {

// Settings of one IDA integration.
// Which unknowns IDA's local error test covers (SimulationOptions::errorTest, --error-test).
enum class ErrorTest { All, States };

struct IdaOptions {
  // Relative tolerance of the local error test.
  double rtol = 1e-6;
  // Scalar absolute tolerance, used when atolPerVariable is empty.
  double atol = 1e-8;
  // One absolute tolerance per unknown (the compiler passes atol * nominal); overrides atol.
  std::vector<double> atolPerVariable;
  // Largest step size; 0 means no limit.
  double maxStep = 0.0;
  // First step size; 0 lets IDA choose.
  double initialStep = 0.0;
  // Most internal steps between two outputs (advanceTo() counts IDA's single steps).
  long maxSteps = 100000;
  // The unknowns the local error test holds to the tolerances (--error-test): All, or the
  // States, the algebraic unknowns left out (IDASetSuppressAlg). The states'
  // error weights are then multiplied by sqrt(n / states), since IDA's masked norm still
  // divides by all n unknowns, so that the states are tested as in an ODE of the states alone;
  // and at interpolated times (outputs, roots) advanceTo() solves F = 0 for the algebraic y and
  // the states' y' with the states held (Newton, KLU factorisation kept between calls), so that
  // y() and yp() are consistent there. Ignored when the system has no differential unknowns.
  ErrorTest errorTest = ErrorTest::All;
  // With ErrorTest::States: algebraic unknowns the test covers all the same (one entry per
  // unknown, or empty for none): an index-reduced model's dummy states and dummy derivatives,
  // which carry the motion of its constrained coordinates. They count as states in the
  // sqrt(n / tested) factor and in IDA's masked norm, never in IDACalcIC's choice of unknowns.
  std::vector<bool> alsoTested;
  // With ErrorTest::States: solve at interpolated output times too (false when
  // nothing read there depends on the algebraic unknowns or y'); roots are always solved.
  bool projectOutputs = true;
  // Vector arithmetic by the optimised kernels of serial_kernels.h (the same results bit for
  // bit as SUNDIALS' serial vector, which Debian builds without optimisation); false keeps
  // the library's own (simulate --vector-kernels sundials). With it, KLU's solves run on
  // klu_solve.h's one-right-hand-side code (the same results bit for bit) too.
  bool optimizedVectorKernels = true;
};

// Cumulative solver counters since construction (re-initialisations do not reset them).
struct IdaStats {
  long steps = 0;
  long residualEvals = 0;
  long jacobianEvals = 0;
  long nonlinIters = 0;
  long nonlinConvFails = 0;
  long errTestFails = 0;
  // KLU factorizations from scratch (ordering analysed, pivots chosen); every other setup
  // refactors with the pivot order kept from the last one, across restarts too.
  long luFactorizations = 0;
  // Interpolated times at which the algebraic unknowns were solved (projectOutputs).
  long outputProjections = 0;
  // Method order and step size of the last successful step.
  int lastOrder = 0;
  double lastStep = 0.0;
  // Restarts whose first step came from an earlier restart (IdaSolver::RestartStep::Learned).
  long learnedRestarts = 0;
  // Of jacobianEvals, those combined from the kept dF/dy and dF/dy' for a new cj without
  // evaluating the Jacobian (after Learned restarts; IdaSolver::reinit).
  long jacobianReuses = 0;
  // Learned restarts made consistent by Newton on F = 0 with the kept factorisation instead
  // of IDACalcIC (calcConsistentInitialConditions).
  long directConsistentRestarts = 0;
};

// A solver failure with a message a user can act on: time reached, IDA's flag and text, the
// unknowns with the largest local errors where relevant, and a likely cause in plain words.
class SolverError : public std::runtime_error {
 public:
  SolverError(std::string msg, double time, std::vector<int> stalledUnknowns = {});
  // Simulation time at which the failure happened.
  double time() const { return time_; }
  // When IDA's Newton iteration or error test kept failing as its step size collapsed
  // (IDA_CONV_FAIL, IDA_ERR_FAIL) during the integration: the unknowns, largest weighted local
  // error first (all of them, also those with a zero estimate); empty for other failures.
  const std::vector<int>& stalledUnknowns() const { return stalled_; }

 private:
  double time_;
  std::vector<int> stalled_;
};

// One IDA integration of a DaeSystem using the KLU sparse direct linear solver (RAII: owns the
// SUNDIALS context, vectors, matrix, linear solver and IDA memory; every return code is checked).
// Nothing from SUNDIALS is printed: IDA's messages end up in SolverError texts or warnings().
// Exceptions thrown by the DaeSystem callbacks are propagated unchanged out of the call that
// triggered them. The system must outlive the solver.
class IdaSolver {
 public:
  // Sets up IDA at t0 with initial values y0, yp0 (both of system.size() entries, which must be
  // positive). Throws std::invalid_argument for inconsistent sizes, SolverError if IDA refuses.
  IdaSolver(DaeSystem& system, double t0, std::span<const double> y0, std::span<const double> yp0,
            const IdaOptions& options);
  ~IdaSolver();
  IdaSolver(const IdaSolver&) = delete;
  IdaSolver& operator=(const IdaSolver&) = delete;
  IdaSolver(IdaSolver&&) = delete;
  IdaSolver& operator=(IdaSolver&&) = delete;

  // Makes the algebraic y and all y' consistent at the current time, keeping the differential y
  // (IDACalcIC with IDA_YA_YDP_INIT). tout1 is the first output time (gives direction and scale).
  // Call after construction or reinit() and before advanceTo(). Throws SolverError on failure.
  void calcConsistentInitialConditions(double tout1);

  // Integrates to exactly tout without ever stepping past it (IDA's stop time is set to tout);
  // afterwards time() == tout. tout equal to time() does nothing; tout behind time() throws
  // std::invalid_argument. Throws SolverError when IDA fails.
  // Returns true when a root function crossed zero first: time() is then the root.
  bool advanceTo(double tout);
  // Integrate to tout without stepping past stopTime (>= tout): IDA takes single steps
  // (IDA_ONE_STEP), possibly beyond tout, and y is interpolated at tout (y' only when yp() is
  // read), which is much cheaper when outputs are dense. A root found in a step that ends
  // beyond tout is returned by the call whose tout reaches it. Roots are searched on y(tn)
  // after each step, then on the step's interpolant (Illinois, IDA's tolerance).
  bool advanceTo(double tout, double stopTime);
  // After advanceTo returned true: per root function, +1 (rising), -1 (falling) or 0.
  const std::vector<int>& rootsFound() const;

  // How the first step after reinit() is sized: by IDA's estimate (0.001 of the distance to
  // the next output, at most 0.5 / ||y'||), or from the first step after the last Learned
  // restart (its size scaled by sqrt(kRestartErrorTarget / its local error), at most 2x and at
  // least 1/4 of it; IDA's estimate at the first such restart). A sampled controller restarts
  // the integration every period with the same kind of jump, so the first steps of successive
  // samples are alike; the local error test still decides every step.
  enum class RestartStep { Estimate, Learned };

  // Restarts the integration at t with new y and y' after a discontinuity (IDAReInit), and
  // re-reads which unknowns are differential; call calcConsistentInitialConditions()
  // afterwards if they may be inconsistent.
  // A Learned restart (a sample that changed only discrete inputs: the same unknowns, states
  // and equations) keeps what the restart need not throw away. The Jacobian's parts dF/dy and
  // dF/dy': each setup until the next other restart combines dF/dy + cj dF/dy' for its cj
  // without evaluating the Jacobian, which is evaluated afresh when kJacobianMaxAge steps old
  // and after a Newton convergence failure (IDA itself keeps a Jacobian while y moves, as
  // long as cj stays within its bounds; these are kDeltaCjLearned instead of IDA's 0.25 in
  // such a segment). And the projection's factorisation, with which
  // calcConsistentInitialConditions() solves F = 0 for the algebraic y and the states' y'
  // directly by Newton's method (IDACalcIC when that does not converge).
  void reinit(double t, std::span<const double> y, std::span<const double> yp,
              RestartStep firstStep = RestartStep::Estimate);

  // Current time and solution; the spans stay valid for the solver's lifetime.
  double time() const;
  std::span<const double> y() const;
  std::span<const double> yp() const;

  // Counters, cumulative over re-initialisations.
  IdaStats stats() const;

  // IDA warnings received so far (at most the first 100), e.g. "t + h = t on the next step".
  const std::vector<std::string>& warnings() const;

  // Whether IDA's vectors run on pneumo's kernels (IdaOptions::optimizedVectorKernels).
  bool usesOptimizedVectorKernels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pneumo::sim
