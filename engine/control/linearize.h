// The linear model dx = A x + B u, y = C x + D u of a compiled (index-1, possibly
// index-reduced) DAE F(t, y, y', p) = 0 at a consistent point, from the symbolic partial
// derivatives of its residuals and output expressions. The unknowns whose derivative appears
// in F are the states x; the others, z, and the derivatives x' are eliminated exactly:
// [F_x' F_z] [dx'; dz] = -(F_x dx + F_u du).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "engine/control/operating_point.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::control {

struct LinearModel {
  std::string model;
  // The operating point: time, the states and their derivatives there, inputs and outputs.
  double time = 0.0;
  std::vector<std::string> states, inputs, outputs;
  std::vector<double> stateValues, stateDerivatives, inputValues, outputValues;
  // dx = A x + B u, y = C x + D u, in deviations from the operating point.
  Eigen::MatrixXd A, B, C, D;
};

class Partials;

// The symbolic partial derivatives of a model's residuals and of some outputs with respect to
// its unknowns, their derivatives and some inputs, lowered to tapes once; evaluated at any
// number of points (a trajectory's rows).
class Linearizer {
 public:
  // Inputs and outputs are flat variables (resolveInputs, resolveOutputs).
  Linearizer(structure::CompiledModel& model, std::vector<int> inputs, std::vector<int> outputs);
  ~Linearizer();
  // completeOperatingPoint and linearize, with this object's tapes.
  void complete(OperatingPoint& point) const;
  LinearModel at(const OperatingPoint& point) const;

 private:
  structure::CompiledModel& model_;
  std::vector<int> inputs_, outputs_;
  std::unique_ptr<Partials> residual_, output_;
};

// Solves x' and the algebraic unknowns at the point's states (the states stay as they are)
// and fills pre(), the relations (their literal values there) and the samples. Throws
// lang::ModelError when the DAE is not index 1 there, naming the unknowns involved.
void completeOperatingPoint(structure::CompiledModel& model, OperatingPoint& point);

// Inputs and outputs are flat variables: inputs top-level inputs or parameters (not
// structural ones; a derivative with respect to a parameter follows the parameters whose
// bindings read it), outputs any variable. The model's graph gains the derivatives.
LinearModel linearize(structure::CompiledModel& model, const OperatingPoint& point,
                      const std::vector<int>& inputs, const std::vector<int>& outputs);

// The default inputs and outputs: the top-level inputs, and the top-level outputs.
std::vector<int> topLevelInputs(const structure::CompiledModel& model);
std::vector<int> topLevelOutputs(const structure::CompiledModel& model);
// Flat variables by name for --inputs and --outputs (option names the list in messages).
// Inputs must be top-level inputs or free-to-set parameters.
std::vector<int> resolveInputs(const structure::CompiledModel& model,
                               const std::vector<std::string>& names,
                               const std::string& option = "--inputs");
std::vector<int> resolveOutputs(const structure::CompiledModel& model,
                                const std::vector<std::string>& names);

}  // namespace pneumo::control
