#include "engine/control/operating_point.h"

#include <algorithm>
#include <cmath>

#include "engine/lang/diagnostics.h"
#include "engine/lang/number_text.h"
#include "engine/sim/simulate.h"

namespace pneumo::control {

namespace {

// Keeps the last row at or before a time (the left limit of an event at that time is
// followed by its right limit, so the last one is the state after the event).
class LastRow : public sim::RowSink {
 public:
  explicit LastRow(double until) : until_(until) {}
  void header(const std::vector<std::string>&) override {}
  void row(double time, const std::vector<double>& values) override {
    if (time > until_) return;
    found = true;
    this->time = time;
    this->values = values;
  }
  bool found = false;
  double time = 0.0;
  std::vector<double> values;

 private:
  double until_;
};

}  // namespace

OperatingPoint simulateToOperatingPoint(const structure::CompiledModel& model,
                                        const OperatingPointOptions& options) {
  const flat::Model& fm = model.flat;
  const double start = options.start.value_or(fm.experiment.startTime.value_or(0.0));
  if (options.at && !(*options.at >= start)) {
    throw lang::ModelError({}, "--at " + lang::shortNumber(*options.at) +
                                   " is before the model's start time (" +
                                   lang::shortNumber(start) + "): give a time at or after it");
  }
  // Columns: every unknown of the DAE, then every slot of the parameter bank (the run may
  // change discrete variables, free parameters and the state selection's coefficients).
  sim::SimulationOptions sim;
  sim.overrides = options.overrides;
  sim.init = options.init;
  sim.rtol = options.rtol;
  for (int var : model.unknownVar) sim.vars.push_back(fm.variables[var].name);
  for (int var : model.parameterVar) sim.vars.push_back(fm.variables[var].name);
  sim.start = start;
  const bool atStart = !options.at || *options.at == start;
  if (atStart) {
    // The initialisation's row at the start is the point; the run goes one short step beyond.
    const double step = 1e-9 * std::max(1.0, std::abs(start));
    sim.stop = start + step;
    sim.interval = step;
  } else {
    sim.stop = *options.at;
    // The driver writes a row at the stop time whatever the interval.
    sim.interval = options.interval;
  }
  LastRow sink(atStart ? start : *sim.stop);
  sim::simulate(model, sim, sink);
  if (!sink.found) throw lang::ModelError({}, "the simulation wrote no row at the operating point");
  OperatingPoint point;
  point.time = sink.time;
  const std::size_t n = model.unknownVar.size();
  point.y.assign(sink.values.begin(), sink.values.begin() + static_cast<long>(n));
  point.yp.assign(n, 0.0);
  point.parameters.assign(sink.values.begin() + static_cast<long>(n), sink.values.end());
  return point;
}

}  // namespace pneumo::control
