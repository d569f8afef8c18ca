// pneumo's public C++ API: a loaded, compiled model and what can be done with it.
//
//   pneumo::Model m = pneumo::Model::fromFile("examples/tank/TankDischarge.mo");
//   m.setParameter("tank.V", 2e-4);
//   pneumo::SimulationResult r = m.simulate({.stop = 1.0, .variables = {"tank.p"}});
//   const std::vector<double>& p = r.table.column("tank.p");
//
// Ownership: a Model owns everything it was built from (the source text, the flat model, the
// compiled tapes, native code); results are plain values owned by the caller. A Model is
// movable, not copyable.
//
// Thread safety (true of this implementation): the const calls (simulate, parameters,
// parameter, variables, check, flatText, generateCode, optimize) may run on one Model from
// several threads at once: each run keeps its solver memory, work arrays and parameter values
// to itself and only reads the compiled model. Per-run parameter values go in
// SimulationOptions::parameters. The non-const calls (setParameter, resetParameters,
// compileNative, buildNative, linearize) must not overlap any other call on the same Model.
// Different Models are independent.
//
// Every call throws pneumo::Error (errors.h) on failure, and nothing else (but an exception
// thrown by a callback of simulate passes through as it is).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pneumo/errors.h"
#include "pneumo/flat_model.h"
#include "pneumo/options.h"
#include "pneumo/report.h"
#include "pneumo/simulation.h"

namespace pneumo {

// What code generation wrote.
struct CodegenResult {
  std::string name;                // the identifier used for files and targets
  std::string directory;           // the output folder
  double step = 0;                 // the fixed step used
  std::vector<std::string> files;  // written, relative to directory
  std::vector<std::string> notes;  // what the user should know (sample rates in steps, ...)
  std::string fmu;                 // the FMU's path (CodegenOptions::fmu), else empty
};

// Why directory cannot take generated code ("" when it can): not a folder, or a folder with
// files but without pneumo's manifest (unless force). Model::generateCode refuses the same.
std::string codegenFolderProblem(const std::string& directory, bool force = false);

// What Model::buildNative did.
struct NativeBuild {
  bool built = false;      // native code is there for later runs
  bool fromCache = false;  // found in the cache, not compiled now
  std::string library;     // the shared library loaded
  double buildMs = 0;      // the compiler's time (0 from the cache)
  std::string cacheNote;   // what the user should know about the cache, else empty
  std::string failure;     // why there is no native code (built false)
};

// The solution of an optimisation.
struct OptimizationResult {
  double objective = 0;
  std::string status;  // Ipopt's outcome in words
  int iterations = 0;
  double finalTime = 0;
  // The free parameters' optimal values.
  std::vector<std::pair<std::string, double>> freeParameters;
  // Largest |collocation equation| and |DAE residual| at the solution.
  double maxCollocationDefect = 0, maxResidual = 0;
  Table trajectory;  // states, algebraics and inputs
  Table inputs;      // the inputs alone, on the collocation points
  std::vector<std::string> notes;
  // The collocation used, and the time spent: building the problem, solving (wall and CPU
  // time, of which functionMs in the model's functions), and the coarse solve that started a
  // fine mesh (its iterations and CPU time; 0 without one).
  CollocationPlan plan;
  double setupMs = 0, solveMs = 0, solveCpuMs = 0, functionMs = 0;
  int coarseIterations = 0;
  double coarseCpuMs = 0;
};

struct LinearModel;
struct LinearizeOptions;

class Model {
 public:
  // Parses, flattens and compiles (balance, index reduction, BLT, tearing, symbolic Jacobian)
  // a model file, as `pneumo check FILE` does before it reports.
  static Model fromFile(const std::string& path, const ModelOptions& options = {});
  // The same for model text held in memory; fileName names it in errors (and is the folder
  // that relative library paths and table files are resolved from).
  static Model fromString(const std::string& text, const std::string& fileName = "model.mo",
                          const ModelOptions& options = {});
  // Compiles a flat model (its options' strictUnits: unit issues are errors).
  static Model fromFlat(FlatModel flat, const ModelOptions& options = {});

  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  // The model's class name.
  const std::string& name() const;
  // The flat model as Modelica-like text (`pneumo flatten`).
  std::string flatText() const;

  // Every parameter with its current value, unit and description, in declaration order
  // (not the selection coefficients index reduction adds).
  std::vector<ParameterInfo> parameters() const;
  // One parameter's current value; throws (ErrorKind::Parameter) for an unknown name.
  double parameter(const std::string& name) const;
  // Sets a parameter for every later run, without recompiling; checked at once (a name that
  // is not a settable parameter, a value outside its min/max, a NaN: ErrorKind::Parameter).
  void setParameter(const std::string& name, double value);
  // Back to the values in the model text.
  void resetParameters();

  // Every flat variable (the possible output columns), in declaration order.
  std::vector<VariableInfo> variables() const;

  // What `pneumo check` prints, as data; also checks the parameter values and the
  // initialisation problem's structure (throws as `pneumo check` fails).
  CheckReport check(InitMode init = InitMode::Start) const;
  CheckReport check(const CheckOptions& options) const;

  // Compiles the residual, Jacobian and root functions to native code with the system C++
  // compiler ($CXX, else c++), cached as for `simulate --compile`; later runs with
  // SimulationOptions::native use it (the same values bit for bit). Returns false, with the
  // reason in *why when given, when there is no compiler or the build fails (runs then
  // interpret the tapes).
  bool compileNative(std::string* why = nullptr);
  // The same, with what the build did (whether it came from the cache, the library, the time).
  NativeBuild buildNative();

  // Simulates and keeps every row in memory: the same values, bit for bit, as the CSV of
  // `pneumo simulate` with the same options.
  SimulationResult simulate(const SimulationOptions& options = {}) const;
  // Simulates and hands each row to onRow as it is computed (nothing kept).
  RunStats simulate(const SimulationOptions& options, const RowCallback& onRow,
                    const ColumnsCallback& onColumns = {}) const;

  // Writes fixed-step C++ for the model into directory (`pneumo codegen -o DIR`), created when
  // absent; see CodegenOptions::force for a folder that holds other files.
  CodegenResult generateCode(const std::string& directory,
                             const CodegenOptions& options = {}) const;

  // Solves the model's optimization class by direct collocation and Ipopt (`pneumo optimize`).
  // The parameters set with setParameter do not apply (the problem is built from the model
  // text, as on the command line).
  OptimizationResult optimize(const OptimizeOptions& options = {}) const;

  // The linear model at an operating point (`pneumo linearize`; control.h). Not const: the
  // model's expression graph gains the partial derivatives, so it must not overlap another
  // call on this Model.
  LinearModel linearize(const LinearizeOptions& options);

  // The implementation's state (engine/api/model_impl.h; not part of the interface).
  struct Impl;

 private:
  explicit Model(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pneumo
