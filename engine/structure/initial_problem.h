// The initialisation problem of a compiled model: F(t0, y, y') = 0 together
// with the initial equations and fixed start values, over y, the derivatives
// of the states and the parameters with fixed = false.
//
// The symbolic part (residuals, Jacobian, homotopy blend) is built once by
// the structure stage; which rows take part (start values or a steady
// state) is chosen when a run starts, by analyzeInitial().
#pragma once

#include <string>
#include <vector>

#include "engine/lang/diagnostics.h"
#include "engine/sym/expr.h"
#include "engine/sym/tape.h"

namespace pneumo::structure {

struct CompiledModel;

// The homotopy parameter lambda in the blended tapes (scalar bank, index 1).
constexpr sym::SymbolId kLambdaSymbol = 0xFFFFFFF1u;

// Where one initial residual comes from.
enum class InitialKind {
  Equation,    // an equation of an `initial equation` section
  FixedStart,  // start value of a variable with fixed = true: var - start
};

struct InitialResidual {
  sym::Ex expr = 0;  // in (t, y, y', p); zero at a consistent initial point
  InitialKind kind = InitialKind::Equation;
  int index = -1;  // flat initial equation (Equation) or flat variable (FixedStart)
  // For the fixed start of a state (or of an alias of one): that state's unknown, else -1.
  int stateUnknown = -1;
};

// An initial equation v = value (or pre(v) = value) for a discrete variable v assigned in a
// when-clause, with value an expression of fixed parameters: v's value before the first event.
struct DiscreteStart {
  int slot = -1;      // v's parameter-bank slot
  sym::Ex value = 0;  // in the parameters
  int equation = -1;  // flat initial equation
};

// An initial equation pre(v) = e of fixed parameters for a Boolean, Integer or discrete variable v
// that an equation (not a when-clause) computes: Modelica 3.6, 8.6 makes pre(v) an unknown of the
// initialisation, and this equation alone determines it, so it is the value pre(v) reads there.
struct PreStart {
  int var = -1;       // flat variable
  sym::Ex value = 0;  // in the parameters
  int equation = -1;  // flat initial equation
};

// Rows are the n DAE residuals, then the initial residuals. Columns are y
// (0..n-1), y' (n..2n-1; only differential unknowns occur), the free
// parameters (2n + j for freeParameters[j]) and the discrete unknowns
// (2n + freeParameters.size() + j for discreteUnknowns[j]).
struct InitialProblem {
  std::vector<InitialResidual> residuals;
  // Parameter-bank slots of the parameters with fixed = false.
  std::vector<int> freeParameters;
  // Parameters whose binding depends on a free one: slot and value in terms of the others.
  std::vector<int> dependentSlots;
  std::vector<sym::Ex> dependentValues;
  // Initial equations that set discrete variables (not rows of the system).
  std::vector<DiscreteStart> discreteStarts;
  std::vector<PreStart> preStarts;
  // Discrete-state slots of the when-assigned variables whose initial equations involve unknowns
  // of the initialisation (or that have several): unknowns of the system, with pre(v) = v.
  std::vector<int> discreteUnknowns;
  // Jacobian entries (entryRow[k], entryCol[k]), unique, in row-major order.
  std::vector<int> entryRow, entryCol;
  // Columns a row reads with a zero derivative (inside a condition or a relation): not Jacobian
  // entries, but the causal order must compute them before the row.
  std::vector<int> readRow, readCol;
  // All rows, and the Jacobian entries; homotopy(a, b) evaluates a.
  sym::Tape residualTape, jacobianTape;
  // With homotopy(a, b) replaced by lambda a + (1 - lambda) b (only when some row has one).
  bool hasHomotopy = false;
  sym::Tape homotopyResidualTape, homotopyJacobianTape;
  // Non-empty when the model uses something the initialisation cannot handle yet;
  // the reason, in words.
  std::string unsupported;
  lang::SourceLoc unsupportedLoc;

  int numRows(int n) const { return n + static_cast<int>(residuals.size()); }
  int numColumns(int n) const {
    return 2 * n + static_cast<int>(freeParameters.size() + discreteUnknowns.size());
  }
  // The discrete-state slot of column >= 2n (a free parameter or a discrete unknown).
  int slotOfColumn(int n, int column) const {
    const int j = column - 2 * n;
    const int free = static_cast<int>(freeParameters.size());
    return j < free ? freeParameters[j] : discreteUnknowns[j - free];
  }
  bool isDiscreteColumn(int n, int column) const {
    return column - 2 * n >= static_cast<int>(freeParameters.size());
  }
  bool isDependent(int slot) const;
};

// The rows and columns taking part in one initialisation.
struct InitialStructure {
  // System rows used (DAE residuals and the kept initial residuals).
  std::vector<int> rows;
  // Extra rows y_k = start_k (unknown k) and y'_k = 0 (steady state).
  std::vector<int> startRows, steadyRows;
  // System columns that are unknowns.
  std::vector<int> columns;
  // States that had neither fixed = true nor an initial equation and were fixed at
  // their start values (subset of startRows that Modelica tools add silently).
  std::vector<int> defaulted;
  // Initial residual rows left out because the others already determine every unknown they
  // involve (a fixed start value and an initial equation for the same variable): they must hold
  // at the solution, else redundantError (the over-determined message) with its notes.
  std::vector<int> redundantRows;
  std::string redundantError;
  std::vector<lang::Note> redundantNotes;
  // The compact system (rows, then start rows, then steady rows; columns) in block lower
  // triangular order: each block's rows determine its columns once the blocks before it are
  // solved.
  struct Block {
    std::vector<int> rows, columns;
  };
  std::vector<Block> blocks;
  int size() const { return static_cast<int>(columns.size()); }
};

// CSC pattern of the compact square system of an InitialStructure: rows are its system rows,
// then the start rows, then the steady rows; columns its unknowns. Per entry its column and the
// InitialProblem entry (entryRow/entryCol) it comes from, -1 for a start or steady row's 1.
struct InitialPattern {
  std::vector<int> colPtr, rowIdx, colOf, source;
};
InitialPattern initialPattern(const CompiledModel& model, const InitialStructure& st);

// Fills model.initial from the compiled DAE, the initial equations and the
// start attributes (run by compileStructure()). Throws lang::ModelError for free
// parameters that cannot be free and derivatives the initialisation lacks.
void buildInitialProblem(CompiledModel& model);

// Chooses the rows for a start-value (steady = false) or steady-state
// initialisation and checks the system is square and structurally regular.
// Rows are matched in priority order (the DAE, steady rows, initial equations,
// fixed start values); an initial row that finds no unknown left is set aside
// as redundant when all unknowns are determined without it. Throws
// lang::ModelError naming the equations and variables involved when it is
// under-determined, or over-determined in the DAE's own equations.
InitialStructure analyzeInitial(const CompiledModel& model, bool steady);

// Messages: a note for a system row (DAE residual or initial residual) and
// the name of a system column ("x", "der(x)", "k").
lang::Note initialRowNote(const CompiledModel& model, int row);
std::string initialColumnName(const CompiledModel& model, int column);
lang::Note initialColumnNote(const CompiledModel& model, int column);

}  // namespace pneumo::structure
