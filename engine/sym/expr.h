// The symbolic core: a hash-consed expression DAG over opaque symbols.
//
// Every distinct expression exists once in a Graph (structural sharing, so
// common subexpressions are shared for free). Construction folds constants
// and applies cheap algebraic identities. Symbols are numbered by the caller
// (the compiler maps them to variables, derivatives, parameters and time).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/sym/ops.h"

namespace pneumo::sym {

// Node identifier inside one Graph.
using Ex = std::uint32_t;
// Caller-chosen identifier of a leaf symbol.
using SymbolId = std::uint32_t;

struct Table;
class FunctionProgram;

// What a call node (Op::Call) runs: a function program and which of its outputs it gives.
struct CallTarget {
  std::shared_ptr<const FunctionProgram> fn;
  std::uint32_t output = 0;
};

struct Node {
  Op op = Op::Const;
  // Operands (unused ones are 0).
  Ex a = 0, b = 0, c = 0;
  // Value of a Const node.
  double value = 0.0;
  // Symbol of a Symbol node.
  SymbolId symbol = 0;
};

class Graph {
 public:
  Graph();

  // Leaves.
  Ex constant(double v);
  Ex symbol(SymbolId id);

  // Generic constructors: fold constants, simplify, hash-cons.
  Ex make(Op op, Ex a);
  Ex make(Op op, Ex a, Ex b);
  Ex ifElse(Ex cond, Ex then, Ex otherwise);
  // Register an interpolation table; table lookups name it by its index.
  std::uint32_t addTable(Table table);
  const Table& table(std::uint32_t index) const;
  std::shared_ptr<const Table> tablePtr(std::uint32_t index) const;
  // A lookup in table `index`: op is Table1D* (one operand) or Table2D* (two).
  Ex lookup(Op op, std::uint32_t index, Ex a, Ex b = 0);
  // A call of a function evaluated at run time: output `output` of fn at args. The node is
  // Op::Call; its operand is the list of arguments, Arg(args[0], Arg(args[1], ... 0)), and its
  // symbol field the index of its CallTarget.
  Ex call(std::shared_ptr<const FunctionProgram> fn, std::uint32_t output,
          std::span<const Ex> args);
  // The same call on an argument list made once by argumentList(args): a function with many
  // outputs and many arguments (an FFT of a sampled buffer) then builds its list only once.
  Ex argumentList(std::span<const Ex> args);
  Ex callOnList(std::shared_ptr<const FunctionProgram> fn, std::uint32_t output,
                std::size_t numArgs, Ex list);
  const CallTarget& callTarget(std::uint32_t index) const { return callTargets_.at(index); }
  // Makes the calls of self in this graph (self's own graph: a recursive function, or a
  // tangent program calling itself) non-owning, so that a program does not own itself; self
  // lives as long as its callers hold it.
  void disownCallsOf(const FunctionProgram* self);
  // The argument nodes of a call (each an Arg node, whose value is its argument's).
  std::vector<Ex> callArgumentNodes(Ex call) const;
  // The derivative of call e whose argument list has derivative da (an Arg list, or zero where
  // the rest of the arguments have none): a call of the tangent program at (args, dargs).
  Ex callDerivative(Ex e, Ex da);

  // Shorthands.
  Ex add(Ex a, Ex b) { return make(Op::Add, a, b); }
  Ex sub(Ex a, Ex b) { return make(Op::Sub, a, b); }
  Ex mul(Ex a, Ex b) { return make(Op::Mul, a, b); }
  Ex div(Ex a, Ex b) { return make(Op::Div, a, b); }
  Ex neg(Ex a) { return make(Op::Neg, a); }
  Ex pow(Ex a, Ex b) { return make(Op::Pow, a, b); }
  Ex zero() const { return zero_; }
  Ex one() const { return one_; }

  const Node& node(Ex e) const { return nodes_[e]; }
  std::size_t size() const { return nodes_.size(); }

  // True when e is a constant; stores its value in *v when v is not null.
  bool isConst(Ex e, double* v = nullptr) const;
  bool isZero(Ex e) const;

  // Symbolic partial derivative de/d(symbol). Relations, sign, floor and
  // ceil have zero derivative; if-else differentiates both branches.
  // Results are memoised per symbol.
  Ex diff(Ex e, SymbolId wrt);

  // Replace symbols by expressions (symbols not in the map stay).
  Ex substitute(Ex e, const std::unordered_map<SymbolId, Ex>& bySymbol);

  // Sorted, unique symbols that e depends on.
  std::vector<SymbolId> symbols(Ex e) const;
  // True when e contains the symbol.
  bool dependsOn(Ex e, SymbolId id) const;
  // Nodes reachable from the roots, each once, operands before their users.
  std::vector<Ex> topoOrder(std::span<const Ex> roots) const;

  // Reference evaluation by walking the DAG (for tests and one-off values;
  // hot paths use Tape).
  double evaluate(Ex e, const std::function<double(SymbolId)>& symbolValue) const;

  // Infix text with minimal parentheses, Modelica syntax.
  std::string toString(Ex e, const std::function<std::string(SymbolId)>& symbolName) const;

 private:
  Ex intern(const Node& n);
  Ex fold(Op op, Ex a, Ex b, Ex c);

  std::vector<Node> nodes_;
  struct NodeHash {
    std::size_t operator()(const Node& n) const;
  };
  struct NodeEq {
    bool operator()(const Node& x, const Node& y) const;
  };
  std::unordered_map<Node, Ex, NodeHash, NodeEq> index_;
  // diffCache_[wrt][e] = de/dwrt
  std::unordered_map<SymbolId, std::unordered_map<Ex, Ex>> diffCache_;
  Ex zero_ = 0, one_ = 0;
  std::vector<std::shared_ptr<const Table>> tables_;
  std::vector<CallTarget> callTargets_;
  std::map<std::pair<const FunctionProgram*, std::uint32_t>, std::uint32_t> callIndex_;
};

// Evaluate an op on plain numbers (shared by folding, DAG evaluation and the tape).
double applyOp(Op op, double a, double b, double c);

}  // namespace pneumo::sym
