// A model text compiled with its parameter values by name, for the pneumatic component tests.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/parameters.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::testing {

struct Loaded {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
  std::map<std::string, double> parameters;
  double parameter(const std::string& name) const {
    auto it = parameters.find(name);
    if (it == parameters.end())
      throw std::out_of_range("the model has no parameter '" + name + "'");
    return it->second;
  }
};

inline std::unique_ptr<Loaded> loadText(const std::string& name, const std::string& text) {
  auto loaded = std::make_unique<Loaded>();
  loaded->model =
      structure::compileStructure(flattenText(*loaded->sources, name, text, LoadOptions{}));
  std::vector<double> values = sim::parameterValues(loaded->model, {});
  for (std::size_t slot = 0; slot < values.size(); ++slot) {
    loaded->parameters[loaded->model.flat.variables[loaded->model.parameterVar[slot]].name] =
        values[slot];
  }
  return loaded;
}

}  // namespace pneumo::testing
