// `pneumo optimize`: transcribe an optimization class, solve it with Ipopt,
// and return the optimal trajectory, the inputs as a table, and statistics.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/optim/problem.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::optim {

struct OptimizeOptions {
  // "radau" or "trapezoidal", Radau collocation points per interval (1..5), mesh intervals. Left
  // empty (0), each is the model's annotation(__pneumo(...)) setting, else the default.
  std::string scheme;
  int order = 0;
  int intervals = 0;
  static constexpr const char* kDefaultScheme = "radau";
  static constexpr int kDefaultOrder = 3, kDefaultIntervals = 50;
  // CSV (time, names...) with a starting trajectory; empty means a simulation with the inputs at
  // their start values.
  std::string guessFile;
  // Ipopt options, name and value as text (--ipopt name=value).
  std::vector<std::pair<std::string, std::string>> ipopt;
  // Output interval of the trajectory; unset means the collocation points (pneumo optimize takes
  // it from --interval, else from the model's annotation(experiment(Interval = ...))).
  std::optional<double> interval;
  int printLevel = 5;  // Ipopt's print_level (0 is silent)
  // Mesh continuation: without a guess file, a mesh finer than kCoarseIntervals starts from the
  // solution on kCoarseIntervals intervals.
  bool meshContinuation = true;
  static constexpr int kCoarseIntervals = 10;
  // Told the NLP's size before the solve starts (one line of text), when set.
  std::function<void(const std::string&)> log;
};

// A table with a time column.
struct Trajectory {
  std::vector<std::string> names;
  std::vector<double> time;
  std::vector<std::vector<double>> rows;
  // Column of a name, or -1.
  int column(const std::string& name) const;
  // Linear interpolation of a column at time t (held beyond the ends).
  double at(int column, double t) const;
};

struct OptimizeResult {
  double objective = 0.0;
  std::string status;  // Ipopt's outcome in words
  int iterations = 0;
  int variables = 0, constraints = 0, jacobianNonZeros = 0, hessianNonZeros = 0;
  int intervals = 0, points = 0;
  std::string scheme;  // "radau 3" or "trapezoidal"
  double finalTime = 0.0;
  std::vector<std::pair<std::string, double>> freeParameters;
  // Largest |collocation equation| and |DAE residual| at the solution (unscaled).
  double maxCollocationDefect = 0.0, maxResidual = 0.0;
  // Times in milliseconds: building the transcription and guess (wall), the solve (wall and
  // CPU), and the CPU time of the solve spent in the model functions (the rest is Ipopt's).
  double setupMs = 0.0, solveMs = 0.0, solveCpuMs = 0.0, functionMs = 0.0;
  long functionCalls = 0;
  // The coarse solve of mesh continuation (0 when there was none): iterations and CPU time.
  int coarseIterations = 0;
  double coarseCpuMs = 0.0;
  // What the user should know (the guess's origin, ...).
  std::vector<std::string> notes;
  Trajectory trajectory;  // states, algebraics and inputs
  Trajectory inputs;      // the inputs alone, on the collocation points
};

// The options with the mesh (scheme, order, intervals) the caller left unset taken from the
// model's annotation(__pneumo(...)), then the defaults.
OptimizeOptions withModelSettings(const Problem& problem, OptimizeOptions options);

// Solve. Throws lang::ModelError for a bad problem and when Ipopt fails (infeasible,
// iteration limit, restoration failure, ...), naming the constraints most violated.
OptimizeResult optimize(structure::CompiledModel model, const OptimizeOptions& options);
// The same on a built problem.
OptimizeResult optimize(const Problem& problem, const OptimizeOptions& options);

}  // namespace pneumo::optim
