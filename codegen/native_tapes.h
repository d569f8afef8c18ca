// The simulation's hot tapes (residual, Jacobian, root functions) compiled to
// native code with the system C++ compiler and loaded with dlopen, as
// OpenModelica and Dymola compile a model before simulating it. The code is
// the tape printed op for op (tape_printer.h) and compiled without
// floating-point contraction, so it computes the interpreter's values bit for
// bit, only faster. Shared objects are cached by a hash of their source and
// compiler command, so a model is compiled once; beside each, NAME.so.check holds its size
// and a hash of its bytes, checked before it is loaded (a truncated file would crash the
// process with SIGBUS when mapped), and a damaged one is compiled again.
#pragma once

#include <memory>
#include <string>

#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::codegen {

// Tapes longer than this stay interpreted: the compiler's time grows faster than the
// instructions of straight-line code (a 60 000-instruction Jacobian takes it 30 s).
constexpr std::size_t kMaxNativeInstructions = 20000;

struct NativeOptions {
  // The compiler (default: $CXX, else c++).
  std::string compiler;
  // Where shared objects are kept (default: $PNEUMO_CACHE, else $XDG_CACHE_HOME/pneumo, else
  // ~/.cache/pneumo, else the system temporary folder).
  std::string cacheDir;
};

// A loaded shared object with the model's native tapes; unloaded on destruction.
class NativeTapes {
 public:
  ~NativeTapes();
  NativeTapes(const NativeTapes&) = delete;
  NativeTapes& operator=(const NativeTapes&) = delete;

  const sim::NativeFunctions& functions() const { return functions_; }
  // True when the shared object came from the cache (nothing was compiled).
  bool fromCache() const { return fromCache_; }
  double compileMs() const { return compileMs_; }
  const std::string& path() const { return path_; }
  // The tapes compiled, e.g. "residual+jacobian+roots" ("" when none was short enough).
  const std::string& compiled() const { return compiled_; }
  // Why a cached shared object was not used but compiled again (truncated, altered, without its
  // check file); "" when it was used or there was none.
  const std::string& cacheNote() const { return cacheNote_; }

  // Compiles (or finds in the cache) and loads the native tapes of model. Throws
  // std::runtime_error naming the compiler command and its first error lines when it fails.
  static std::unique_ptr<NativeTapes> build(const structure::CompiledModel& model,
                                            const NativeOptions& options = {});

 private:
  NativeTapes() = default;
  void* handle_ = nullptr;
  sim::NativeFunctions functions_;
  bool fromCache_ = false;
  double compileMs_ = 0.0;
  std::string path_;
  std::string compiled_;
  std::string cacheNote_;
};

// The C++ source of the native tapes (for tests and for reading).
std::string nativeTapeSource(const structure::CompiledModel& model);

}  // namespace pneumo::codegen
