#include "engine/sym/function_code.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/sym/function.h"
#include "engine/sym/tape.h"
#include "runtime/tape_ops.h"

namespace pneumo::sym {

namespace {

// The instructions that are not ops of the expression graph, numbered after them.
enum Extra : std::size_t { kMove, kJump, kJumpUnless, kEnd, kNumExtras };

// Runs code from ip to its End on the register file r (ip == nullptr: gives the code addresses,
// indexed by op, then kNumOps + Extra). Direct threading, as the tape interpreter: each
// instruction ends with the jump to the next one's code. jumps counts the jumps taken; a run
// past maxJumps gives false.
bool interpret(const FunctionCode::Operation* ip, double* r,
               const std::shared_ptr<const Table>* tables, const FunctionCode::Call* calls,
               std::size_t maxJumps, const void* const** addresses);

}  // namespace

void FunctionCode::compile(const FunctionProgram& fn, const std::vector<Tape>& stepTapes) {
  const void* const* codeOf = nullptr;
  interpret(nullptr, nullptr, nullptr, nullptr, 0, &codeOf);
  code_.clear();
  tables_.clear();
  calls_.clear();
  inputSlots_ = fn.inputSlots;
  outputSlots_ = fn.outputSlots;
  const std::uint32_t numSlots = fn.numSlots;
  // Constants get registers after the slots, one per distinct value (bit for bit).
  std::vector<double> constants;
  const auto constantRegister = [&](double v) {
    for (std::size_t k = 0; k < constants.size(); ++k) {
      if (std::memcmp(&constants[k], &v, sizeof v) == 0)
        return static_cast<std::uint32_t>(numSlots + k);
    }
    constants.push_back(v);
    return static_cast<std::uint32_t>(numSlots + constants.size() - 1);
  };
  for (const Tape& tape : stepTapes) {
    for (const Instr& in : tape.instructions()) {
      if (in.op == Op::Const) constantRegister(tape.constants()[in.a]);
    }
  }
  // Then a step's temporaries (its tape's work slots), then the copies of values that a
  // multiple assignment reads from slots it also writes.
  const std::uint32_t temps = numSlots + static_cast<std::uint32_t>(constants.size());
  std::size_t maxWork = 0, maxValues = 0;
  for (std::size_t i = 0; i < stepTapes.size(); ++i) {
    maxWork = std::max(maxWork, stepTapes[i].workSize());
    maxValues = std::max(maxValues, fn.steps[i].values.size());
  }
  const std::uint32_t copies = temps + static_cast<std::uint32_t>(maxWork);
  numRegisters_ = copies + maxValues;
  initial_.assign(temps, 0.0);
  std::copy(constants.begin(), constants.end(), initial_.begin() + numSlots);

  const auto emit = [&](std::size_t op, std::uint32_t dst, std::uint32_t a, std::uint32_t b,
                        std::uint32_t c) {
    code_.push_back({codeOf[op], dst, a, b, c});
  };
  using Kind = FunctionProgram::Step::Kind;
  // Whether instruction k reads register x; renames its reads of register x to y.
  const auto operandsOf = [&](std::size_t k) {
    const Operation& in = code_[k];
    for (std::size_t op = 0; op < kNumOps; ++op) {
      if (in.code == codeOf[op]) return static_cast<Op>(op);
    }
    throw std::logic_error("sym: a step's instruction is not an op");
  };
  const auto reads = [&](std::size_t k, std::uint32_t x) {
    const Op op = operandsOf(k);
    const Operation& in = code_[k];
    if (isCallOp(op)) {
      const auto& args = calls_[in.c].argRegisters;
      return std::find(args.begin(), args.end(), x) != args.end();
    }
    const int n = arity(op);
    return (n >= 1 && in.a == x) || (n >= 2 && in.b == x) ||
           (n >= 3 && !isTableOp(op) && in.c == x);
  };
  const auto rename = [&](std::size_t k, std::uint32_t x, std::uint32_t y) {
    const Op op = operandsOf(k);
    Operation& in = code_[k];
    if (isCallOp(op)) {
      for (std::uint32_t& a : calls_[in.c].argRegisters) a = a == x ? y : a;
      return;
    }
    const int n = arity(op);
    if (n >= 1 && in.a == x) in.a = y;
    if (n >= 2 && in.b == x) in.b = y;
    if (n >= 3 && !isTableOp(op) && in.c == x) in.c = y;
  };
  std::vector<char> jumpedTo(fn.steps.size() + 1, 0);
  for (const FunctionProgram::Step& step : fn.steps) {
    if (step.kind != Kind::Assign) jumpedTo[step.jump] = 1;
  }
  std::vector<std::size_t> stepStart(fn.steps.size() + 1, 0);
  // The jumps to patch: (instruction, step it goes to).
  std::vector<std::pair<std::size_t, std::uint32_t>> jumps;
  std::vector<std::uint32_t> current;
  for (std::size_t i = 0; i < fn.steps.size(); ++i) {
    const FunctionProgram::Step& step = fn.steps[i];
    const Tape& tape = stepTapes[i];
    stepStart[i] = code_.size();
    if (step.kind == Kind::Jump) {
      jumps.emplace_back(code_.size(), step.jump);
      emit(kNumOps + kJump, 0, 0, 0, 0);
      continue;
    }
    // The register holding each work slot's current value: a slot read or a constant is its
    // register itself (no instruction), any other value a temporary.
    current.assign(tape.workSize(), 0);
    const std::size_t first = code_.size();
    for (const Instr& in : tape.instructions()) {
      if (in.op == Op::Const) {
        current[in.dst] = constantRegister(tape.constants()[in.a]);
        continue;
      }
      if (in.op == Op::Symbol) {
        if (in.b != 0 || in.c >= numSlots)
          throw std::logic_error("sym: a function program reads a symbol that is not a slot");
        current[in.dst] = in.c;
        continue;
      }
      const std::uint32_t dst = temps + in.dst;
      const int k = arity(in.op);
      std::uint32_t a = k >= 1 ? current[in.a] : 0, b = k >= 2 ? current[in.b] : 0,
                    c = k >= 3 ? current[in.c] : 0;
      if (isTableOp(in.op)) {
        c = static_cast<std::uint32_t>(tables_.size());
        tables_.push_back(tape.tables()[in.c]);
      } else if (isCallOp(in.op)) {
        const TapeCall& call = tape.calls()[in.c];
        Call target{call.fn.get(), call.output, {}};
        for (std::uint32_t slot : call.argSlots) target.argRegisters.push_back(current[slot]);
        c = static_cast<std::uint32_t>(calls_.size());
        calls_.push_back(std::move(target));
      }
      emit(static_cast<std::size_t>(in.op), dst, a, b, c);
      current[in.dst] = dst;
    }
    std::vector<std::uint32_t> values;
    for (std::uint32_t slot : tape.outputSlots()) values.push_back(current[slot]);
    if (step.kind == Kind::JumpUnless) {
      jumps.emplace_back(code_.size(), step.jump);
      emit(kNumOps + kJumpUnless, 0, values.at(0), 0, 0);
      continue;
    }
    // A value computed in a temporary is written into its slot by the instruction that
    // computes it, when nothing after that instruction reads the slot's old value.
    for (std::size_t v = 0; v < values.size(); ++v) {
      const std::uint32_t temp = values[v], target = step.targets[v];
      if (temp < temps || temp >= copies) continue;
      std::size_t at = code_.size();
      for (std::size_t k = code_.size(); k-- > first;) {
        if (code_[k].dst == temp) {
          at = k;
          break;
        }
      }
      bool free = at < code_.size();
      for (std::size_t u = 0; u < values.size() && free; ++u)
        free = u == v || (values[u] != temp && values[u] != target);
      for (std::size_t k = at + 1; k < code_.size() && free; ++k) free = !reads(k, target);
      if (!free) continue;
      code_[at].dst = target;
      for (std::size_t k = at + 1; k < code_.size(); ++k) rename(k, temp, target);
      values[v] = target;
    }
    // The first step's constants, when no jump comes back to it and none of its instructions
    // reads the slot, are the slot's value at the start of the call.
    if (i == 0 && !jumpedTo[0]) {
      for (std::size_t v = 0; v < values.size(); ++v) {
        const std::uint32_t target = step.targets[v];
        bool preset =
            values[v] >= numSlots && values[v] < temps &&
            std::find(inputSlots_.begin(), inputSlots_.end(), target) == inputSlots_.end();
        for (std::size_t u = 0; u < values.size() && preset; ++u) preset = values[u] != target;
        for (std::size_t k = first; k < code_.size() && preset; ++k) preset = !reads(k, target);
        if (!preset) continue;
        initial_[target] = constants[values[v] - numSlots];
        values[v] = target;
      }
    }
    // All values are read before any slot is written: a value still in a slot that an earlier
    // move of this step writes is copied first.
    for (std::size_t v = 0; v < values.size(); ++v) {
      const bool overwritten =
          values[v] < numSlots && std::find(step.targets.begin(), step.targets.begin() + v,
                                            values[v]) != step.targets.begin() + v;
      if (overwritten) {
        const std::uint32_t copy = copies + static_cast<std::uint32_t>(v);
        emit(kNumOps + kMove, copy, values[v], 0, 0);
        values[v] = copy;
      }
    }
    for (std::size_t v = 0; v < values.size(); ++v) {
      if (values[v] != step.targets[v]) emit(kNumOps + kMove, step.targets[v], values[v], 0, 0);
    }
  }
  stepStart[fn.steps.size()] = code_.size();
  emit(kNumOps + kEnd, 0, 0, 0, 0);
  for (const auto& [at, step] : jumps) code_[at].b = static_cast<std::uint32_t>(stepStart[step]);
}

double FunctionCode::run(const double* args, const std::uint32_t* index, std::uint32_t output,
                         std::size_t maxJumps, std::size_t maxDepth) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // One register file per depth of nested calls (a call inside the program runs one deeper),
  // kept from call to call; a deeper call may add files, which keeps the others' memory.
  thread_local std::vector<std::vector<double>> frames;
  thread_local std::size_t depth = 0;
  if (depth >= maxDepth) return kNaN;
  if (frames.size() <= depth) frames.resize(depth + 1);
  std::vector<double>& frame = frames[depth];
  if (frame.size() < numRegisters_) frame.resize(numRegisters_);
  double* r = frame.data();
  std::memcpy(r, initial_.data(), initial_.size() * sizeof(double));
  for (std::size_t k = 0; k < inputSlots_.size(); ++k)
    r[inputSlots_[k]] = args[index != nullptr ? index[k] : k];
  // One deeper while the program runs, also when a lookup or a native call throws.
  struct Deeper {
    std::size_t& d;
    explicit Deeper(std::size_t& x) : d(x) { ++d; }
    ~Deeper() { --d; }
    Deeper(const Deeper&) = delete;
    Deeper& operator=(const Deeper&) = delete;
  } deeper(depth);
  const bool ended = interpret(code_.data(), r, tables_.data(), calls_.data(), maxJumps, nullptr);
  return ended ? r[outputSlots_.at(output)] : kNaN;
}

namespace {

// The numeric semantics of every value op (the EVAL column of ops.h), forced inline so that
// each op's code is the one operation.
[[gnu::always_inline]] inline double apply(Op op, double a, double b, double c) {
  switch (op) {
#define PNEUMO_FUNCTION_APPLY_CASE(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, \
                                   RMIN, PTEXT, UNIT, EVAL, DIFF)                             \
  case Op::NAME:                                                                              \
    return (EVAL);
    PNEUMO_SYM_VALUE_OPS(PNEUMO_FUNCTION_APPLY_CASE)
#undef PNEUMO_FUNCTION_APPLY_CASE
    default:
      break;
  }
  throw std::invalid_argument(std::string("sym: not a value op: ") + opName(op));
}

bool interpret(const FunctionCode::Operation* ip, double* r,
               const std::shared_ptr<const Table>* tables, const FunctionCode::Call* calls,
               std::size_t maxJumps, const void* const** addresses) {
#define PNEUMO_FUNCTION_LEAF_LABEL(OP, ...) &&op_Trap,
#define PNEUMO_FUNCTION_OP_LABEL(OP, ...) &&op_##OP,
  static const void* const kCode[] = {
      PNEUMO_SYM_LEAF_OPS(PNEUMO_FUNCTION_LEAF_LABEL) PNEUMO_SYM_VALUE_OPS(PNEUMO_FUNCTION_OP_LABEL)
              PNEUMO_SYM_TABLE_OPS(PNEUMO_FUNCTION_OP_LABEL)
                  PNEUMO_SYM_CALL_OPS(PNEUMO_FUNCTION_OP_LABEL) &&
          op_Move,
      &&op_Jump, &&op_JumpUnless, &&op_End};
#undef PNEUMO_FUNCTION_OP_LABEL
#undef PNEUMO_FUNCTION_LEAF_LABEL
  static_assert(std::size(kCode) == kNumOps + kNumExtras);
  if (ip == nullptr) {
    *addresses = kCode;
    return true;
  }
  const FunctionCode::Operation* const base = ip;
  std::size_t jumps = 0;
  goto * ip->code;
#define PNEUMO_FUNCTION_VALUE_OP(OP, ...)                             \
  op_##OP : r[ip->dst] = apply(Op::OP, r[ip->a], r[ip->b], r[ip->c]); \
  ++ip;                                                               \
  goto * ip->code;
  PNEUMO_SYM_VALUE_OPS(PNEUMO_FUNCTION_VALUE_OP)
#undef PNEUMO_FUNCTION_VALUE_OP
#define PNEUMO_FUNCTION_TABLE_OP(OP, ...)                                     \
  op_##OP : r[ip->dst] = tableOp(*tables[ip->c], Op::OP, r[ip->a], r[ip->b]); \
  ++ip;                                                                       \
  goto * ip->code;
  PNEUMO_SYM_TABLE_OPS(PNEUMO_FUNCTION_TABLE_OP)
#undef PNEUMO_FUNCTION_TABLE_OP
op_Call : {
  const FunctionCode::Call& call = calls[ip->c];
  r[ip->dst] = call.fn->evaluateGathered(r, call.argRegisters.data(), call.output);
  ++ip;
  goto * ip->code;
}
op_Move:
  r[ip->dst] = r[ip->a];
  ++ip;
  goto * ip->code;
op_Jump:
  if (++jumps > maxJumps) return false;
  ip = base + ip->b;
  goto * ip->code;
op_JumpUnless:
  if (r[ip->a] != 0.0) {
    ++ip;
  } else {
    if (++jumps > maxJumps) return false;
    ip = base + ip->b;
  }
  goto * ip->code;
op_End:
  return true;
op_Trap:
  throw std::logic_error("sym: a function's code holds a leaf instruction");
}

}  // namespace

}  // namespace pneumo::sym
