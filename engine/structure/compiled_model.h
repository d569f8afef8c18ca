// The structure stage's output: an index-1 DAE F(t, y, y', p) = 0 ready for
// the solver, with every flat variable recoverable by name.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/flatten/flat_model.h"
#include "engine/structure/initial_problem.h"
#include "engine/structure/state_sets.h"
#include "engine/structure/tearing.h"
#include "engine/sym/sparse_pattern.h"
#include "engine/sym/tape.h"

namespace pneumo::structure {

// Tape input banks.
enum Bank : std::uint32_t {
  kBankScalars = 0,
  kBankY = 1,
  kBankYp = 2,
  kBankDiscreteState = 3,  // the discrete state: parameters, top-level inputs, discrete variables
  kBankPre = 4,            // pre(v) of every flat variable, by variable index
  kBankRelations = 5,      // the held values of the event relations
  kBankSamples = 6,        // 1 while a sample() instant is being handled
  kNumBanks = 7
};
// The bank whose values change rarely (parameters, and discrete variables at events): the hot
// tapes are compiled with their instructions on it first, which Tape::evalCached skips while
// it is unchanged.
constexpr std::uint64_t kInvariantBanks = std::uint64_t{1} << kBankDiscreteState;
// kBankScalars holds time (0), the Jacobian factor cj (1) and initial() (2).
constexpr sym::SymbolId kCjSymbol = 0xFFFFFFF0u;

// How one flat variable is obtained at run time.
enum class VarRole { Unknown, Eliminated, Alias, Parameter, Input, Discrete };

struct VarInfo {
  VarRole role = VarRole::Eliminated;
  int unknown = -1;  // index in y when role == Unknown
  int parameter =
      -1;  // slot in the discrete state (kBankDiscreteState): Parameter, Input, Discrete
  int aliasRoot = -1;  // when Alias: the variable it equals aliasSign times
  double aliasSign = 1.0;
};

// Sizes and decisions, for `pneumo check`.
struct StructureReport {
  int variables = 0;  // unknowns of the flat model
  int equations = 0;
  int states = 0;             // variables appearing differentiated
  int aliases = 0;            // removed by alias elimination
  int eliminated = 0;         // solved explicitly and substituted
  int eliminatedInLoops = 0;  // of those, inner variables of torn algebraic loops
  int daeSize = 0;            // unknowns left for IDA
  int jacobianNonZeros = 0;
  std::vector<int> blockSizes;  // BLT block sizes in evaluation order
  std::vector<int> blockTears;  // tearing variables of each BLT block (0 for a single equation)
  std::vector<TornBlock> tornBlocks;  // the algebraic loops (blocks of size > 1), torn, in order
  std::vector<std::string> stateNames;
  // Index reduction (index_reduction.h): the structural index before it (1 when none was
  // needed), the equations it differentiated, the dummy derivatives at the start, and one
  // line per constraint block with a choice of states.
  int index = 1;
  int differentiations = 0;
  std::vector<std::string> differentiatedEquations;
  std::vector<std::string> dummyDerivatives;
  std::vector<std::string> stateSelection;
};

struct CompiledModel {
  flat::Model flat;
  // Per flat variable, after index reduction (empty when the model needed none): whether it
  // appears differentiated in the model as written or is a derivative variable index reduction
  // added, i.e. a state, a dummy state or a dummy derivative. IDA's error test covers these
  // and the states, not the other algebraic unknowns (simulate.cpp).
  std::vector<bool> indexReductionMotion;

  // The DAE: unknown k is flat variable unknownVar[k].
  std::vector<int> unknownVar;
  std::vector<bool> differential;
  // Flat equation behind each residual (for messages).
  std::vector<int> residualOrigin;
  sym::Tape residualTape;
  // The residual expressions behind residualTape, in (t, y, y', p).
  std::vector<sym::Ex> residualExpr;
  sym::SparsePattern pattern;
  sym::Tape jacobianTape;

  // The discrete state's slots (parameters, top-level inputs, discrete variables): the flat
  // variable of each.
  std::vector<int> parameterVar;
  std::vector<VarInfo> varInfo;
  // Value of every flat variable from (t, y, y', p), in flat variable order,
  // followed by the assertion conditions.
  sym::Tape outputTape;
  std::vector<sym::Ex> outputExpr;

  // Events: relations, samples and when-clauses, all over the tape banks.
  struct Events {
    // Relations whose a - b is a root function for IDA, and those linear in time.
    std::vector<int> crossingRelations;
    std::vector<int> timeRelations;
    // Literal value of every relation.
    sym::Tape relationTape;
    // a - b of each crossing relation.
    sym::Tape crossingTape;
    // slope and value at t = 0 of a - b for each time relation.
    sym::Tape timeRelationTape;
    // start and interval of each sample().
    sym::Tape sampleTape;
    // Every when-condition component.
    sym::Tape whenTape;
    struct Action {
      flat::WhenAction::Kind kind;
      int var = -1;   // flat variable
      int slot = -1;  // discrete-state slot (Assign) or unknown index (Reinit)
      // The new value (or assert condition), evaluated after the assignments before it.
      sym::Tape value;
      // Or its place in the branch's assignValues (then value is empty).
      int output = -1;
      std::string message;
      lang::SourceLoc loc;
    };
    struct Branch {
      int firstCondition = 0, numConditions = 0;
      std::vector<Action> actions;
      // The values of all its assignments in one tape, when none reads what another assigns
      // (the usual case: they read pre()), so that what they share (the call of a function
      // with several outputs, the value of x[i] := e for every element) is computed once.
      sym::Tape assignValues;
    };
    std::vector<std::vector<Branch>> clauses;
    int numConditions = 0;
    bool any() const {
      return !clauses.empty() || relationTape.numOutputs() > 0 || sampleTape.numOutputs() > 0;
    }
  } events;

  // Initial equations, fixed start values and free parameters (initial_problem.h).
  InitialProblem initial;

  // Constraint blocks of index reduction whose choice of states depends on the solution
  // (state_sets.h), and their selection-matrix entries in (t, y, y', p).
  std::vector<StateSet> stateSets;
  sym::Tape stateSetTape;

  // The flat variables whose pre() one of the simulationTapes() reads (increasing), and the tape
  // of their values from (t, y, y', p): an event iteration refreshes only these.
  std::vector<std::uint32_t> preRead;
  sym::Tape preTape;

  StructureReport report;

  // Index of the unknown for flat variable var, or -1.
  int unknownOf(int var) const { return varInfo[var].unknown; }
  // Every tape a simulation evaluates over the run's work array: the DAE, outputs, state sets,
  // events and when-clause actions.
  std::vector<const sym::Tape*> simulationTapes() const;
};

// Where the tapes read a symbol (time, cj, y, y' or the discrete state).
sym::InputSlot slotOf(const CompiledModel& model, sym::SymbolId s);

// Alias elimination, matching, BLT, explicit elimination, Jacobian: the whole
// structure stage. Throws lang::ModelError for unbalanced, singular or
// high-index models, naming the equations and variables involved.
CompiledModel compileStructure(flat::Model model);
// The same, and *beforeIndexReduction = the flat model as flattened, before index reduction added
// its derivative variables and differentiated equations (null when the model needed none): what
// the controller/plant split cuts (codegen/split.h). The compiled model does not keep it; the
// caller keeps it beside the compiled model when it needs it.
CompiledModel compileStructure(flat::Model model,
                               std::shared_ptr<const flat::Model>* beforeIndexReduction);

}  // namespace pneumo::structure
