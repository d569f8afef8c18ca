// Prints an evaluation tape (engine/sym/tape.h) as straight-line C++: one
// `const double` per computed instruction, leaves inlined as bank reads or
// literals, table lookups calling runtime/tape_ops.h with static data.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "codegen/function_printer.h"
#include "engine/sym/tape.h"

namespace pneumo::codegen {

// The C++ literal of a double that reads back to the same value.
std::string literal(double v);

// Tables met in any tape, each emitted once as static arrays.
class TableRegistry {
 public:
  // Name of the rt::Table object for this table.
  std::string name(const sym::Table* table);
  // Definitions of every table met so far.
  std::string definitions() const;

 private:
  std::map<const sym::Table*, int> ids_;
  std::vector<const sym::Table*> order_;
};

// How the printed code reads a bank slot, e.g. "y[3]" with a comment naming the variable.
using BankReader = std::function<std::string(std::uint32_t bank, std::uint32_t index)>;

// Common subexpressions of several tapes printed into one C++ scope (the actions of a
// when-branch): an expression printed before is reused by its name until a bank slot it reads
// is written (forget). Names are prefix + the instruction's index; set a new prefix per tape.
struct SharedScope {
  std::string prefix = "s0_v";
  std::map<std::string, std::string> names;            // expression -> name
  std::map<std::string, std::set<std::string>> reads;  // name -> bank reads it depends on
  // After the code writes the slot printed as `read`: expressions of it are stale.
  void forget(const std::string& read);
};

class TapePrinter {
 public:
  // Calls of functions run at simulation time print as calls of the functions' C++ names in
  // functions (function_printer.h); without it, a tape with a call is refused.
  explicit TapePrinter(TableRegistry& tables, FunctionRegistry* functions = nullptr)
      : tables_(tables), functions_(functions) {}

  // Appends the statements of tape to out (each line starting with indent);
  // returns the C++ expression of each output.
  std::vector<std::string> print(const sym::Tape& tape, const BankReader& read, std::string& out,
                                 const std::string& indent, SharedScope* shared = nullptr);
  // The statements of instructions [begin, end) only. slot holds the C++ expression of each work
  // slot (workSize() entries, empty for none yet) and is updated, so that a second range can
  // continue where a first one stopped.
  void printRange(const sym::Tape& tape, std::size_t begin, std::size_t end, const BankReader& read,
                  std::string& out, const std::string& indent, std::vector<std::string>& slot);

 private:
  // The C++ expression of a computed instruction, its operands taken from slot.
  std::string expression(const sym::Tape& tape, const sym::Instr& in,
                         const std::vector<std::string>& slot);

  TableRegistry& tables_;
  FunctionRegistry* functions_;
};

}  // namespace pneumo::codegen
