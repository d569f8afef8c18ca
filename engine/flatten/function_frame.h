// What the flattener knows of a user function (its variables in declaration order, its algorithm
// and external clause) and the frame of an algorithm being executed symbolically. Private to
// engine/flatten/ (the files of functions and algorithms).
#pragma once

#include <deque>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/flatten/flattener.h"
#include "engine/sym/function.h"

namespace pneumo::flat::detail {

// A variable declared in a function: an input, an output or a protected one.
struct FunctionVar {
  std::string name;
  BaseType type = BaseType::Real;
  std::string enumName;
  lang::Causality causality = lang::Causality::None;
  ClassDef* record = nullptr;   // a record type, whose scalar fields are `fields`
  bool externalObject = false;  // an external object compiled from C (an Integer handle)
  std::vector<std::pair<std::string, BaseType>> fields;
  ExprPtr binding;  // default value of an input, initial value of the others
  // Declared dimensions, outermost first (':' as a Colon expression); empty for a scalar.
  std::vector<ExprPtr> dims;
  ClassDef* declaredIn = nullptr;
  SourceLoc loc;
};

// An array field of a record variable of a function ("p.c" of `input Poly p` with Real c[3]):
// its elements are fields of the record ("c[1]", ...), and as an array it is read, sliced and
// assigned like a function's own array.
struct FieldArray {
  FunctionVar var;        // named by its path ("p.c"), with the record variable's causality
  std::vector<int> dims;  // known when the function is declared
};

struct FunctionInfo {
  ClassDef* cls = nullptr;
  std::string name;  // full name, for messages
  std::vector<FunctionVar> vars;
  std::deque<FieldArray> fieldArrays;        // a deque: FunctionVar pointers to them stay valid
  std::vector<std::size_t> inputs, outputs;  // indices into vars
  std::vector<std::pair<const std::vector<lang::StatementPtr>*, ClassDef*>> algorithms;
  const lang::ExternalDecl* external = nullptr;
  std::set<const ClassDef*> classes;  // the function and the classes it extends
  const FunctionVar* find(const std::string& n) const {
    for (const FunctionVar& v : vars) {
      if (v.name == n) return &v;
    }
    return nullptr;
  }
  const FieldArray* findFieldArray(const std::string& path) const {
    for (const FieldArray& a : fieldArrays) {
      if (a.var.name == path) return &a;
    }
    return nullptr;
  }
};

// The state of an algorithm while it is executed: the current value of every assigned variable.
// For a function the keys are local names ("y", "r.x"); for an algorithm section of a model they
// are the instance paths of the assigned variables.
struct FunctionFrame {
  const FunctionInfo* function = nullptr;  // null for an algorithm section of a model
  FieldValues env;
  std::set<std::string> targets;   // model algorithm: variables it assigns somewhere
  std::vector<std::string> order;  // model algorithm: assigned variables, first assignment first
  std::map<std::string, SourceLoc> firstAssigned;
  std::map<std::string, Instance*> leafOf;
  std::string where;  // instance path of the calling component, for messages
  // Function: the sizes of its array variables in this call (elements are in env as "x[2,1]").
  std::map<std::string, std::vector<int>> dims;
  // Model algorithm: executing a when-statement's branch (unassigned targets read as pre()),
  // and the variables when-statements assign (they get when-actions, not equations).
  bool inWhen = false;
  // In a when-statement's branch: the range checks of its run-time subscripts (when-actions).
  std::vector<WhenAction> whenChecks;
  std::set<std::string> whenAssigned;
  // The when-clause (index in the flat model) each variable of this algorithm's when-statements
  // is assigned in: a later when-statement that assigns it again is merged into that clause.
  std::map<int, std::size_t> whenClauseOf;
  // Function compiled to a program (function_programs.cpp): the slot each variable is kept in.
  std::map<std::string, std::uint32_t> slots;
  // Function: its String inputs' values (known when the model is translated).
  std::map<std::string, std::string> strings;
};

// The symbols of a program's slots while it is built in the model's graph (slot s is
// kSlotBase + s); outside the ranges the model's symbols use (flat_model.h).
constexpr sym::SymbolId kSlotBase = 0xE0000000u;

// A function program being built: its steps, whose expressions are in the model's graph over
// the slot symbols, and the next free slot.
// An assert() of a function run at simulation time: the slot (the program output, once
// compiled) that stays 1 while every pass through it held, and what a failure reports.
struct ProgramAssert {
  std::uint32_t slot = 0;
  std::string message;
  SourceLoc loc;
  bool warning = false;
};

struct ProgramBuilder {
  std::vector<sym::FunctionProgram::Step> steps;
  std::uint32_t nextSlot = 0;
  // The asserts reached while building, and each one's index by its statement.
  std::vector<ProgramAssert> asserts;
  std::map<const void*, std::size_t> assertOf;
};

// A compiled function for one signature (array sizes and constant Integer, Boolean and
// enumeration arguments): its program and the shape of its outputs, whose values' expressions
// are the numbers of the program outputs they are.
struct CompiledFunction {
  std::shared_ptr<sym::FunctionProgram> program;
  std::vector<LocalValue> outputs;
  bool shaped = false;
  // Its asserts; `slot` is the number of the program output that holds each one's condition.
  std::vector<ProgramAssert> asserts;
};

// Thrown when an algorithm cannot be unrolled into an expression (a loop bound or a while
// condition that depends on time-varying arguments, or unbounded recursion).
struct NotUnrollable : std::runtime_error {
  NotUnrollable(const SourceLoc& l, const std::string& why) : std::runtime_error(why), loc(l) {}
  SourceLoc loc;
};

// Thrown when a size is asked of a function's array whose own size is not known yet (its
// declaration comes later); the sizes are then taken in another pass.
struct UnsizedArray : ModelError {
  using ModelError::ModelError;
};

// The scalar a call gives in an expression: its first output, or, for the field bindings that
// R r = f(x) becomes (function_records.cpp, recordBindingToFields), the field of that record output
// which the call's text names ("w", "b.h"). Null when the output is no such scalar.
inline const Value* selectedOutput(const LocalValue& first, const Expr& call) {
  auto it = first.fields.find(call.kind == ExprKind::Call ? call.text : std::string());
  return it == first.fields.end() ? nullptr : &it->second;
}

// The dotted name of ref's parts from the from-th on ("b.h" of "r.b.h" from 1).
inline std::string joined(const ComponentRef& ref, std::size_t from = 0) {
  std::string s;
  for (std::size_t i = from; i < ref.parts.size(); ++i)
    s += (s.empty() ? "" : ".") + ref.parts[i].name;
  return s;
}

// The names of the function's variables at indices idx, for messages ("none" for none).
inline std::string names(const FunctionInfo& info, const std::vector<std::size_t>& idx) {
  std::string s;
  for (std::size_t i : idx) s += (s.empty() ? "" : ", ") + info.vars[i].name;
  return s.empty() ? "none" : s;
}

// True when e is a constant other than 0 (a guard known to hold).
inline bool isOne(sym::Graph& g, Ex e) {
  double v = 0;
  return g.isConst(e, &v) && v != 0.0;
}

}  // namespace pneumo::flat::detail
