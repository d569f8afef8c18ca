#include "codegen/native_tapes.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/system_compiler.h"
#include "codegen/tape_printer.h"

namespace pneumo::codegen {

namespace {

// The tapes compiled, each as the function pneumo_native_<name>.
struct NativeTape {
  const char* name;
  const sym::Tape& (*tape)(const structure::CompiledModel&);
  sim::NativeFn sim::NativeFunctions::*function;
};
constexpr NativeTape kTapes[] = {
    {"residual",
     [](const structure::CompiledModel& m) -> const sym::Tape& { return m.residualTape; },
     &sim::NativeFunctions::residual},
    {"jacobian",
     [](const structure::CompiledModel& m) -> const sym::Tape& { return m.jacobianTape; },
     &sim::NativeFunctions::jacobian},
    {"roots",
     [](const structure::CompiledModel& m) -> const sym::Tape& { return m.events.crossingTape; },
     &sim::NativeFunctions::roots},
};
// No contraction into fused multiply-adds: the interpreter's values, bit for bit.
constexpr const char* kFlags[] = {"-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-math-errno",
                                  "-w"};

bool compilable(const sym::Tape& tape) {
  return tape.instructions().size() <= kMaxNativeInstructions;
}

std::string symbolName(const NativeTape& t) { return std::string("pneumo_native_") + t.name; }

std::string runtimeFile(const std::string& name) {
  for (const auto& [file, text] : runtimeFiles()) {
    if (file == name) return text;
  }
  throw std::logic_error("pneumo internal error: " + name + " is not embedded");
}

std::string defaultCacheDir() {
  if (const char* p = std::getenv("PNEUMO_CACHE"); p && *p) return p;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/pneumo";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.cache/pneumo";
  return (std::filesystem::temp_directory_path() / "pneumo").string();
}

// The first lines of a compiler's output, for the error message.
std::string headOf(const std::string& text, int lines) {
  std::string out;
  std::size_t start = 0;
  for (int k = 0; k < lines && start < text.size(); ++k) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    out += "\n  " + text.substr(start, end - start);
    start = end + 1;
  }
  return out;
}

// The body of a tape's native function: the parameter-only instructions inside
// `if (recompute)`, which keeps in kept[] the values the others read; then the others and the
// outputs.
std::string partedBody(TapePrinter& printer, const sym::Tape& tape, const BankReader& read) {
  const std::size_t invariantEnd = tape.numInvariant(), end = tape.instructions().size();
  std::vector<std::string> slot(tape.workSize());
  std::string invariant, rest;
  printer.printRange(tape, 0, invariantEnd, read, invariant, "    ", slot);
  // The slots the rest reads (or returns) before writing them hold parameter-only values.
  std::vector<char> written(tape.workSize(), 0), readFirst(tape.workSize(), 0);
  for (std::size_t i = invariantEnd; i < end; ++i) {
    const sym::Instr& in = tape.instructions()[i];
    const std::uint32_t operands[3] = {in.a, in.b, in.c};
    for (int k = 0; k < sym::arity(in.op); ++k) {
      if (!written[operands[k]]) readFirst[operands[k]] = 1;
    }
    // A call reads its arguments' slots too.
    if (sym::isCallOp(in.op)) {
      for (std::uint32_t arg : tape.calls().at(in.c).argSlots) {
        if (!written[arg]) readFirst[arg] = 1;
      }
    }
    written[in.dst] = 1;
  }
  for (std::uint32_t s : tape.outputSlots()) {
    if (!written[s]) readFirst[s] = 1;
  }
  // Computed ones (named v<i>) are kept; literals and bank reads are printed again.
  std::size_t numKept = 0;
  for (std::size_t s = 0; s < slot.size(); ++s) {
    const bool named = slot[s].size() >= 2 && slot[s][0] == 'v' &&
                       std::isdigit(static_cast<unsigned char>(slot[s][1]));
    if (!readFirst[s] || !named) continue;
    const std::string kept = "kept[" + std::to_string(numKept++) + "]";
    invariant += "    " + kept + " = " + slot[s] + ";\n";
    slot[s] = kept;
  }
  printer.printRange(tape, invariantEnd, end, read, rest, "  ", slot);
  std::string body;
  if (!invariant.empty()) body += "  if (recompute) {\n" + invariant + "  }\n";
  body += "  (void)recompute;\n" + rest;
  for (std::size_t i = 0; i < tape.outputSlots().size(); ++i)
    body += "  out[" + std::to_string(i) + "] = " + slot[tape.outputSlots()[i]] + ";\n";
  return body;
}

// "SIZE HASH" of a file's bytes (its check line), "" when it cannot be read.
std::string checkLineOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return "";
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(bytes)));
  return std::to_string(bytes.size()) + " " + hash;
}

// Why the cached object at path must not be loaded ("" when its bytes match its check file).
std::string damage(const std::string& path) {
  std::ifstream in(path + ".check");
  std::string expected;
  if (!in || !std::getline(in, expected)) return "it has no check file " + path + ".check";
  const std::string actual = checkLineOf(path);
  if (actual == expected) return "";
  return "its size and hash are " + (actual.empty() ? std::string("unreadable") : actual) +
         ", not " + expected;
}

}  // namespace

std::string nativeTapeSource(const structure::CompiledModel& model) {
  TableRegistry tables;
  FunctionRegistry programs;
  TapePrinter printer(tables, &programs);
  const BankReader read = [](std::uint32_t bank, std::uint32_t index) {
    return "in[" + std::to_string(bank) + "][" + std::to_string(index) + "]";
  };
  // One function per tape: out[i] = root i; tapes too long to compile quickly stay interpreted.
  std::string functions;
  for (const NativeTape& t : kTapes) {
    const sym::Tape& tape = t.tape(model);
    if (!compilable(tape)) continue;
    functions += "extern \"C\" void " + symbolName(t) +
                 "(const double* const* in, double* out, double* kept, int recompute) {\n";
    functions += "  (void)in;\n  (void)kept;\n" + partedBody(printer, tape, read);
    functions += "}\n\n";
  }
  std::string src =
      "// Generated by pneumo: the residual, Jacobian and root-function tapes of model '" +
      model.flat.name +
      "' as native code (codegen/native_tapes.h).\n#include <cmath>\n#include <limits>\n\n";
  std::string ops = runtimeFile("runtime/tape_ops.h");
  // The functions run at simulation time that the tapes call, in the file's own namespace.
  const std::string programText = programs.definitions(printer);
  src += ops + "\n" + tables.definitions() + "\n";
  if (!programText.empty()) src += "namespace {\n\n" + programText + "}  // namespace\n\n";
  src += functions;
  return src;
}

NativeTapes::~NativeTapes() {
  if (handle_) dlclose(handle_);
}

std::unique_ptr<NativeTapes> NativeTapes::build(const structure::CompiledModel& model,
                                                const NativeOptions& options) {
  const auto begin = std::chrono::steady_clock::now();
  const std::string compiler = options.compiler.empty() ? systemCompiler() : options.compiler;
  const std::string dir = options.cacheDir.empty() ? defaultCacheDir() : options.cacheDir;
  const std::string source = nativeTapeSource(model);
  std::string key = compiler;
  for (const char* f : kFlags) key += std::string(" ") + f;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fnv1a(key + "\n" + source)));
  std::unique_ptr<NativeTapes> tapes(new NativeTapes());
  tapes->path_ = dir + "/pneumo-" + hex + ".so";
  std::error_code ec;
  tapes->fromCache_ = std::filesystem::exists(tapes->path_, ec);
  if (tapes->fromCache_) {
    // Loading a truncated shared object would end the process with SIGBUS.
    if (const std::string why = damage(tapes->path_); !why.empty()) {
      tapes->cacheNote_ = "the cached native tapes '" + tapes->path_ + "' are damaged (" + why +
                          "): compiled again";
      tapes->fromCache_ = false;
    }
  }
  if (!tapes->fromCache_) {
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw std::runtime_error("cannot create the cache folder '" + dir + "': " + ec.message() +
                               " (set PNEUMO_CACHE to a writable folder)");
    // Compiled under a private name and renamed when complete: a concurrent run never loads half a
    // file.
    const std::string stem = dir + "/pneumo-" + hex + "." + std::to_string(getpid());
    const std::string cpp = stem + ".cpp", so = stem + ".so";
    {
      std::ofstream out(cpp);
      out << source;
      if (!out)
        throw std::runtime_error("cannot write '" + cpp +
                                 "' (set PNEUMO_CACHE to a writable folder)");
    }
    std::vector<std::string> argv{compiler};
    for (const char* f : kFlags) argv.push_back(f);
    argv.insert(argv.end(), {"-o", so, cpp});
    const CommandResult built = runCommand(argv);
    std::filesystem::remove(cpp, ec);
    if (built.status != 0) {
      const std::string why = built.status < 0
                                  ? "could not be started (is a C++ compiler installed? set CXX)"
                                  : "failed with status " + std::to_string(built.status) + ":" +
                                        headOf(built.output, 8);
      std::filesystem::remove(so, ec);
      throw std::runtime_error("compiling the native tapes: '" + commandLine(argv) + "' " + why);
    }
    // The check file first: a reader that sees the new object sees its check line too (a reader
    // that sees the new check line with the old object compiles again).
    const std::string check = checkLineOf(so);
    {
      std::ofstream out(stem + ".check");
      out << check << "\n";
      out.close();
      if (!out || check.empty())
        throw std::runtime_error("cannot write '" + stem +
                                 ".check' (set PNEUMO_CACHE to a writable folder)");
    }
    std::filesystem::rename(stem + ".check", tapes->path_ + ".check", ec);
    if (!ec) std::filesystem::rename(so, tapes->path_, ec);
    if (ec)
      throw std::runtime_error("cannot move the compiled tapes to '" + tapes->path_ +
                               "': " + ec.message());
  }
  tapes->handle_ = dlopen(tapes->path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!tapes->handle_) throw std::runtime_error("cannot load '" + tapes->path_ + "': " + dlerror());
  for (const NativeTape& t : kTapes) {
    if (!compilable(t.tape(model))) continue;
    void* f = dlsym(tapes->handle_, symbolName(t).c_str());
    if (!f)
      throw std::runtime_error("'" + tapes->path_ + "' has no " + symbolName(t) +
                               " (delete it to recompile)");
    tapes->functions_.*t.function = reinterpret_cast<sim::NativeFn>(f);
    tapes->compiled_ += std::string(tapes->compiled_.empty() ? "" : "+") + t.name;
  }
  tapes->compileMs_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  return tapes;
}

}  // namespace pneumo::codegen
