// pneumo::Model::simulate: the engine's run (sim::simulate) with its rows kept as columns or
// handed to a callback.
#include <exception>

#include "engine/api/model_impl.h"
#include "engine/sim/simulate.h"
#include "pneumo/model.h"

namespace pneumo {

int Table::find(std::string_view name) const {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<int>(k);
  }
  return -1;
}

const std::vector<double>& Table::column(std::string_view name) const {
  if (name == "time") return time;
  int k = find(name);
  if (k < 0) {
    std::string near;
    for (const std::string& n : names) {
      if (n.find(name) != std::string::npos || std::string(name).find(n) != std::string::npos) {
        near += (near.empty() ? "" : ", ") + n;
      }
    }
    throw Error(ErrorKind::Option,
                "the result has no column '" + std::string(name) + "'" +
                    (near.empty() ? "" : "; columns with a similar name: " + near),
                {}, 0, 0, std::string(name));
  }
  return columns[k];
}

namespace {

// A row callback asked the run to stop at time.
struct StopRequested : std::exception {
  explicit StopRequested(double t) : time(t) {}
  const char* what() const noexcept override { return "the row callback stopped the run"; }
  double time;
};

// Keeps every row, column by column.
class TableSink : public sim::RowSink {
 public:
  explicit TableSink(Table& table) : table_(table) {}
  void header(const std::vector<std::string>& names) override {
    table_.names = names;
    table_.columns.assign(names.size(), {});
  }
  void row(double time, const std::vector<double>& values) override {
    table_.time.push_back(time);
    for (std::size_t k = 0; k < table_.columns.size(); ++k) table_.columns[k].push_back(values[k]);
  }

 private:
  Table& table_;
};

// Hands every row to the user's callbacks; what they throw is kept, to leave simulate as it is.
class CallbackSink : public sim::RowSink {
 public:
  CallbackSink(const RowCallback& onRow, const ColumnsCallback& onColumns)
      : onRow_(onRow), onColumns_(onColumns) {}
  void header(const std::vector<std::string>& names) override {
    width_ = names.size();
    try {
      if (onColumns_) onColumns_(names);
    } catch (...) {
      failure = std::current_exception();
      throw;
    }
  }
  void row(double time, const std::vector<double>& values) override {
    bool more = true;
    try {
      if (onRow_) more = onRow_(time, std::span<const double>(values.data(), width_));
    } catch (...) {
      failure = std::current_exception();
      throw;
    }
    if (!more) throw StopRequested(time);
  }
  // The exception a callback threw, if any.
  std::exception_ptr failure;

 private:
  const RowCallback& onRow_;
  const ColumnsCallback& onColumns_;
  std::size_t width_ = 0;
};

std::optional<rt::Scheme> fixedStepScheme(Solver solver) {
  switch (solver) {
    case Solver::Sdirk2:
      return rt::Scheme::Sdirk2;
    case Solver::Sdirk3:
      return rt::Scheme::Sdirk3;
    case Solver::Bdf2:
      return rt::Scheme::Bdf2;
    case Solver::Euler:
      return rt::Scheme::ImplicitEuler;
    case Solver::Ida:
      break;
  }
  return std::nullopt;
}

sim::SimulationOptions engineOptions(const Model::Impl& impl, const SimulationOptions& o) {
  sim::SimulationOptions s;
  s.start = o.start;
  s.stop = o.stop;
  s.interval = o.interval;
  s.rtol = o.rtol;
  s.atol = o.atol;
  s.outputTimes = o.outputTimes;
  s.overrides = impl.overrides;
  s.overrides.insert(s.overrides.end(), o.parameters.begin(), o.parameters.end());
  s.vars = o.variables;
  if (o.errorTest == ErrorTest::States) s.errorTest = sim::ErrorTest::States;
  if (o.errorTest == ErrorTest::All) s.errorTest = sim::ErrorTest::All;
  s.init = o.init == InitMode::Steady ? sim::InitMode::Steady : sim::InitMode::Start;
  s.vectorKernels = o.vectorKernels == VectorKernels::Sundials ? sim::VectorKernels::Sundials
                                                               : sim::VectorKernels::Pneumo;
  s.fixedStep = fixedStepScheme(o.solver);
  s.step = o.step;
  s.restartStep = o.restart == RestartStep::Ida ? sim::IdaSolver::RestartStep::Estimate
                                                : sim::IdaSolver::RestartStep::Learned;
  s.interrupt = o.interrupt;
  if (o.native && impl.native) s.native = impl.native->functions();
  return s;
}

RunStats statsOf(const sim::SimulationResult& r, bool native, int daeSize) {
  RunStats s;
  s.start = r.start;
  s.stop = r.stop;
  s.interval = r.interval;
  s.rtol = r.rtol;
  s.atol = r.atol;
  s.rows = r.rows;
  s.steps = r.stats.steps;
  s.residualEvaluations = r.stats.residualEvals;
  s.jacobianEvaluations = r.stats.jacobianEvals;
  s.luFactorizations = r.stats.luFactorizations;
  s.timeEvents = r.timeEvents;
  s.restarts = r.restarts;
  s.errorTestFailures = r.stats.errTestFails;
  s.convergenceFailures = r.stats.nonlinConvFails;
  s.outputProjections = r.stats.outputProjections;
  s.learnedRestarts = r.stats.learnedRestarts;
  s.jacobianReuses = r.stats.jacobianReuses;
  s.directConsistentRestarts = r.stats.directConsistentRestarts;
  s.unconvergedSteps = r.unconvergedSteps;
  s.daeSize = daeSize;
  s.stateEvents = r.stateEvents;
  s.initIterations = r.initIterations;
  s.initHomotopySteps = r.initHomotopySteps;
  s.initDefaultedStates = r.initDefaultedStates;
  s.terminated = r.terminated;
  s.simulateMs = r.simulateMs;
  s.writeMs = r.writeMs;
  for (const lang::Note& w : r.initWarnings)
    s.warnings.push_back(api::diagnosticAt(w.loc, "warning", w.message));
  for (const lang::Note& w : r.warnings)
    s.warnings.push_back(api::diagnosticAt(w.loc, "warning", w.message));
  s.native = native;
  return s;
}

RunStats run(const Model::Impl& impl, const SimulationOptions& options, sim::RowSink& sink,
             const std::exception_ptr* callbackFailure = nullptr) {
  sim::SimulationOptions engine = engineOptions(impl, options);
  try {
    return statsOf(sim::simulate(impl.compiled, engine, sink), engine.native.residual != nullptr,
                   impl.compiled.report.daeSize);
  } catch (const StopRequested& stop) {
    throw Error(ErrorKind::Stopped, stop.what(), {}, 0, 0, {}, {}, {}, stop.time);
  } catch (...) {
    if (callbackFailure && *callbackFailure) std::rethrow_exception(*callbackFailure);
    api::rethrowAsError(api::Stage::Run, impl.compiled);
  }
}

}  // namespace

SimulationResult Model::simulate(const SimulationOptions& options) const {
  SimulationResult result;
  TableSink sink(result.table);
  result.stats = run(*impl_, options, sink);
  return result;
}

RunStats Model::simulate(const SimulationOptions& options, const RowCallback& onRow,
                         const ColumnsCallback& onColumns) const {
  CallbackSink sink(onRow, onColumns);
  return run(*impl_, options, sink, &sink.failure);
}

}  // namespace pneumo
