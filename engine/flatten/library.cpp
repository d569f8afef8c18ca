#include "engine/flatten/library.h"

#include <filesystem>

#include "engine/lang/parser.h"

namespace pneumo::flat {

namespace fs = std::filesystem;
using lang::ClassDef;
using lang::ClassPtr;

void linkParents(ClassDef& cls) {
  for (const ClassPtr& nested : cls.classes) {
    nested->parent = &cls;
    linkParents(*nested);
  }
}

Library::Library(lang::SourceManager& sources, std::vector<std::string> libraryPaths)
    : sources_(sources), paths_(std::move(libraryPaths)) {}

std::vector<ClassPtr> Library::addFile(const lang::SourceFile& file) {
  lang::StoredDefinition def = lang::parseFile(file);
  // within A.B.C: the classes are members of A.B.C, wherever the file lies.
  ClassDef* within = nullptr;
  if (def.within) {
    std::vector<std::string> parts;
    for (const lang::RefPart& p : def.within->parts) parts.push_back(p.name);
    within = lookupGlobal(parts);
    if (!within) {
      throw lang::ModelError(def.within->loc,
                             "'within " + def.within->str() +
                                 "': no such package (add the folder holding '" + parts[0] +
                                 "' with -L)");
    }
  }
  if (within) {
    std::vector<ClassPtr> classes;
    std::error_code ec;
    for (const ClassPtr& cls : def.classes) {
      // The library's own file for this class: use the library's copy (one class, one object).
      if (!within->directory.empty()) {
        fs::path dir = within->directory;
        bool same = fs::equivalent(file.path, dir / (cls->name + ".mo"), ec) ||
                    fs::equivalent(file.path, dir / cls->name / "package.mo", ec);
        if (same) {
          if (ClassDef* known = child(within, cls->name)) {
            for (const ClassPtr& nested : within->classes) {
              if (nested.get() == known) {
                classes.push_back(nested);
                break;
              }
            }
            if (!classes.empty() && classes.back().get() == known) continue;
          }
        }
      }
      linkParents(*cls);
      cls->parent = within;
      if (fs::path(file.path).filename() == "package.mo")
        cls->directory = fs::path(file.path).parent_path().string();
      keepAlive_.push_back(cls);
      classes.push_back(cls);
    }
    return classes;
  }
  for (const ClassPtr& cls : def.classes) {
    linkParents(*cls);
    auto [it, inserted] = topLevel_.emplace(cls->name, cls);
    if (!inserted) {
      throw lang::ModelError(cls->loc, "class '" + cls->name + "' is defined twice",
                             {{it->second->loc, "first defined here"}});
    }
  }
  return def.classes;
}

ClassDef* Library::topLevel(const std::string& name) {
  auto it = topLevel_.find(name);
  if (it != topLevel_.end()) return it->second.get();
  for (const std::string& dir : paths_) {
    if (ClassDef* cls = loadFromFolder(dir, name, nullptr)) return cls;
  }
  return predefined(name);
}

// Modelica's predefined enumeration types, as classes a model can name and use.
ClassDef* Library::predefined(const std::string& name) {
  static const std::map<std::string, std::string> kPredefined = {
      {"StateSelect",
       "type StateSelect = enumeration(never, avoid, default, prefer, always);\n"},
      {"AssertionLevel", "type AssertionLevel = enumeration(warning, error);\n"}};
  auto it = kPredefined.find(name);
  if (it == kPredefined.end()) return nullptr;
  if (auto made = topLevel_.find(name); made != topLevel_.end())
    return made->second.get();
  const lang::SourceFile* file = sources_.add("<predefined " + name + ">", it->second);
  lang::StoredDefinition def = lang::parseFile(*file);
  topLevel_.emplace(name, def.classes.front());
  return def.classes.front().get();
}

ClassDef* Library::adopt(lang::StoredDefinition def, const std::string& name,
                         const std::string& path, ClassDef* parent) {
  ClassDef* found = nullptr;
  for (const ClassPtr& cls : def.classes) {
    keepAlive_.push_back(cls);
    linkParents(*cls);
    cls->parent = parent;
    if (cls->name == name) found = cls.get();
  }
  if (!found) {
    lang::SourceLoc loc = def.classes.empty() ? lang::SourceLoc{} : def.classes.front()->loc;
    throw lang::ModelError(loc, "file '" + path + "' should define class '" + name +
                                    "' (a library file is named after its class)");
  }
  if (parent) {
    parent->classes.push_back(keepAlive_.back());
  } else {
    topLevel_.emplace(name, keepAlive_.back());
  }
  return found;
}

ClassDef* Library::loadFromFolder(const std::string& folder, const std::string& name,
                                  ClassDef* parent) {
  // Names already known to be absent from a folder are not looked up again.
  std::string key = folder + "/" + name;
  if (missing_.count(key)) return nullptr;
  std::error_code ec;
  fs::path packageFile = fs::path(folder) / name / "package.mo";
  fs::path classFile = fs::path(folder) / (name + ".mo");
  if (fs::is_regular_file(packageFile, ec)) {
    const lang::SourceFile* file = sources_.load(packageFile.string());
    ClassDef* cls = adopt(lang::parseFile(*file), name, packageFile.string(), parent);
    cls->directory = (fs::path(folder) / name).string();
    return cls;
  }
  if (fs::is_regular_file(classFile, ec)) {
    const lang::SourceFile* file = sources_.load(classFile.string());
    return adopt(lang::parseFile(*file), name, classFile.string(), parent);
  }
  missing_.insert(key);
  return nullptr;
}

ClassDef* Library::child(ClassDef* cls, const std::string& name) {
  for (const ClassPtr& nested : cls->classes) {
    if (nested->name == name) return nested.get();
  }
  if (!cls->directory.empty()) return loadFromFolder(cls->directory, name, cls);
  return nullptr;
}

namespace {

// The first part of a class name: in the scope and then each enclosing class, its own elements
// first and then its imports (imports are not inherited); then the top level. An encapsulated
// class ends the search unless through is set.
ClassDef* lookupFirst(Library& lib, ClassDef* scope, const std::string& name, bool through) {
  for (ClassDef* s = scope; s; s = s->parent) {
    if (ClassDef* cls = lib.child(s, name)) return cls;
    if (ClassDef* cls = lib.viaImports(s, name)) return cls;
    if (s->name == name && !s->parent) return s;
    if (s->encapsulated && !through) return lib.predefined(name);
  }
  return lib.topLevel(name);
}

}  // namespace

ClassDef* Library::lookup(ClassDef* scope, const std::vector<std::string>& parts) {
  if (parts.empty()) return nullptr;
  ClassDef* cls = lookupFirst(*this, scope, parts[0], false);
  for (std::size_t i = 1; cls && i < parts.size(); ++i) cls = child(cls, parts[i]);
  return cls;
}

std::string Library::encapsulationNote(ClassDef* scope, const std::vector<std::string>& parts) {
  const ClassDef* sealed = nullptr;
  for (const ClassDef* s = scope; s && !sealed; s = s->parent) {
    if (s->encapsulated) sealed = s;
  }
  if (!sealed || parts.empty()) return "";
  ClassDef* cls = lookupFirst(*this, scope, parts[0], true);
  for (std::size_t i = 1; cls && i < parts.size(); ++i) cls = child(cls, parts[i]);
  if (!cls) return "";
  return ": '" + parts[0] + "' is not visible inside the encapsulated " +
         lang::restrictionName(sealed->restriction) + " '" + fullName(sealed) +
         "', where name lookup stops (only its own elements, its imports and the predefined "
         "names are visible); import it there, e.g. 'import " +
         fullName(cls) + ";'";
}

ClassDef* Library::lookupGlobal(const std::vector<std::string>& parts) {
  if (parts.empty()) return nullptr;
  ClassDef* cls = topLevel(parts[0]);
  for (std::size_t i = 1; cls && i < parts.size(); ++i) cls = child(cls, parts[i]);
  return cls;
}

ClassDef* Library::viaImports(ClassDef* scope, const std::string& name) {
  auto dotted = [](const std::vector<std::string>& parts) {
    std::string s;
    for (const std::string& p : parts) s += (s.empty() ? "" : ".") + p;
    return s;
  };
  // Qualified and renaming imports name one class; they win over unqualified ones.
  for (const lang::ImportClause& imp : scope->imports) {
    if (imp.kind == lang::ImportKind::Unqualified || imp.alias != name) continue;
    if (ClassDef* cls = lookupGlobal(imp.path)) return cls;
    // An imported constant (import Modelica.Constants.pi) is no class: the caller looks further.
    std::vector<std::string> package(imp.path.begin(), imp.path.end() - 1);
    if (ClassDef* holder = imp.path.size() > 1 ? lookupGlobal(package) : nullptr) {
      for (const lang::ComponentClause& clause : holder->components) {
        for (const lang::ComponentDecl& decl : clause.decls) {
          if (decl.name == imp.path.back()) return nullptr;
        }
      }
    }
    throw lang::ModelError(imp.loc, "import '" + dotted(imp.path) + "': no such class (imports "
                                    "name classes by their full name; add the library with -L)");
  }
  for (const lang::ImportClause& imp : scope->imports) {
    if (imp.kind != lang::ImportKind::Unqualified) continue;
    ClassDef* package = lookupGlobal(imp.path);
    if (!package) {
      throw lang::ModelError(imp.loc, "import '" + dotted(imp.path) +
                                          ".*': no such package (add the library with -L)");
    }
    if (ClassDef* cls = child(package, name)) return cls;
  }
  return nullptr;
}

void Library::requireSupported(const ClassDef& cls, const std::string& user) {
  // An external object (the MSL's table and random-number objects) is made by external C code.
  for (const lang::ExtendsClause& ext : cls.extends) {
    if (ext.base.str() != "ExternalObject" || nativeExternalObject(cls) ||
        compiledExternalObject(cls))
      continue;
    std::string made;
    for (const lang::ClassPtr& c : cls.classes) {
      if (c->name == "constructor" && c->external && !c->external->functionName.empty())
        made = " (its constructor is the C function '" + c->external->functionName + "')";
    }
    throw lang::ModelError(ext.loc, "'" + fullName(&cls) + "', needed by '" + user +
                                        "', is an external object" + made +
                                        ", which pneumo cannot make: only external objects "
                                        "whose constructor is an external \"C\" function are "
                                        "supported");
  }
  if (cls.deferred.empty()) return;
  const lang::DeferredConstruct& d = cls.deferred.front();
  // enumeration(:) is valid Modelica that a redeclaration completes, not an unsupported construct.
  if (cls.isEnumeration && cls.literals.empty()) {
    throw lang::ModelError(d.loc, lang::restrictionName(cls.restriction) + std::string(" '") +
                                      fullName(&cls) + "' is " + d.what +
                                      ", whose literals are left open, and '" + user +
                                      "' uses it: " + d.hint);
  }
  throw lang::ModelError(d.loc, d.what + " is not supported yet (used in " +
                                    lang::restrictionName(cls.restriction) + " '" + fullName(&cls) +
                                    "', needed by '" + user + "')" +
                                    (d.hint.empty() ? "" : ": " + d.hint));
}

std::string Library::fullName(const ClassDef* cls) {
  std::string name = cls->name;
  for (const ClassDef* p = cls->parent; p; p = p->parent) name = p->name + "." + name;
  return name;
}

}  // namespace pneumo::flat
