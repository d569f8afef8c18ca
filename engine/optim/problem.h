// The optimal-control problem of an Optimica `optimization` class, lowered
// onto the compiled index-1 DAE: the local variables at one time point
// (unknowns y, derivatives of the states, inputs, free parameters, free final
// time) and groups of local functions (DAE residuals, path and point
// constraints, objective terms) with exact symbolic first and second
// derivatives, lowered to tapes once.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/lang/diagnostics.h"
#include "engine/structure/compiled_model.h"
#include "engine/sym/tape.h"

namespace pneumo::optim {

// Normalised time tau in [0, 1]: time = startTime + tau (finalTime - startTime).
constexpr sym::SymbolId kTauSymbol = 0xC0000000u;

// Input banks of the local tapes.
enum LocalBank : std::uint32_t {
  kLocalScalars = 0,  // tau, final time
  kLocalY = 1,
  kLocalYp = 2,      // y' for every unknown (zero for the algebraic ones)
  kLocalParams = 3,  // the model's parameter bank, with the inputs and free parameters written in
  kNumLocalBanks = 4
};

// Where a constraint row or objective term comes from, for messages.
struct RowSource {
  std::string what;
  lang::SourceLoc loc;
};

// Scalar functions of the local variables at one time point, with exact derivatives.
struct LocalFunctions {
  std::vector<sym::Ex> expr;
  std::vector<RowSource> source;
  std::vector<double> lower, upper;  // bounds of each row (constraint groups)
  sym::Tape value, jacobian, hessian;
  // Jacobian tape output k is d expr[jacRow[k]] / d local[jacVar[k]].
  std::vector<int> jacRow, jacVar;
  // Hessian tape output k is d2 expr[hessRow[k]] / d local[hessVarA[k]] d local[hessVarB[k]], A >=
  // B.
  std::vector<int> hessRow, hessVarA, hessVarB;
  std::size_t size() const { return expr.size(); }
  std::size_t workSize() const;
};

// How the model asks to be solved: the mesh from annotation(__pneumo(scheme = "radau", order = 3,
// intervals = 50)) and the output interval from annotation(experiment(Interval = ...)); unset
// where the model says nothing. The caller's options win over these.
struct ModelSettings {
  std::optional<std::string> scheme;
  std::optional<int> order, intervals;
  std::optional<double> interval;
};

struct Problem {
  structure::CompiledModel model;
  std::string name;
  lang::SourceLoc loc;

  // Local variables: y (n), derivatives of the differential unknowns (nd), inputs (nu),
  // free parameters (np), and the final time when it is free.
  int n = 0, nd = 0, nu = 0, np = 0;
  bool freeFinalTime = false;
  std::vector<int> differentialUnknown;  // unknown of derivative d
  std::vector<int> inputVar, inputSlot;  // flat variable and parameter-bank slot of input j
  std::vector<int> freeVar, freeSlot;    // the same for free parameter j
  int numLocal() const { return n + nd + nu + np + (freeFinalTime ? 1 : 0); }
  int localY(int k) const { return k; }
  int localYp(int d) const { return n + d; }
  int localU(int j) const { return n + nd + j; }
  int localP(int j) const { return n + nd + nu + j; }
  int localTf() const { return n + nd + nu + np; }

  // Bounds, nominal values and names of the local variables.
  std::vector<double> localLower, localUpper, localNominal;
  std::vector<std::string> localName;
  // Starting values of the free parameters.
  std::vector<double> freeGuess;

  double startTime = 0.0;
  double finalTime = 1.0;  // the fixed final time, or the guess of a free one
  double finalTimeMin = 0.0, finalTimeMax = 0.0;

  // Parameter bank with the inputs at their start values.
  std::vector<double> parameters;

  ModelSettings settings;

  // DAE residuals (every point), path constraints (every point), point constraints at the
  // start (with the initial equations and fixed start values) and at the end.
  LocalFunctions dae, path, start, final;
  // Objective: Mayer term at the end, Lagrange integrand times (finalTime - startTime).
  LocalFunctions mayer, lagrange;
  bool hasMayer = false, hasLagrange = false;
  // Values of the flat variables written to the trajectory (no derivatives).
  LocalFunctions outputs;
  std::vector<int> outputVar;
  // Measured variables of a least-squares fit (buildFitProblem), with exact derivatives: the
  // transcription's least-squares terms compare them with the data.
  LocalFunctions measured;
  std::vector<int> measuredVar;
};

// Build the problem from a compiled optimization class. Throws lang::ModelError for what the
// optimiser cannot take (no objective, nothing to choose, free final time without bounds,
// when-clauses, ...), naming the file, line and column.
Problem buildProblem(structure::CompiledModel model);

// The problem of a least-squares fit on a plain model (no optimization class): the parameters
// freeVar (flat variables) become free parameters (decision variables constant in time, bounded
// by their min/max), the top-level inputs stay at their values in the bank, the variables
// measuredVar fill Problem::measured, over the fixed horizon [startTime, finalTime]. There is no
// objective of the model's own: the caller adds least-squares terms to the transcription.
// parameters is the model's parameter bank (with the caller's overrides and the starting values
// of the free parameters).
struct FitProblemSpec {
  std::vector<int> freeVar, measuredVar;
  std::vector<double> parameters;
  double startTime = 0.0, finalTime = 1.0;
};
Problem buildFitProblem(structure::CompiledModel model, const FitProblemSpec& spec);

}  // namespace pneumo::optim
