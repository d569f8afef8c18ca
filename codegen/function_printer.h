// Functions run at simulation time (sym::FunctionProgram) as C++ functions of the generated
// code: one `double fnK(double a0, ..., unsigned output)` per program met in a printed tape
// (tangent programs and the programs they call included), its slots a fixed-size local array,
// its steps labelled blocks joined by gotos. So a call allocates nothing, and is bounded: it
// gives NaN after FunctionProgram::kMaxSteps passes through a jump target, or when calls of
// recursive functions nest FunctionProgram::kMaxDepth deep, as the interpreter does (a
// recursive function takes its nesting depth as a last argument: no global state; a function
// with many slots stops shallower, so that its frames stay within about 2 MiB of stack).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pneumo::sym {
class FunctionProgram;
}

namespace pneumo::codegen {

class TapePrinter;

class FunctionRegistry {
 public:
  // The C++ name of a program's function (registering it on first use).
  std::string name(const sym::FunctionProgram* fn);
  // The C++ expression of a call of output `output` of fn on the argument expressions.
  std::string call(const sym::FunctionProgram* fn, const std::vector<std::string>& args,
                   std::uint32_t output);
  bool empty() const { return order_.empty(); }
  // Prototypes and definitions of every function met so far and of the functions they call,
  // printed with printer (whose table registry then holds their tables too).
  std::string definitions(TapePrinter& printer);

 private:
  std::string definition(TapePrinter& printer, const sym::FunctionProgram& fn);
  // Whether fn can call itself through the programs its steps call.
  bool recursive(const sym::FunctionProgram* fn);

  std::map<const sym::FunctionProgram*, int> ids_;
  std::map<const sym::FunctionProgram*, bool> recursive_;
  // While a recursive function's body is printed, its calls pass on its depth.
  bool inRecursiveBody_ = false;
  std::vector<const sym::FunctionProgram*> order_;
};

}  // namespace pneumo::codegen
