#include "engine/control/fit_experiment.h"

#include <cmath>
#include <limits>

#include "engine/lang/number_text.h"
#include "engine/sim/simulate.h"

namespace pneumo::control {

namespace {

using structure::VarRole;

// The closest names of a model's variables to a wanted one (by containment), for messages.
std::string suggestions(const flat::Model& fm, const std::string& name) {
  std::string near;
  int shown = 0;
  for (const flat::Variable& v : fm.variables) {
    if (v.name[0] == '$' || shown == 6) continue;
    std::string last =
        name.substr(name.find_last_of('.') == std::string::npos ? 0 : name.find_last_of('.') + 1);
    if (v.name.find(last) != std::string::npos) {
      near += (near.empty() ? "" : ", ") + v.name;
      ++shown;
    }
  }
  return near.empty() ? "" : "; variables with a similar name: " + near;
}

// The variable of a column, or an error at the column naming the model.
int columnVariable(const flat::Model& fm, const Measurement& m, std::size_t c) {
  int var = fm.find(m.columns[c]);
  if (var < 0) {
    throw lang::ModelError(m.columnLoc.empty() ? lang::SourceLoc{} : m.columnLoc[c],
                           "the column '" + m.columns[c] + "' names no variable of model '" +
                               fm.name + "'" + suggestions(fm, m.columns[c]));
  }
  return var;
}

// u = the column, linearly interpolated in time (held beyond its ends), instead of the input.
void replayInput(flat::Model& fm, int var, const Measurement& m, std::size_t c) {
  sym::Table table;
  table.label = "the column " + m.columns[c] + " of " + m.path;
  table.x = m.time;
  table.y = m.values[c];
  sym::Graph& g = fm.graph;
  std::uint32_t index = g.addTable(std::move(table));
  flat::Equation eq;
  eq.lhs = g.symbol(flat::valueSymbol(static_cast<std::size_t>(var)));
  eq.rhs = g.lookup(sym::Op::Table1D, index, g.symbol(flat::kTimeSymbol));
  eq.loc = m.columnLoc.empty() ? fm.variables[var].loc : m.columnLoc[c];
  eq.kind = "replayed input";
  fm.equations.push_back(eq);
  fm.variables[var].topLevelInput = false;
  fm.variables[var].causality = flat::Causality::None;
}

}  // namespace

FitRun prepareExperiment(const flat::Model& base, const Experiment& e, const FitOptions& options) {
  const Measurement& m = e.data;
  FitRun run;
  run.data = &m;
  for (const std::string& name : options.params) {
    const int var = base.find(name);
    if (var >= 0 && base.variables[var].topLevelInput) {
      throw lang::ModelError(base.variables[var].loc,
                             "--params " + name + ": '" + name +
                                 "' is a top-level input, not a parameter; give its "
                                 "values as a column of the data");
    }
  }
  flat::Model fm = base;
  std::vector<bool> isInput(m.columns.size(), false);
  for (std::size_t c = 0; c < m.columns.size(); ++c) {
    int var = columnVariable(fm, m, c);
    if (fm.variables[var].topLevelInput) {
      isInput[c] = true;
      replayInput(fm, var, m, c);
    }
  }
  for (const Measurement& in : e.inputs) {
    for (std::size_t c = 0; c < in.columns.size(); ++c) {
      int var = columnVariable(fm, in, c);
      if (!fm.variables[var].topLevelInput) {
        throw lang::ModelError(in.columnLoc.empty() ? lang::SourceLoc{} : in.columnLoc[c],
                               "the column '" + in.columns[c] + "' of an inputs file names '" +
                                   in.columns[c] + "', which is not a top-level input of model '" +
                                   fm.name + "' (or is replayed already)");
      }
      replayInput(fm, var, in, c);
    }
  }
  run.model =
      std::make_unique<structure::CompiledModel>(structure::compileStructure(std::move(fm)));
  const structure::CompiledModel& model = *run.model;
  run.params = resolveInputs(model, options.params, "--params");
  for (std::size_t j = 0; j < run.params.size(); ++j) {
    const flat::Variable& v = model.flat.variables[run.params[j]];
    if (model.varInfo[run.params[j]].role != VarRole::Parameter) {
      throw lang::ModelError(
          v.loc,
          "--params " + v.name + ": '" + v.name +
              "' is a top-level input, not a parameter; give its values as a column of the data");
    }
  }
  for (std::size_t c = 0; c < m.columns.size(); ++c) {
    if (isInput[c]) continue;
    const int var = model.flat.find(m.columns[c]);
    const VarRole role = model.varInfo[var].role;
    if (role == VarRole::Parameter) {
      throw lang::ModelError(m.columnLoc.empty() ? lang::SourceLoc{} : m.columnLoc[c],
                             "the column '" + m.columns[c] +
                                 "' names a parameter; measured columns name variables the "
                                 "model computes");
    }
    run.measured.push_back(var);
    run.column.push_back(static_cast<int>(c));
    auto w = options.weights.find(m.columns[c]);
    run.weight.push_back(w == options.weights.end() ? 1.0 : w->second);
  }
  if (run.measured.empty()) {
    throw lang::ModelError(m.columnLoc.empty() ? lang::SourceLoc{} : m.columnLoc[0],
                           m.path + " has input columns only: add a column of a measured variable");
  }
  // Rows at every sample exactly, and options.substeps - 1 evenly between two (the
  // sensitivities' trapezoidal steps): the samples may come at any increasing times.
  const std::vector<double>& time = m.time;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!std::isfinite(time[i]) || (i > 0 && !(time[i] > time[i - 1]))) {
      throw lang::ModelError(m.rowLoc.empty() ? lang::SourceLoc{} : m.rowLoc[i],
                             "time is not increasing: " + lang::shortNumber(time[i]) + " s" +
                                 (i > 0 ? " after " + lang::shortNumber(time[i - 1]) + " s" : "") +
                                 "; sort the rows by time and remove repeated times");
    }
  }
  if (time.size() < 2)
    throw lang::ModelError({}, m.path + ": a measurement needs at least two rows");
  run.start = time.front();
  run.stop = time.back();
  for (std::size_t i = 0; i + 1 < time.size(); ++i) {
    const double step = (time[i + 1] - time[i]) / options.substeps;
    for (int j = 0; j < options.substeps; ++j)
      run.outputTimes.push_back(time[i] + static_cast<double>(j) * step);
  }
  run.outputTimes.push_back(time.back());
  run.linearizer = std::make_unique<Linearizer>(*run.model, run.params, run.measured);
  return run;
}

std::vector<FitRun> prepareExperiments(const flat::Model& base,
                                       const std::vector<Experiment>& experiments,
                                       const FitOptions& options) {
  std::vector<FitRun> runs;
  for (const Experiment& e : experiments) runs.push_back(prepareExperiment(base, e, options));
  for (const auto& [name, w] : options.weights) {
    bool used = false;
    for (const FitRun& run : runs) {
      for (int var : run.measured) used = used || run.model->flat.variables[var].name == name;
    }
    if (!used)
      throw lang::ModelError({},
                             "--weights " + name + ": no data file has a column '" + name + "'");
    if (!(w > 0.0)) throw lang::ModelError({}, "--weights " + name + ": a weight must be positive");
  }
  return runs;
}

FitStart startingValues(const FitRun& run, const FitOptions& options) {
  const structure::CompiledModel& model = *run.model;
  const std::vector<double> bank = sim::parameterValues(model, options.overrides);
  const Eigen::Index P = static_cast<Eigen::Index>(run.params.size());
  FitStart s;
  s.value.resize(P);
  s.scale.resize(P);
  s.lower.resize(P);
  s.upper.resize(P);
  for (Eigen::Index j = 0; j < P; ++j) {
    const int var = run.params[static_cast<std::size_t>(j)];
    const flat::Variable& v = model.flat.variables[var];
    s.value(j) = bank[model.varInfo[var].parameter];
    s.scale(j) = s.value(j) != 0.0 ? std::abs(s.value(j)) : 1.0;
    auto bound = [&](const std::optional<sym::Ex>& e, double otherwise) {
      if (!e) return otherwise;
      return model.flat.graph.evaluate(*e, [&](sym::SymbolId sym) -> double {
        if (!flat::isVarSymbol(sym) || flat::isDerSymbol(sym)) return 0.0;
        const int slot = model.varInfo[flat::varOfSymbol(sym)].parameter;
        return slot >= 0 ? bank[slot] : 0.0;
      });
    };
    s.lower(j) = bound(v.min, -std::numeric_limits<double>::infinity());
    s.upper(j) = bound(v.max, std::numeric_limits<double>::infinity());
    s.bounds.push_back({s.lower(j), s.upper(j)});
  }
  return s;
}

}  // namespace pneumo::control
