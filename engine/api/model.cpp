// pneumo::Model: loading, parameters, variables and the check report.
#include "pneumo/model.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/api/model_impl.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/initial_problem.h"
#include "engine/structure/unit_check.h"

namespace pneumo {

namespace {

// Units, then the structure stage: what the command line does after flattening.
void compileInto(Model::Impl& impl, flat::Model flat, const std::vector<units::UnitIssue>& issues,
                 const ModelOptions& options) {
  if (options.strictUnits && !issues.empty())
    throw lang::ModelError(issues.front().loc, issues.front().message);
  for (const units::UnitIssue& issue : issues) {
    impl.unitWarnings.push_back(api::diagnosticAt(issue.loc, "warning", issue.message));
  }
  // Structure errors point into the flat model's equations and declarations.
  const api::Places places = api::placesOf(flat);
  try {
    impl.compiled = structure::compileStructure(std::move(flat), &impl.flatBeforeIndexReduction);
  } catch (...) {
    api::rethrowAsError(api::Stage::Load, &places);
  }
}

// A parameter the user sees (not the selection coefficients index reduction adds, named $...).
bool isUserParameter(const structure::CompiledModel& m, std::size_t var) {
  const flat::Variable& v = m.flat.variables[var];
  return m.varInfo[var].role == structure::VarRole::Parameter && !v.name.empty() &&
         v.name[0] != '$';
}

// Whether setParameter accepts the parameter (the checks of sim::parameterValues).
bool settable(const structure::CompiledModel& m, std::size_t var) {
  const flat::Variable& v = m.flat.variables[var];
  return v.variability != flat::Variability::Constant && !v.structural &&
         v.type != flat::BaseType::String && !m.initial.isDependent(m.varInfo[var].parameter);
}

std::optional<double> boundValue(const structure::CompiledModel& m,
                                 const std::optional<sym::Ex>& bound,
                                 const std::vector<double>& values) {
  if (!bound) return std::nullopt;
  return m.flat.graph.evaluate(*bound, [&](sym::SymbolId s) -> double {
    if (!flat::isVarSymbol(s) || flat::isDerSymbol(s)) return NAN;
    int slot = m.varInfo[flat::varOfSymbol(s)].parameter;
    return slot < 0 ? NAN : values[slot];
  });
}

}  // namespace

Model::Model(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

Model Model::fromFile(const std::string& path, const ModelOptions& options) {
  return fromFlat(FlatModel::fromFile(path, options), options);
}

Model Model::fromString(const std::string& text, const std::string& fileName,
                        const ModelOptions& options) {
  return fromFlat(FlatModel::fromString(text, fileName, options), options);
}

Model Model::fromFlat(FlatModel flat, const ModelOptions& options) {
  FlatModel::Impl& from = *flat.impl_;
  auto impl = std::make_unique<Impl>();
  impl->sourcePath = from.sourcePath;
  try {
    const std::vector<units::UnitIssue> issues = from.units();
    impl->sources = std::move(from.sources);
    compileInto(*impl, std::move(from.flat), issues, options);
  } catch (...) {
    api::rethrowAsError(api::Stage::Load);
  }
  return Model(std::move(impl));
}

const std::string& Model::name() const { return impl_->compiled.flat.name; }

std::string Model::flatText() const { return impl_->compiled.flat.toText(); }

std::vector<ParameterInfo> Model::parameters() const {
  const structure::CompiledModel& m = impl_->compiled;
  std::vector<ParameterInfo> list;
  try {
    std::vector<double> values = sim::parameterValues(m, impl_->overrides);
    for (std::size_t var = 0; var < m.flat.variables.size(); ++var) {
      if (!isUserParameter(m, var)) continue;
      const flat::Variable& v = m.flat.variables[var];
      if (v.type == flat::BaseType::String) continue;
      ParameterInfo p;
      p.name = v.name;
      p.value = values[m.varInfo[var].parameter];
      p.unit = v.unit;
      p.description = v.description;
      p.min = boundValue(m, v.min, values);
      p.max = boundValue(m, v.max, values);
      p.settable = settable(m, var);
      list.push_back(std::move(p));
    }
  } catch (...) {
    api::rethrowAsError(api::Stage::Parameter, m);
  }
  return list;
}

double Model::parameter(const std::string& name) const {
  const structure::CompiledModel& m = impl_->compiled;
  int var = m.flat.find(name);
  if (var < 0 || m.varInfo[var].parameter < 0 ||
      m.varInfo[var].role != structure::VarRole::Parameter) {
    throw Error(ErrorKind::Parameter, "the model has no parameter '" + name + "'", {}, 0, 0, name);
  }
  try {
    return sim::parameterValues(m, impl_->overrides)[m.varInfo[var].parameter];
  } catch (...) {
    api::rethrowAsError(api::Stage::Parameter, m, name);
  }
}

void Model::setParameter(const std::string& name, double value) {
  std::vector<std::pair<std::string, double>> overrides = impl_->overrides;
  auto same = std::find_if(overrides.begin(), overrides.end(),
                           [&](const auto& o) { return o.first == name; });
  if (same != overrides.end())
    same->second = value;
  else
    overrides.emplace_back(name, value);
  if (std::isnan(value)) {
    throw Error(ErrorKind::Parameter, "parameter '" + name + "' cannot be set to NaN", {}, 0, 0,
                name);
  }
  try {
    // Every check a run makes on the values (names, bounds, assertions), before keeping them.
    sim::parameterValues(impl_->compiled, overrides);
  } catch (...) {
    api::rethrowAsError(api::Stage::Parameter, impl_->compiled, name);
  }
  impl_->overrides = std::move(overrides);
}

void Model::resetParameters() { impl_->overrides.clear(); }

std::vector<VariableInfo> Model::variables() const {
  const structure::CompiledModel& m = impl_->compiled;
  std::vector<VariableInfo> list;
  for (std::size_t var = 0; var < m.flat.variables.size(); ++var) {
    const flat::Variable& v = m.flat.variables[var];
    if (v.name.empty() || v.name[0] == '$') continue;
    VariableInfo info;
    info.name = v.name;
    info.unit = v.unit;
    info.description = v.description;
    const structure::VarInfo& role = m.varInfo[var];
    if (v.variability == flat::Variability::Constant)
      info.kind = VariableKind::Constant;
    else if (role.role == structure::VarRole::Parameter)
      info.kind = VariableKind::Parameter;
    else if (role.role == structure::VarRole::Input)
      info.kind = VariableKind::Input;
    else if (role.role == structure::VarRole::Discrete)
      info.kind = VariableKind::Discrete;
    else if (role.role == structure::VarRole::Alias)
      info.kind = VariableKind::Alias;
    else if (role.role == structure::VarRole::Unknown && m.differential[role.unknown])
      info.kind = VariableKind::State;
    else
      info.kind = VariableKind::Algebraic;
    list.push_back(std::move(info));
  }
  return list;
}

CheckReport Model::check(InitMode init) const { return check(CheckOptions{.init = init}); }

CheckReport Model::check(const CheckOptions& options) const {
  const structure::CompiledModel& m = impl_->compiled;
  const bool steady = options.init == InitMode::Steady;
  CheckReport c;
  try {
    // Parameter values and bounds, and a square, regular initialisation problem: as `pneumo check`.
    std::vector<std::pair<std::string, double>> overrides = impl_->overrides;
    overrides.insert(overrides.end(), options.parameters.begin(), options.parameters.end());
    std::vector<double> values = sim::parameterValues(m, overrides);
    structure::InitialStructure initial = structure::analyzeInitial(m, steady);
    // Redundant initial equations must hold at the solution of the others (warnings when they do).
    if (!initial.redundantRows.empty()) {
      sim::InitOptions init;
      init.steady = steady;
      for (const lang::Note& w : sim::initialize(m, values, init).warnings)
        c.initWarnings.push_back(api::diagnosticAt(w.loc, "warning", w.message));
    }
  } catch (...) {
    api::rethrowAsError(api::Stage::Run, m);
  }
  const structure::StructureReport& r = m.report;
  c.model = m.flat.name;
  c.equations = r.equations;
  c.unknowns = r.variables;
  for (std::size_t var = 0; var < m.varInfo.size(); ++var) c.parameters += isUserParameter(m, var);
  c.index = r.index;
  c.differentiations = r.differentiations;
  c.differentiatedEquations = r.differentiatedEquations;
  c.dummyDerivatives = r.dummyDerivatives;
  c.stateSelection = r.stateSelection;
  c.aliases = r.aliases;
  c.eliminated = r.eliminated;
  c.eliminatedInLoops = r.eliminatedInLoops;
  c.daeSize = r.daeSize;
  c.states = r.states;
  c.jacobianNonZeros = r.jacobianNonZeros;
  c.residualInstructions = static_cast<int>(m.residualTape.instructions().size());
  c.residualOnParameters = static_cast<int>(m.residualTape.numInvariant());
  c.jacobianInstructions = static_cast<int>(m.jacobianTape.instructions().size());
  c.jacobianOnParameters = static_cast<int>(m.jacobianTape.numInvariant());
  c.blockSizes = r.blockSizes;
  for (const structure::TornBlock& b : r.tornBlocks) {
    AlgebraicLoop loop;
    loop.equations = b.size;
    loop.solvedExplicitly = static_cast<int>(b.inner.size());
    loop.closedForm = b.closedForm;
    loop.keptWhole = !b.torn;
    loop.maxFill = b.maxFill;
    for (int v : b.tearVariables) loop.tearingVariables.push_back(m.flat.variables[v].name);
    c.loops.push_back(std::move(loop));
  }
  c.stateNames = r.stateNames;
  c.unitWarnings = impl_->unitWarnings;
  return c;
}

NativeBuild Model::buildNative() {
  NativeBuild build;
  try {
    impl_->native = codegen::NativeTapes::build(impl_->compiled);
    build.built = true;
    build.fromCache = impl_->native->fromCache();
    build.library = impl_->native->compiled();
    build.buildMs = impl_->native->compileMs();
    build.cacheNote = impl_->native->cacheNote();
  } catch (const std::exception& e) {
    impl_->native.reset();
    build.failure = e.what();
  }
  return build;
}

bool Model::compileNative(std::string* why) {
  NativeBuild build = buildNative();
  if (!build.built && why) *why = build.failure;
  return build.built;
}

}  // namespace pneumo
