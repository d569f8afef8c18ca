// Class lookup over the user's files and the library folders, loading
// directory packages (Name/package.mo, Name/Child.mo) on demand.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/lang/ast.h"
#include "engine/lang/diagnostics.h"

namespace pneumo::flat {

class Library {
 public:
  Library(lang::SourceManager& sources, std::vector<std::string> libraryPaths);

  // Parse a user file and register its top-level classes; returns them.
  std::vector<lang::ClassPtr> addFile(const lang::SourceFile& file);

  // A top-level class by name (user files first, then library folders), or null.
  lang::ClassDef* topLevel(const std::string& name);
  // A class nested directly in cls (declared there, or a file in its folder), or null.
  lang::ClassDef* child(lang::ClassDef* cls, const std::string& name);
  // Resolve a dotted class name as seen from inside `scope` (null = top level):
  // the first part is searched in scope, its enclosing classes, then the top
  // level; an encapsulated class stops the search (Modelica 3.6, 5.3.1: only its own
  // elements and imports are visible from it). Returns null when not found.
  lang::ClassDef* lookup(lang::ClassDef* scope, const std::vector<std::string>& parts);
  // When a name is not found from scope because an encapsulated class stops the lookup but
  // would be found past it: why, and how to import it ("" otherwise).
  std::string encapsulationNote(lang::ClassDef* scope, const std::vector<std::string>& parts);
  // Full dotted name of a class.
  static std::string fullName(const lang::ClassDef* cls);
  // A class by its fully qualified name (as import clauses and 'within' name it), or null.
  lang::ClassDef* lookupGlobal(const std::vector<std::string>& parts);
  // The class that a simple name denotes through the import clauses of scope, or null.
  lang::ClassDef* viaImports(lang::ClassDef* scope, const std::string& name);
  // Throws for the first construct of cls that was read but is not supported
  // (lang::DeferredConstruct), naming it and the instance `user` that needs it.
  static void requireSupported(const lang::ClassDef& cls, const std::string& user);
  // True for an external object whose C constructor pneumo implements natively (the Modelica
  // Standard Tables, engine/flatten/standard_tables.cpp).
  static bool nativeExternalObject(const lang::ClassDef& cls);
  // Modelica's predefined enumeration types (StateSelect, AssertionLevel) by name, or null.
  lang::ClassDef* predefined(const std::string& name);
  // The files of this compilation (models, and the data files they read, such as CSV tables).
  lang::SourceManager& sources() { return sources_; }
  // True for any other external object whose constructor is an external "C" function: made
  // and destroyed by its compiled C code (engine/flatten/external_objects.cpp).
  static bool compiledExternalObject(const lang::ClassDef& cls);

 private:
  lang::ClassDef* loadFromFolder(const std::string& folder, const std::string& name,
                                 lang::ClassDef* parent);
  lang::ClassDef* adopt(lang::StoredDefinition def, const std::string& name,
                        const std::string& path, lang::ClassDef* parent);

  lang::SourceManager& sources_;
  std::vector<std::string> paths_;
  std::map<std::string, lang::ClassPtr> topLevel_;
  std::vector<lang::ClassPtr> keepAlive_;
  std::set<std::string> missing_;
};

// Set parent pointers of nested classes (recursively).
void linkParents(lang::ClassDef& cls);

}  // namespace pneumo::flat
