// pneumo's public C++ API: what a loaded model declares (parameters, variables) and what
// `pneumo check` reports about it, as data.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace pneumo {

// One parameter of the flat model (a dotted instance path such as "tank.V").
struct ParameterInfo {
  std::string name;
  // The value now: the model's binding, after Model::setParameter values (parameters bound to
  // others follow them).
  double value = 0;
  std::string unit, description;
  std::optional<double> min, max;
  // False for parameters Model::setParameter refuses: those bound to a final modification,
  // those that select equations (structural), and those the initialisation computes
  // (fixed = false).
  bool settable = true;
};

// How a flat variable is obtained.
enum class VariableKind {
  State,      // appears differentiated, an unknown of the DAE
  Algebraic,  // an unknown of the DAE, or solved explicitly from the others
  Alias,      // equal to another variable (or its negative): removed by alias elimination
  Input,      // a top-level input, known from outside
  Discrete,   // changes only at events
  Parameter,
  Constant,
};

// One variable of the flat model (any of them can be asked for as an output column).
struct VariableInfo {
  std::string name;
  VariableKind kind = VariableKind::Algebraic;
  std::string unit, description;
};

// A location in the model text and a message (a unit warning).
struct Diagnostic {
  std::string file;
  int line = 0, column = 0;
  std::string message;
  // The text the command line prints ("file:line:col: warning: ..." and the source line).
  std::string formatted;
};

// One algebraic loop of the BLT and how it was torn.
struct AlgebraicLoop {
  int equations = 0;
  // Inner equations solved explicitly from the tearing variables.
  int solvedExplicitly = 0;
  // Linear in its one tearing variable, solved in closed form.
  bool closedForm = false;
  // Given to IDA whole (its explicit equations would couple every tearing variable).
  bool keptWhole = false;
  // The fill limit of the tearing kept: no inner equation is solved from more tearing
  // variables than this (0: no limit).
  int maxFill = 0;
  std::vector<std::string> tearingVariables;
};

// `pneumo check` as data: balance, index reduction, sizes, loops and states.
struct CheckReport {
  std::string model;
  int equations = 0, unknowns = 0;
  // Parameters of the model (not the selection coefficients index reduction adds).
  int parameters = 0;
  // The structural index before reduction (1: none was needed), the equation
  // differentiations, the differentiated equations, the dummy derivatives and the state
  // selection lines.
  int index = 1, differentiations = 0;
  std::vector<std::string> differentiatedEquations, dummyDerivatives, stateSelection;
  int aliases = 0, eliminated = 0, eliminatedInLoops = 0;
  // The DAE IDA integrates.
  int daeSize = 0, states = 0, jacobianNonZeros = 0;
  // Tape lengths, and of them the instructions on parameters alone.
  int residualInstructions = 0, residualOnParameters = 0;
  int jacobianInstructions = 0, jacobianOnParameters = 0;
  std::vector<int> blockSizes;
  std::vector<AlgebraicLoop> loops;
  std::vector<std::string> stateNames;
  // Unit inconsistencies (errors instead with ModelOptions::strictUnits).
  std::vector<Diagnostic> unitWarnings;
  // Redundant initial equations that hold at the solution of the others (they are dropped).
  std::vector<Diagnostic> initWarnings;
};

}  // namespace pneumo
