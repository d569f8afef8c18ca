// A consistent point of a compiled model at which to linearise: after a simulation to a
// given time, or at the start (the initialisation with start values, or a steady state).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::control {

struct OperatingPointOptions {
  // Simulate from the start to this time first; unset: the point the initialisation gives.
  std::optional<double> at;
  // The start time (unset: the model's experiment StartTime, else 0).
  std::optional<double> start;
  // Initialisation: start values and initial equations, or a steady state (der(x) = 0).
  sim::InitMode init = sim::InitMode::Start;
  // --set NAME=VALUE parameter overrides.
  std::vector<std::pair<std::string, double>> overrides;
  // Simulation settings (unset: the model's experiment annotation).
  std::optional<double> rtol, interval;
};

// Every bank the tapes read, at one point (t, y, y').
struct OperatingPoint {
  double time = 0.0;
  std::vector<double> y, yp;
  // The parameter bank: parameters, top-level inputs and discrete variables, as the run left them.
  std::vector<double> parameters;
  // pre(v) of every flat variable, the event relations' held values, the sample flags.
  std::vector<double> pre, relations, samples;
};

// The run's state at the point: y and the parameter bank from its last output row (the
// algebraic unknowns there are consistent). y' is left zero, pre(), relations and samples
// empty: completeOperatingPoint (linearize.h) solves and fills them.
OperatingPoint simulateToOperatingPoint(const structure::CompiledModel& model,
                                        const OperatingPointOptions& options);

}  // namespace pneumo::control
