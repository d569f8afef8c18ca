// The pipeline from a model file to a flat model (load, parse, flatten with the libraries),
// under the public API (engine/api) and shared with the tests and the benchmarks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {

struct LoadOptions {
  // Model to use; empty means the last top-level model of the file.
  std::string modelName;
  // Extra library folders (-L), searched after the bundled components/.
  std::vector<std::string> libraryPaths;
  // Search the bundled component library.
  bool bundledLibrary = true;
};

// The bundled components/ folder.
std::string bundledLibraryPath();

// Parse and flatten a model held in memory (file name used in messages).
flat::Model flattenText(lang::SourceManager& sources, const std::string& fileName,
                        const std::string& text, const LoadOptions& options);
// Parse and flatten a model file; with an empty path, the class options.modelName (a full
// name) from the library folders.
flat::Model flattenFile(lang::SourceManager& sources, const std::string& path,
                        const LoadOptions& options);

}  // namespace pneumo
