#include "engine/sym/tape.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "engine/sym/function.h"
#include "runtime/tape_ops.h"

namespace pneumo::sym {

namespace {

// The numeric semantics of every value op (the EVAL column of ops.h), forced inline so that
// each op's code in the interpreter is the one operation, without calls.
[[gnu::always_inline]] inline double apply(Op op, double a, double b, double c) {
  switch (op) {
#define PNEUMO_TAPE_APPLY_CASE(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, RMIN, \
                               PTEXT, UNIT, EVAL, DIFF)                                         \
  case Op::NAME:                                                                                \
    return (EVAL);
    PNEUMO_SYM_VALUE_OPS(PNEUMO_TAPE_APPLY_CASE)
#undef PNEUMO_TAPE_APPLY_CASE
    default:
      break;
  }
  throw std::invalid_argument(std::string("sym: applyOp needs operands only: ") + opName(op));
}

}  // namespace

double applyOp(Op op, double a, double b, double c) { return apply(op, a, b, c); }

Tape Tape::lower(const Graph& g, std::span<const Ex> roots,
                 const std::function<InputSlot(SymbolId)>& slotOf, std::uint64_t invariantBanks) {
  std::vector<Ex> order = g.topoOrder(roots);
  constexpr std::size_t kForever = std::numeric_limits<std::size_t>::max();

  // Which nodes depend on constants and invariant banks only. They go first, each part in its
  // topological order (so still a topological order).
  std::vector<char> invariant(invariantBanks != 0 ? g.size() : 0, 0);
  std::size_t numInvariant = 0;
  if (!invariant.empty()) {
    for (Ex x : order) {
      const Node& n = g.node(x);
      bool constant = true;
      if (n.op == Op::Symbol) {
        const std::uint32_t bank = slotOf(n.symbol).bank;
        constant = bank < 64 && (invariantBanks >> bank & 1u) != 0;
      } else {
        const Ex operands[3] = {n.a, n.b, n.c};
        for (int k = 0; k < arity(n.op); ++k) constant = constant && invariant[operands[k]] != 0;
      }
      invariant[x] = constant ? 1 : 0;
      numInvariant += constant ? 1 : 0;
    }
    std::stable_partition(order.begin(), order.end(), [&](Ex x) { return invariant[x] != 0; });
  }

  // Position in the order of each node's last reader; roots live to the end, and so do the
  // invariant values that later instructions read (evalCached computes them once). Dense over
  // the graph's nodes: cheaper than hashing every node of a large model's tapes.
  std::vector<std::size_t> lastUse(g.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Node& n = g.node(order[i]);
    const Ex operands[3] = {n.a, n.b, n.c};
    for (int k = 0; k < arity(n.op); ++k) {
      const bool keep = !invariant.empty() && i >= numInvariant && invariant[operands[k]] != 0;
      lastUse[operands[k]] = keep ? kForever : i;
    }
  }
  for (Ex r : roots) lastUse[r] = kForever;
  // A call reads its arguments from the slots of its argument list's nodes, which therefore
  // keep them (Arg nodes are read by calls and by other Arg nodes only).
  for (Ex x : order) {
    if (g.node(x).op == Op::Arg) lastUse[x] = kForever;
  }

  // Emit instructions; a slot returns to the free list after its last reader,
  // and may be reused by that reader's own result (operands are read first).
  Tape t;
  t.code_.reserve(order.size());
  std::vector<std::uint32_t> slot(g.size(), 0);
  std::vector<std::uint32_t> freeSlots;
  std::unordered_map<std::uint32_t, std::uint32_t> tableIndex;
  const auto newSlot = [&] {
    if (freeSlots.empty()) return static_cast<std::uint32_t>(t.workSize_++);
    const std::uint32_t s = freeSlots.back();
    freeSlots.pop_back();
    return s;
  };
  // A division by an invariant value becomes a multiplication by its reciprocal, computed with
  // the invariant instructions (as -freciprocal-math: at most one more rounding; zeros,
  // infinities and NaNs give the division's results). The divisors, in order of first use.
  const auto dividesByInvariant = [&](const Node& n) {
    return n.op == Op::Div && !invariant.empty() && invariant[n.b] != 0;
  };
  std::vector<Ex> divisors;
  std::unordered_map<Ex, std::uint32_t> reciprocalSlot;
  for (std::size_t i = numInvariant; i < order.size(); ++i) {
    const Node& n = g.node(order[i]);
    if (dividesByInvariant(n) && reciprocalSlot.emplace(n.b, 0).second) divisors.push_back(n.b);
  }
  std::size_t numReciprocals = 0;
  std::vector<InputSlot> invariantReads;
  for (std::size_t i = 0; i < order.size(); ++i) {
    // The reciprocals close the invariant part; their slots are never freed.
    if (i == numInvariant && !divisors.empty()) {
      const std::uint32_t one = newSlot();
      t.code_.push_back({Op::Const, one, static_cast<std::uint32_t>(t.constants_.size()), 0, 0});
      t.constants_.push_back(1.0);
      for (Ex d : divisors) {
        reciprocalSlot[d] = newSlot();
        t.code_.push_back({Op::Div, reciprocalSlot[d], one, slot[d], 0});
      }
      numReciprocals = divisors.size() + 1;
    }
    const Ex x = order[i];
    const Node& n = g.node(x);
    Instr in{n.op, 0, 0, 0, 0};
    if (n.op == Op::Const) {
      in.a = static_cast<std::uint32_t>(t.constants_.size());
      t.constants_.push_back(n.value);
    } else if (n.op == Op::Symbol) {
      const InputSlot s = slotOf(n.symbol);
      in.b = s.bank;
      in.c = s.index;
      t.banksRead_ |= s.bank < 64 ? std::uint64_t{1} << s.bank : 0;
      if (i < numInvariant) invariantReads.push_back(s);
    } else {
      // A lookup names its table in c (operands use a and b).
      if (isTableOp(n.op)) {
        auto [it, added] =
            tableIndex.try_emplace(n.symbol, static_cast<std::uint32_t>(t.tables_.size()));
        if (added) t.tables_.push_back(g.tablePtr(n.symbol));
        in.c = it->second;
      }
      const Ex operands[3] = {n.a, n.b, n.c};
      std::uint32_t* fields[3] = {&in.a, &in.b, &in.c};
      const int k = arity(n.op);
      for (int j = 0; j < k; ++j) *fields[j] = slot[operands[j]];
      const std::uint32_t tableField = in.c;
      for (int j = 0; j < k; ++j) {
        const bool repeated =
            (j >= 1 && operands[j] == operands[0]) || (j == 2 && operands[2] == operands[1]);
        if (!repeated && lastUse[operands[j]] == i) freeSlots.push_back(*fields[j]);
      }
      if (isTableOp(n.op)) in.c = tableField;
      if (isCallOp(n.op)) {
        const CallTarget& target = g.callTarget(n.symbol);
        TapeCall call{target.fn, target.output, {}};
        for (Ex node : g.callArgumentNodes(x)) call.argSlots.push_back(slot[node]);
        in.c = static_cast<std::uint32_t>(t.calls_.size());
        t.calls_.push_back(std::move(call));
      }
      // (The divisor's slot is kept: the reciprocal's instruction read it.)
      if (i >= numInvariant && dividesByInvariant(n)) {
        in.op = Op::Mul;
        in.b = reciprocalSlot[n.b];
      }
    }
    in.dst = newSlot();
    slot[x] = in.dst;
    t.code_.push_back(in);
  }

  t.outputSlots_.reserve(roots.size());
  for (Ex r : roots) t.outputSlots_.push_back(slot[r]);
  t.invariantEnd_ = numInvariant + numReciprocals;
  // One span per invariant bank read.
  std::sort(invariantReads.begin(), invariantReads.end(), [](InputSlot p, InputSlot q) {
    return p.bank != q.bank ? p.bank < q.bank : p.index < q.index;
  });
  for (const InputSlot& r : invariantReads) {
    if (t.invariantSpans_.empty() || t.invariantSpans_.back().bank != r.bank) {
      t.invariantSpans_.push_back({r.bank, r.index, 1});
    } else {
      t.invariantSpans_.back().count = r.index - t.invariantSpans_.back().first + 1;
    }
  }
  for (const Span& span : t.invariantSpans_) t.invariantSpanTotal_ += span.count;
  t.thread();
  return t;
}

void Tape::eval(const double* const* inputs, double* outputs, double* work) const {
  run(0, inputs, work);
  copyMirrors(inputs, work);
  run(invariantEnd_ + 1, inputs, work);
  for (std::size_t i = 0; i < runOutputSlots_.size(); ++i) outputs[i] = work[runOutputSlots_[i]];
}

void Tape::copyMirrors(const double* const* inputs, double* work) const {
  // (A bank is never the work array.)
  for (const Mirror& m : mirrors_)
    std::memcpy(work + m.slot, inputs[m.bank] + m.first, m.count * sizeof(double));
}

namespace {
// Invariant parts up to this many instructions (reciprocals included) run at every call.
constexpr std::size_t kAlwaysRerunInvariants = 32;
}  // namespace

std::vector<std::uint32_t> Tape::indicesRead(std::uint32_t bank) const {
  std::vector<std::uint32_t> indices;
  for (const Instr& in : code_) {
    if (in.op == Op::Symbol && in.b == bank) indices.push_back(in.c);
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

void Tape::prepare(TapeCache& cache) const {
  cache.work.assign(std::max<std::size_t>(runWorkSize_, 1), 0.0);
  cache.seen.assign(invariantSpanTotal_, 0.0);
  cache.primed = false;
  cache.version = 0;
}

bool Tape::refreshInvariants(const double* const* inputs, TapeCache& cache) const {
  if (cache.seen.size() != invariantSpanTotal_ || cache.work.size() < runWorkSize_) prepare(cache);
  // A few instructions cost less to run again than their inputs cost to compare.
  if (invariantEnd_ <= kAlwaysRerunInvariants) {
    cache.primed = true;
    return true;
  }
  // Each span of invariant inputs against its copy from the last call.
  bool stale = !cache.primed;
  double* seen = cache.seen.data();
  for (const Span& span : invariantSpans_) {
    const double* now = inputs[span.bank] + span.first;
    const std::size_t bytes = span.count * sizeof(double);
    if (std::memcmp(now, seen, bytes) != 0) {
      std::memcpy(seen, now, bytes);
      stale = true;
    }
    seen += span.count;
  }
  cache.primed = true;
  cache.version = 0;
  return stale;
}

bool Tape::refreshInvariants(const double* const* inputs, TapeCache& cache,
                             std::uint64_t version) const {
  // Unchanged since the last comparison: only a tape that always reruns its invariants does.
  const bool sized = cache.seen.size() == invariantSpanTotal_ && cache.work.size() >= runWorkSize_;
  if (version != 0 && cache.primed && cache.version == version && sized)
    return invariantEnd_ <= kAlwaysRerunInvariants;
  const bool stale = refreshInvariants(inputs, cache);
  cache.version = version;
  return stale;
}

void Tape::evalCached(const double* const* inputs, double* outputs, TapeCache& cache,
                      std::uint64_t version) const {
  // The invariant part again only when one of its inputs changed.
  const bool stale = refreshInvariants(inputs, cache, version);
  double* work = cache.work.data();
  if (stale) run(0, inputs, work);
  copyMirrors(inputs, work);
  run(invariantEnd_ + 1, inputs, work);
  for (std::size_t i = 0; i < runOutputSlots_.size(); ++i) outputs[i] = work[runOutputSlots_[i]];
}

void Tape::evalCached(const double* const* inputs, double* outputs, TapeCache& cache) const {
  evalCached(inputs, outputs, cache, 0);
}

// The ops apply() computes, and the table lookups: the rows of ops.h, of which the macros
// applied to them below read the first column, the op's name.
// clang-format off
#define PNEUMO_TAPE_APPLY_OPS(X) PNEUMO_SYM_VALUE_OPS(X)
#define PNEUMO_TAPE_TABLE_OPS(X) PNEUMO_SYM_TABLE_OPS(X)
// The ops of which any two adjacent instructions run as one, in the order fusedIndex numbers
// them; PNEUMO_TAPE_FUSABLE_SECOND(X, OP1) pairs OP1 with each.
#define PNEUMO_TAPE_FUSABLE(X) X(Add) X(Sub) X(Mul) X(Div)
#define PNEUMO_TAPE_FUSABLE_SECOND(X, OP1) X(OP1, Add) X(OP1, Sub) X(OP1, Mul) X(OP1, Div)
// The forms of a pair, in the order pairForm numbers them: the first's operand form (w, a, b)
// and result (keep, drop), then the second's; a dropped first is read by the second (a, b).
#define PNEUMO_TAPE_SECOND_FORMS(X, OP1, F1, OP2)                                             \
  X(OP1, F1, keep, OP2, w, keep) X(OP1, F1, keep, OP2, w, drop) X(OP1, F1, keep, OP2, a, keep) \
  X(OP1, F1, keep, OP2, a, drop) X(OP1, F1, keep, OP2, b, keep) X(OP1, F1, keep, OP2, b, drop) \
  X(OP1, F1, drop, OP2, a, keep) X(OP1, F1, drop, OP2, a, drop) X(OP1, F1, drop, OP2, b, keep) \
  X(OP1, F1, drop, OP2, b, drop)
#define PNEUMO_TAPE_PAIR_FORMS(X, OP1, OP2)                                        \
  PNEUMO_TAPE_SECOND_FORMS(X, OP1, w, OP2) PNEUMO_TAPE_SECOND_FORMS(X, OP1, a, OP2) \
  PNEUMO_TAPE_SECOND_FORMS(X, OP1, b, OP2)
// Every op in the order of its enum value: the interpreter's jump table.
#define PNEUMO_TAPE_OPS(X) PNEUMO_SYM_OPS(X)
// clang-format on

namespace {
#define PNEUMO_TAPE_OP_VALUE(OP, ...) Op::OP,
constexpr Op kOpOrder[] = {PNEUMO_TAPE_OPS(PNEUMO_TAPE_OP_VALUE)};
constexpr Op kFusable[] = {PNEUMO_TAPE_FUSABLE(PNEUMO_TAPE_OP_VALUE)};
#undef PNEUMO_TAPE_OP_VALUE
constexpr bool listedInEnumOrder() {
  for (std::size_t i = 0; i < std::size(kOpOrder); ++i) {
    if (static_cast<std::size_t>(kOpOrder[i]) != i) return false;
  }
  return std::size(kOpOrder) == kNumOps;
}
static_assert(listedInEnumOrder(), "PNEUMO_TAPE_OPS must list every Op in enum order");
}  // namespace

namespace {

// How an instruction takes the previous instruction's result: the interpreter keeps it in a
// register, so a chain of operations does not wait on each store and reload.
enum Operand : std::size_t { kFromWork, kAFromLast, kBFromLast, kCFromLast, kNumOperandForms };
// Each op's code, per operand form, stores its result in the work array (kKeep) or not, when
// only the next instruction reads it, from the register (kDrop).
enum Result : std::size_t { kKeep, kDrop, kNumResultForms };
constexpr std::size_t kFormsPerOp = std::size_t{kNumOperandForms} * kNumResultForms;
// The ops in PNEUMO_TAPE_FUSABLE, and the forms of each pair (PNEUMO_TAPE_PAIR_FORMS).
constexpr std::size_t kNumFusable = std::size(kFusable);
constexpr std::size_t kPairForms = 30;

// Runs threaded code from ip to its end marker. Direct threading (GCC's and Clang's labels as
// values): each instruction holds the address of its op's code, and each op's code ends with
// its own indirect jump to the next instruction's, which the branch predictor learns per op,
// and no bounds check: the code ends with an end marker. Every op has a form per Operand and
// Result, and any two adjacent arithmetic instructions run as one. With ip == nullptr it runs
// nothing and returns the addresses, indexed by (op * kNumOperandForms + operand form) *
// kNumResultForms + result form, then the end marker's, then the pairs' (pair * kPairForms +
// pairForm).
// The value of a call instruction: its function run on the arguments in the work array.
double callValue(const TapeCall& call, const double* work) {
  return call.fn->evaluateGathered(work, call.argSlots.data(), call.output);
}

const void* const* interpret(const ThreadedInstr* ip, const double* constants,
                             const std::shared_ptr<const Table>* tables, const TapeCall* calls,
                             const double* const* inputs, double* work) {
#define PNEUMO_TAPE_LABELS(OP, ...)                                                    \
  &&op_##OP##_w, &&op_##OP##_w_drop, &&op_##OP##_a, &&op_##OP##_a_drop, &&op_##OP##_b, \
      &&op_##OP##_b_drop, &&op_##OP##_c, &&op_##OP##_c_drop,
#define PNEUMO_TAPE_FUSED_LABEL(OP1, F1, S1, OP2, F2, S2) \
  &&fused_##OP1##_##F1##_##S1##_##OP2##_##F2##_##S2,
#define PNEUMO_TAPE_FUSED_LABELS(OP1, OP2) PNEUMO_TAPE_PAIR_FORMS(PNEUMO_TAPE_FUSED_LABEL, OP1, OP2)
#define PNEUMO_TAPE_FUSED_LABELS_OF(OP1) PNEUMO_TAPE_FUSABLE_SECOND(PNEUMO_TAPE_FUSED_LABELS, OP1)
  static const void* const kCode[] = {PNEUMO_TAPE_OPS(PNEUMO_TAPE_LABELS) && op_End,
                                      PNEUMO_TAPE_FUSABLE(PNEUMO_TAPE_FUSED_LABELS_OF)};
#undef PNEUMO_TAPE_FUSED_LABELS_OF
#undef PNEUMO_TAPE_FUSED_LABELS
#undef PNEUMO_TAPE_FUSED_LABEL
#undef PNEUMO_TAPE_LABELS
  static_assert(std::size(kCode) ==
                std::size(kOpOrder) * kFormsPerOp + 1 + kNumFusable * kNumFusable * kPairForms);
  if (ip == nullptr) return kCode;
  // The previous instruction's result.
  double last = 0.0;
  // LABEL computes last = VALUE and stores it; LABEL_drop only computes it.
#define PNEUMO_TAPE_BODY(LABEL, VALUE) \
  LABEL:                               \
  last = (VALUE);                      \
  work[ip->dst] = last;                \
  ++ip;                                \
  goto * ip->code;                     \
  LABEL##_drop : last = (VALUE);       \
  ++ip;                                \
  goto * ip->code;
  goto * ip->code;
// Leaves and lookups read no previous result: their operand forms share one body.
#define PNEUMO_TAPE_SHARED(OP)              \
  op_##OP##_a : goto op_##OP##_w;           \
  op_##OP##_b : goto op_##OP##_w;           \
  op_##OP##_c : goto op_##OP##_w;           \
  op_##OP##_a_drop : goto op_##OP##_w_drop; \
  op_##OP##_b_drop : goto op_##OP##_w_drop; \
  op_##OP##_c_drop : goto op_##OP##_w_drop;
  PNEUMO_TAPE_BODY(op_Const_w, constants[ip->a])
  PNEUMO_TAPE_SHARED(Const)
  PNEUMO_TAPE_BODY(op_Symbol_w, inputs[ip->b][ip->c])
  PNEUMO_TAPE_SHARED(Symbol)
#define PNEUMO_TAPE_TABLE_CASE(OP, ...)                                                    \
  PNEUMO_TAPE_BODY(op_##OP##_w, tableOp(*tables[ip->c], Op::OP, work[ip->a], work[ip->b])) \
  PNEUMO_TAPE_SHARED(OP)
  PNEUMO_TAPE_TABLE_OPS(PNEUMO_TAPE_TABLE_CASE)
#undef PNEUMO_TAPE_TABLE_CASE
  PNEUMO_TAPE_BODY(op_Call_w, callValue(calls[ip->c], work))
  PNEUMO_TAPE_SHARED(Call)
#undef PNEUMO_TAPE_SHARED
// Each op's code with its op a constant, so apply() folds to the one operation (and the loads
// of operands it does not take are dropped), in each operand form.
#define PNEUMO_TAPE_CASE(OP, ...)                                                     \
  PNEUMO_TAPE_BODY(op_##OP##_w, apply(Op::OP, work[ip->a], work[ip->b], work[ip->c])) \
  PNEUMO_TAPE_BODY(op_##OP##_a, apply(Op::OP, last, work[ip->b], work[ip->c]))        \
  PNEUMO_TAPE_BODY(op_##OP##_b, apply(Op::OP, work[ip->a], last, work[ip->c]))        \
  PNEUMO_TAPE_BODY(op_##OP##_c, apply(Op::OP, work[ip->a], work[ip->b], last))
  PNEUMO_TAPE_APPLY_OPS(PNEUMO_TAPE_CASE)
#undef PNEUMO_TAPE_CASE
#undef PNEUMO_TAPE_BODY
// A pair run as one instruction (its second's fields at ip[1]): the first in operand form F1
// (w, a, b), stored or not (S1: keep, drop), then the second in form F2, where a or b is the
// first's value and w reads nothing from it.
#define PNEUMO_TAPE_FIRST_w(OP) apply(Op::OP, work[ip->a], work[ip->b], 0.0)
#define PNEUMO_TAPE_FIRST_a(OP) apply(Op::OP, last, work[ip->b], 0.0)
#define PNEUMO_TAPE_FIRST_b(OP) apply(Op::OP, work[ip->a], last, 0.0)
#define PNEUMO_TAPE_SECOND_w(OP) apply(Op::OP, work[ip[1].a], work[ip[1].b], 0.0)
#define PNEUMO_TAPE_SECOND_a(OP) apply(Op::OP, last, work[ip[1].b], 0.0)
#define PNEUMO_TAPE_SECOND_b(OP) apply(Op::OP, work[ip[1].a], last, 0.0)
#define PNEUMO_TAPE_STORE_FIRST_keep work[ip->dst] = last;
#define PNEUMO_TAPE_STORE_FIRST_drop
#define PNEUMO_TAPE_STORE_SECOND_keep work[ip[1].dst] = last;
#define PNEUMO_TAPE_STORE_SECOND_drop
#define PNEUMO_TAPE_FUSED_BODY(OP1, F1, S1, OP2, F2, S2)                                \
  fused_##OP1##_##F1##_##S1##_##OP2##_##F2##_##S2 : last = PNEUMO_TAPE_FIRST_##F1(OP1); \
  PNEUMO_TAPE_STORE_FIRST_##S1 last = PNEUMO_TAPE_SECOND_##F2(OP2);                     \
  PNEUMO_TAPE_STORE_SECOND_##S2 ip += 2;                                                \
  goto * ip->code;
#define PNEUMO_TAPE_FUSED_CASE(OP1, OP2) PNEUMO_TAPE_PAIR_FORMS(PNEUMO_TAPE_FUSED_BODY, OP1, OP2)
#define PNEUMO_TAPE_FUSED_CASES_OF(OP1) PNEUMO_TAPE_FUSABLE_SECOND(PNEUMO_TAPE_FUSED_CASE, OP1)
  PNEUMO_TAPE_FUSABLE(PNEUMO_TAPE_FUSED_CASES_OF)
#undef PNEUMO_TAPE_FUSED_CASES_OF
#undef PNEUMO_TAPE_FUSED_CASE
#undef PNEUMO_TAPE_FUSED_BODY
#undef PNEUMO_TAPE_STORE_SECOND_drop
#undef PNEUMO_TAPE_STORE_SECOND_keep
#undef PNEUMO_TAPE_STORE_FIRST_drop
#undef PNEUMO_TAPE_STORE_FIRST_keep
#undef PNEUMO_TAPE_SECOND_b
#undef PNEUMO_TAPE_SECOND_a
#undef PNEUMO_TAPE_SECOND_w
#undef PNEUMO_TAPE_FIRST_b
#undef PNEUMO_TAPE_FIRST_a
#undef PNEUMO_TAPE_FIRST_w
op_End:
  return nullptr;
}

// The form in which in takes the result of prev (nullptr: none).
Operand operandForm(const Instr& in, const Instr* prev) {
  if (prev == nullptr || in.op == Op::Const || in.op == Op::Symbol || isTableOp(in.op) ||
      isCallOp(in.op))
    return kFromWork;
  const int k = arity(in.op);
  if (k >= 1 && in.a == prev->dst) return kAFromLast;
  if (k >= 2 && in.b == prev->dst) return kBFromLast;
  if (k >= 3 && in.c == prev->dst) return kCFromLast;
  return kFromWork;
}

// The work slots instruction in reads from the work array in form f (at most 3).
int slotsRead(const Instr& in, Operand f, std::uint32_t* slots) {
  const int k = arity(in.op);
  const std::uint32_t operands[3] = {in.a, in.b, in.c};
  int n = 0;
  for (int j = 0; j < k; ++j) {
    if (static_cast<std::size_t>(f) != static_cast<std::size_t>(j) + 1) slots[n++] = operands[j];
  }
  return n;
}

// The position of op in PNEUMO_TAPE_FUSABLE, or -1.
int fusedIndex(Op op) {
  for (std::size_t i = 0; i < kNumFusable; ++i) {
    if (kFusable[i] == op) return static_cast<int>(i);
  }
  return -1;
}

// The position of a pair's forms in PNEUMO_TAPE_PAIR_FORMS (first's operand form f and whether
// it is stored, then the second's). A first that is not stored is read by the second.
std::size_t pairForm(Operand f, bool storeFirst, Operand g, bool storeSecond) {
  const std::size_t second = static_cast<std::size_t>(g) * 2 + (storeSecond ? 0 : 1);
  return static_cast<std::size_t>(f) * 10 + (storeFirst ? second : 6 + second - 2);
}

}  // namespace

// The instructions as the interpreter runs them: code_ without the loads of inputs in the rest
// that can be mirrored (a bank's span of indices from the first read to the last, when the
// indices read fill at least half of it), each read of such a load's slot while it holds the
// input redirected to its copy.
namespace {
// A bank read at fewer indices keeps its loads.
constexpr std::uint32_t kMinMirroredReads = 4;
}  // namespace

std::vector<Instr> Tape::mirroredCode() {
  mirrors_.clear();
  runWorkSize_ = workSize_;
  runOutputSlots_ = outputSlots_;
  // (A call reads its arguments from the work slots of its argument list as lowered.)
  if (!calls_.empty()) return code_;
  struct Reads {
    std::uint32_t first = std::numeric_limits<std::uint32_t>::max(), last = 0, count = 0;
  };
  std::unordered_map<std::uint32_t, Reads> reads;
  for (std::size_t i = invariantEnd_; i < code_.size(); ++i) {
    const Instr& in = code_[i];
    if (in.op != Op::Symbol) continue;
    Reads& r = reads[in.b];
    r.first = std::min(r.first, in.c);
    r.last = std::max(r.last, in.c);
    ++r.count;
  }
  std::vector<std::uint32_t> banks;
  for (const auto& [bank, r] : reads) {
    // (A copy costs about as much as a few loads.)
    if (r.count >= kMinMirroredReads &&
        2 * static_cast<std::uint64_t>(r.count) >= std::uint64_t{r.last} - r.first + 1)
      banks.push_back(bank);
  }
  if (banks.empty()) return code_;
  std::sort(banks.begin(), banks.end());
  std::unordered_map<std::uint32_t, std::size_t> mirrorOf;
  for (std::uint32_t bank : banks) {
    const Reads& r = reads[bank];
    mirrorOf[bank] = mirrors_.size();
    mirrors_.push_back(
        {bank, r.first, r.last - r.first + 1, static_cast<std::uint32_t>(runWorkSize_)});
    runWorkSize_ += r.last - r.first + 1;
  }
  // Where the value that code_ holds in each slot is now.
  std::vector<std::uint32_t> current(workSize_);
  for (std::uint32_t k = 0; k < workSize_; ++k) current[k] = k;
  std::vector<Instr> code;
  code.reserve(code_.size());
  for (std::size_t i = 0; i < code_.size(); ++i) {
    Instr in = code_[i];
    if (in.op == Op::Symbol && i >= invariantEnd_) {
      const auto m = mirrorOf.find(in.b);
      if (m != mirrorOf.end()) {
        const Mirror& mirror = mirrors_[m->second];
        current[in.dst] = mirror.slot + (in.c - mirror.first);
        continue;
      }
    }
    if (in.op != Op::Const && in.op != Op::Symbol) {
      std::uint32_t* fields[3] = {&in.a, &in.b, &in.c};
      const int k = isTableOp(in.op) ? std::min(arity(in.op), 2) : arity(in.op);
      for (int j = 0; j < k; ++j) *fields[j] = current[*fields[j]];
    }
    current[in.dst] = in.dst;
    code.push_back(in);
  }
  for (std::uint32_t& slot : runOutputSlots_) slot = current[slot];
  return code;
}

void Tape::thread() {
  const void* const* codeOf = interpret(nullptr, nullptr, nullptr, nullptr, nullptr, nullptr);
  const void* const end = codeOf[std::size(kOpOrder) * kFormsPerOp];
  const std::vector<Instr> code = mirroredCode();
  // How each instruction takes its operands; each part starts without a previous result.
  std::vector<Operand> form(code.size(), kFromWork);
  for (std::size_t i = 1; i < code.size(); ++i) {
    if (i != invariantEnd_) form[i] = operandForm(code[i], &code[i - 1]);
  }
  // Which results some instruction reads from the work array, or the caller does (roots).
  std::vector<char> stored(code.size(), 0);
  std::vector<std::size_t> writer(runWorkSize_, code.size());
  for (std::size_t i = 0; i < code.size(); ++i) {
    std::uint32_t slots[3];
    const int n = slotsRead(code[i], form[i], slots);
    for (int j = 0; j < n; ++j) {
      if (writer[slots[j]] < code.size()) stored[writer[slots[j]]] = 1;
    }
    // A call reads its arguments from the work array.
    if (isCallOp(code[i].op)) {
      for (std::uint32_t a : calls_[code[i].c].argSlots) {
        if (writer[a] < code.size()) stored[writer[a]] = 1;
      }
    }
    writer[code[i].dst] = i;
  }
  for (std::uint32_t slot : runOutputSlots_) {
    if (writer[slot] < code.size()) stored[writer[slot]] = 1;
  }
  threaded_.clear();
  threaded_.reserve(code.size() + 2);
  const auto codeFor = [&](std::size_t i) {
    const std::size_t op = static_cast<std::size_t>(code[i].op);
    return codeOf[(op * kNumOperandForms + form[i]) * kNumResultForms +
                  (stored[i] ? kKeep : kDrop)];
  };
  const void* const* fusedCodeOf = codeOf + std::size(kOpOrder) * kFormsPerOp + 1;
  for (std::size_t i = 0; i < code.size(); ++i) {
    if (i == invariantEnd_) threaded_.push_back({end, 0, 0, 0, 0});
    const Instr& in = code[i];
    threaded_.push_back({codeFor(i), in.dst, in.a, in.b, in.c});
    // Two arithmetic instructions in the same part run as one: the first in form w, a or b.
    if (i + 1 == code.size() || i + 1 == invariantEnd_) continue;
    const int first = fusedIndex(in.op), second = fusedIndex(code[i + 1].op);
    const Operand f = form[i], g = form[i + 1];
    // (A first that is not stored is always read by the second.)
    if (first < 0 || second < 0 || f == kCFromLast || (!stored[i] && g == kFromWork)) continue;
    const std::size_t pair =
        static_cast<std::size_t>(first) * kNumFusable + static_cast<std::size_t>(second);
    const std::size_t fused =
        pair * kPairForms + pairForm(f, stored[i] != 0, g, stored[i + 1] != 0);
    threaded_.back().code = fusedCodeOf[fused];
    const Instr& next = code[++i];
    threaded_.push_back({codeFor(i), next.dst, next.a, next.b, next.c});
  }
  if (invariantEnd_ == code.size()) threaded_.push_back({end, 0, 0, 0, 0});
  threaded_.push_back({end, 0, 0, 0, 0});
}

void Tape::run(std::size_t begin, const double* const* inputs, double* work) const {
  if (threaded_.empty()) return;
  interpret(threaded_.data() + begin, constants_.data(), tables_.data(), calls_.data(), inputs,
            work);
}

#undef PNEUMO_TAPE_OPS
#undef PNEUMO_TAPE_PAIR_FORMS
#undef PNEUMO_TAPE_SECOND_FORMS
#undef PNEUMO_TAPE_FUSABLE_SECOND
#undef PNEUMO_TAPE_FUSABLE
#undef PNEUMO_TAPE_TABLE_OPS
#undef PNEUMO_TAPE_APPLY_OPS

}  // namespace pneumo::sym
