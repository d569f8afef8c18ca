// pneumo::FlatModel: a model parsed and flattened with its libraries (engine/api/pipeline.h).
#include "pneumo/flat_model.h"

#include "engine/api/model_impl.h"
#include "engine/api/pipeline.h"

namespace pneumo {

namespace {

LoadOptions pipelineOptions(const ModelOptions& options) {
  LoadOptions load;
  load.modelName = options.modelName;
  load.libraryPaths = options.libraryPaths;
  load.bundledLibrary = options.bundledLibrary;
  return load;
}

}  // namespace

FlatModel::FlatModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FlatModel::FlatModel(FlatModel&&) noexcept = default;
FlatModel& FlatModel::operator=(FlatModel&&) noexcept = default;
FlatModel::~FlatModel() = default;

FlatModel FlatModel::fromFile(const std::string& path, const ModelOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->sourcePath = path;
  try {
    impl->flat = flattenFile(*impl->sources, path, pipelineOptions(options));
  } catch (...) {
    api::rethrowAsError(api::Stage::Load);
  }
  return FlatModel(std::move(impl));
}

FlatModel FlatModel::fromString(const std::string& text, const std::string& fileName,
                                const ModelOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->sourcePath = fileName;
  try {
    impl->flat = flattenText(*impl->sources, fileName, text, pipelineOptions(options));
  } catch (...) {
    api::rethrowAsError(api::Stage::Load);
  }
  return FlatModel(std::move(impl));
}

const std::string& FlatModel::name() const { return impl_->flat.name; }

std::string FlatModel::text() const { return impl_->flat.toText(); }

std::vector<std::string> FlatModel::sourceFiles() const { return impl_->sources->loadedPaths(); }

std::vector<Diagnostic> FlatModel::warnings() const {
  std::vector<Diagnostic> list;
  for (const flat::Model::Warning& w : impl_->flat.warnings)
    list.push_back(api::diagnosticAt(w.loc, "warning", w.message));
  return list;
}

std::vector<Diagnostic> FlatModel::unitIssues(bool asErrors) const {
  std::vector<Diagnostic> list;
  for (const units::UnitIssue& issue : impl_->units()) {
    list.push_back(api::diagnosticAt(issue.loc, asErrors ? "error" : "warning", issue.message));
  }
  return list;
}

}  // namespace pneumo
