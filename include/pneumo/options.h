// pneumo's public C++ API: the options of loading, simulating, generating code and optimising,
// as small structs with enums. Every field has the default the `pneumo` command line has when
// the corresponding option is not given.
#pragma once

#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pneumo {

// Loading a model (`-L DIR`, `--model NAME`, `--strict-units`).
struct ModelOptions {
  // The class to use; empty: the last top-level model (or optimization) of the text.
  std::string modelName{};
  // Library folders searched after the bundled components/ (package Pneumo). The folder of the
  // model file is searched last (classes in files next to it, one class per file).
  std::vector<std::string> libraryPaths{};
  // Search the bundled component library (set PNEUMO_COMPONENTS to use another copy).
  bool bundledLibrary = true;
  // Inconsistent units are errors (thrown by the load) instead of warnings
  // (CheckReport::unitWarnings).
  bool strictUnits = false;
};

// Initial values (`--init`).
enum class InitMode {
  Start,   // start values with fixed = true and the initial equations
  Steady,  // der(x) = 0 for every state instead of the states' start values
};

// The unknowns IDA's local error test holds to the tolerances (`--error-test`).
enum class ErrorTest {
  Default,  // States (and an index-reduced model's dummy states and derivatives)
  States,   // the states; each output row's algebraic values are solved from them
  All,
};

// IDA's vector arithmetic (`--vector-kernels`): the same values bit for bit either way.
enum class VectorKernels { Pneumo, Sundials };

// The integrator of a simulation (`--solver`): IDA, or one of the fixed-step schemes of the
// generated code (runtime/fixed_step.h), with its steps, Newton iterations and events at step
// ends, as `pneumo codegen`'s SIL program runs them (systems of up to 32 unknowns).
enum class Solver { Ida, Sdirk2, Sdirk3, Bdf2, Euler };

// The first IDA step after a sample that changed only discrete values (`--restart`).
enum class RestartStep {
  Learned,  // sized from the first step after the previous sample
  Ida,      // IDA's own estimate
};

// A simulation (`pneumo simulate`). Every member has a default, so designated initializers
// such as {.stop = 1.0, .variables = {"tank.p"}} name only what differs.
struct SimulationOptions {
  // Time span, output interval and tolerances; unset: the model's
  // annotation(experiment(...)), else 0, 1, (stop - start) / 500 and 1e-6 (atol = rtol; atol
  // is scaled by each variable's nominal).
  std::optional<double> start{}, stop{}, interval{}, rtol{}, atol{};
  // Rows at these times (finite, increasing; the first and the last are the span, start and
  // stop are then ignored) instead of one every interval; rows at events come as always. IDA
  // only.
  std::vector<double> outputTimes{};
  // Output columns by dotted name (any flat variable, alias-eliminated ones included); empty:
  // every variable of the model, in declaration order.
  std::vector<std::string> variables{};
  // Parameter values for this run only, applied after those set with Model::setParameter
  // (`--set NAME=VALUE`). They let several threads run one model with different values.
  std::vector<std::pair<std::string, double>> parameters{};
  InitMode init = InitMode::Start;
  ErrorTest errorTest = ErrorTest::Default;
  VectorKernels vectorKernels = VectorKernels::Pneumo;
  // Use the native code built by Model::compileNative (`--compile`) when there is some; the
  // same values bit for bit. Without it (or when the build failed) the tapes are interpreted.
  bool native = true;
  Solver solver = Solver::Ida;
  // The fixed step of the fixed-step solvers in seconds (`--step`); unset: the output
  // interval, at most 1 ms. IDA ignores it.
  std::optional<double> step{};
  RestartStep restart = RestartStep::Learned;
  // When set, the run reads this flag before every output step and in every residual
  // evaluation, and stops when it is not zero (a signal handler sets it to the signal's
  // number): simulate then throws pneumo::Error (ErrorKind::Stopped, time() where it stopped),
  // after the rows computed until then.
  const volatile std::sig_atomic_t* interrupt = nullptr;
};

// `pneumo check` (Model::check): the initialisation problem and the parameter values checked.
struct CheckOptions {
  InitMode init = InitMode::Start;
  // Parameter values for this check only, after those of Model::setParameter (`--set`).
  std::vector<std::pair<std::string, double>> parameters{};
};

// Fixed-step integration scheme of generated code (`--scheme`, runtime/fixed_step.h).
enum class CodegenScheme { Sdirk2, Sdirk3, Bdf2, Euler };

// Code generation (`pneumo codegen`).
struct CodegenOptions {
  // The fixed step in seconds; unset: the experiment Interval, at most 1 ms.
  std::optional<double> step{};
  // C++ identifier of the model (namespace, file and target names); empty: the name of the
  // output folder, else the model name in lower case.
  std::string name{};
  CodegenScheme scheme = CodegenScheme::Sdirk2;
  // Newton iterations per Newton system, 1 to 50 (`--newton`).
  int newtonIterations = 2;
  // Integration substeps per step, 1 to 64 (`--substeps`).
  int substeps = 1;
  // Systems of at most this many unknowns use a dense LU (`--dense-max`).
  int denseThreshold = 32;
  // Also write the FMI 2.0 co-simulation wrapper and package NAME.fmu (`--fmu`; needs a C++
  // compiler).
  bool fmu = false;
  // Controller/plant split: both component names, or neither (`--controller`, `--plant`).
  std::string controller{}, plant{};
  // The code is generated beside the folder's files and moved in when complete; the folder's
  // pneumo-manifest.txt lists what pneumo wrote, and a later generation replaces only those
  // files. A folder with other files and no manifest is refused unless force (`--force`).
  bool force = false;
};

// Collocation scheme of an optimisation (`pneumo optimize --scheme`).
enum class CollocationScheme {
  Default,  // the model's annotation(__pneumo(scheme = ...)), else Radau
  Radau,
  Trapezoidal,
};

// The collocation an optimisation uses, once the model's annotations and the defaults have
// filled in what OptimizeOptions left open.
struct CollocationPlan {
  CollocationScheme scheme = CollocationScheme::Radau;
  int order = 3;  // Radau points per interval
  int intervals = 50;
};

// Trajectory optimisation of an optimization class (`pneumo optimize`).
struct OptimizeOptions {
  CollocationScheme scheme = CollocationScheme::Default;
  // Radau points per interval (1 to 5) and mesh intervals; 0: the model's annotation, else 3
  // and 50.
  int order = 0;
  int intervals = 0;
  // A CSV table (time, names...) with a starting trajectory; empty: a simulation with the
  // inputs at their start values.
  std::string guessFile{};
  // Start a fine mesh from the solution on a coarse one (off: `--no-continuation`).
  bool meshContinuation = true;
  // Ipopt options by name (`--ipopt NAME=VALUE`).
  std::vector<std::pair<std::string, std::string>> ipopt{};
  // Output interval of the trajectory; unset: the model's experiment Interval, else the
  // collocation points.
  std::optional<double> interval{};
  // Ipopt's print_level: 0 (the default here) prints nothing; the command line uses 5.
  int printLevel = 0;
  // Called with pneumo's lines about the problem (its size, the guess) when set.
  std::function<void(const std::string&)> log{};
  // Called once the problem is built and its collocation known, before Ipopt starts.
  std::function<void(const CollocationPlan&)> onStart{};
};

}  // namespace pneumo
