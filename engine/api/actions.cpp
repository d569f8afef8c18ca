// pneumo::Model::generateCode and Model::optimize: code generation and trajectory
// optimisation on a loaded model, with the checks `pneumo codegen` and `pneumo optimize` make
// on their options.
#include "codegen/codegen.h"
#include "codegen/output_folder.h"
#include "codegen/split.h"
#include "engine/api/initial_point.h"
#include "engine/api/model_impl.h"
#include "engine/optim/optimize.h"
#include "engine/optim/problem.h"
#include "pneumo/model.h"

namespace pneumo {

namespace {

const char* schemeName(CodegenScheme s) {
  switch (s) {
    case CodegenScheme::Sdirk3:
      return "sdirk3";
    case CodegenScheme::Bdf2:
      return "bdf2";
    case CodegenScheme::Euler:
      return "euler";
    case CodegenScheme::Sdirk2:
      break;
  }
  return "sdirk2";
}

// The last component of a folder path ("gen/knee/" gives "knee"; "" for "." and "..").
std::string folderName(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  std::size_t slash = dir.find_last_of('/');
  std::string base = slash == std::string::npos ? dir : dir.substr(slash + 1);
  return base == "." || base == ".." ? std::string() : base;
}

Table tableOf(const optim::Trajectory& t) {
  Table table;
  table.time = t.time;
  table.names = t.names;
  table.columns.assign(t.names.size(), std::vector<double>(t.time.size()));
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (std::size_t k = 0; k < t.names.size(); ++k) table.columns[k][r] = t.rows[r][k];
  }
  return table;
}

}  // namespace

std::string codegenFolderProblem(const std::string& directory, bool force) {
  return codegen::OutputFolder::problem(directory, force);
}

CodegenResult Model::generateCode(const std::string& directory,
                                  const CodegenOptions& options) const {
  if (directory.empty()) api::throwOptionError("code generation needs an output folder");
  if (options.newtonIterations < 1 || options.newtonIterations > 50) {
    api::throwOptionError("newtonIterations needs a number of iterations from 1 to 50");
  }
  if (options.substeps < 1 || options.substeps > 64)
    api::throwOptionError("substeps needs 1 to 64");
  if (options.controller.empty() != options.plant.empty()) {
    api::throwOptionError("controller and plant go together: name both components of the split");
  }
  if (!options.plant.empty() && options.fmu)
    api::throwOptionError("an FMU does not go with a controller/plant split");
  codegen::Options engine;
  engine.step = options.step;
  engine.name = options.name.empty() ? folderName(directory) : options.name;
  engine.scheme = schemeName(options.scheme);
  engine.newtonIterations = options.newtonIterations;
  engine.substeps = options.substeps;
  engine.denseThreshold = options.denseThreshold;
  engine.fmu = options.fmu;
  engine.controller = options.controller;
  engine.plant = options.plant;
  engine.sourceFile = impl_->sourcePath;
  CodegenResult out;
  try {
    // Generated beside the folder's files, moved in when complete; no file of the user's is
    // replaced.
    if (std::string problem = codegenFolderProblem(directory, options.force); !problem.empty())
      api::throwOptionError(problem);
    codegen::OutputFolder folder(directory, options.force);
    codegen::Result r = options.plant.empty()
                            ? codegen::generate(impl_->compiled, engine, folder.staging(),
                                                api::initialPointForCodegen(impl_->compiled))
                            : codegen::generateSplit(impl_->flatAsFlattened(), engine,
                                                     folder.staging(), api::initialPointForCodegen);
    std::string fmu;
    if (options.fmu) fmu = codegen::packageFmu(r);
    folder.commit();
    std::string dir = directory;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    out.name = r.name;
    out.directory = dir;
    out.step = r.step;
    out.files = r.files;
    out.notes = r.notes;
    if (options.fmu) out.fmu = dir + "/" + fmu.substr(fmu.find_last_of('/') + 1);
  } catch (...) {
    api::rethrowAsError(api::Stage::Run, impl_->compiled);
  }
  return out;
}

OptimizationResult Model::optimize(const OptimizeOptions& options) const {
  if (options.order < 0 || options.order > 5)
    api::throwOptionError("order takes 1 to 5 collocation points per interval");
  if (options.intervals < 0)
    api::throwOptionError("intervals needs a positive number of mesh intervals");
  optim::OptimizeOptions engine;
  engine.scheme = options.scheme == CollocationScheme::Radau         ? "radau"
                  : options.scheme == CollocationScheme::Trapezoidal ? "trapezoidal"
                                                                     : "";
  engine.order = options.order;
  engine.intervals = options.intervals;
  engine.guessFile = options.guessFile;
  engine.ipopt = options.ipopt;
  engine.interval = options.interval;
  engine.printLevel = options.printLevel;
  engine.meshContinuation = options.meshContinuation;
  engine.log = options.log;
  OptimizationResult out;
  try {
    optim::Problem problem = optim::buildProblem(impl_->compiled);
    // What the options leave open comes from the model's annotations, then the defaults.
    engine = optim::withModelSettings(problem, engine);
    if (!engine.interval) engine.interval = problem.settings.interval;
    out.plan.scheme =
        engine.scheme == "radau" ? CollocationScheme::Radau : CollocationScheme::Trapezoidal;
    out.plan.order = engine.order;
    out.plan.intervals = engine.intervals;
    if (options.onStart) options.onStart(out.plan);
    optim::OptimizeResult r = optim::optimize(problem, engine);
    out.objective = r.objective;
    out.status = r.status;
    out.iterations = r.iterations;
    out.finalTime = r.finalTime;
    out.freeParameters = r.freeParameters;
    out.maxCollocationDefect = r.maxCollocationDefect;
    out.maxResidual = r.maxResidual;
    out.trajectory = tableOf(r.trajectory);
    out.inputs = tableOf(r.inputs);
    out.notes = r.notes;
    out.setupMs = r.setupMs;
    out.solveMs = r.solveMs;
    out.solveCpuMs = r.solveCpuMs;
    out.functionMs = r.functionMs;
    out.coarseIterations = r.coarseIterations;
    out.coarseCpuMs = r.coarseCpuMs;
  } catch (...) {
    api::rethrowAsError(api::Stage::Run, impl_->compiled);
  }
  return out;
}

}  // namespace pneumo
