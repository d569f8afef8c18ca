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

// NAME.Of.A.Class split at the dots.
std::vector<std::string> dottedParts(const std::string& name) {
  std::vector<std::string> parts;
  for (std::size_t pos = 0;;) {
    std::size_t dot = name.find('.', pos);
    parts.push_back(name.substr(pos, dot - pos));
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return parts;
}

std::vector<std::string> searchPaths(const LoadOptions& options) {
  std::vector<std::string> paths;
  if (options.bundledLibrary) paths.push_back(bundledLibraryPath());
  paths.insert(paths.end(), options.libraryPaths.begin(), options.libraryPaths.end());
  return paths;
}

// --model A.B.C without a model file: the class is found in the library folders.
flat::Model flattenLibraryClass(lang::SourceManager& sources, const LoadOptions& options) {
  std::vector<std::string> paths = searchPaths(options);
  paths.push_back(".");
  flat::Library library(sources, paths);
  lang::ClassDef* top = library.lookupGlobal(dottedParts(options.modelName));
  if (!top) {
    throw lang::ModelError({}, "--model " + options.modelName +
                                   ": no such class in the library folders (give the folder "
                                   "holding its top-level package with -L, or the model file)");
  }
  return flat::flatten(library, top);
}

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
    // A class of the file named by its simple or full name (the file may say 'within P;'),
    // else any class by its full name.
    for (const lang::ClassPtr& cls : classes) {
      if (!top && (cls->name == options.modelName ||
                   flat::Library::fullName(cls.get()) == options.modelName))
        top = cls.get();
    }
    if (!top) top = library.lookup(nullptr, parts);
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
  if (path.empty() && !options.modelName.empty()) return flattenLibraryClass(sources, options);
  return flattenSource(sources, *sources.load(path), options);
}

}  // namespace pneumo
