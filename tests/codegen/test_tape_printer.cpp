// The C++ that codegen prints for each operation of the op table (engine/sym/ops.h), against the
// spellings written out by hand here: the printer substitutes the operands into the expression
// the interpreter evaluates, and the generated code must read exactly so.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "codegen/tape_printer.h"
#include "engine/sym/table.h"

namespace pneumo::codegen {
namespace {

using sym::Ex;
using sym::Op;

// The statement printed for root, its operands read as "b", "c" and "a" (operand names that are
// themselves the table's placeholders, so a second substitution would show).
std::string printed(const sym::Graph& g, Ex root) {
  const sym::Tape tape = sym::Tape::lower(g, {&root, 1}, [](sym::SymbolId id) {
    return sym::InputSlot{1, id};
  });
  TableRegistry tables;
  TapePrinter printer(tables);
  std::string out;
  const std::vector<std::string> outputs = printer.print(
      tape, [](std::uint32_t, std::uint32_t i) { return std::string(1, "bca"[i]); }, out, "");
  const std::size_t eq = out.rfind(" = ");
  return eq == std::string::npos ? outputs.at(0) : out.substr(eq + 3, out.size() - eq - 5);
}

TEST(TapePrinter, EveryValueOpPrintsItsCppSpelling) {
  sym::Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1), z = g.symbol(2);
  const std::vector<std::pair<Op, std::string>> unary = {
      {Op::Neg, "-b"},
      {Op::Sqrt, "std::sqrt(b)"},
      {Op::Exp, "std::exp(b)"},
      {Op::Log, "std::log(b)"},
      {Op::Log10, "std::log10(b)"},
      {Op::Sin, "std::sin(b)"},
      {Op::Cos, "std::cos(b)"},
      {Op::Tan, "std::tan(b)"},
      {Op::Asin, "std::asin(b)"},
      {Op::Acos, "std::acos(b)"},
      {Op::Atan, "std::atan(b)"},
      {Op::Sinh, "std::sinh(b)"},
      {Op::Cosh, "std::cosh(b)"},
      {Op::Tanh, "std::tanh(b)"},
      {Op::Abs, "std::fabs(b)"},
      {Op::Sign, "pneumo::rt::tsign(b)"},
      {Op::Floor, "std::floor(b)"},
      {Op::Ceil, "std::ceil(b)"},
      {Op::Not, "(b == 0.0 ? 1.0 : 0.0)"},
  };
  for (const auto& [op, text] : unary)
    EXPECT_EQ(printed(g, g.make(op, x)), text) << sym::opName(op);
  const std::vector<std::pair<Op, std::string>> binary = {
      {Op::Add, "b + c"},
      {Op::Sub, "b - c"},
      {Op::Mul, "b * c"},
      {Op::Div, "b / c"},
      {Op::Pow, "pneumo::rt::tpow(b, c)"},
      {Op::Atan2, "std::atan2(b, c)"},
      {Op::Min, "pneumo::rt::tmin(b, c)"},
      {Op::Max, "pneumo::rt::tmax(b, c)"},
      {Op::PositiveMax, "pneumo::rt::tpositivemax(b, c)"},
      {Op::Lt, "(b < c ? 1.0 : 0.0)"},
      {Op::Le, "(b <= c ? 1.0 : 0.0)"},
      {Op::Gt, "(b > c ? 1.0 : 0.0)"},
      {Op::Ge, "(b >= c ? 1.0 : 0.0)"},
      {Op::Eq, "(b == c ? 1.0 : 0.0)"},
      {Op::Ne, "(b != c ? 1.0 : 0.0)"},
      {Op::And, "(b != 0.0 && c != 0.0 ? 1.0 : 0.0)"},
      {Op::Or, "(b != 0.0 || c != 0.0 ? 1.0 : 0.0)"},
      {Op::Homotopy, "b"},
      {Op::Arg, "b"},
  };
  for (const auto& [op, text] : binary) {
    EXPECT_EQ(printed(g, g.make(op, x, y)), text) << sym::opName(op);
  }
  EXPECT_EQ(printed(g, g.ifElse(x, y, z)), "(b != 0.0 ? c : a)");
  // Every value op is covered above (2 leaves, 6 interpolation and 4 standard-table lookups, the
  // function call).
  EXPECT_EQ(unary.size() + binary.size() + 1, sym::kNumOps - 2 - 6 - 4 - 1);
}

TEST(TapePrinter, LookupsCallTheRuntimeKernel) {
  sym::Graph g;
  const Ex x = g.symbol(0), y = g.symbol(1);
  const std::uint32_t line = g.addTable({"line", {0.0, 1.0}, {0.0, 2.0}, {}, false});
  const std::uint32_t plane =
      g.addTable({"plane", {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0, 2.0, 3.0}, true});
  EXPECT_EQ(printed(g, g.lookup(Op::Table1D, line, x)),
            "pneumo::rt::tableEval(kTable0, 0, b, 0.0)");
  EXPECT_EQ(printed(g, g.lookup(Op::Table1DSlope, line, x)),
            "pneumo::rt::tableEval(kTable0, 1, b, 0.0)");
  const std::vector<std::pair<Op, int>> twoD = {
      {Op::Table2D, 0}, {Op::Table2DdX, 1}, {Op::Table2DdY, 2}, {Op::Table2DdXY, 3}};
  for (const auto& [op, kernel] : twoD) {
    EXPECT_EQ(printed(g, g.lookup(op, plane, x, y)),
              "pneumo::rt::tableEval(kTable0, " + std::to_string(kernel) + ", b, c)")
        << sym::opName(op);
  }
  // A Modelica Standard Tables column: value, derivatives at (time, next event); next event.
  sym::Table column{"column", {0.0, 1.0}, {0.0, 2.0}, {}, false};
  column.standard = true;
  const std::uint32_t standard = g.addTable(std::move(column));
  const std::vector<std::pair<Op, int>> standardOps = {
      {Op::StdTable, 4}, {Op::StdTableDer, 5}, {Op::StdTableDer2, 6}};
  for (const auto& [op, kernel] : standardOps) {
    EXPECT_EQ(printed(g, g.lookup(op, standard, x, y)),
              "pneumo::rt::tableEval(kTable0, " + std::to_string(kernel) + ", b, c)")
        << sym::opName(op);
  }
  EXPECT_EQ(printed(g, g.lookup(Op::StdTableNextEvent, standard, x)),
            "pneumo::rt::tableEval(kTable0, 7, b, 0.0)");
}

}  // namespace
}  // namespace pneumo::codegen
