// A function program compiled into one stream of register instructions with jumps, as the
// interpreter runs it: every step's tape becomes a run of instructions over one register file
// (the program's slots, its constants, the temporaries of a step), an assignment a move into
// its slot (or its last instruction writing the slot itself), a JumpUnless or Jump step a jump.
// A call runs the whole program in one loop, instead of one tape run per step. Registers live
// in a frame per depth of nested calls, kept from call to call (no allocation per call).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/sym/expr.h"
#include "engine/sym/table.h"

namespace pneumo::sym {

class FunctionProgram;
class Tape;

class FunctionCode {
 public:
  // One instruction: the address of its code in the interpreter, then its registers (dst = op
  // of a, b, c), or for a jump its condition (a) and target position (b), for a call its
  // entry in calls_ (c), for a lookup its table (c).
  struct Operation {
    const void* code;
    std::uint32_t dst, a, b, c;
  };

  // Compiles the steps of fn, whose tapes are stepTapes (one per step, lowered with slot s as
  // InputSlot{0, s}).
  void compile(const FunctionProgram& fn, const std::vector<Tape>& stepTapes);
  // Runs the program: its inputs are args[index[k]] (index == nullptr: args[k]); gives output
  // `output`, or NaN when it does not end within maxJumps jumps or nests deeper than maxDepth.
  double run(const double* args, const std::uint32_t* index, std::uint32_t output,
             std::size_t maxJumps, std::size_t maxDepth) const;

  // A call instruction's function, its output, and the registers of its arguments.
  struct Call {
    const FunctionProgram* fn;
    std::uint32_t output;
    std::vector<std::uint32_t> argRegisters;
  };

 private:
  std::vector<Operation> code_;
  // The registers the call starts with: the slots (zero) then the constants.
  std::vector<double> initial_;
  std::size_t numRegisters_ = 0;
  std::vector<std::uint32_t> inputSlots_, outputSlots_;
  std::vector<std::shared_ptr<const Table>> tables_;
  std::vector<Call> calls_;
};

}  // namespace pneumo::sym
