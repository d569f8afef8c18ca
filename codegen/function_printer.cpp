#include "codegen/function_printer.h"

#include <algorithm>
#include <set>
#include <string>

#include "codegen/code_text.h"
#include "codegen/tape_printer.h"
#include "engine/sym/function.h"

namespace pneumo::codegen {

namespace {

using Step = sym::FunctionProgram::Step;

std::string str(std::size_t v) { return std::to_string(v); }

std::string label(std::size_t step) { return "step" + str(step); }

const char* const kNaN = "std::numeric_limits<double>::quiet_NaN()";

}  // namespace

std::string FunctionRegistry::name(const sym::FunctionProgram* fn) {
  auto [it, added] = ids_.try_emplace(fn, static_cast<int>(order_.size()));
  if (added) order_.push_back(fn);
  return "fn" + std::to_string(it->second);
}

std::string FunctionRegistry::call(const sym::FunctionProgram* fn,
                                   const std::vector<std::string>& args, std::uint32_t output) {
  std::string e = name(fn) + "(";
  for (const std::string& a : args) e += a + ", ";
  e += std::to_string(output) + "u";
  if (recursive(fn)) e += inRecursiveBody_ ? ", depth + 1u" : ", 0u";
  return e + ")";
}

bool FunctionRegistry::recursive(const sym::FunctionProgram* fn) {
  auto known = recursive_.find(fn);
  if (known != recursive_.end()) return known->second;
  bool& result = recursive_[fn];
  std::set<const sym::FunctionProgram*> seen;
  std::vector<const sym::FunctionProgram*> open = {fn};
  while (!open.empty()) {
    const sym::FunctionProgram* p = open.back();
    open.pop_back();
    for (const sym::Tape& tape : p->stepTapes()) {
      for (const sym::TapeCall& call : tape.calls()) {
        if (call.fn.get() == fn) return result = true;
        if (seen.insert(call.fn.get()).second) open.push_back(call.fn.get());
      }
    }
  }
  return result = false;
}

namespace {

// The parameter list of a function: its inputs, the output asked for, the depth if recursive.
std::string parameterList(const sym::FunctionProgram& fn, bool recursive, bool named) {
  std::string s;
  for (std::size_t k = 0; k < fn.numInputs(); ++k)
    s += named ? "double a" + std::to_string(k) + ", " : std::string("double, ");
  s += named ? "unsigned output" : "unsigned";
  if (recursive) s += named ? ", unsigned depth" : ", unsigned";
  return s;
}

}  // namespace

std::string FunctionRegistry::definition(TapePrinter& printer, const sym::FunctionProgram& fn) {
  const std::string self = name(&fn);
  const bool isRecursive = recursive(&fn);
  inRecursiveBody_ = isRecursive;
  std::string s = "// " + detail::commentSafe(fn.name) +
                  ", run at simulation time: " + str(fn.numInputs()) + " inputs, " +
                  str(fn.numOutputs()) + " outputs, " + str(fn.numSlots) + " slots, " +
                  str(fn.steps.size()) + " steps.\n";
  s += "double " + self + "(" + parameterList(fn, isRecursive, true) + ") {\n";
  if (isRecursive) {
    // The frames live on the stack: at most about 2 MiB of slots deep, and never deeper than
    // the interpreter goes.
    const std::size_t frame = 8 * fn.numSlots + 256;
    const std::size_t limit =
        std::clamp<std::size_t>((std::size_t{2} << 20) / frame, 1, sym::FunctionProgram::kMaxDepth);
    s += "  if (depth >= " + str(limit) + "u) return " + kNaN + ";\n";
  }
  s += "  double s[" + str(std::max<std::size_t>(fn.numSlots, 1)) + "] = {};\n";
  for (std::size_t k = 0; k < fn.numInputs(); ++k)
    s += "  s[" + str(fn.inputSlots[k]) + "] = a" + str(k) + ";\n";
  // The steps that a jump goes to get labels; passes through them are counted.
  std::set<std::size_t> targets;
  for (const Step& step : fn.steps) {
    if (step.kind != Step::Kind::Assign) targets.insert(step.jump);
  }
  if (!targets.empty()) s += "  unsigned long passes = 0;\n";
  const BankReader read = [](std::uint32_t, std::uint32_t index) {
    return "s[" + std::to_string(index) + "]";
  };
  const std::vector<sym::Tape>& tapes = fn.stepTapes();
  for (std::size_t k = 0; k < fn.steps.size(); ++k) {
    const Step& step = fn.steps[k];
    if (targets.count(k)) {
      s += label(k) + ":\n  if (++passes > " + str(sym::FunctionProgram::kMaxSteps) +
           "ul) return " + kNaN + ";\n";
    }
    if (step.kind == Step::Kind::Jump) {
      s += "  goto " + label(step.jump) + ";\n";
      continue;
    }
    s += "  {\n";
    const std::vector<std::string> values = printer.print(tapes[k], read, s, "    ");
    if (step.kind == Step::Kind::JumpUnless) {
      s += "    if (" + values[0] + " == 0.0) goto " + label(step.jump) + ";\n  }\n";
      continue;
    }
    // Every value is read before any slot is written.
    if (step.targets.size() == 1) {
      s += "    s[" + str(step.targets[0]) + "] = " + values[0] + ";\n  }\n";
      continue;
    }
    for (std::size_t i = 0; i < values.size(); ++i)
      s += "    const double o" + str(i) + " = " + values[i] + ";\n";
    for (std::size_t i = 0; i < step.targets.size(); ++i)
      s += "    s[" + str(step.targets[i]) + "] = o" + str(i) + ";\n";
    s += "  }\n";
  }
  if (targets.count(fn.steps.size())) s += label(fn.steps.size()) + ":\n";
  if (fn.numOutputs() == 1) {
    s += "  (void)output;\n  return s[" + str(fn.outputSlots[0]) + "];\n}\n\n";
    return s;
  }
  s += "  switch (output) {\n";
  for (std::size_t k = 1; k < fn.numOutputs(); ++k)
    s += "    case " + str(k) + "u:\n      return s[" + str(fn.outputSlots[k]) + "];\n";
  s += "    default:\n      return s[" + str(fn.outputSlots[0]) + "];\n  }\n}\n\n";
  return s;
}

std::string FunctionRegistry::definitions(TapePrinter& printer) {
  if (order_.empty()) return "";
  // Printing a definition registers the functions it calls (order_ grows).
  std::string bodies;
  for (std::size_t k = 0; k < order_.size(); ++k) bodies += definition(printer, *order_[k]);
  inRecursiveBody_ = false;
  std::string s = "// Functions run at simulation time (called by the tapes).\n";
  for (std::size_t k = 0; k < order_.size(); ++k) {
    s += "double fn" + str(k) + "(" + parameterList(*order_[k], recursive(order_[k]), false) +
         ");\n";
  }
  return s + "\n" + bodies;
}

}  // namespace pneumo::codegen
