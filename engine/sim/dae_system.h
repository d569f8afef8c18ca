// The implicit DAE F(t, y, y') = 0 that the IDA driver integrates.
#pragma once

#include <string>
#include <vector>

#include "engine/sym/sparse_pattern.h"

namespace pneumo::sim {

using sym::SparsePattern;

class DaeSystem {
 public:
  virtual ~DaeSystem() = default;

  // Number of unknowns (and equations).
  virtual int size() const = 0;
  // Pattern of dF/dy + cj dF/dy', fixed before the first step.
  virtual const SparsePattern& jacobianPattern() const = 0;
  // r = F(t, y, y').
  virtual void residual(double t, const double* y, const double* yp, double* r) = 0;
  // values[k] = (dF/dy + cj dF/dy') at the k-th entry of jacobianPattern(), CSC order.
  virtual void jacobian(double t, const double* y, const double* yp, double cj,
                        double* values) = 0;
  // True when y'[i] appears in the equations (a differential variable).
  virtual bool isDifferential(int i) const = 0;
  // Dotted name of unknown i, for messages.
  virtual std::string variableName(int i) const = 0;
  // Typical magnitude of unknown i (for scaling; 1 by default).
  virtual double nominal(int /*i*/) const { return 1.0; }
  // Where residual row i comes from, for messages (e.g. "'der(x) = -x' at m.mo:4:3"); may be empty.
  virtual std::string equationDescription(int /*i*/) const { return ""; }
  // Root functions g(t, y, y') whose sign changes are events (none by default).
  virtual int numRoots() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, const double* /*yp*/, double* /*g*/) {}
};

}  // namespace pneumo::sim
