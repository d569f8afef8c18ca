#include "engine/api/pipeline.h"

#include <cstdlib>

#include "engine/flatten/flatten.h"
#include "engine/flatten/library.h"

#ifndef PNEUMO_COMPONENTS_DIR
#define PNEUMO_COMPONENTS_DIR "components"
#endif

namespace pneumo {

std::string bundledLibraryPath() {
  if (const char* env = std::getenv("PNEUMO_COMPONENTS")) return env;
  return PNEUMO_COMPONENTS_DIR;
}

namespace {

flat::Model flattenSource(lang::SourceManager& sources, const lang::SourceFile& file,
                          const LoadOptions& options) {
  std::vector<std::string> paths;
  if (options.bundledLibrary) paths.push_back(bundledLibraryPath());
  paths.insert(paths.end(), options.libraryPaths.begin(), options.libraryPaths.end());
  // Classes in files next to the model (one class per file, named after it) are found too.
  std::string dir = file.path.substr(
      0, file.path.find_last_of('/') == std::string::npos ? 0 : file.path.find_last_of('/'));
  paths.push_back(dir.empty() ? "." : dir);
  flat::Library library(sources, paths);
  std::vector<lang::ClassPtr> classes = library.addFile(file);
  lang::ClassDef* top = nullptr;
  if (options.modelName.empty()) {
    // The last top-level model of the file.
    for (const lang::ClassPtr& cls : classes) {
      if (cls->restriction == lang::Restriction::Model ||
          cls->restriction == lang::Restriction::Block ||
          cls->restriction == lang::Restriction::Class ||
          cls->restriction == lang::Restriction::Optimization) {
        top = cls.get();
      }
    }
    if (!top) {
      lang::SourceLoc loc{&file, 1, 1};
      throw lang::ModelError(
          loc,
          "no model in this file: define 'model Name ... end Name;' or choose one with --model");
    }
  } else {
    std::vector<std::string> parts;
    std::string name = options.modelName;
    for (std::size_t pos = 0;;) {
      std::size_t dot = name.find('.', pos);
      parts.push_back(name.substr(pos, dot - pos));
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
    top = library.lookup(nullptr, parts);
    if (!top) {
      std::string names;
      for (const lang::ClassPtr& cls : classes) names += (names.empty() ? "" : ", ") + cls->name;
      throw lang::ModelError({}, "--model " + options.modelName + ": no such class (classes in " +
                                     file.path + ": " + names + ")");
    }
  }
  return flat::flatten(library, top);
}

}  // namespace

flat::Model flattenText(lang::SourceManager& sources, const std::string& fileName,
                        const std::string& text, const LoadOptions& options) {
  return flattenSource(sources, *sources.add(fileName, text), options);
}

flat::Model flattenFile(lang::SourceManager& sources, const std::string& path,
                        const LoadOptions& options) {
  return flattenSource(sources, *sources.load(path), options);
}

}  // namespace pneumo
