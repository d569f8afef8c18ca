// Functions evaluated at run time: a function whose algorithm cannot be unrolled into an
// expression (a loop or recursion that ends on time-varying values) runs as a small program of
// steps over numbered slots (its variables). An Assign step computes new values of some slots
// (all read before any is written); a JumpUnless step goes to another step when its condition
// is false; a Jump always does. Each step's expressions are lowered to a tape once, and the
// tapes are compiled into one instruction stream with jumps (function_code.h), which a call
// runs in one loop. Its derivative is a program too: the tangent program (forward-mode
// derivative of every assignment, by Graph::diff) takes the inputs and their derivatives and
// gives the outputs' derivatives; so derivatives of any order are programs of the same kind.
// A call appears in a Graph as Op::Call (Graph::call).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/sym/expr.h"
#include "engine/sym/function_code.h"
#include "engine/sym/tape.h"

namespace pneumo::sym {

class FunctionProgram {
 public:
  struct Step {
    enum class Kind : std::uint8_t { Assign, JumpUnless, Jump };
    Kind kind = Kind::Assign;
    // Assign: the slots written, one per value.
    std::vector<std::uint32_t> targets;
    // Assign: the new values; JumpUnless: the condition (one value). Expressions of graph.
    std::vector<Ex> values;
    // JumpUnless, Jump: the step to go to (steps.size() ends the program).
    std::uint32_t jump = 0;
  };

  // How the function is named in messages and printed expressions.
  std::string name;
  // The steps' expressions; its symbols are slot numbers.
  Graph graph;
  std::uint32_t numSlots = 0;
  // The slots that receive the arguments and hold the results, in order.
  std::vector<std::uint32_t> inputSlots, outputSlots;
  std::vector<Step> steps;
  // A function run by native code instead of steps (an external "C" function loaded from a
  // shared object, engine/flatten/external_library.h): writes all numOutputs() outputs from
  // the numInputs() arguments, false when the call failed (its value is then NaN). Its tangent
  // program differentiates it by central differences. inputSlots and outputSlots still give
  // the counts.
  std::function<bool(const double* args, double* outputs)> native;

  // Lowers every step to its tape; once the steps are complete, before any run.
  void finish();
  std::size_t numInputs() const { return inputSlots.size(); }
  std::size_t numOutputs() const { return outputSlots.size(); }
  // Runs the program on args (numInputs() values) and gives its output `output`. A program
  // that does not end within kMaxSteps jumps (loop passes), or calls nested deeper than
  // kMaxDepth, gives NaN (which the solver reports as a failed residual). Allocation-free
  // after the first calls.
  double evaluate(const double* args, std::uint32_t output) const;
  // The same with the arguments gathered: argument k is values[index[k]].
  double evaluateGathered(const double* values, const std::uint32_t* index,
                          std::uint32_t output) const;
  // The tangent program: inputs (x, dx), outputs dy (the directional derivative of each
  // output along dx). Made once, on first use (not thread-safe: as Graph::diff).
  std::shared_ptr<const FunctionProgram> tangent() const;
  // Each step's tape (finish()), indexed as steps; a Jump step's is empty.
  const std::vector<Tape>& stepTapes() const { return tapes_; }

  static constexpr std::size_t kMaxSteps = 100000000;
  static constexpr std::size_t kMaxDepth = 2000;

 private:
  double evaluateNative(const double* args, std::uint32_t output) const;
  std::shared_ptr<const FunctionProgram> nativeTangent() const;

  std::vector<Tape> tapes_;
  // The steps as one stream of instructions with jumps (finish()), which evaluate runs.
  FunctionCode code_;
  mutable std::shared_ptr<FunctionProgram> tangent_;
};

// Copies the expressions roots of src into dst (tables and calls included); symbols map
// through symbolOf. For building a program from expressions made in another graph.
std::vector<Ex> copyExpressions(const Graph& src, std::span<const Ex> roots, Graph& dst,
                                const std::function<Ex(SymbolId)>& symbolOf);

}  // namespace pneumo::sym
