// The operations of the expression DAG, one row each: what every stage knows about an op.
//
// A row is X(NAME, ARITY, TEXT, FAMILY, COMMUTATIVE, DIFF_OPERANDS, PRINT, PRECEDENCE, LEFT_MIN,
// RIGHT_MIN, PRINT_TEXT, UNIT, EVAL, DERIVATIVE):
//   NAME         the enumerator of Op.
//   ARITY        operands taken (0 for leaves).
//   TEXT         the op's name in messages and in Modelica text ("sin", "+").
//   FAMILY       OpFamily: leaf, arithmetic, function, relation, logic, choice, table.
//   COMMUTATIVE  operands may swap (Graph::make orders them canonically).
//   DIFF_OPERANDS bit i set when the derivative needs the derivative of operand i.
//   PRINT        PrintForm of Graph::toString; PRECEDENCE the binding strength of the text (8
//                primary, 7 ^, 6 * /, 5 + - and unary minus, 4 relations, 3 not, 2 and, 1 or,
//                0 if-expression); LEFT_MIN and RIGHT_MIN the least precedence an operand may
//                have without parentheses (a prefix op's operand uses LEFT_MIN); PRINT_TEXT the
//                infix or prefix text.
//   UNIT         UnitRule: how the unit checker derives the op's dimension from its operands'.
//   EVAL         value ops: the value as a C++ expression of the operand values a, b, c. The
//                interpreter (tape.cpp) compiles it; generated code (codegen/tape_printer.cpp)
//                prints its text with a, b, c replaced by the operands, so the two cannot differ.
//                Kernels of more than one C++ operation live in runtime/tape_ops.h. Table
//                lookups: the kernel's op number in rt::tableEval. Leaves: unused (0).
//   DERIVATIVE   the derivative as an expression of the Graph g, the node e, its operands a, b,
//                its table t (lookups) and the operands' derivatives da, db, dc (expr.cpp).
//
// The lists are in enum order: leaves, then the value ops, then the table lookups, then the
// call. Adding an op means adding a row here (and, when its kernel is more than one C++
// operation, the kernel to runtime/tape_ops.h); every switch over ops is generated from these
// lists.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>

// clang-format off
#define PNEUMO_SYM_LEAF_OPS(X)                                                                    \
  X(Const,  0, "const",  Leaf, false, 0u, Leaf, 8, 0, 0, "", None,     0, g.zero())                 \
  X(Symbol, 0, "symbol", Leaf, false, 0u, Leaf, 8, 0, 0, "", OfSymbol, 0, g.zero())

#define PNEUMO_SYM_VALUE_OPS(X)                                                                   \
  /* Arithmetic. */                                                                               \
  X(Neg, 1, "-", Arithmetic, false, 1u, Prefix, 5, 6, 0, "-",   SameAsOperand, -a,     g.neg(da))  \
  X(Add, 2, "+", Arithmetic, true,  3u, Infix,  5, 5, 6, " + ", SameOperands,  a + b,  g.add(da, db)) \
  X(Sub, 2, "-", Arithmetic, false, 3u, Infix,  5, 5, 6, " - ", SameOperands,  a - b,  g.sub(da, db)) \
  X(Mul, 2, "*", Arithmetic, true,  3u, Infix,  6, 6, 7, "*",   Product,       a * b,                  \
    g.add(g.mul(da, b), g.mul(a, db)))                                                            \
  X(Div, 2, "/", Arithmetic, false, 3u, Infix,  6, 6, 7, "/",   Quotient,      a / b,                  \
    g.div(g.sub(da, g.mul(e, db)), b))                                                            \
  /* The power rule when the exponent is locally constant (also valid for a < 0). */              \
  X(Pow, 2, "^", Arithmetic, false, 3u, Infix,  7, 8, 8, "^",   Power, pneumo::rt::tpow(a, b),        \
    g.isZero(db) ? g.mul(g.mul(b, g.pow(a, g.sub(b, g.one()))), da)                               \
    : g.isZero(da) ? g.mul(g.mul(e, g.make(Op::Log, a)), db)                                      \
    : g.mul(e, g.add(g.mul(db, g.make(Op::Log, a)), g.div(g.mul(b, da), a))))                     \
  /* Elementary functions of one argument. */                                                     \
  X(Sqrt,  1, "sqrt",  Function, false, 1u, Call, 8, 0, 0, "", SquareRoot, std::sqrt(a),            \
    g.div(da, g.mul(g.constant(2.0), e)))                                                         \
  X(Exp,   1, "exp",   Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::exp(a),  \
    g.mul(e, da))                                                                                 \
  X(Log,   1, "log",   Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::log(a),  \
    g.div(da, a))                                                                                 \
  X(Log10, 1, "log10", Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument,               \
    std::log10(a), g.div(da, g.mul(a, g.constant(std::numbers::ln10))))                           \
  X(Sin,   1, "sin",   Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::sin(a),  \
    g.mul(g.make(Op::Cos, a), da))                                                                \
  X(Cos,   1, "cos",   Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::cos(a),  \
    g.neg(g.mul(g.make(Op::Sin, a), da)))                                                         \
  X(Tan,   1, "tan",   Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::tan(a),  \
    g.mul(g.add(g.one(), g.mul(e, e)), da))                                                       \
  X(Asin,  1, "asin",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::asin(a), \
    g.div(da, g.make(Op::Sqrt, g.sub(g.one(), g.mul(a, a)))))                                     \
  X(Acos,  1, "acos",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::acos(a), \
    g.neg(g.div(da, g.make(Op::Sqrt, g.sub(g.one(), g.mul(a, a))))))                              \
  X(Atan,  1, "atan",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::atan(a), \
    g.div(da, g.add(g.one(), g.mul(a, a))))                                                       \
  X(Sinh,  1, "sinh",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::sinh(a), \
    g.mul(g.make(Op::Cosh, a), da))                                                               \
  X(Cosh,  1, "cosh",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::cosh(a), \
    g.mul(g.make(Op::Sinh, a), da))                                                               \
  X(Tanh,  1, "tanh",  Function, false, 1u, Call, 8, 0, 0, "", DimensionlessArgument, std::tanh(a), \
    g.mul(g.sub(g.one(), g.mul(e, e)), da))                                                       \
  X(Abs,   1, "abs",   Function, false, 1u, Call, 8, 0, 0, "", SameAsOperand, std::fabs(a),         \
    g.mul(g.make(Op::Sign, a), da))                                                               \
  /* Zero and NaN map to themselves. */                                                           \
  X(Sign,  1, "sign",  Function, false, 0u, Call, 8, 0, 0, "", Dimensionless,                       \
    pneumo::rt::tsign(a), g.zero())                                                               \
  X(Floor, 1, "floor", Function, false, 0u, Call, 8, 0, 0, "", SameAsOperand, std::floor(a),        \
    g.zero())                                                                                     \
  X(Ceil,  1, "ceil",  Function, false, 0u, Call, 8, 0, 0, "", SameAsOperand, std::ceil(a),         \
    g.zero())                                                                                     \
  /* Functions of two arguments. atan2(y, x)' = (x dy - y dx) / (x^2 + y^2). */                   \
  X(Atan2, 2, "atan2", Function, false, 3u, Call, 8, 0, 0, "", SameArgumentsDimensionless,          \
    std::atan2(a, b), g.div(g.sub(g.mul(b, da), g.mul(a, db)), g.add(g.mul(a, a), g.mul(b, b))))  \
  /* Ties pick b; at a tie max follows its first operand and min its second, so that           \
     max(a, b) - min(a, b) differentiates like a - b (as in an orifice's p_up - p_dn). */         \
  X(Min,   2, "min",   Function, false, 3u, Call, 8, 0, 0, "", SameArguments,                       \
    pneumo::rt::tmin(a, b), g.ifElse(g.make(Op::Lt, a, b), da, db))                               \
  X(Max,   2, "max",   Function, false, 3u, Call, 8, 0, 0, "", SameArguments,                       \
    pneumo::rt::tmax(a, b), g.ifElse(g.make(Op::Ge, a, b), da, db))                               \
  /* positiveMax(x, eps): a smooth max(x, 0), (x + sqrt(x^2 + eps^2))/2, the flow weight of       \
     Modelica's stream mixing (written eps^2/(2 (sqrt(x^2 + eps^2) - x)) for x < 0, where the     \
     sum would cancel). d/dx = w/r and d/deps = eps/(2 r) with r = sqrt(x^2 + eps^2): exact on    \
     both branches, without the cancellation of (1 + x/r)/2 for x < 0. */                         \
  X(PositiveMax, 2, "positiveMax", Function, false, 3u, Call, 8, 0, 0, "", SameArguments,           \
    pneumo::rt::tpositivemax(a, b), ([&] {                                                        \
      const Ex r = g.make(Op::Sqrt, g.add(g.mul(a, a), g.mul(b, b)));                             \
      return g.div(g.add(g.mul(e, da), g.mul(g.mul(g.constant(0.5), b), db)), r);                 \
    }()))                                                                                         \
  /* Relations and logic: values are 1.0 (true) or 0.0 (false). */                                \
  X(Lt,  2, "<",   Relation, false, 0u, Infix,  4, 5, 5, " < ",   ComparedOperands,                 \
    (a < b ? 1.0 : 0.0), g.zero())                                                                \
  X(Le,  2, "<=",  Relation, false, 0u, Infix,  4, 5, 5, " <= ",  ComparedOperands,                 \
    (a <= b ? 1.0 : 0.0), g.zero())                                                               \
  X(Gt,  2, ">",   Relation, false, 0u, Infix,  4, 5, 5, " > ",   ComparedOperands,                 \
    (a > b ? 1.0 : 0.0), g.zero())                                                                \
  X(Ge,  2, ">=",  Relation, false, 0u, Infix,  4, 5, 5, " >= ",  ComparedOperands,                 \
    (a >= b ? 1.0 : 0.0), g.zero())                                                               \
  X(Eq,  2, "==",  Relation, true,  0u, Infix,  4, 5, 5, " == ",  ComparedOperands,                 \
    (a == b ? 1.0 : 0.0), g.zero())                                                               \
  X(Ne,  2, "<>",  Relation, true,  0u, Infix,  4, 5, 5, " <> ",  ComparedOperands,                 \
    (a != b ? 1.0 : 0.0), g.zero())                                                               \
  X(And, 2, "and", Logic,    true,  0u, Infix,  2, 2, 3, " and ", None,                             \
    (a != 0.0 && b != 0.0 ? 1.0 : 0.0), g.zero())                                                 \
  X(Or,  2, "or",  Logic,    true,  0u, Infix,  1, 1, 2, " or ",  None,                             \
    (a != 0.0 || b != 0.0 ? 1.0 : 0.0), g.zero())                                                 \
  X(Not, 1, "not", Logic,    false, 0u, Prefix, 3, 4, 0, "not ",  None,                             \
    (a == 0.0 ? 1.0 : 0.0), g.zero())                                                             \
  /* a != 0 ? b : c, both branches evaluated, one selected. */                                    \
  X(IfElse, 3, "if", Choice, false, 6u, Conditional, 0, 0, 0, "", SameBranches,                     \
    (a != 0.0 ? b : c), g.ifElse(a, db, dc))                                                      \
  /* homotopy(actual = a, simplified = b): a, except inside initialisation homotopy. */           \
  X(Homotopy, 2, "homotopy", Choice, false, 3u, Call, 8, 0, 0, "", SameHomotopyArguments, a,        \
    g.make(Op::Homotopy, da, db))                                                                 \
  /* The argument list of a call: Arg(first, rest), valued as its first (never folded). */          \
  X(Arg, 2, "args", Choice, false, 3u, Call, 8, 0, 0, "", None, a, g.make(Op::Arg, da, db))

// Table lookups: Node::symbol holds the table index (see Graph::addTable); t in DERIVATIVE.
// Piecewise-linear (bilinear) tables: their slopes are tables too.
#define PNEUMO_SYM_TABLE_OPS(X)                                                                   \
  X(Table1D,      1, "table1D",      Table, false, 1u, Call, 8, 0, 0, "", None, 0,                  \
    g.mul(g.lookup(Op::Table1DSlope, t, a), da))                                                  \
  X(Table1DSlope, 1, "table1DSlope", Table, false, 0u, Call, 8, 0, 0, "", None, 1, g.zero())        \
  X(Table2D,      2, "table2D",      Table, false, 3u, Call, 8, 0, 0, "", None, 0,                  \
    g.add(g.mul(g.lookup(Op::Table2DdX, t, a, b), da), g.mul(g.lookup(Op::Table2DdY, t, a, b), db))) \
  X(Table2DdX,    2, "table2DdX",    Table, false, 2u, Call, 8, 0, 0, "", None, 1,                  \
    g.mul(g.lookup(Op::Table2DdXY, t, a, b), db))                                                 \
  X(Table2DdY,    2, "table2DdY",    Table, false, 1u, Call, 8, 0, 0, "", None, 2,                  \
    g.mul(g.lookup(Op::Table2DdXY, t, a, b), da))                                                 \
  X(Table2DdXY,   2, "table2DdXY",   Table, false, 0u, Call, 8, 0, 0, "", None, 3, g.zero())       \
  /* Modelica Standard Tables columns at (abscissa, next time event); the next event itself. */ \
  X(StdTable,     2, "stdTable",     Table, false, 1u, Call, 8, 0, 0, "", None, 4,                  \
    g.mul(g.lookup(Op::StdTableDer, t, a, b), da))                                                \
  X(StdTableDer,  2, "stdTableDer",  Table, false, 1u, Call, 8, 0, 0, "", None, 5,                  \
    g.mul(g.lookup(Op::StdTableDer2, t, a, b), da))                                               \
  X(StdTableDer2, 2, "stdTableDer2", Table, false, 0u, Call, 8, 0, 0, "", None, 6, g.zero())        \
  X(StdTableNextEvent, 1, "stdTableNextEvent", Table, false, 0u, Call, 8, 0, 0, "", None, 7, g.zero())

// Calls of functions evaluated at run time (function.h): Node::symbol holds the call target
// (Graph::call), the operand is the argument list; the derivative calls the tangent program.
#define PNEUMO_SYM_CALL_OPS(X)                                                                    \
  X(Call, 1, "call", Call, false, 1u, Call, 8, 0, 0, "", None, 0, g.callDerivative(e, da))

// Every op in enum order.
#define PNEUMO_SYM_OPS(X)                                                                         \
  PNEUMO_SYM_LEAF_OPS(X) PNEUMO_SYM_VALUE_OPS(X) PNEUMO_SYM_TABLE_OPS(X) PNEUMO_SYM_CALL_OPS(X)
// clang-format on

namespace pneumo::sym {

#define PNEUMO_SYM_OP_ENUMERATOR(NAME, ...) NAME,
enum class Op : std::uint8_t { PNEUMO_SYM_OPS(PNEUMO_SYM_OP_ENUMERATOR) };
#undef PNEUMO_SYM_OP_ENUMERATOR

enum class OpFamily : std::uint8_t {
  Leaf,
  Arithmetic,
  Function,
  Relation,
  Logic,
  Choice,
  Table,
  Call
};

// How Graph::toString writes a node: a leaf, `a op b`, `op a`, `if a then b else c`, or a call
// `name(a, b)` (a lookup also names its table: `table1D[label](a)`).
enum class PrintForm : std::uint8_t { Leaf, Infix, Prefix, Conditional, Call };

// How the unit checker derives an op's dimension (unknown: a wildcard that matches any).
enum class UnitRule : std::uint8_t {
  None,                        // unknown (constants, logic, table data, which carry no units)
  OfSymbol,                    // the symbol's declared unit
  SameAsOperand,               // that of its operand
  Dimensionless,               // 1, whatever the operand
  SameOperands,                // operands agree ("the operands of '+'"); theirs
  SameArguments,               // arguments agree ("the arguments of max"); theirs
  SameArgumentsDimensionless,  // arguments agree; the result is 1 (atan2)
  SameHomotopyArguments,       // actual and simplified agree; theirs
  SameBranches,                // the branches of an if-expression agree; theirs
  ComparedOperands,            // operands agree; the truth value has none
  Product,                     // the product of the operands'
  Quotient,                    // the quotient of the operands'
  Power,                       // the base's to a constant dimensionless exponent
  SquareRoot,                  // the operand's to the power 1/2
  DimensionlessArgument,       // the operand must be 1; so is the result
};

// One row of the table as data.
struct OpInfo {
  const char* name;
  int arity;
  OpFamily family;
  bool commutative;
  unsigned diffOperands;
  PrintForm print;
  int precedence, leftMin, rightMin;
  const char* printText;
  UnitRule unit;
  // Value ops: the EVAL column's text, the op's C++ spelling over operands a, b, c.
  const char* cpp;
  // Table lookups: the kernel's op number in rt::tableEval (-1 for other ops).
  int tableKernel;
};

// clang-format off
#define PNEUMO_SYM_OP_INFO(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, RMIN, PTEXT,  \
                           UNIT, EVAL, DIFF)                                                       \
  OpInfo{TEXT, ARITY, OpFamily::FAMILY, COMM, DMASK, PrintForm::PRINT, PREC, LMIN, RMIN, PTEXT,    \
         UnitRule::UNIT, "", -1},
#define PNEUMO_SYM_VALUE_OP_INFO(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, RMIN,  \
                                 PTEXT, UNIT, EVAL, DIFF)                                          \
  OpInfo{TEXT, ARITY, OpFamily::FAMILY, COMM, DMASK, PrintForm::PRINT, PREC, LMIN, RMIN, PTEXT,    \
         UnitRule::UNIT, #EVAL, -1},
#define PNEUMO_SYM_TABLE_OP_INFO(NAME, ARITY, TEXT, FAMILY, COMM, DMASK, PRINT, PREC, LMIN, RMIN,  \
                                 PTEXT, UNIT, EVAL, DIFF)                                          \
  OpInfo{TEXT, ARITY, OpFamily::FAMILY, COMM, DMASK, PrintForm::PRINT, PREC, LMIN, RMIN, PTEXT,    \
         UnitRule::UNIT, "", EVAL},
inline constexpr OpInfo kOps[] = {PNEUMO_SYM_LEAF_OPS(PNEUMO_SYM_OP_INFO)
                                  PNEUMO_SYM_VALUE_OPS(PNEUMO_SYM_VALUE_OP_INFO)
                                  PNEUMO_SYM_TABLE_OPS(PNEUMO_SYM_TABLE_OP_INFO)
                                  PNEUMO_SYM_CALL_OPS(PNEUMO_SYM_OP_INFO)};
#undef PNEUMO_SYM_TABLE_OP_INFO
#undef PNEUMO_SYM_VALUE_OP_INFO
#undef PNEUMO_SYM_OP_INFO
// clang-format on

#define PNEUMO_SYM_OP_COUNT(NAME, ...) +1
inline constexpr std::size_t kNumOps = 0 PNEUMO_SYM_OPS(PNEUMO_SYM_OP_COUNT);
#undef PNEUMO_SYM_OP_COUNT
static_assert(std::size(kOps) == kNumOps);

// The row of op.
constexpr const OpInfo& opInfo(Op op) { return kOps[static_cast<std::size_t>(op)]; }
// Number of operands an op takes (0 for leaves).
constexpr int arity(Op op) { return opInfo(op).arity; }
// Printable name of an op ("sin", "+", ...).
constexpr const char* opName(Op op) { return opInfo(op).name; }
// True for the relations Lt..Ne.
constexpr bool isRelation(Op op) { return opInfo(op).family == OpFamily::Relation; }
// True for the table lookups Table1D..Table2DdXY.
constexpr bool isTableOp(Op op) { return opInfo(op).family == OpFamily::Table; }
// True for Op::Call.
constexpr bool isCallOp(Op op) { return opInfo(op).family == OpFamily::Call; }

}  // namespace pneumo::sym
