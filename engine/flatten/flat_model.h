// The flat model: named scalar variables and equations over the symbolic core.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/lang/ast.h"
#include "engine/lang/diagnostics.h"
#include "engine/sym/expr.h"

namespace pneumo::flat {

enum class BaseType { Real, Integer, Boolean, String, Enumeration };
const char* baseTypeName(BaseType t);

using lang::Causality;
using lang::Variability;

// The stateSelect attribute (Modelica's builtin enumeration StateSelect).
enum class StateSelect { Never, Avoid, Default, Prefer, Always };

// A scalar variable after instantiation, named by its dotted instance path.
struct Variable {
  std::string name;
  BaseType type = BaseType::Real;
  std::string enumName;  // the enumeration's class name when type == Enumeration
  Variability variability = Variability::Continuous;
  Causality causality = Causality::None;
  bool isFlow = false;
  bool isStream = false;
  bool topLevelInput = false;  // an input of the top-level model: known from outside
  // Declaration equation (continuous) or value (parameter, constant).
  std::optional<sym::Ex> binding;
  // Attributes (expressions over parameters; unset when not given).
  std::optional<sym::Ex> start, min, max, nominal;
  std::optional<bool> fixed;
  std::string unit, displayUnit, description;
  StateSelect stateSelect = StateSelect::Default;
  // Optimica attributes (optimization classes only): a parameter chosen by the optimiser, and
  // its starting value there.
  bool free = false;
  std::optional<sym::Ex> initialGuess;
  // Set when a parameter's value selected equations at flattening time.
  bool structural = false;
  // What a structural parameter decides, for the message that refuses to set it ("decides
  // whether the conditional component 'd.heatPort' exists"); empty for the other uses.
  std::string structuralUse;
  lang::SourceLoc loc;
  // Where the binding's expression was written (the modifier that set it), if any.
  lang::SourceLoc bindingLoc;
};

// lhs = rhs, with where it came from.
struct Equation {
  sym::Ex lhs = 0, rhs = 0;
  lang::SourceLoc loc;
  // Instance path of the component whose class holds the equation ("" for the top).
  std::string origin;
  // "connect", "declaration", "unconnected flow", or "" for an equation written as such.
  std::string kind;
};

// assert(condition, message): checked when parameters are set and at each output.
struct Assertion {
  sym::Ex condition = 0;
  std::string message;
  lang::SourceLoc loc;
  std::string origin;
  // level = AssertionLevel.warning: a failure is reported, and the simulation goes on.
  bool warning = false;
};

// Simulation defaults from annotation(experiment(...)).
struct Experiment {
  std::optional<double> startTime, stopTime, interval, tolerance;
};

// Symbols: 0 = time, 1 + 2 i = value of variable i, 2 + 2 i = der(variable i);
// above those, initial(), pre(variable i), event relations and sample() calls.
constexpr sym::SymbolId kTimeSymbol = 0;
constexpr sym::SymbolId kInitialSymbol = 0x3FFFFFFEu;
constexpr sym::SymbolId kPreBase = 0x40000000u;
constexpr sym::SymbolId kInStreamBase = 0x50000000u;
constexpr sym::SymbolId kRelationBase = 0x60000000u;
constexpr sym::SymbolId kSampleBase = 0x70000000u;
constexpr sym::SymbolId kSampleEnd = 0x7FFFFFFFu;
inline bool isVarSymbol(sym::SymbolId s) { return s != 0 && s < kInitialSymbol; }
inline sym::SymbolId valueSymbol(std::size_t var) { return static_cast<sym::SymbolId>(1 + 2 * var); }
inline sym::SymbolId derSymbol(std::size_t var) { return static_cast<sym::SymbolId>(2 + 2 * var); }
inline bool isDerSymbol(sym::SymbolId s) { return isVarSymbol(s) && s % 2 == 0; }
inline std::size_t varOfSymbol(sym::SymbolId s) { return (s - 1) / 2; }
inline sym::SymbolId preSymbol(std::size_t var) { return static_cast<sym::SymbolId>(kPreBase + var); }
inline bool isPreSymbol(sym::SymbolId s) { return s >= kPreBase && s < kInStreamBase; }
// inStream(variable i): a placeholder the flattener replaces once connections are known.
inline sym::SymbolId inStreamSymbol(std::size_t var) { return static_cast<sym::SymbolId>(kInStreamBase + var); }
inline bool isInStreamSymbol(sym::SymbolId s) { return s >= kInStreamBase && s < kRelationBase; }
inline sym::SymbolId relationSymbol(std::size_t k) { return static_cast<sym::SymbolId>(kRelationBase + k); }
inline bool isRelationSymbol(sym::SymbolId s) { return s >= kRelationBase && s < kSampleBase; }
inline sym::SymbolId sampleSymbol(std::size_t k) { return static_cast<sym::SymbolId>(kSampleBase + k); }
inline bool isSampleSymbol(sym::SymbolId s) { return s >= kSampleBase && s < kSampleEnd; }
// Optimica, in an optimization's objective and constraints only: startTime, finalTime, and
// x(startTime), x(finalTime), the value of variable i at the start or the end of the horizon.
constexpr sym::SymbolId kStartTimeSymbol = 0x80000000u;
constexpr sym::SymbolId kFinalTimeSymbol = 0x80000001u;
constexpr sym::SymbolId kAtStartBase = 0x90000000u;
constexpr sym::SymbolId kAtFinalBase = 0xA0000000u;
inline sym::SymbolId atStartSymbol(std::size_t var) { return static_cast<sym::SymbolId>(kAtStartBase + var); }
inline sym::SymbolId atFinalSymbol(std::size_t var) { return static_cast<sym::SymbolId>(kAtFinalBase + var); }
inline bool isAtStartSymbol(sym::SymbolId s) { return s >= kAtStartBase && s < kAtFinalBase; }
inline bool isAtFinalSymbol(sym::SymbolId s) { return s >= kAtFinalBase && s < kAtFinalBase + 0x10000000u; }

// A relation outside noEvent(): its value changes only at events, found by
// a zero crossing of a - b (or exactly, when it is linear in time).
struct Relation {
  sym::Op op = sym::Op::Lt;
  sym::Ex a = 0, b = 0;
  lang::SourceLoc loc;
};

// sample(start, interval): true at the instants start + k interval.
struct Sample {
  sym::Ex start = 0, interval = 0;
  lang::SourceLoc loc;
};

// One statement of a when-branch.
struct WhenAction {
  enum class Kind { Assign, Reinit, Assert, Terminate };
  Kind kind = Kind::Assign;
  int var = -1;        // assigned or reinitialised variable
  sym::Ex value = 0;   // new value, or the assert condition
  std::string message;
  lang::SourceLoc loc;
};

// when c1 then ... elsewhen c2 then ... end when; a branch fires when one of its
// conditions becomes true (a condition written {a, b} has two components).
struct WhenBranch {
  std::vector<sym::Ex> conditions;
  std::vector<WhenAction> actions;
  lang::SourceLoc loc;
};

struct WhenClause {
  std::vector<WhenBranch> branches;
  lang::SourceLoc loc;
  std::string origin;
};

// One constraint of an optimization's constraint section: lhs op rhs, op one of Eq, Le, Ge.
struct OptimizationConstraint {
  sym::Op op = sym::Op::Eq;
  sym::Ex lhs = 0, rhs = 0;
  lang::SourceLoc loc;
  std::string origin;
};

// The problem statement of an Optimica `optimization` class: minimise objective (evaluated at
// finalTime) plus the integral of objectiveIntegrand from startTime to finalTime.
struct Optimization {
  bool present = false;
  std::optional<sym::Ex> objective, objectiveIntegrand;
  lang::SourceLoc objectiveLoc, integrandLoc;
  // Parameter expressions; finalTime may be free, then with a guess and bounds.
  std::optional<sym::Ex> startTime, finalTime;
  lang::SourceLoc startTimeLoc, finalTimeLoc;
  bool finalTimeFree = false;
  std::optional<sym::Ex> finalTimeGuess, finalTimeMin, finalTimeMax;
  std::vector<OptimizationConstraint> constraints;
  // The arguments of the class's annotation(__pneumo(...)): mesh settings, checked by pneumo
  // optimize.
  std::vector<lang::ElementModifier> settings;
};

struct Model {
  std::string name;
  lang::SourceLoc loc;
  sym::Graph graph;
  std::vector<Variable> variables;
  std::vector<Equation> equations;
  std::vector<Equation> initialEquations;
  std::vector<Assertion> assertions;
  std::vector<Relation> relations;
  std::vector<Sample> samples;
  std::vector<WhenClause> whenClauses;
  Experiment experiment;
  Optimization optimization;
  // Warnings of the translation, where they arise (a default inner element added for an outer
  // one without an inner, as its class's missingInnerMessage allows).
  struct Warning {
    lang::SourceLoc loc;
    std::string message;
  };
  std::vector<Warning> warnings;

  // Index of a variable by dotted name, or -1.
  int find(const std::string& name) const;
  // Name of a symbol as written in flat text: time, x, der(x).
  std::string symbolName(sym::SymbolId s) const;
  // Modelica-like text of the whole flat model.
  std::string toText() const;
};

}  // namespace pneumo::flat
