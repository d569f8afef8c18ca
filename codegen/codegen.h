// Code generation: from a compiled model, a self-contained folder of
// readable C++ that runs the model at a fixed step (a SIL executable and a
// real-time loop), optionally packaged as an FMI 2.0 co-simulation FMU.
//
// The generated code needs the runtime headers (copied into the folder) and
// a C++20 compiler only: never the engine, SUNDIALS or Ipopt.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/structure/compiled_model.h"

namespace pneumo::codegen {

struct Options {
  // The fixed step in seconds (default: the experiment Interval, at most 1 ms).
  std::optional<double> step;
  // C++ identifier of the model (namespace, file and target names); default:
  // the model name in lower case.
  std::string name;
  // "sdirk2" (default), "sdirk3", "bdf2" or "euler" (runtime/fixed_step.h).
  std::string scheme = "sdirk2";
  // Newton iterations per Newton system (per stage of the SDIRKs; fixed, on the Newton matrix
  // factorised once per step).
  int newtonIterations = 2;
  // Integration substeps per step() (fixed): the plant is integrated at step/substeps, the
  // sample rates stay multiples of the step.
  int substeps = 1;
  // A step in which a relation of the state that switches the equations (a slack cable, an
  // end stop) changes is taken again with the relation's value at the step's end, at most
  // this many times (0: relations act from the next step on).
  int modeRedos = 2;
  // Systems of at most this many unknowns use a dense LU with partial
  // pivoting (unless the sparse elimination needs fewer than half its
  // multiply-adds); larger ones a sparse LU with the pivot order fixed here.
  int denseThreshold = 32;
  // Also write the FMI 2.0 co-simulation wrapper and modelDescription.xml.
  bool fmu = false;
  // Controller/plant split (split.h): the plant component and the controller component of
  // the top level; empty: no split.
  std::string controller, plant;
  // The file the model came from (for comments).
  std::string sourceFile;
};

struct Result {
  std::string name;       // identifier used for files and targets
  std::string directory;  // the output folder
  double step = 0.0;
  std::vector<std::string> files;  // written, relative to directory
  // Facts worth telling the user (sample rates in steps, LU choice, ...).
  std::vector<std::string> notes;
};

// The consistent point at the start time where code generation samples the model (the
// Newton matrices whose sparse LU pivots it fixes, the projection after events): the
// initialisation's solution with the parameters' default values. Code generation does not
// initialise the model itself: its caller computes this point before it (the public API with
// the simulator's initialisation, engine/api/initial_point.h).
struct InitialPoint {
  std::vector<double> y, yp, parameters;
  // Why there is no solution (the initialisation failed); the samples are then taken at the
  // start values, and a note of the Result says so.
  std::string failure;
};

// The InitialPoint of a compiled model (generateSplit compiles its two parts itself).
using InitialPointFn = std::function<InitialPoint(const structure::CompiledModel&)>;

// Writes the generated folder, sampling the model at point. Throws lang::ModelError when the
// model cannot run at this step (a sample() interval that is not a multiple of it) or uses
// something code generation does not support, naming it.
Result generate(const structure::CompiledModel& model, const Options& options,
                const std::string& directory, const InitialPoint& point);

// Compiles the FMU's shared library with the system C++ compiler ($CXX or
// c++) and zips NAME.fmu (modelDescription.xml, binaries/linux64/NAME.so,
// sources/) in the output folder. Returns its path; throws
// std::runtime_error with the compiler's output when the build fails.
std::string packageFmu(const Result& result);

// The runtime headers as embedded in this build: (relative path, text).
const std::vector<std::pair<std::string, std::string>>& runtimeFiles();

}  // namespace pneumo::codegen
