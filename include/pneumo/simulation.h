// pneumo's public C++ API: results of a simulation, as columns or row by row.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pneumo/report.h"

namespace pneumo {

// A table with a time column: one contiguous std::vector<double> per column (what a Python
// binding hands to NumPy without copying element by element).
struct Table {
  std::vector<double> time;
  // The column names (dotted flat-variable names), in order, without "time".
  std::vector<std::string> names;
  // columns[k] holds names[k] at every time; columns[k].size() == time.size().
  std::vector<std::vector<double>> columns;

  std::size_t rows() const { return time.size(); }
  // The index of a column, or -1.
  int find(std::string_view name) const;
  // A column by name ("time" gives the time column); throws pneumo::Error (ErrorKind::Option)
  // naming the closest columns when there is none of that name.
  const std::vector<double>& column(std::string_view name) const;
};

// What a run did (the figures `pneumo simulate --stats` prints).
struct RunStats {
  // The span, interval and tolerances used (the options, else the model's experiment).
  double start = 0, stop = 0, interval = 0, rtol = 0, atol = 0;
  long rows = 0;
  long steps = 0, residualEvaluations = 0, jacobianEvaluations = 0, luFactorizations = 0;
  long timeEvents = 0, stateEvents = 0;
  // Events after the start after which IDA was restarted (the others changed nothing the
  // integration reads).
  long restarts = 0;
  // IDA's error test and Newton convergence failures, the output rows whose algebraic values
  // were solved from interpolated states (ErrorTest::States), and the restarts whose first
  // step came from an earlier one (RestartStep::Learned).
  long errorTestFailures = 0, convergenceFailures = 0, outputProjections = 0, learnedRestarts = 0;
  // Of jacobianEvaluations, those combined from the Jacobian's parts kept across sample
  // restarts instead of evaluated; learned restarts made consistent without IDACalcIC.
  long jacobianReuses = 0, directConsistentRestarts = 0;
  // Fixed-step solvers: steps whose Newton iterations did not converge (the step stands).
  long unconvergedSteps = 0;
  // The size of the DAE integrated.
  int daeSize = 0;
  int initIterations = 0, initHomotopySteps = 0;
  // States held at their start values for want of fixed = true or an initial equation.
  std::vector<std::string> initDefaultedStates;
  // Set when the model called terminate(): its message (the run ended there, not an error).
  std::optional<std::string> terminated;
  // Wall time of the run (initialisation, integration and the rows), in milliseconds.
  double simulateMs = 0;
  // Of simulateMs, the time the rows took in the callback (or in filling the table).
  double writeMs = 0;
  // Redundant initial equations the initialisation dropped because they held, then the
  // failed assertions of level AssertionLevel.warning (each once, at its first failure).
  std::vector<Diagnostic> warnings;
  // True when the residual, Jacobian and root functions ran as native code.
  bool native = false;
};

// A whole simulation kept in memory.
struct SimulationResult {
  Table table;
  RunStats stats;
};

// Called once before the first row with the column names (without "time").
using ColumnsCallback = std::function<void(const std::vector<std::string>& names)>;
// Called for every output row, in time order, with one value per column. Return false to stop
// the run there: simulate then throws pneumo::Error (ErrorKind::Stopped, time() the row's
// time). The span is valid only during the call. An exception thrown by either callback
// propagates out of simulate as it is (it does not become a pneumo::Error).
using RowCallback = std::function<bool(double time, std::span<const double> values)>;

}  // namespace pneumo
