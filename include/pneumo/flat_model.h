// pneumo's public C++ API: a model parsed and flattened, before compilation.
//
//   pneumo::FlatModel flat = pneumo::FlatModel::fromFile("examples/tank/TankDischarge.mo");
//   std::fputs(flat.text().c_str(), stdout);               // `pneumo flatten`
//   for (const pneumo::Diagnostic& d : flat.unitIssues()) ...
//   pneumo::Model model = pneumo::Model::fromFlat(std::move(flat));
//
// Model::fromFile does both steps at once. The flat model is what `pneumo flatten` prints; it
// need not be balanced (compiling it checks that). Movable, not copyable; every call throws
// pneumo::Error (errors.h) on failure.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pneumo/errors.h"
#include "pneumo/options.h"
#include "pneumo/report.h"

namespace pneumo {

struct FitResult;
struct FitExperiment;
struct FitOptions;

class FlatModel {
 public:
  // Parses and flattens a model file with its libraries (ModelOptions::strictUnits is read by
  // Model::fromFlat, not here).
  static FlatModel fromFile(const std::string& path, const ModelOptions& options = {});
  // The same for model text held in memory; fileName names it in errors.
  static FlatModel fromString(const std::string& text, const std::string& fileName = "model.mo",
                              const ModelOptions& options = {});

  FlatModel(FlatModel&&) noexcept;
  FlatModel& operator=(FlatModel&&) noexcept;
  ~FlatModel();

  // The model's class name.
  const std::string& name() const;
  // The flat model as Modelica-like text (`pneumo flatten`).
  std::string text() const;
  // Every file read so far: the model file and the library classes it uses (and, after
  // fitParameters, its measurement files).
  std::vector<std::string> sourceFiles() const;
  // The unit inconsistencies of the equations, in order; each formatted() as the command line
  // prints it, as a warning, or as an error when asErrors (`--strict-units`).
  std::vector<Diagnostic> unitIssues(bool asErrors = false) const;
  // The warnings of the translation (a default inner element added for an outer one), each
  // formatted() as the command line prints it.
  std::vector<Diagnostic> warnings() const;

  // The implementation's state (engine/api/flat_model_impl.h; not part of the interface).
  struct Impl;

 private:
  friend class Model;
  friend FitResult fitParameters(FlatModel& model, const std::vector<FitExperiment>& experiments,
                                 const FitOptions& options);
  explicit FlatModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pneumo
