#include "engine/api/initial_point.h"

#include <algorithm>
#include <exception>

#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"

namespace pneumo::api {

codegen::InitialPoint initialPointForCodegen(const structure::CompiledModel& model) {
  codegen::InitialPoint point;
  try {
    const double start = model.flat.experiment.startTime.value_or(0.0);
    const std::vector<double> defaults = sim::parameterValues(model, {});
    sim::DaeRun dae(model, defaults);
    const std::vector<double> y0 = dae.initialY();
    const std::vector<double> yp0(static_cast<std::size_t>(model.pattern.n), 0.0);
    // pre() of every variable and the relations' values at the start values, as the
    // generated code's first step holds them.
    std::vector<double> values(model.outputTape.numOutputs());
    if (!values.empty()) dae.eval(model.outputTape, start, y0.data(), yp0.data(), values.data());
    std::copy(values.begin(), values.begin() + static_cast<long>(model.flat.variables.size()),
              dae.preBank().begin());
    std::vector<double> literal(model.events.relationTape.numOutputs());
    if (!literal.empty())
      dae.eval(model.events.relationTape, start, y0.data(), yp0.data(), literal.data());
    dae.relationBank() = literal;
    sim::InitOptions init;
    init.time = start;
    init.eventBanks = {dae.preBank().data(), dae.relationBank().data(), dae.sampleBank().data()};
    sim::InitResult r = sim::initialize(model, defaults, init);
    point.y = std::move(r.y);
    point.yp = std::move(r.yp);
    point.parameters = std::move(r.parameters);
  } catch (const std::exception& e) {
    point.failure = e.what();
  }
  return point;
}

}  // namespace pneumo::api
