// What a pneumo::FlatModel and a pneumo::Model hold, and the translation of the engine's exceptions
// into pneumo::Error (shared by the API's source files; not a public header).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "codegen/native_tapes.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/unit_check.h"
#include "pneumo/model.h"

namespace pneumo {

struct FlatModel::Impl {
  // Owns the source files the flat model's locations point into.
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  flat::Model flat;
  // The model file (or the name given to fromString).
  std::string sourcePath;
  // checkUnits(flat), once asked for.
  mutable std::optional<std::vector<units::UnitIssue>> unitIssues;
  const std::vector<units::UnitIssue>& units() const {
    if (!unitIssues) unitIssues = units::checkUnits(flat);
    return *unitIssues;
  }
};

struct Model::Impl {
  // Owns the source files the compiled model's locations point into.
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel compiled;
  // The flat model before index reduction changed it (null when the model needed none): what
  // the controller/plant split of codegen cuts. Kept here, beside the compiled model, not in it.
  std::shared_ptr<const flat::Model> flatBeforeIndexReduction;
  // The flat model as flattened: the one above, else the compiled model's.
  const flat::Model& flatAsFlattened() const {
    return flatBeforeIndexReduction ? *flatBeforeIndexReduction : compiled.flat;
  }
  // Model::setParameter values, in the order set (one entry per name).
  std::vector<std::pair<std::string, double>> overrides;
  std::vector<Diagnostic> unitWarnings;
  // The model file (or the name given to Model::fromString), for generated code's comments.
  std::string sourcePath;
  std::unique_ptr<codegen::NativeTapes> native;
};

namespace api {

// The ErrorKind a lang::ModelError becomes, by the call it escaped from.
enum class Stage { Load, Parameter, Run };

// Instance paths by source location: each flat variable's declaration and binding, and each
// equation's component (the equations of the top level have none).
using Places = std::vector<std::pair<lang::SourceLoc, std::string>>;
Places placesOf(const flat::Model& model);

// Rethrows the exception being handled as a pneumo::Error (call inside a catch block).
// instancePath names the component or variable the call was about, if any; otherwise places,
// when given, names the one instance at the error's location (none when several instances of
// a class share it).
[[noreturn]] void rethrowAsError(Stage stage, const Places* places = nullptr,
                                 const std::string& instancePath = {});
// The same with the places of a compiled model.
[[noreturn]] void rethrowAsError(Stage stage, const structure::CompiledModel& model,
                                 const std::string& instancePath = {});

// A pneumo::Error about an option (ErrorKind::Option).
[[noreturn]] void throwOptionError(const std::string& message);

// The whole text of a diagnostic at loc, as the command line prints it.
Diagnostic diagnosticAt(const lang::SourceLoc& loc, const std::string& kind,
                        const std::string& message);

}  // namespace api
}  // namespace pneumo
