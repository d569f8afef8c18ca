// External "C" functions made callable: a small C glue for one call signature, compiled with
// the system C compiler together with the function's Include code, its C sources and its
// libraries into a cached shared object, loaded with dlopen. The glue converts the engine's
// doubles to the C types and back, and provides ModelicaUtilities.h (ModelicaError and the
// others) to the loaded code; a ModelicaError ends the call with its message (not the process).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pneumo::flat::detail {

// One argument of the C call, in order, or its return value.
struct ExternalArgument {
  // Object: an external object's pointer, an Integer handle in the engine. String: a string
  // known when the model is translated (text), written into the glue as a C literal.
  enum class Type { Real, Integer, Boolean, Size, Object, String };
  Type type = Type::Real;
  std::string text;
  // Written by the C function (an output passed by pointer).
  bool output = false;
  // Elements of an array argument; 0 for a scalar.
  std::size_t count = 0;
};

struct ExternalCall {
  // The C function.
  std::string function;
  bool returns = false;
  ExternalArgument result;
  std::vector<ExternalArgument> args;
  // The Include annotation: C code or #include lines, written before the call. Without it
  // pneumo declares the function from the signature.
  std::string include;
  std::vector<std::string> includeDirs, libraryDirs;
  // Libraries linked (-lNAME), and C source files compiled in (for a library shipped as
  // sources).
  std::vector<std::string> libraries, sources;
};

// A loaded external function. Its inputs are the values of the input arguments in order
// (arrays element by element); its outputs the return value first, then the output
// arguments' values in order.
class ExternalFunction {
 public:
  using Glue = int (*)(const double* in, double* out, const char** message, void* const* objects,
                       void** made);
  ExternalFunction(Glue glue, std::size_t inputs, std::size_t outputs)
      : glue_(glue), inputs_(inputs), outputs_(outputs) {}
  // False when the function called ModelicaError (or ModelicaFormatError), whose message is
  // then in *message. A constructor of an external object gives the object in *made.
  bool call(const double* in, double* out, std::string* message, void** made = nullptr) const;
  std::size_t numInputs() const { return inputs_; }
  std::size_t numOutputs() const { return outputs_; }

 private:
  Glue glue_;
  std::size_t inputs_, outputs_;
};

// The call compiled (or taken from the cache, keyed by a hash of everything compiled) and
// loaded; kept loaded until the process ends. Throws std::runtime_error saying what failed
// (no C compiler, the compiler's messages, a library that does not load).
std::shared_ptr<const ExternalFunction> loadExternalFunction(const ExternalCall& call);

// Registers an external object a constructor made, with its destructor (a function of the
// object alone); gives its handle (1, 2, ...), by which calls find it.
double registerExternalObject(void* object, std::shared_ptr<const ExternalFunction> destructor);
// Calls the destructors of the objects made so far, the last made first; also done when the
// process ends.
void destroyExternalObjects();

// The folder the shared objects are cached in: $PNEUMO_CACHE, else $XDG_CACHE_HOME/pneumo,
// else ~/.cache/pneumo; then /external.
std::string externalCacheFolder();

}  // namespace pneumo::flat::detail
