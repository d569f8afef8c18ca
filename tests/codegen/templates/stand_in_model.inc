// The body of the stand-in model header (included by TEMPLATE_NAME_model.h and the controller's
// and plant's): the interface of a generated NAME_model.h (here of examples/events/Thermostat.mo),
// declared in namespace PNEUMO_STAND_IN_NAMESPACE. Declarations only: the templates are compiled,
// not linked. Keep it in step with Generator::emitHeader (codegen/emit_header.cpp).
#include "runtime/fixed_step.h"
#include "runtime/linear_solve.h"

namespace PNEUMO_STAND_IN_NAMESPACE {

// Parameters of the stand-in model that can change at run time: call Model::init() (or
// Model::applyParameters() between steps) after changing them.
struct Parameters {
  // tau [s]: Thermal time constant
  double tau = 100.0;
  // T_amb [K]: Ambient temperature
  double T_amb = 288.14999999999998;
  // dT_heat [K]: Temperature rise the heater can sustain
  double dT_heat = 20.0;
  // T_low [K]: Switch-on temperature
  double T_low = 292.14999999999998;
  // T_high [K]: Switch-off temperature
  double T_high = 294.14999999999998;
};

// A parameter's dotted name and its field.
struct ParameterInfo {
  const char* name;
  double Parameters::*field;
};

// Why a model stopped.
enum class Error : int { None = 0, SampleNotMultiple, InitFailed, EventIteration, Assertion };

class Model {
 public:
  static constexpr int kNumUnknowns = 1;  // DAE unknowns
  static constexpr int kNumStates = 1;
  static constexpr int kNumVariables = 7;  // every flat variable, in variables()
  static constexpr int kNumAssertions = 0;
  static constexpr int kNumParameterSlots = 6;  // parameters, inputs, discrete
  static constexpr int kNumParameters = 5;  // fields of Parameters
  static constexpr int kNumInputs = 0;
  static constexpr int kNumOutputs = 0;
  static constexpr int kNumLogColumns = 2;  // non-parameter variables
  static constexpr int kNumRelations = 2;
  static constexpr int kNumSamples = 0;
  static constexpr int kNumConditions = 2;
  static constexpr int kNumReinits = 0;
  static constexpr int kJacobianNonZeros = 1;
  static constexpr int kInitSize = 2;
  static constexpr int kInitNonZeros = 3;
  static constexpr int kMaxEventIterations = 20;
  // State relations the equations read, and how often a step is retaken for them.
  static constexpr int kNumModeRelations = 0;
  static constexpr int kMaxModeRedos = 8;
  static constexpr int kMaxSubsteps = 64;
  static constexpr int kInitIterations = 50;
  static constexpr double kStartTime = 0.0;
  static constexpr double kStopTime = 300.0;
  static constexpr double kDefaultStep = 0.001;
  static constexpr long kOutputEvery = 500;  // steps between output rows
  static const char* const kModelName;
  static const char* const kVariableNames[7];
  static const ParameterInfo kParameters[5];
  static const int kLogColumns[2];  // variable index of each log column
  static const int kInputVariables[1];
  static const int kOutputVariables[1];
  // Parameter-bank slot of each input.
  static constexpr int kInputSlot[1] = {0};

  Parameters par;

  Model();
  // Assignment copies the whole state (time, unknowns, discrete values, the
  // integrator's history, parameters): a saved copy restores the model exactly.
  Model(const Model&) = delete;
  Model& operator=(const Model&) = default;
  // Calls f on every value of that state (each a trivially copyable object or array; the
  // LU factors and work arrays aside, each step recomputes them): the state as bytes.
  template <class F>
  void visitState(F&& f) {
    f(par), f(y_), f(yp_), f(p_), f(pre_), f(rel_), f(smp_), f(initial_), f(outputs_);
    f(when_), f(mem_), f(start_), f(vars_), f(relLiteral_), f(reinitSlot_);
    f(reinitValue_), f(numPendingReinits_), f(substeps_), f(modeRedos_), f(sampleEvery_);
    f(sampleOffset_), f(input_), f(inputSet_), f(t0_), f(t_), f(h_), f(n_), f(events_);
    f(initIterations_), f(errorIndex_), f(error_), f(terminated_), f(offGrid_), f(restartNext_);
    stepper_.visitState(f);
  }
  // Parameters, start values, initial equations and the initial event at startTime. False
  // when the step does not fit the sample rates or the initialisation fails (see error()).
  bool init(double step = kDefaultStep, double startTime = kStartTime);
  // Advances one fixed step and handles the events at its end. False when the step's Newton
  // iteration did not converge (see stats()) or the model stopped (error(), terminated()).
  bool step();
  // Advances to tEnd, at most to nextGridTime(): a tEnd short of it leaves the model between
  // two points of its fixed grid (the next step ends on the grid again; samples fall on the
  // grid only). For a caller whose steps are not whole multiples of the fixed step (an FMU).
  bool advanceTo(double tEnd);
  // The next point of the integration grid, and whether the model is on a point of the
  // caller's step grid (where step() takes a whole fixed step).
  double nextGridTime() const { return t0_ + static_cast<double>(n_ + 1) * h_; }
  bool onStepGrid() const { return !offGrid_ && n_ % substeps_ == 0; }
  // Copies par into the parameter bank and recomputes the parameters bound to others.
  void applyParameters();
  // Every flat variable at the current time (kNumVariables values); checks the assertions.
  void variables(double* values);
  // Top-level output k (by position in kOutputVariables) as of the last step() or init();
  // only the outputs are computed in step(), the other variables in variables().
  double output(int k) const { return k >= 0 && k < kNumOutputs ? outputs_[k] : 0.0; }
  // Top-level inputs, by position in kInputVariables.
  void setInput(int k, double value) {
    if (k < 0 || k >= kNumInputs) return;
    input_[k] = value;
    inputSet_[k] = true;
  }
  double input(int k) const;
  // Retakes of a step whose mode relations changed (0 to kMaxModeRedos).
  void setModeRedos(int n) {
    modeRedos_ = n < 0 ? 0 : n > kMaxModeRedos ? kMaxModeRedos : n;
  }
  double time() const { return t_; }
  long steps() const { return n_ / substeps_; }
  // The caller's step (step() advances time by it) and the integration substep.
  double stepSize() const { return h_ * substeps_; }
  double substepSize() const { return h_; }
  // Integration substeps per step() (1 to kMaxSubsteps); takes effect at init().
  void setSubsteps(int m) {
    substeps_ = m < 1 ? 1 : m > kMaxSubsteps ? kMaxSubsteps : m;
  }
  int substeps() const { return substeps_; }
  long events() const { return events_; }
  Error error() const { return error_; }
  // The failed assertion (or -1), and its message (or "").
  int errorIndex() const { return errorIndex_; }
  const char* assertionMessage() const;
  bool terminated() const { return terminated_; }
  const pneumo::rt::StepStats& stats() const { return stepper_.stats; }
  pneumo::rt::StepOptions& stepOptions() { return stepper_.options; }
  // Newton iterations of the last init().
  int initIterations() const { return initIterations_; }

  // F(t, y, y') and dF/dy + cj dF/dy' on the CSC pattern, for the integrator.
  void residual(double t, const double* y, const double* yp, double* r);
  void jacobian(double t, const double* y, const double* yp, double cj, double* values);

 private:
  bool substep();
  bool substepTo(double tEnd);
  bool explicitSubstep(double tNext, double h, bool onGrid);
  void computeVariables(double t);
  // The event helpers (inline: defined and used in the model's source only).
  inline void refreshPre();
  inline void computeOutputs();
  inline void relationValues(double t, double* out);
  inline bool updateRelations(double t, bool fresh = false);
  inline void conditions(double t, double* out);
  inline bool fireWhen(double t);
  inline bool handleEvent(bool initial, bool relationsFresh = false);
  void projectConsistent(int iterations);
  void startValues();
  void computeParameters();
  bool scheduleSamples();
  bool initialize();
  void initLoad(const double* z);
  void initGuess(double* z) const;
  void initResidual(const double* z, double* r);
  void initJacobian(const double* z, double* values);

  using StepLu = pneumo::rt::DenseLu<kNumUnknowns>;
  using ProjLu = pneumo::rt::DenseLu<kNumUnknowns>;  // the projection after events
  using InitLu = pneumo::rt::DenseLu<kInitSize>;
  // Tape banks: y, y', parameters/inputs/discrete, pre(), relations, samples.
  double y_[1] = {};
  double yp_[1] = {};
  double p_[6] = {};
  double pre_[7] = {};
  double rel_[2] = {};
  double smp_[1] = {};
  double initial_ = 0.0;
  double outputs_[1] = {};
  // When-conditions now and at the last event; start values of the unknowns.
  double when_[2] = {};
  double mem_[2] = {};
  double start_[1] = {};
  double vars_[7] = {};
  double relLiteral_[2] = {};
  // Work arrays of the consistent restart after an event.
  double res_[1] = {};
  double jac0_[1] = {};
  double jac1_[1] = {};
  // reinit() values waiting for the end of the event iteration round.
  int reinitSlot_[1] = {};
  double reinitValue_[1] = {};
  int numPendingReinits_ = 0;
  int substeps_ = 1;
  int modeRedos_ = 2;
  // Sample k is due at step n when n >= offset and (n - offset) % every == 0.
  long sampleEvery_[1] = {};
  long sampleOffset_[1] = {};
  double input_[1] = {};
  bool inputSet_[1] = {};
  double t0_ = kStartTime, t_ = kStartTime, h_ = kDefaultStep;
  long n_ = 0, events_ = 0;
  int initIterations_ = 0, errorIndex_ = -1;
  Error error_ = Error::None;
  bool terminated_ = false;
  // Between two grid points (after advanceTo), and BDF2's history from a step of another size.
  bool offGrid_ = false, restartNext_ = false;
  StepLu lu_;
  ProjLu projLu_;
  InitLu initLu_;
  pneumo::rt::FixedStepDae<kNumUnknowns, kJacobianNonZeros, StepLu> stepper_;
};

}  // namespace PNEUMO_STAND_IN_NAMESPACE
