// A flat instruction tape lowered from expression DAG roots.
//
// Evaluation is one tight loop over {op, dst, a, b, c} instructions into a
// work array; no tree walking. Leaves read from caller-provided input banks
// (for instance bank 0 = time, 1 = y, 2 = y', 3 = parameters), so the caller
// never copies its vectors into the tape. Codegen prints the same
// instructions as straight-line C++.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "engine/sym/expr.h"
#include "engine/sym/table.h"

namespace pneumo::sym {

// Where a symbol's value lives: inputs[bank][index].
struct InputSlot {
  std::uint32_t bank = 0;
  std::uint32_t index = 0;
};

// One instruction. For Op::Const, the value is constants[a]; for
// Op::Symbol, the value is inputs[b][c] (a is unused). Otherwise the operands
// a, b, c are work-array slots.
struct Instr {
  Op op;
  std::uint32_t dst;
  std::uint32_t a, b, c;
};

// A call instruction's function (Op::Call, named by the instruction's c field): the program,
// its output, and the work slots that hold its arguments when it runs.
struct TapeCall {
  std::shared_ptr<const FunctionProgram> fn;
  std::uint32_t output = 0;
  std::vector<std::uint32_t> argSlots;
};

// One instruction as the interpreter runs it: the address of its op's code (direct threading),
// then the fields of its Instr. Tapes build these themselves.
struct ThreadedInstr {
  const void* code;
  std::uint32_t dst, a, b, c;
};

// A caller's state for Tape::evalCached: its own work array, in which the instructions on
// constants and invariant banks keep their values between calls, and the bit patterns of the
// invariant inputs they were computed from.
struct TapeCache {
  std::vector<double> work;
  std::vector<double> seen;
  bool primed = false;
  // The caller's number for the state of the invariant banks at the last comparison (0: none).
  std::uint64_t version = 0;
};

class Tape {
 public:
  Tape() = default;

  // Lower the roots (shared subexpressions are computed once). slotOf tells
  // where each symbol reached from the roots lives. Instructions whose value
  // depends only on constants and on the banks set in invariantBanks (bit b
  // for inputs[b], banks that change rarely, such as parameters) come first,
  // and their results keep their work slots, so evalCached can skip them.
  static Tape lower(const Graph& g, std::span<const Ex> roots,
                    const std::function<InputSlot(SymbolId)>& slotOf,
                    std::uint64_t invariantBanks = 0);

  // Evaluate all roots: outputs[i] = value of roots[i]. work must hold
  // workSize() doubles. Allocation-free.
  void eval(const double* const* inputs, double* outputs, double* work) const;
  // The same values as eval(), but the invariant instructions run only when an
  // invariant input differs (bit for bit) from the last call with this cache.
  // Allocation-free once cache is prepared (prepare(cache)).
  void evalCached(const double* const* inputs, double* outputs, TapeCache& cache) const;
  // Whether the invariant instructions must run again for inputs: the cache is unprimed, an
  // invariant input differs bit for bit from the last call, or they are so few that running
  // them costs less than comparing. Remembers the inputs and marks the cache primed. For
  // callers that run this tape's instructions some other way (native code).
  bool refreshInvariants(const double* const* inputs, TapeCache& cache) const;
  // The same, for a caller that numbers the states of its invariant banks and gives every
  // change a new version (never 0): a cache last compared at this version is not compared
  // again. Both forms may be mixed on one cache.
  bool refreshInvariants(const double* const* inputs, TapeCache& cache,
                         std::uint64_t version) const;
  void evalCached(const double* const* inputs, double* outputs, TapeCache& cache,
                  std::uint64_t version) const;
  // Sizes cache for this tape and marks it unprimed.
  void prepare(TapeCache& cache) const;
  // The leading instructions that depend on constants and invariant banks only.
  std::size_t numInvariant() const { return invariantEnd_; }

  // The doubles eval() needs in its work array: the instructions' slots, then the interpreter's
  // copies of the input banks it reads directly (see mirrors_).
  std::size_t workSize() const { return runWorkSize_; }
  // True when some instruction reads inputs[bank].
  bool readsBank(std::uint32_t bank) const { return bank >= 64 || (banksRead_ >> bank & 1u) != 0; }
  // The indices of inputs[bank] that some instruction reads, ascending.
  std::vector<std::uint32_t> indicesRead(std::uint32_t bank) const;
  std::size_t numOutputs() const { return outputSlots_.size(); }
  const std::vector<Instr>& instructions() const { return code_; }
  const std::vector<double>& constants() const { return constants_; }
  // Tables the lookups read, indexed by an instruction's c field (for codegen).
  const std::vector<std::shared_ptr<const Table>>& tables() const { return tables_; }
  // Functions the calls run, indexed by an instruction's c field.
  const std::vector<TapeCall>& calls() const { return calls_; }
  // Work slot holding root i after eval.
  const std::vector<std::uint32_t>& outputSlots() const { return outputSlots_; }

 private:
  // Translates code_ into threaded_ (and mirrors_, runOutputSlots_, runWorkSize_).
  void thread();
  // code_ as the interpreter runs it (sets mirrors_, runOutputSlots_, runWorkSize_).
  std::vector<Instr> mirroredCode();
  // Copies the mirrored spans of inputs into work.
  void copyMirrors(const double* const* inputs, double* work) const;
  // Runs threaded_ from position begin to its next end marker on work.
  void run(std::size_t begin, const double* const* inputs, double* work) const;

  std::vector<Instr> code_;
  // code_ as the interpreter runs it: the invariant part, an end marker, the rest, an end marker.
  std::vector<ThreadedInstr> threaded_;
  std::vector<double> constants_;
  std::vector<std::uint32_t> outputSlots_;
  std::size_t workSize_ = 0;
  // The interpreter reads the inputs of the rest (after the invariant part) from copies in the
  // work array instead of running a load instruction per input: work[slot + k] =
  // inputs[bank][first + k], copied before the rest runs. threaded_ reads those slots, its
  // outputs are at runOutputSlots_, and it needs runWorkSize_ doubles.
  struct Mirror {
    std::uint32_t bank, first, count, slot;
  };
  std::vector<Mirror> mirrors_;
  std::vector<std::uint32_t> runOutputSlots_;
  std::size_t runWorkSize_ = 0;
  // code_[0, invariantEnd_) depends on constants and invariant banks only.
  std::size_t invariantEnd_ = 0;
  // The invariant inputs those instructions read: per bank, the span of indices from the
  // first read to the last (compared as a whole, which is cheaper than one read at a time).
  struct Span {
    std::uint32_t bank, first, count;
  };
  std::vector<Span> invariantSpans_;
  std::size_t invariantSpanTotal_ = 0;
  // Bit b set when an instruction reads inputs[b].
  std::uint64_t banksRead_ = 0;
  // Tables the lookups read (an instruction's c field indexes them).
  std::vector<std::shared_ptr<const Table>> tables_;
  std::vector<TapeCall> calls_;
};

}  // namespace pneumo::sym
