// Calls of external "C" functions (other than the ones pneumo implements itself,
// standard_tables.cpp): the C call's arguments from the external clause (written, or the
// default mapping), its annotations (Include, IncludeDirectory, Library, LibraryDirectory), the
// shared object compiled and loaded by external_library.h, and the outputs as its values: a
// number now when the arguments are constants, else a call evaluated at run time (Op::Call of a
// native function program).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/external_library.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

namespace {

namespace fs = std::filesystem;

// The strings of annotation entry `name` (a string or an array of strings).
std::vector<std::string> annotationStrings(const lang::Modification& annotation,
                                           const std::string& name) {
  std::vector<std::string> out;
  for (const lang::ElementModifier& m : annotation.args) {
    if (m.path.size() != 1 || m.path[0] != name || !m.mod || !m.mod->value) continue;
    const Expr& v = *m.mod->value;
    if (v.kind == ExprKind::String) out.push_back(v.text);
    if (v.kind == ExprKind::Array) {
      for (const ExprPtr& x : v.args) {
        if (x->kind == ExprKind::String) out.push_back(x->text);
      }
    }
  }
  return out;
}

ExternalArgument::Type cTypeOf(BaseType t) {
  switch (t) {
    case BaseType::Real:
      return ExternalArgument::Type::Real;
    case BaseType::Boolean:
      return ExternalArgument::Type::Boolean;
    default:
      return ExternalArgument::Type::Integer;
  }
}

// The sources of the Modelica Standard Library's libraries (its BuildProjects), when only its
// C sources are at hand: a library NAME is NAME.c otherwise.
std::vector<std::string> librarySources(const std::string& name) {
  if (name == "ModelicaExternalC")
    return {"ModelicaFFT.c", "ModelicaInternal.c", "ModelicaRandom.c", "ModelicaStrings.c"};
  if (name == "ModelicaStandardTables")
    return {"ModelicaStandardTables.c", "ModelicaStandardTablesUsertab.c"};
  return {name + ".c"};
}

bool hasLibrary(const std::string& dir, const std::string& name) {
  std::error_code ec;
  return fs::exists(dir + "/lib" + name + ".so", ec) || fs::exists(dir + "/lib" + name + ".a", ec);
}

}  // namespace

// The annotations of fn's external clause into c; directories default to the top-level
// package's Resources. The library folders searched go to *libraryDirs (for messages).
void Flattener::describeExternalCall(const FunctionInfo& info, ExternalCall& c,
                                     std::vector<std::string>* libraryDirs) {
  ClassDef* fn = info.cls;
  const lang::ExternalDecl& ext = *info.external;
  c.function = ext.functionName.empty() ? fn->name : ext.functionName;
  for (const std::string& s : annotationStrings(ext.annotation, "Include")) c.include += s + "\n";
  ClassDef* top = fn;
  while (top->parent) top = top->parent;
  const SourceLoc& at = ext.loc;
  std::string topFolder = top->directory;
  if (topFolder.empty() && top->loc.file)
    topFolder = fs::path(top->loc.file->path).parent_path().string();
  if (topFolder.empty()) topFolder = ".";
  const auto folders = [&](const std::string& name, const std::string& fallback) {
    std::vector<std::string> out;
    for (const std::string& d : annotationStrings(ext.annotation, name))
      out.push_back(resolveFile(d, at));
    if (out.empty()) out.push_back(topFolder + "/Resources/" + fallback);
    return out;
  };
  c.includeDirs = folders("IncludeDirectory", "Include");
  // Each library from a LibraryDirectory (or its platform folder), else from the C sources next
  // to it, else from the linker's own search path (system libraries such as m).
  *libraryDirs = folders("LibraryDirectory", "Library");
  for (const std::string& name : annotationStrings(ext.annotation, "Library")) {
    bool found = false;
    for (const std::string& d : *libraryDirs) {
      for (const char* sub : {"", "/linux64", "/x86_64-linux"}) {
        if (found || !hasLibrary(d + sub, name)) continue;
        c.libraryDirs.push_back(d + sub);
        c.libraries.push_back(name);
        found = true;
      }
      const std::string sources = fs::path(d).parent_path().string() + "/C-Sources";
      if (found) continue;
      std::vector<std::string> files;
      for (const std::string& s : librarySources(name)) {
        std::error_code ec;
        if (fs::exists(sources + "/" + s, ec)) files.push_back(sources + "/" + s);
      }
      if (files.empty()) continue;
      c.sources.insert(c.sources.end(), files.begin(), files.end());
      c.includeDirs.push_back(sources);
      found = true;
    }
    if (!found) c.libraries.push_back(name);
  }
}

// The destructor of the external object whose constructor is ctor, loaded.
std::shared_ptr<const ExternalFunction> Flattener::objectDestructor(const FunctionInfo& ctor,
                                                                    const SourceLoc& loc) {
  ClassDef* owner = ctor.cls->parent;
  ClassDef* dtor = nullptr;
  for (const lang::ClassPtr& c : owner ? owner->classes : std::vector<lang::ClassPtr>{}) {
    if (c->name == "destructor" && c->external) dtor = c.get();
  }
  if (!dtor) return nullptr;
  const FunctionInfo& info = functionInfo(dtor, loc);
  ExternalCall c;
  std::vector<std::string> dirs;
  describeExternalCall(info, c, &dirs);
  ExternalArgument object;
  object.type = ExternalArgument::Type::Object;
  c.args.push_back(object);
  try {
    return loadExternalFunction(c);
  } catch (const std::runtime_error& e) {
    throw ModelError(
        loc, "the destructor of '" + Library::fullName(owner) + "' cannot be called: " + e.what());
  }
}

void Flattener::externalC(const FunctionInfo& info, const Expr& call) {
  ClassDef* fn = info.cls;
  const lang::ExternalDecl& ext = *info.external;
  const std::string cName = ext.functionName.empty() ? fn->name : ext.functionName;
  const std::string where = frame_->where.empty() ? "" : " (in '" + frame_->where + "')";
  const std::string what = "'" + info.name + "' (the C function '" + cName + "')";
  const Scope scope{nullptr, fn};

  // The C arguments: the written ones, or the default mapping (the inputs, each array followed
  // by its sizes as size_t; the outputs too when there is not exactly one).
  struct Argument {
    ExternalArgument arg;
    std::vector<Ex> values;               // an input's values
    const FunctionVar* output = nullptr;  // an output's variable
  };
  std::vector<Argument> args;
  const auto addVariable = [&](const FunctionVar& v, const SourceLoc& loc) {
    const bool isInput = v.causality == lang::Causality::Input;
    Argument a;
    // A String input: its text, known when the model is translated, is passed as a C string.
    if (v.type == BaseType::String && isInput && v.dims.empty() && frame_->strings.count(v.name)) {
      a.arg.type = ExternalArgument::Type::String;
      a.arg.text = frame_->strings.at(v.name);
      args.push_back(std::move(a));
      return;
    }
    if (v.type == BaseType::String || v.record) {
      throw ModelError(loc, what + ": " + (v.record ? "record" : "String") + " argument '" +
                                v.name + "' of an external C function is not supported yet" +
                                where);
    }
    a.arg.type = v.externalObject ? ExternalArgument::Type::Object : cTypeOf(v.type);
    a.arg.output = !isInput;
    std::vector<std::string> keys;
    if (v.dims.empty()) {
      keys.push_back(v.name);
    } else {
      const std::vector<int>& dims = frame_->dims.at(v.name);
      for (const std::vector<int>& idx : allIndices(dims)) keys.push_back(v.name + indexText(idx));
      a.arg.count = keys.size();
      // An empty array is passed as one unused element.
      if (keys.empty()) a.arg.count = 1;
    }
    if (isInput) {
      for (const std::string& k : keys) {
        auto it = frame_->env.find(k);
        if (it == frame_->env.end())
          throw ModelError(loc, what + ": the input '" + k + "' has no value" + where);
        a.values.push_back(it->second.ex);
      }
      if (keys.empty()) a.values.push_back(model_.graph.zero());
    } else {
      a.output = &v;
    }
    args.push_back(std::move(a));
  };
  const FunctionVar* result = nullptr;
  if (ext.explicitCall) {
    for (const ExprPtr& e : ext.args) {
      if (e->kind == ExprKind::Ref && e->ref.parts.size() == 1 &&
          e->ref.parts[0].subscripts.empty()) {
        if (const FunctionVar* v = info.find(e->ref.parts[0].name)) {
          addVariable(*v, e->loc);
          continue;
        }
      }
      const Value v = translate(*e, scope);
      Argument a;
      a.arg.type = cTypeOf(v.type);
      a.values.push_back(v.ex);
      args.push_back(std::move(a));
    }
    if (ext.output) {
      if (ext.output->kind != ExprKind::Ref || ext.output->ref.parts.size() != 1 ||
          !(result = info.find(ext.output->ref.parts[0].name)) || !result->dims.empty()) {
        throw ModelError(ext.output->loc,
                         what + ": the value of the C function must be a scalar output");
      }
    }
  } else {
    if (info.outputs.size() == 1 && info.vars[info.outputs[0]].dims.empty())
      result = &info.vars[info.outputs[0]];
    for (const FunctionVar& v : info.vars) {
      if (v.causality == lang::Causality::None || &v == result) continue;
      addVariable(v, ext.loc);
      if (v.dims.empty()) continue;
      for (int d : frame_->dims.at(v.name)) {
        Argument size;
        size.arg.type = ExternalArgument::Type::Size;
        size.values.push_back(model_.graph.constant(d));
        args.push_back(std::move(size));
      }
    }
  }
  if (result && (result->type == BaseType::String || result->record)) {
    throw ModelError(ext.loc, what +
                                  ": a String or record result of an external C function is not "
                                  "supported yet" +
                                  where);
  }

  ExternalCall c;
  std::vector<std::string> libraryDirs;
  describeExternalCall(info, c, &libraryDirs);
  const std::vector<std::string> libraries = annotationStrings(ext.annotation, "Library");
  if (result) {
    c.returns = true;
    c.result.type = result->externalObject ? ExternalArgument::Type::Object : cTypeOf(result->type);
  }
  for (const Argument& a : args) c.args.push_back(a.arg);

  std::shared_ptr<const ExternalFunction> loaded;
  try {
    loaded = loadExternalFunction(c);
  } catch (const std::runtime_error& e) {
    std::string why = e.what();
    for (const std::string& name : libraries) {
      if (why.find("cannot find -l" + name) != std::string::npos) {
        std::string dirs;
        for (const std::string& d : libraryDirs) dirs += (dirs.empty() ? "'" : ", '") + d + "'";
        why = "its library '" + name +
              "' (annotation Library) is neither in the LibraryDirectory " + dirs +
              " (nor its linux64 or x86_64-linux folder), nor as C sources in a C-Sources "
              "folder next to it, nor a system library; give LibraryDirectory the folder that "
              "holds lib" +
              name + ".so or lib" + name + ".a";
      }
    }
    throw ModelError(call.loc, what + " cannot be called: " + why + where);
  }

  // The outputs' places among the C call's outputs: the result first, then the arguments'.
  std::map<std::string, std::size_t> outputAt;
  std::size_t next = 0;
  if (result) outputAt[result->name] = next++;
  for (const Argument& a : args) {
    if (!a.output) continue;
    if (!outputAt.count(a.output->name)) outputAt[a.output->name] = next;
    next += a.arg.count ? a.arg.count : 1;
  }
  std::vector<Ex> inputs;
  // An impure function is called when the model runs, even on constant arguments, unless it
  // has no outputs (a call for its side effect, made once now).
  bool constant = !fn->isImpure || info.outputs.empty();
  for (const Argument& a : args) {
    for (Ex x : a.values) {
      inputs.push_back(x);
      constant = constant && model_.graph.isConst(x);
    }
  }
  const auto set = [&](const std::string& name, const std::function<Ex(std::size_t)>& valueAt) {
    const FunctionVar* v = info.find(name);
    auto it = outputAt.find(name);
    if (it == outputAt.end()) return;
    if (v->dims.empty()) {
      frame_->env[name] = Value{valueAt(it->second), v->type, v->enumName};
      return;
    }
    std::size_t k = it->second;
    for (const std::vector<int>& idx : allIndices(frame_->dims.at(name)))
      frame_->env[name + indexText(idx)] = Value{valueAt(k++), v->type, v->enumName};
  };
  if (constant) {
    // Evaluated now, as the flattener folds any constant expression.
    std::vector<double> in, out(loaded->numOutputs());
    for (Ex x : inputs) {
      double value = 0.0;
      model_.graph.isConst(x, &value);
      in.push_back(value);
    }
    std::string message;
    void* made = nullptr;
    if (!loaded->call(in.data(), out.data(), &message, &made))
      throw ModelError(call.loc, what + " stopped with the error: " + message + where);
    // A constructor: the object is kept with its destructor, and its handle is the value.
    if (result && result->externalObject)
      out[0] = registerExternalObject(made, objectDestructor(info, call.loc));
    for (std::size_t k : info.outputs) {
      set(info.vars[k].name, [&](std::size_t i) { return model_.graph.constant(out[i]); });
    }
    return;
  }
  if (result && result->externalObject) {
    throw ModelError(call.loc, what +
                                   " makes an external object: its arguments must be known "
                                   "before simulation (parameters or constants)" +
                                   where);
  }
  if (info.outputs.empty()) {
    throw ModelError(call.loc, what +
                                   " has no outputs: calling it for its side effect on values "
                                   "that change while the model runs is not supported yet" +
                                   where);
  }
  // At run time: one native program per loaded function, whose failure is reported where the
  // call is written (the solver then sees a NaN).
  auto& program = externalPrograms_[loaded.get()];
  if (!program) {
    auto p = std::make_shared<sym::FunctionProgram>();
    p->name = info.name;
    for (std::uint32_t k = 0; k < loaded->numInputs(); ++k) p->inputSlots.push_back(k);
    for (std::uint32_t k = 0; k < loaded->numOutputs(); ++k) p->outputSlots.push_back(k);
    p->numSlots = static_cast<std::uint32_t>(std::max(loaded->numInputs(), loaded->numOutputs()));
    const std::string place = call.loc.str() + ": error: " + what + " stopped with the error: ";
    p->native = [loaded, place](const double* in, double* out) {
      std::string message;
      if (loaded->call(in, out, &message)) return true;
      std::cerr << place << message << "\n";
      return false;
    };
    program = std::move(p);
  }
  // The argument list is made at the first output (as a single call would make it).
  std::optional<Ex> list;
  for (std::size_t k : info.outputs) {
    set(info.vars[k].name, [&](std::size_t i) {
      if (!list) list = model_.graph.argumentList(inputs);
      return model_.graph.callOnList(program, static_cast<std::uint32_t>(i), inputs.size(), *list);
    });
  }
}

}  // namespace pneumo::flat::detail
