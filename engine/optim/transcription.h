// Direct collocation of a Problem on a uniform mesh: the NLP
//   min f(x)  subject to  gL <= g(x) <= gU,  xL <= x <= xU
// with its exact sparse constraint Jacobian and the exact sparse Hessian of
// the Lagrangian, both with fixed structure.
//
// Variables, point by point: y and the state derivatives at every point p =
// 0 .. N K (p = i K + k is point k of interval i), then the inputs at every
// point (Radau: from point 1 on; the start uses point 1's inputs), then the
// free parameters and the free final time. Constraints: the DAE residuals and
// path constraints at every point, the collocation equations
//   x_{i,j} - x_{i,0} - h (tf - t0) sum_k A_jk x'_{i,k} = 0,
// the start rows (initial equations, fixed starts, x(startTime) constraints)
// and the end rows (x(finalTime) constraints).
//
// A fit (pneumo fit --method collocation) gives its own mesh (interval ends in normalised time,
// so that every sample time is a mesh point) and least-squares terms instead of an objective
// of the problem's: weight (measured_m - target)^2 at a point, with the Gauss-Newton Hessian
// 2 weight J^T J of each term, or its exact Hessian when asked.
#pragma once

#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/optim/collocation.h"
#include "engine/optim/problem.h"

namespace pneumo::optim {

// weight * (Problem::measured[measured] at point - target)^2 in the objective.
struct LeastSquaresTerm {
  int point = 0, measured = 0;
  double target = 0.0, weight = 1.0;
};

struct FitTerms {
  // Interval ends in normalised time, 0 = mesh[0] < ... < mesh[intervals] = 1.
  std::vector<double> mesh;
  std::vector<LeastSquaresTerm> squares;
  // Drop the terms' second derivatives (r * d2r) from the Hessian of the Lagrangian.
  bool gaussNewton = true;
};

class Transcription {
 public:
  // A uniform mesh of `intervals` intervals.
  Transcription(const Problem& problem, CollocationScheme scheme, int intervals);
  // A fit's mesh (fit.mesh.size() == intervals + 1) with its least-squares terms.
  Transcription(const Problem& problem, CollocationScheme scheme, const FitTerms& fit);

  int numVariables() const { return numVars_; }
  int numConstraints() const { return numRows_; }
  int numPoints() const { return numPoints_; }
  int intervals() const { return intervals_; }
  const CollocationScheme& scheme() const { return scheme_; }
  const Problem& problem() const { return problem_; }

  const std::vector<double>& variableLower() const { return xLower_; }
  const std::vector<double>& variableUpper() const { return xUpper_; }
  const std::vector<double>& constraintLower() const { return gLower_; }
  const std::vector<double>& constraintUpper() const { return gUpper_; }
  // Triplet structures; the Hessian's holds the lower triangle (row >= column).
  const std::vector<int>& jacobianRows() const { return jacRows_; }
  const std::vector<int>& jacobianCols() const { return jacCols_; }
  const std::vector<int>& hessianRows() const { return hessRows_; }
  const std::vector<int>& hessianCols() const { return hessCols_; }

  double objective(const double* x);
  void gradient(const double* x, double* grad);
  void constraints(const double* x, double* g);
  void jacobian(const double* x, double* values);
  // sigma * Hessian(f) + sum_i lambda_i Hessian(g_i), lower triangle.
  void hessian(const double* x, double sigma, const double* lambda, double* values);

  // Layout.
  double tau(int point) const { return pointTau_[point]; }
  double finalTime(const double* x) const;
  double time(const double* x, int point) const;
  int yIndex(int point, int k) const { return point * (problem_.n + problem_.nd) + k; }
  int ypIndex(int point, int d) const {
    return point * (problem_.n + problem_.nd) + problem_.n + d;
  }
  int uIndex(int point, int j) const;
  int pIndex(int j) const { return globalBase_ + j; }
  int tfIndex() const { return globalBase_ + problem_.np; }

  // The starting point: y, y' (every unknown) and u at a time from the guess.
  using GuessFunction = std::function<void(double t, double* y, double* yp, double* u)>;
  // The final time (when free) and the free parameters start at the given values.
  std::vector<double> initialPoint(const GuessFunction& guess, double finalTime,
                                   const std::vector<double>& freeParameters) const;
  // Nominal magnitude of every variable.
  std::vector<double> variableNominal() const;
  // Where constraint row `row` comes from, and the time of its point.
  RowSource rowSource(int row, const double* x, double* time) const;
  // Rows from this one on are the collocation equations.
  int collocationRowBegin() const { return defectRow_; }
  // True for the rows of user constraints and bounds (not model equations or collocation).
  bool isUserRow(int row) const;
  // Values of Problem::outputVar at a point.
  void outputs(const double* x, int point, double* out);
  // A least-squares term's residual (measured - target) and its gradient with respect to the
  // variables (variable, derivative; the entries of one variable to be summed).
  double squareResidual(const double* x, std::size_t term,
                        std::vector<std::pair<int, double>>& gradient);
  const std::vector<LeastSquaresTerm>& squares() const { return fit_.squares; }

  // CPU time spent in the functions above, in seconds, and how often they ran.
  double functionSeconds() const { return functionSeconds_; }
  long evaluations() const { return evaluations_; }

 private:
  struct Evaluation {
    const LocalFunctions* f;
    int point;
    int row;        // first constraint row, or -1 for an objective term
    double weight;  // objective terms
    int jacStart;   // into jacTarget_ (constraint rows) or gradTarget_ (objective terms)
    int hessStart;  // into hessTarget_
  };
  enum class Group { Dae, Path, Start, Final };

  void build(const std::vector<double>& mesh);
  void addLeastSquares();
  // Measured values, their Jacobian and (exact Hessian) second derivatives at a point.
  void evalMeasured(const double* x, int point, bool jacobian, bool hessian);
  int globalOf(int point, int local) const;
  void addEvaluation(const LocalFunctions& f, int point, int row, double weight);
  void fillBanks(const double* x, int point);
  int hessianEntry(int a, int b);

  const Problem& problem_;
  CollocationScheme scheme_;
  int intervals_ = 0, numPoints_ = 0, numVars_ = 0, numRows_ = 0;
  int uBase_ = 0, globalBase_ = 0, defectRow_ = 0, defectJacStart_ = 0;
  // Interval lengths in normalised time.
  std::vector<double> intervalH_;
  std::vector<double> pointTau_;
  FitTerms fit_;
  // Per measured variable: its entries of the measured Jacobian and Hessian tapes.
  std::vector<std::vector<int>> measuredJac_, measuredHess_;
  // Per least-squares term: its first entry in hessTarget_ (the J^T J pairs, then the exact
  // second derivatives).
  std::vector<int> squareHessStart_;
  std::vector<double> measuredValue_, measuredJacValue_, measuredHessValue_;
  std::vector<double> xLower_, xUpper_, gLower_, gUpper_;
  std::vector<int> jacRows_, jacCols_, hessRows_, hessCols_;
  std::vector<Evaluation> evals_;
  std::vector<int> jacTarget_, gradTarget_, hessTarget_;
  // Collocation-equation Hessian entries (final time x derivative), when the final time is free.
  std::vector<int> defectHessTarget_;
  std::unordered_map<long long, int> hessIndex_;
  // Per constraint row: the evaluation it belongs to (or -1 for a collocation equation).
  std::vector<int> rowEval_;
  // Scratch.
  std::vector<double> banks_[kNumLocalBanks];
  const double* bankPtr_[kNumLocalBanks] = {};
  std::vector<double> work_, out_;
  double functionSeconds_ = 0.0;
  long evaluations_ = 0;
};

}  // namespace pneumo::optim
