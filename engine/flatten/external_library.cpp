#include "engine/flatten/external_library.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "engine/lang/system_command.h"

namespace pneumo::flat::detail {

namespace {

// ModelicaUtilities.h as the loaded code sees it (the functions of the Modelica
// specification's section 12.9.6 that a C function may call).
constexpr const char* kUtilitiesHeader = R"(#ifndef PNEUMO_MODELICA_UTILITIES_H
#define PNEUMO_MODELICA_UTILITIES_H
#include <stdarg.h>
#include <stddef.h>
#if defined(__GNUC__)
#define PNEUMO_NORETURN __attribute__((noreturn))
#define PNEUMO_FORMAT(f, a) __attribute__((format(printf, f, a)))
#else
#define PNEUMO_NORETURN
#define PNEUMO_FORMAT(f, a)
#endif
void ModelicaMessage(const char* string);
void ModelicaFormatMessage(const char* format, ...) PNEUMO_FORMAT(1, 2);
void ModelicaVFormatMessage(const char* format, va_list args);
void ModelicaWarning(const char* string);
void ModelicaFormatWarning(const char* format, ...) PNEUMO_FORMAT(1, 2);
void ModelicaVFormatWarning(const char* format, va_list args);
PNEUMO_NORETURN void ModelicaError(const char* string);
PNEUMO_NORETURN void ModelicaFormatError(const char* format, ...) PNEUMO_FORMAT(1, 2);
PNEUMO_NORETURN void ModelicaVFormatError(const char* format, va_list args);
char* ModelicaAllocateString(size_t len);
char* ModelicaAllocateStringWithErrorReturn(size_t len);
char* ModelicaDuplicateString(const char* str);
char* ModelicaDuplicateStringWithErrorReturn(const char* str);
#endif
)";

// Their definitions, compiled once into their own shared object that the glue and the
// libraries compiled from sources link: messages and warnings go to standard error; an error
// jumps back to the glue with its message; strings live until the call returns.
constexpr const char* kUtilitiesSource = R"(#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ModelicaUtilities.h"
jmp_buf* pneumo_jump = NULL;
char pneumo_message[4096];
static void** pneumo_strings = NULL;
static size_t pneumo_string_count = 0, pneumo_string_capacity = 0;
void pneumo_free_strings(void) {
  size_t k;
  for (k = 0; k < pneumo_string_count; ++k) free(pneumo_strings[k]);
  pneumo_string_count = 0;
}
void ModelicaMessage(const char* string) { fputs(string, stderr); }
void ModelicaVFormatMessage(const char* format, va_list args) { vfprintf(stderr, format, args); }
void ModelicaFormatMessage(const char* format, ...) {
  va_list args;
  va_start(args, format);
  ModelicaVFormatMessage(format, args);
  va_end(args);
}
void ModelicaWarning(const char* string) { fprintf(stderr, "warning: %s\n", string); }
void ModelicaVFormatWarning(const char* format, va_list args) {
  fputs("warning: ", stderr);
  vfprintf(stderr, format, args);
  fputc('\n', stderr);
}
void ModelicaFormatWarning(const char* format, ...) {
  va_list args;
  va_start(args, format);
  ModelicaVFormatWarning(format, args);
  va_end(args);
}
void ModelicaVFormatError(const char* format, va_list args) {
  vsnprintf(pneumo_message, sizeof pneumo_message, format, args);
  if (pneumo_jump) longjmp(*pneumo_jump, 1);
  fprintf(stderr, "error: %s\n", pneumo_message);
  abort();
}
void ModelicaFormatError(const char* format, ...) {
  va_list args;
  va_start(args, format);
  ModelicaVFormatError(format, args);
  va_end(args);
}
void ModelicaError(const char* string) { ModelicaFormatError("%s", string); }
char* ModelicaAllocateStringWithErrorReturn(size_t len) {
  char* s;
  if (pneumo_string_count == pneumo_string_capacity) {
    size_t capacity = pneumo_string_capacity ? 2 * pneumo_string_capacity : 16;
    void** grown = (void**)realloc(pneumo_strings, capacity * sizeof(void*));
    if (!grown) return NULL;
    pneumo_strings = grown;
    pneumo_string_capacity = capacity;
  }
  s = (char*)malloc(len + 1);
  if (!s) return NULL;
  s[len] = '\0';
  pneumo_strings[pneumo_string_count++] = s;
  return s;
}
char* ModelicaAllocateString(size_t len) {
  char* s = ModelicaAllocateStringWithErrorReturn(len);
  if (!s) ModelicaFormatError("cannot allocate a string of %lu characters", (unsigned long)len);
  return s;
}
char* ModelicaDuplicateStringWithErrorReturn(const char* str) {
  char* s = ModelicaAllocateStringWithErrorReturn(strlen(str));
  if (s) strcpy(s, str);
  return s;
}
char* ModelicaDuplicateString(const char* str) {
  char* s = ModelicaAllocateString(strlen(str));
  strcpy(s, str);
  return s;
}
)";

const char* cType(ExternalArgument::Type t) {
  switch (t) {
    case ExternalArgument::Type::Real:
      return "double";
    case ExternalArgument::Type::Size:
      return "size_t";
    case ExternalArgument::Type::Object:
      return "void*";
    case ExternalArgument::Type::String:
      return "const char*";
    default:
      return "int";
  }
}

// text as the body of a C string literal (octal escapes for all but plain characters).
std::string cStringBody(const std::string& text) {
  std::string out;
  for (unsigned char ch : text) {
    if (std::isalnum(ch) || ch == ' ' || ch == '.' || ch == '_' || ch == '[' || ch == ']' ||
        ch == ',') {
      out.push_back(static_cast<char>(ch));
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", ch);
      out += buf;
    }
  }
  return out;
}

// The C text of the glue: pneumo_external_call(in, out, message) converts the inputs, calls
// the function under a setjmp that ModelicaError returns to, and converts the outputs.
std::string glueSource(const ExternalCall& call) {
  std::ostringstream c;
  c << "#include <math.h>\n#include <setjmp.h>\n#include <stddef.h>\n#include "
       "\"ModelicaUtilities.h\"\n"
       "extern jmp_buf* pneumo_jump;\nextern char pneumo_message[];\n"
       "void pneumo_free_strings(void);\n/* Include annotation */\n"
    << call.include << "\n";
  if (call.include.empty()) {
    c << (call.returns ? cType(call.result.type) : "void") << " " << call.function << "(";
    for (std::size_t k = 0; k < call.args.size(); ++k) {
      const ExternalArgument& a = call.args[k];
      c << (k ? ", " : "") << (!a.output && a.count ? "const " : "") << cType(a.type)
        << (a.output || a.count ? "*" : "");
    }
    c << (call.args.empty() ? "void" : "") << ");\n";
  }
  c << "int pneumo_external_call(const double* in, double* out, const char** message,\n"
       "                         void* const* objects, void** made) {\n"
       "  jmp_buf jump;\n  jmp_buf* outer = pneumo_jump;\n";
  for (std::size_t k = 0; k < call.args.size(); ++k) {
    const ExternalArgument& a = call.args[k];
    c << "  " << cType(a.type) << " a" << k;
    if (a.count) c << "[" << a.count << "]";
    c << ";\n";
  }
  if (call.returns) c << "  " << cType(call.result.type) << " r;\n";
  c << "  size_t i;\n  (void)i;\n  (void)objects;\n  (void)made;\n  pneumo_jump = &jump;\n"
       "  if (setjmp(jump)) {\n    pneumo_jump = outer;\n    pneumo_free_strings();\n"
       "    *message = pneumo_message;\n    return 1;\n  }\n";
  std::size_t in = 0, out = call.returns ? 1 : 0;
  for (std::size_t k = 0; k < call.args.size(); ++k) {
    const ExternalArgument& a = call.args[k];
    // Integers and handles arrive as exact doubles (rounded, should a difference quotient
    // have moved them).
    const std::string cast = a.type == ExternalArgument::Type::Real ? "" : "(long)floor(0.5 + ";
    const std::string end = a.type == ExternalArgument::Type::Real ? "" : ")";
    if (a.type == ExternalArgument::Type::String) {
      c << "  a" << k << " = \"" << cStringBody(a.text) << "\";\n";
    } else if (a.output) {
      // An output starts at zero.
      if (a.count)
        c << "  for (i = 0; i < " << a.count << "; ++i) a" << k << "[i] = 0;\n";
      else
        c << "  a" << k << " = 0;\n";
    } else if (a.count) {
      c << "  for (i = 0; i < " << a.count << "; ++i) a" << k << "[i] = " << cast << "in[" << in
        << " + i]" << end << ";\n";
      in += a.count;
    } else {
      if (a.type == ExternalArgument::Type::Object)
        c << "  a" << k << " = objects[" << cast << "in[" << in++ << "]" << end << "];\n";
      else
        c << "  a" << k << " = " << cast << "in[" << in++ << "]" << end << ";\n";
    }
  }
  c << "  " << (call.returns ? "r = " : "") << call.function << "(";
  for (std::size_t k = 0; k < call.args.size(); ++k)
    c << (k ? ", " : "") << (call.args[k].output && !call.args[k].count ? "&" : "") << "a" << k;
  c << ");\n";
  if (call.returns && call.result.type == ExternalArgument::Type::Object)
    c << "  *made = r;\n  out[0] = 0;\n";
  else if (call.returns)
    c << "  out[0] = (double)r;\n";
  for (std::size_t k = 0; k < call.args.size(); ++k) {
    const ExternalArgument& a = call.args[k];
    if (!a.output) continue;
    if (a.count) {
      c << "  for (i = 0; i < " << a.count << "; ++i) out[" << out << " + i] = (double)a" << k
        << "[i];\n";
      out += a.count;
    } else {
      c << "  out[" << out++ << "] = (double)a" << k << ";\n";
    }
  }
  c << "  pneumo_jump = outer;\n  pneumo_free_strings();\n  *message = 0;\n  return 0;\n}\n";
  return c.str();
}

std::string firstLines(const std::string& text, int lines) {
  std::size_t end = 0;
  for (int k = 0; k < lines && end != std::string::npos; ++k) {
    end = text.find('\n', end == 0 ? 0 : end + 1);
  }
  return end == std::string::npos ? text : text.substr(0, end);
}

}  // namespace

namespace {

// The external objects made so far: their pointers (0 is no object) and destructors.
struct ObjectRegistry {
  std::vector<void*> objects = {nullptr};
  std::vector<std::shared_ptr<const ExternalFunction>> destructors = {nullptr};
  ~ObjectRegistry() { destroy(); }
  void destroy() {
    for (std::size_t k = objects.size(); k-- > 1;) {
      if (!objects[k]) continue;
      const double handle = static_cast<double>(k);
      double unused = 0.0;
      std::string message;
      if (destructors[k]) destructors[k]->call(&handle, &unused, &message);
      objects[k] = nullptr;
    }
  }
};

ObjectRegistry& registry() {
  static ObjectRegistry r;
  return r;
}

}  // namespace

double registerExternalObject(void* object, std::shared_ptr<const ExternalFunction> destructor) {
  registry().objects.push_back(object);
  registry().destructors.push_back(std::move(destructor));
  return static_cast<double>(registry().objects.size() - 1);
}

void destroyExternalObjects() { registry().destroy(); }

bool ExternalFunction::call(const double* in, double* out, std::string* message,
                            void** made) const {
  const char* error = nullptr;
  void* object = nullptr;
  const int status = glue_(in, out, &error, registry().objects.data(), &object);
  if (made) *made = object;
  if (status == 0) return true;
  if (message) *message = error ? error : "";
  return false;
}

std::string externalCacheFolder() {
  std::string base;
  if (const char* p = std::getenv("PNEUMO_CACHE"); p && *p)
    base = p;
  else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    base = std::string(x) + "/pneumo";
  else if (const char* home = std::getenv("HOME"); home && *home)
    base = std::string(home) + "/.cache/pneumo";
  else
    base = (std::filesystem::temp_directory_path() / "pneumo").string();
  return base + "/external";
}

namespace {

// Compiles into folder/NAME-KEY.so (KEY a hash of keyText and the command but its argument
// `unkeyed`, a per-process file name) unless it is there; gives its path. The command's "-o"
// target is added here.
std::string compiled(const std::string& name, std::vector<std::string> command,
                     const std::string& keyText, const std::string& what,
                     const std::string& unkeyed = {}) {
  std::string text = keyText;
  for (const std::string& a : command)
    if (unkeyed.empty() || a != unkeyed) text.append("\n").append(a);
  char key[17];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(lang::fnv1a(text)));
  const std::string folder = externalCacheFolder();
  const std::string object = folder + "/" + name + "-" + key + ".so";
  std::error_code ec;
  if (std::filesystem::exists(object, ec)) return object;
  const std::string part = object + ".part" + std::to_string(getpid());
  command.push_back("-o");
  command.push_back(part);
  const lang::CommandResult ran = lang::runCommand(command);
  const int status = ran.status;
  const std::string& output = ran.output;
  if (status == -1 || status == 127) {
    std::filesystem::remove(part, ec);
    throw std::runtime_error("the C compiler '" + command[0] +
                             "' cannot be run, which external C functions need: install a C "
                             "compiler (gcc or clang), or name one in $CC");
  }
  if (status != 0) {
    std::filesystem::remove(part, ec);
    throw std::runtime_error("the C compiler failed on " + what + ":\n" + firstLines(output, 12));
  }
  std::filesystem::rename(part, object, ec);
  if (ec) throw std::runtime_error("cannot store '" + object + "': " + ec.message());
  return object;
}

// Writes path with text unless it holds it (by a rename, for concurrent runs).
void writeFile(const std::string& path, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream have;
  have << in.rdbuf();
  if (in && have.str() == text) return;
  const std::string part = path + ".part" + std::to_string(getpid());
  std::ofstream(part, std::ios::binary) << text;
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec) throw std::runtime_error("cannot write '" + path + "': " + ec.message());
}

}  // namespace

std::shared_ptr<const ExternalFunction> loadExternalFunction(const ExternalCall& call) {
  std::size_t inputs = 0, outputs = call.returns ? 1 : 0;
  for (const ExternalArgument& a : call.args)
    (a.output ? outputs : inputs) += a.count ? a.count : 1;
  const char* cc = std::getenv("CC");
  const std::string compiler = cc && *cc ? cc : "cc";
  const std::string folder = externalCacheFolder();

  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const ExternalFunction>> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  std::error_code ec;
  std::filesystem::create_directories(folder + "/include", ec);
  if (ec)
    throw std::runtime_error("cannot create the cache folder '" + folder + "': " + ec.message() +
                             " (set PNEUMO_CACHE to a writable folder)");
  writeFile(folder + "/include/ModelicaUtilities.h", kUtilitiesHeader);
  const std::vector<std::string> flags = {compiler,  "-O2", "-fPIC",
                                          "-shared", "-w",  "-I" + folder + "/include"};
  // ModelicaUtilities, then the library compiled from sources (one object each, so the state
  // the C code keeps in static variables is shared by all the functions that use it).
  writeFile(folder + "/include/pneumo_modelica_utilities.c", kUtilitiesSource);
  std::vector<std::string> command = flags;
  command.push_back(folder + "/include/pneumo_modelica_utilities.c");
  const std::string utilities =
      compiled("utilities", command, kUtilitiesSource, "ModelicaUtilities");
  std::string sources;
  if (!call.sources.empty()) {
    command = flags;
    std::string text;
    for (const std::string& d : call.includeDirs) command.push_back("-I" + d);
    for (const std::string& s : call.sources) {
      std::ifstream f(s, std::ios::binary);
      std::ostringstream t;
      t << f.rdbuf();
      text.append("\n").append(t.str());
      command.push_back(s);
    }
    command.insert(command.end(), {utilities, "-lm"});
    sources = compiled("sources", command, text, "the C sources of '" + call.function + "'");
  }
  const std::string source = glueSource(call);
  const std::string gluePath = folder + "/include/glue-" + std::to_string(getpid()) + ".c";
  command = flags;
  for (const std::string& d : call.includeDirs) command.push_back("-I" + d);
  command.push_back(gluePath);
  if (!sources.empty()) command.push_back(sources);
  command.push_back(utilities);
  for (const std::string& d : call.libraryDirs) {
    command.push_back("-L" + d);
    command.push_back("-Wl,-rpath," + d);
  }
  for (const std::string& l : call.libraries) command.push_back("-l" + l);
  command.insert(command.end(), {"-lm", "-Wl,-Bsymbolic"});
  std::string keyText = source;
  std::string object;
  {
    // The glue's key leaves out the glue's own (per-process) file name.
    std::vector<std::string> keyed = command;
    keyed.erase(std::find(keyed.begin(), keyed.end(), gluePath));
    for (const std::string& a : keyed) keyText.append("\n").append(a);
  }
  if (auto it = loaded.find(keyText); it != loaded.end()) return it->second;
  {
    std::ofstream(gluePath) << source;
    try {
      object = compiled("glue", command, keyText, "the call of '" + call.function + "'", gluePath);
    } catch (...) {
      std::filesystem::remove(gluePath, ec);
      throw;
    }
    std::filesystem::remove(gluePath, ec);
  }
  void* handle = dlopen(object.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const std::string why = dlerror();
    if (why.find("undefined symbol: " + call.function) != std::string::npos) {
      throw std::runtime_error("the C function '" + call.function +
                               "' is defined neither by the Include annotation nor by a library "
                               "(name its library in the Library annotation)");
    }
    throw std::runtime_error("cannot load '" + object + "': " + why);
  }
  auto glue = reinterpret_cast<ExternalFunction::Glue>(dlsym(handle, "pneumo_external_call"));
  if (!glue) throw std::runtime_error("'" + object + "' has no pneumo_external_call");
  auto fn = std::make_shared<const ExternalFunction>(glue, inputs, outputs);
  loaded[keyText] = fn;
  return fn;
}

}  // namespace pneumo::flat::detail
