#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/sym/expr.h"
#include "engine/sym/tape.h"
#include "tests/sym/sym_test_util.h"

namespace pneumo::sym {
namespace {

// Equal, or both NaN.
bool sameValue(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

TEST(TapeTest, ReadsInputBanksAndConstants) {
  Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1);
  const Ex f = g.add(g.mul(x, y), g.make(Op::Sin, x));
  const Ex roots[] = {f, f, x, g.constant(2.5)};
  const Tape t = Tape::lower(g, roots, [](SymbolId id) {
    return id == 0 ? InputSlot{1, 0} : InputSlot{2, 3};
  });
  // x, y, x*y, sin(x), the sum and the constant: shared nodes appear once.
  EXPECT_EQ(t.instructions().size(), 6u);
  EXPECT_EQ(t.constants(), std::vector<double>{2.5});
  EXPECT_EQ(t.numOutputs(), 4u);
  EXPECT_EQ(t.outputSlots()[0], t.outputSlots()[1]);
  bool sawX = false;
  for (const Instr& in : t.instructions()) {
    if (in.op == Op::Symbol && in.b == 1 && in.c == 0) sawX = true;
  }
  EXPECT_TRUE(sawX);

  const double time = 0.0, ys[] = {0.5}, yps[] = {0.0, 0.0, 0.0, 3.0};
  const double* banks[] = {&time, ys, yps};
  std::vector<double> work(t.workSize());
  double out[4] = {};
  t.eval(banks, out, work.data());
  EXPECT_DOUBLE_EQ(out[0], 1.5 + std::sin(0.5));
  EXPECT_EQ(out[1], out[0]);
  EXPECT_EQ(out[2], 0.5);
  EXPECT_EQ(out[3], 2.5);

  // Re-evaluation with new inputs leaves no stale state behind.
  const double ys2[] = {2.0};
  banks[1] = ys2;
  t.eval(banks, out, work.data());
  EXPECT_DOUBLE_EQ(out[0], 6.0 + std::sin(2.0));
}

// The interpreter reads a densely read bank from a copy of it in the work array instead of a
// load instruction per input, and a sparsely read one by loads: the values are those of the
// expressions at every call (inputs changed between calls, an input as a root, an input read
// far from where it was loaded, a load's slot reused while its copy is still read), with and
// without the cache, and the work array eval() needs includes the copies.
TEST(TapeTest, InputsReadFromCopiesOfTheirBanks) {
  Graph g;
  // Symbols 0..7: bank 1 (dense), 8 and 9: bank 2 at 0 and 100 (sparse), 10: bank 3 (a
  // parameter).
  auto slotOf = [](SymbolId id) {
    if (id < 8) return InputSlot{1, id};
    if (id < 10) return InputSlot{2, id == 8 ? 0u : 100u};
    return InputSlot{3, 0};
  };
  std::vector<Ex> s;
  for (SymbolId id = 0; id < 11; ++id) s.push_back(g.symbol(id));
  // A chain that reads s[0] first and last, so its copy is read long after the load's slot is
  // free again; products of neighbours; the sparse bank and the parameter.
  Ex chain = s[0];
  for (int i = 1; i < 8; ++i) chain = g.add(g.mul(chain, s[i]), g.constant(0.5));
  chain = g.sub(chain, s[0]);
  const Ex sparse = g.div(g.mul(s[8], s[9]), s[10]);
  const Ex roots[] = {chain, s[3], sparse, g.add(s[7], s[10])};
  const auto expected = [](const double* y, const double* yp, double p) {
    double c = y[0];
    for (int i = 1; i < 8; ++i) c = c * y[i] + 0.5;
    return std::vector<double>{c - y[0], y[3], yp[0] * yp[100] / p, y[7] + p};
  };
  for (const std::uint64_t invariant : {std::uint64_t{0}, std::uint64_t{1} << 3}) {
    const Tape t = Tape::lower(g, roots, slotOf, invariant);
    std::size_t loads = 0;
    for (const Instr& in : t.instructions()) loads += in.op == Op::Symbol ? 1 : 0;
    EXPECT_EQ(loads, 11u);
    // Room for the copy of bank 1 (8 values) beyond the instructions' slots.
    std::size_t slots = 0;
    for (const Instr& in : t.instructions()) slots = std::max<std::size_t>(slots, in.dst + 1);
    EXPECT_GE(t.workSize(), slots + 8);
    std::vector<double> y(8), yp(101, 0.0), work(t.workSize());
    double p = 2.0, time = 0.0;
    TapeCache cache;
    t.prepare(cache);
    for (int call = 0; call < 4; ++call) {
      for (int i = 0; i < 8; ++i) y[i] = 0.25 * (i + 1) + call;
      yp[0] = 1.5 - call;
      yp[100] = 3.0 + call;
      if (call == 2) p = -4.0;
      const double* banks[] = {&time, y.data(), yp.data(), &p};
      std::vector<double> out(4), cached(4);
      t.eval(banks, out.data(), work.data());
      t.evalCached(banks, cached.data(), cache);
      const std::vector<double> want = expected(y.data(), yp.data(), p);
      for (int k = 0; k < 4; ++k) {
        // (With the parameter invariant, the division is by its reciprocal: one rounding more.)
        EXPECT_NEAR(out[k], want[k], 1e-15 * std::abs(want[k]))
            << "call " << call << ", root " << k;
        EXPECT_EQ(std::bit_cast<std::uint64_t>(cached[k]), std::bit_cast<std::uint64_t>(out[k]));
      }
      EXPECT_EQ(out[1], y[3]);
    }
  }
}

TEST(TapeTest, SharedSubexpressionsOnce) {
  Graph g;
  const Ex s = g.add(g.symbol(0), g.symbol(1));
  const Ex f = g.add(g.mul(s, s), g.make(Op::Exp, s));
  const Tape t = Tape::lower(g, {&f, 1}, test::bankZero);
  EXPECT_EQ(t.instructions().size(), 6u);
  EXPECT_DOUBLE_EQ(test::tapeValue(g, f, {1.0, 2.0}), 9.0 + std::exp(3.0));
}

TEST(TapeTest, EmptyRoots) {
  Graph g;
  const Tape t = Tape::lower(g, {}, test::bankZero);
  EXPECT_EQ(t.numOutputs(), 0u);
  EXPECT_TRUE(t.instructions().empty());
  t.eval(nullptr, nullptr, nullptr);
}

TEST(TapeTest, IfElseSelectsAfterComputingBothBranches) {
  Graph g;
  const Ex x = g.symbol(0);
  // The untaken branch produces NaN, which must not leak into the result.
  const Ex f = g.ifElse(g.make(Op::Gt, x, g.zero()), g.make(Op::Sqrt, x), g.neg(x));
  EXPECT_EQ(test::tapeValue(g, f, {4.0}), 2.0);
  EXPECT_EQ(test::tapeValue(g, f, {-3.0}), 3.0);
}

// A random expression and its value computed op by op before any
// simplification; clean when no intermediate value was a NaN or an infinity
// (simplifications such as x - x -> 0 legitimately differ there) and no
// atan2 saw a signed zero.
struct Sample {
  Ex e;
  double value;
  bool clean;
};

class RandomExpressions {
 public:
  RandomExpressions(Graph& g, std::vector<double> x) : g_(g), x_(std::move(x)) {}

  Sample make(int depth) {
    if (depth == 0 || uniform_(rng_) < 0.2) return leaf();
    const Op op = static_cast<Op>(opDist_(rng_));
    const int k = arity(op);
    const Sample a = make(depth - 1);
    const Sample b = k >= 2 ? make(depth - 1) : Sample{0, 0.0, true};
    const Sample c = k >= 3 ? make(depth - 1) : Sample{0, 0.0, true};
    const double v = applyOp(op, a.value, b.value, c.value);
    const Ex e = k == 1   ? g_.make(op, a.e)
                 : k == 2 ? g_.make(op, a.e, b.e)
                          : g_.ifElse(a.e, b.e, c.e);
    const bool clean =
        a.clean && b.clean && c.clean && std::isfinite(v) && !(op == Op::Atan2 && a.value == 0.0);
    const Sample s{e, v, clean};
    pool_.push_back(s);
    return s;
  }

 private:
  Sample leaf() {
    const double r = uniform_(rng_);
    // Reusing earlier subexpressions creates sharing and x - x style patterns.
    if (r < 0.15 && !pool_.empty()) {
      return pool_[std::uniform_int_distribution<std::size_t>(0, pool_.size() - 1)(rng_)];
    }
    if (r < 0.6) {
      const SymbolId id =
          std::uniform_int_distribution<SymbolId>(0, static_cast<SymbolId>(x_.size() - 1))(rng_);
      return {g_.symbol(id), x_[id], true};
    }
    static constexpr double kSpecial[] = {0.0, 1.0, -1.0, 2.0, 0.5};
    const double v = r < 0.8 ? kSpecial[std::uniform_int_distribution<int>(0, 4)(rng_)]
                             : std::uniform_real_distribution<double>(-3.0, 3.0)(rng_);
    return {g_.constant(v), v, true};
  }

  Graph& g_;
  std::vector<double> x_;
  std::mt19937 rng_{7};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::uniform_int_distribution<int> opDist_{static_cast<int>(Op::Neg),
                                             static_cast<int>(Op::IfElse)};
  std::vector<Sample> pool_;
};

TEST(TapeTest, RandomExpressionsAgreeWithGraphEvaluation) {
  Graph g;
  const std::vector<double> x = {0.7, -1.3, 2.1, 0.25};
  RandomExpressions gen(g, x);
  std::vector<Sample> samples;
  for (int i = 0; i < 1000; ++i) samples.push_back(gen.make(5));

  // Symbols spread over two banks: bank i % 2, index i / 2.
  auto slotOf = [](SymbolId id) { return InputSlot{id % 2, id / 2}; };
  const double bank0[] = {x[0], x[2]}, bank1[] = {x[1], x[3]};
  const double* banks[] = {bank0, bank1};
  auto symbolValue = [&](SymbolId id) { return x[id]; };

  std::vector<Ex> roots;
  int clean = 0;
  for (const Sample& s : samples) {
    roots.push_back(s.e);
    const double reference = g.evaluate(s.e, symbolValue);
    const Tape single = Tape::lower(g, {&s.e, 1}, slotOf);
    std::vector<double> work(single.workSize());
    double out = 0.0;
    single.eval(banks, &out, work.data());
    EXPECT_TRUE(sameValue(out, reference)) << g.toString(s.e, test::symbolName);
    if (s.clean) {
      ++clean;
      EXPECT_EQ(reference, s.value) << g.toString(s.e, test::symbolName);
    }
  }
  EXPECT_GT(clean, 300);

  // One tape for all roots: slot reuse must not clobber live values.
  const Tape all = Tape::lower(g, roots, slotOf);
  EXPECT_LT(all.workSize(), all.instructions().size());
  std::vector<double> work(all.workSize()), out(roots.size());
  all.eval(banks, out.data(), work.data());
  for (std::size_t i = 0; i < roots.size(); ++i) {
    EXPECT_TRUE(sameValue(out[i], g.evaluate(roots[i], symbolValue))) << i;
  }
}

// Bank 1 declared invariant: the instructions on constants and bank 1 alone come first, and
// evalCached reruns them only when a bank-1 value changes. Its values are eval()'s, bit for
// bit, whichever bank changes between calls (NaN inputs included).
TEST(TapeTest, CachedEvaluationSkipsInvariantInstructionsAndMatchesEval) {
  Graph g;
  const std::vector<double> x = {0.7, -1.3, 2.1, 0.25};
  RandomExpressions gen(g, x);
  std::vector<Ex> roots;
  for (int i = 0; i < 300; ++i) roots.push_back(gen.make(5).e);
  auto slotOf = [](SymbolId id) { return InputSlot{id % 2, id / 2}; };
  const Tape plain = Tape::lower(g, roots, slotOf);
  const Tape hoisted = Tape::lower(g, roots, slotOf, std::uint64_t{1} << 1);
  EXPECT_EQ(plain.numInvariant(), 0u);
  EXPECT_GT(hoisted.numInvariant(), hoisted.instructions().size() / 10);
  // The same instructions, and the reciprocals of the invariant divisors.
  EXPECT_GE(hoisted.instructions().size(), plain.instructions().size());
  // The invariant part reads no input of bank 0.
  for (std::size_t i = 0; i < hoisted.numInvariant(); ++i) {
    const Instr& in = hoisted.instructions()[i];
    EXPECT_FALSE(in.op == Op::Symbol && in.b == 0) << i;
  }

  double bank0[] = {x[0], x[2]}, bank1[] = {x[1], x[3]};
  const double* banks[] = {bank0, bank1};
  std::vector<double> work(plain.workSize()), want(roots.size()), got(roots.size());
  TapeCache cache;
  hoisted.prepare(cache);
  std::vector<double> hoistedWork(hoisted.workSize()), plainValues(roots.size());
  // evalCached gives eval's values bit for bit, and those of the tape without invariants up to
  // the rounding of a reciprocal.
  const auto bitsEqual = [&] {
    hoisted.eval(banks, want.data(), hoistedWork.data());
    hoisted.evalCached(banks, got.data(), cache);
    plain.eval(banks, plainValues.data(), work.data());
    for (std::size_t i = 0; i < roots.size(); ++i) {
      if (std::bit_cast<std::uint64_t>(got[i]) != std::bit_cast<std::uint64_t>(want[i]) &&
          !(std::isnan(got[i]) && std::isnan(want[i])))
        return false;
      EXPECT_TRUE(sameValue(want[i], plainValues[i]) ||
                  std::abs(want[i] - plainValues[i]) <= 1e-9 * std::abs(plainValues[i]))
          << i << ": " << want[i] << " vs " << plainValues[i];
    }
    return true;
  };
  EXPECT_TRUE(bitsEqual());
  // The varying bank alone, several times (the invariant values come from the cache).
  for (double v : {1.5, -0.25, 3.0}) {
    bank0[0] = v;
    bank0[1] = -v;
    EXPECT_TRUE(bitsEqual()) << v;
  }
  // The invariant bank changes: its instructions run again.
  for (double v : {0.4, -2.0, std::nan(""), 0.4}) {
    bank1[1] = v;
    EXPECT_TRUE(bitsEqual()) << v;
    bank0[0] += 0.5;
    EXPECT_TRUE(bitsEqual()) << v;
  }
  // A cache prepared for another tape is resized, not overrun.
  TapeCache small;
  hoisted.evalCached(banks, got.data(), small);
  EXPECT_GE(small.work.size(), hoisted.workSize());
}

// A caller that numbers its invariant banks' states: at the version of the last comparison the
// invariant inputs are not compared again (a change the caller did not number is not seen: the
// contract), a new version compares them, version 0 and the plain form always compare, and the
// forms mix on one cache.
TEST(TapeTest, VersionedCacheComparesTheInvariantBankOnlyAtANewVersion) {
  Graph g;
  const Ex x = g.symbol(0), p = g.symbol(1);
  // Enough invariant instructions that the tape compares rather than reruns them.
  Ex invariant = p;
  for (int i = 0; i < 40; ++i)
    invariant = g.add(g.mul(invariant, g.constant(1.0 + i * 1e-3)), g.constant(0.5));
  const std::vector<Ex> roots = {g.add(x, invariant)};
  auto slotOf = [](SymbolId id) { return InputSlot{id, 0}; };
  const Tape tape = Tape::lower(g, roots, slotOf, std::uint64_t{1} << 1);
  ASSERT_GT(tape.numInvariant(), 32u);
  double bank0[] = {1.0}, bank1[] = {2.0};
  const double* banks[] = {bank0, bank1};
  const auto fresh = [&] {
    std::vector<double> work(tape.workSize());
    double value = 0.0;
    tape.eval(banks, &value, work.data());
    return value;
  };
  TapeCache cache;
  tape.prepare(cache);
  double got = 0.0;
  tape.evalCached(banks, &got, cache, 7);
  EXPECT_EQ(got, fresh());
  const double atTwo = got - bank0[0];
  // The same version: the invariant value is kept, even where the bank was changed behind it.
  bank1[0] = 3.0;
  tape.evalCached(banks, &got, cache, 7);
  EXPECT_EQ(got - bank0[0], atTwo);
  EXPECT_FALSE(tape.refreshInvariants(banks, cache, 7));
  // A new version compares, and recomputes what changed.
  tape.evalCached(banks, &got, cache, 8);
  EXPECT_EQ(got, fresh());
  // Version 0 always compares; so does the plain form, after which the old version compares too.
  bank1[0] = 4.0;
  tape.evalCached(banks, &got, cache, 0);
  EXPECT_EQ(got, fresh());
  bank1[0] = 5.0;
  tape.evalCached(banks, &got, cache);
  EXPECT_EQ(got, fresh());
  bank1[0] = 6.0;
  tape.evalCached(banks, &got, cache, 8);
  EXPECT_EQ(got, fresh());
  // prepare() forgets the version.
  tape.prepare(cache);
  EXPECT_TRUE(tape.refreshInvariants(banks, cache, 8));
}

// The interpreter keeps each result in a register for the next instruction: an operand that is
// the previous result, in any position (both positions of x * x, the condition or either branch
// of a selection), gives the value the graph evaluates, for non-commutative ops too, and so do
// the pairs of arithmetic ops it runs as one.
TEST(TapeTest, OperandsThatAreThePreviousResultInEveryPosition) {
  Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1), z = g.symbol(2), w = g.symbol(3);
  const double values[] = {0.7, -1.3, 2.5, 0.3};
  auto symbolValue = [&](SymbolId id) { return values[id]; };
  const Ex last = g.sub(x, y);
  std::vector<Ex> cases;
  for (Op op : {Op::Sub, Op::Div, Op::Pow, Op::Atan2, Op::Min, Op::Lt, Op::Mul}) {
    cases.push_back(g.make(op, last, z));
    cases.push_back(g.make(op, z, last));
    // (x - y) - (x - y) simplifies to 0.
    if (op != Op::Sub) cases.push_back(g.make(op, last, last));
  }
  cases.push_back(g.make(Op::Sqrt, g.make(Op::Abs, last)));
  cases.push_back(g.ifElse(g.make(Op::Gt, x, z), y, z));
  cases.push_back(g.ifElse(z, last, y));
  cases.push_back(g.ifElse(z, y, last));
  const double* banks[] = {values};
  for (const Ex e : cases) {
    const Tape t = Tape::lower(g, {&e, 1}, test::bankZero);
    const std::vector<Instr>& code = t.instructions();
    // The root reads the instruction just before it.
    ASSERT_GE(code.size(), 2u);
    const Instr& root = code.back();
    const std::uint32_t previous = code[code.size() - 2].dst;
    const int k = arity(root.op);
    EXPECT_TRUE(root.a == previous || (k >= 2 && root.b == previous) ||
                (k >= 3 && root.c == previous))
        << g.toString(e, test::symbolName);
    std::vector<double> work(t.workSize());
    double out = 0.0;
    t.eval(banks, &out, work.data());
    EXPECT_TRUE(sameValue(out, g.evaluate(e, symbolValue))) << g.toString(e, test::symbolName);
  }
  // Pairs of arithmetic ops and selections (adjacent arithmetic ops run as one instruction): the
  // first reading the value before it as either operand or not at all, stored or not, the
  // second reading the first as each of its operands or not at all. A root before them loads the
  // symbols, so that the first reads nothing from the instruction before it.
  const Ex before = g.mul(g.mul(x, y), z);
  const auto make = [&](Op op, Ex a, Ex b) {
    return op == Op::IfElse ? g.ifElse(a, b, y) : g.make(op, a, b);
  };
  for (Op first : {Op::Add, Op::Sub, Op::Mul, Op::Div, Op::IfElse}) {
    for (Op second : {Op::Add, Op::Sub, Op::Mul, Op::Div, Op::IfElse}) {
      std::vector<Ex> pairs;
      // The value before the first comes from ops that are never paired (sqrt, a load of w).
      const Ex unpaired = g.make(Op::Sqrt, z);
      for (const Ex a : {make(first, x, z), make(first, unpaired, x), make(first, x, w)}) {
        pairs.push_back(make(second, a, x));
        pairs.push_back(make(second, x, a));
        // The first read again later (so stored), and a second that does not read it.
        pairs.push_back(g.add(make(second, a, x), a));
        pairs.push_back(g.sub(a, make(second, x, z)));
        // A false condition, so that the selection returns the pair's first.
        if (second == Op::IfElse) pairs.push_back(g.ifElse(g.make(Op::Lt, z, x), z, a));
      }
      for (const Ex e : pairs) {
        const Ex roots[] = {before, e};
        const Tape t = Tape::lower(g, roots, test::bankZero);
        std::vector<double> work(t.workSize());
        double out[2] = {0.0, 0.0};
        t.eval(banks, out, work.data());
        EXPECT_TRUE(sameValue(out[1], g.evaluate(e, symbolValue)))
            << g.toString(e, test::symbolName);
      }
    }
  }
}

// Divisions by an invariant value run as multiplications by its reciprocal, computed with the
// invariant instructions: within one rounding of the division, and the division's results for
// zeros, infinities and NaNs in either place.
TEST(TapeTest, DivisionsByInvariantsMultiplyByTheReciprocal) {
  Graph g;
  const Ex x = g.symbol(0), c = g.symbol(1);
  // Bank 0 varies (x), bank 1 is invariant (c); c appears in two divisions, one reciprocal.
  auto slotOf = [](SymbolId id) { return InputSlot{id, 0}; };
  const Ex roots[] = {g.div(x, c), g.div(g.add(x, g.constant(1.0)), c), g.div(c, x)};
  const Tape t = Tape::lower(g, roots, slotOf, std::uint64_t{1} << 1);
  int variantDivisions = 0, invariantDivisions = 0;
  for (std::size_t i = 0; i < t.instructions().size(); ++i) {
    if (t.instructions()[i].op != Op::Div) continue;
    (i < t.numInvariant() ? invariantDivisions : variantDivisions) += 1;
  }
  EXPECT_EQ(invariantDivisions, 1);  // 1 / c
  EXPECT_EQ(variantDivisions, 1);    // c / x
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  const double specials[] = {0.0, -0.0, 1.0, -3.0, 0.1, 7e-300, 1e300, inf, -inf, nan};
  TapeCache cache;
  for (double cv : specials) {
    for (double xv : specials) {
      const double bank0[] = {xv}, bank1[] = {cv};
      const double* banks[] = {bank0, bank1};
      double out[3];
      t.evalCached(banks, out, cache);
      const double want[] = {xv / cv, (xv + 1.0) / cv, cv / xv};
      for (int k = 0; k < 3; ++k) {
        const bool close = std::abs(out[k] - want[k]) <= 2.3e-16 * std::abs(want[k]);
        EXPECT_TRUE(sameValue(out[k], want[k]) || close)
            << k << ": x = " << xv << ", c = " << cv << ": " << out[k] << " vs " << want[k];
        EXPECT_EQ(std::signbit(out[k]), std::signbit(want[k]))
            << k << ": x = " << xv << ", c = " << cv;
      }
    }
  }
}

TEST(TapeTest, DeepChainOfAdditions) {
  // x + sum_i y*sin(c_i + x) with 50000 terms, built left to right.
  Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1);
  const double xv = 0.4, yv = -1.7;
  const int n = 50000;
  Ex s = x;
  double want = xv, wantDx = 1.0;
  for (int i = 1; i <= n; ++i) {
    const double ci = 1e-3 * i;
    s = g.add(s, g.mul(g.make(Op::Sin, g.add(x, g.constant(ci))), y));
    want += yv * std::sin(ci + xv);
    wantDx += yv * std::cos(ci + xv);
  }
  const Ex roots[] = {s, g.diff(s, 0), g.diff(s, 1)};
  const Tape t = Tape::lower(g, roots, test::bankZero);
  EXPECT_GT(t.instructions().size(), 4u * n);
  // Alone, the sum needs few live slots; with its derivatives, the shared sin
  // and argument nodes stay live until the derivative roots read them.
  EXPECT_LT(Tape::lower(g, {&s, 1}, test::bankZero).workSize(), 100u);
  const double in[] = {xv, yv};
  const double* banks[] = {in};
  std::vector<double> work(t.workSize());
  double out[3];
  t.eval(banks, out, work.data());
  EXPECT_NEAR(out[0], want, 1e-9 * std::abs(want));
  EXPECT_NEAR(out[1], wantDx, 1e-9 * std::abs(wantDx));
  EXPECT_NEAR(out[2], (want - xv) / yv, 1e-9 * std::abs(want));
  EXPECT_EQ(g.evaluate(s, [&](SymbolId id) { return in[id]; }), out[0]);

  EXPECT_EQ(g.symbols(s), (std::vector<SymbolId>{0, 1}));
  EXPECT_TRUE(g.dependsOn(s, 1));
  EXPECT_FALSE(g.dependsOn(s, 2));
  const std::string text = g.toString(s, test::symbolName);
  EXPECT_EQ(text.rfind("x + y*sin(0.001 + x) + y*sin(0.002 + x) + ", 0), 0u);
  // Left-associated sums need no parentheses: only the n calls have them.
  EXPECT_EQ(std::count(text.begin(), text.end(), '('), n);
  const Ex halved = g.substitute(s, {{1, g.constant(0.5)}});
  EXPECT_NEAR(test::tapeValue(g, halved, {xv, 0.0}), xv + (want - xv) * 0.5 / yv,
              1e-9 * std::abs(want));
}

TEST(TapeTest, DeepNestedFunctions) {
  // sin(sin(...sin(x)...)) 30000 deep, and its derivative.
  Graph g;
  const Ex x = g.symbol(0);
  const double xv = 1.1;
  Ex e = x;
  double v = xv, dv = 1.0;
  for (int i = 0; i < 30000; ++i) {
    e = g.make(Op::Sin, e);
    dv *= std::cos(v);
    v = std::sin(v);
  }
  EXPECT_EQ(g.evaluate(e, [&](SymbolId) { return xv; }), v);
  EXPECT_EQ(test::tapeValue(g, e, {xv}), v);
  EXPECT_NEAR(test::tapeValue(g, g.diff(e, 0), {xv}), dv, 1e-9 * std::abs(dv));
  const std::string text = g.toString(e, test::symbolName);
  EXPECT_EQ(text.size(), 30000u * 5 + 1);
  EXPECT_EQ(text.substr(0, 8), "sin(sin(");
}

}  // namespace
}  // namespace pneumo::sym
