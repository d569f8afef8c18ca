#include "engine/sim/initialization.h"

#include <klu.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/lang/diagnostics.h"
#include "engine/structure/initial_problem.h"

namespace pneumo::sim {

using lang::ModelError;
using lang::Note;
using structure::CompiledModel;
using structure::InitialProblem;
using structure::InitialStructure;

namespace {

// Residuals and variables listed in a failure message.
constexpr std::size_t kMaxListed = 6;
// Armijo constant and smallest step of the backtracking line search.
constexpr double kArmijo = 1e-4;
constexpr double kMinAlpha = 1e-10;
// Newton steps that stay this close to a bound stop short of it.
constexpr double kFractionToBound = 0.99;
// Below this reciprocal condition number the Jacobian counts as singular.
constexpr double kMinRcond = 1e-14;
// Homotopy: first step, smallest step and most steps in lambda; Newton iterations per step.
constexpr double kFirstLambdaStep = 0.1;
constexpr double kMinLambdaStep = 1e-7;
constexpr int kMaxLambdaSteps = 2000;
constexpr int kStepIterations = 10;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// KLU's LU factorisation of one sparsity pattern (RAII).
class SparseLu {
 public:
  SparseLu(int n, std::vector<int> colPtr, std::vector<int> rowIdx)
      : n_(n), colPtr_(std::move(colPtr)), rowIdx_(std::move(rowIdx)) {
    klu_defaults(&common_);
    symbolic_ = klu_analyze(n_, colPtr_.data(), rowIdx_.data(), &common_);
    if (!symbolic_) {
      throw std::runtime_error("KLU could not analyse the initialisation Jacobian (status " +
                               std::to_string(common_.status) + ")");
    }
  }
  ~SparseLu() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  // Factorises the values (CSC order); false when the matrix is (nearly) singular.
  bool factor(std::vector<double>& values) {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    singularColumn_ = -1;
    numeric_ = klu_factor(colPtr_.data(), rowIdx_.data(), values.data(), symbolic_, &common_);
    if (!numeric_) {
      if (common_.status == KLU_SINGULAR && common_.singular_col < n_)
        singularColumn_ = common_.singular_col;
      return false;
    }
    klu_rcond(symbolic_, numeric_, &common_);
    return common_.rcond > kMinRcond;
  }
  // b := A^-1 b after a successful factor().
  void solve(std::vector<double>& b) { klu_solve(symbolic_, numeric_, n_, 1, b.data(), &common_); }
  int singularColumn() const { return singularColumn_; }

 private:
  int n_;
  std::vector<int> colPtr_, rowIdx_;
  klu_common common_{};
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int singularColumn_ = -1;
};

// The result of one Newton solve.
struct Outcome {
  bool converged = false;
  int iterations = 0;
  std::string reason;
  // Residuals and scaled residuals at the last point, and the last Newton step (in nominal units).
  std::vector<double> residual, scaledResidual, lastStep;
  int singularColumn = -1;
  // Unknown whose min or max cut the last Newton step short, or -1.
  int boundColumn = -1;
};

class Solver {
 public:
  Solver(const CompiledModel& model, std::vector<double> parameters, const InitOptions& options,
         InitialStructure structure)
      : cm_(model),
        ip_(model.initial),
        options_(options),
        st_(std::move(structure)),
        n_(model.pattern.n),
        size_(st_.size()),
        y_(static_cast<std::size_t>(n_), 0.0),
        yp_(static_cast<std::size_t>(n_), 0.0),
        params_(std::move(parameters)) {
    scalars_[0] = options.time;
    setUpBanks();
    setUpColumns();
    setUpPattern();
  }

  InitResult solve() {
    InitResult result;
    for (int k : st_.startRows)
      result.defaultedStates.push_back(cm_.flat.variables[cm_.unknownVar[k]].name);
    std::vector<double> z = guess_;
    if (size_ > 0) {
      Outcome plain = newton(z, 1.0, false, options_.tolerance, options_.maxIterations);
      result.newtonIterations = plain.iterations;
      if (!plain.converged) {
        if (!ip_.hasHomotopy || !options_.homotopy)
          fail(plain, "Newton's method did not converge (" + plain.reason + ")", result);
        z = guess_;
        result.homotopySteps = continuation(z, plain, result);
        Outcome last = newton(z, 1.0, false, options_.tolerance, options_.maxIterations);
        result.newtonIterations += last.iterations;
        if (!last.converged) {
          fail(
              last,
              "Newton's method did not converge on the actual model after homotopy continuation (" +
                  last.reason + ")",
              result);
        }
        result.residualNorm = maxAbs(last.scaledResidual);
      } else {
        result.residualNorm = maxAbs(plain.scaledResidual);
      }
      load(z);
    }
    // Parameters computed from free ones follow them.
    for (std::size_t k = 0; k < ip_.dependentSlots.size(); ++k) {
      params_[ip_.dependentSlots[k]] = evalParameters(ip_.dependentValues[k]);
    }
    checkParameterBounds();
    for (int k = 0; k < n_; ++k) {
      if (!cm_.differential[k]) yp_[k] = 0.0;
    }
    result.y = y_;
    result.yp = yp_;
    result.parameters = params_;
    return result;
  }

 private:
  // The tapes read time, lambda and initial() from the scalars; event banks from the caller.
  void setUpBanks() {
    scalars_[1] = 1.0;
    scalars_[2] = 1.0;
    banks_ = {scalars_, y_.data(), yp_.data(), params_.data()};
    for (const double* b : options_.eventBanks) banks_.push_back(b);
    // Banks the tapes read but the caller did not give: zeros.
    std::vector<std::size_t> need;
    std::size_t work = 1;
    for (const sym::Tape* tape : {&ip_.residualTape, &ip_.jacobianTape, &ip_.homotopyResidualTape,
                                  &ip_.homotopyJacobianTape}) {
      work = std::max(work, tape->workSize());
      for (const sym::Instr& in : tape->instructions()) {
        if (in.op != sym::Op::Symbol) continue;
        if (need.size() <= in.b) need.resize(in.b + 1, 0);
        need[in.b] = std::max<std::size_t>(need[in.b], in.c + 1);
      }
    }
    for (std::size_t b = banks_.size(); b < need.size(); ++b) {
      zeros_.emplace_back(need[b], 0.0);
      banks_.push_back(zeros_.back().data());
    }
    work_.resize(work);
    rowsAll_.resize(static_cast<std::size_t>(ip_.numRows(n_)));
    entriesAll_.resize(ip_.entryRow.size());
  }

  double evalParameters(sym::Ex e) const {
    return cm_.flat.graph.evaluate(e, [this](sym::SymbolId s) -> double {
      if (!flat::isVarSymbol(s) || flat::varOfSymbol(s) >= cm_.flat.variables.size()) return 0.0;
      int p = cm_.varInfo[flat::varOfSymbol(s)].parameter;
      return p < 0 ? 0.0 : params_[p];
    });
  }
  const flat::Variable& columnVariable(int column) const {
    if (column >= 2 * n_)
      return cm_.flat.variables[cm_.parameterVar[ip_.freeParameters[column - 2 * n_]]];
    return cm_.flat.variables[cm_.unknownVar[column % n_]];
  }

  // Start guesses, nominal scales and bounds of the unknowns.
  void setUpColumns() {
    startValue_.assign(static_cast<std::size_t>(n_), 0.0);
    for (int k = 0; k < n_; ++k) {
      const flat::Variable& v = cm_.flat.variables[cm_.unknownVar[k]];
      if (v.start) startValue_[k] = evalParameters(*v.start);
    }
    const double inf = std::numeric_limits<double>::infinity();
    for (int c : st_.columns) {
      const flat::Variable& v = columnVariable(c);
      double nominal = v.nominal ? std::abs(evalParameters(*v.nominal)) : 0.0;
      // Without a start value, the nominal value is a better guess than 0 (a temperature of 0 K
      // or a pressure of 0 Pa makes many laws infinite).
      double guess = c < n_       ? (v.start || !std::isfinite(nominal) ? startValue_[c] : nominal)
                     : c < 2 * n_ ? 0.0
                                  : params_[ip_.freeParameters[c - 2 * n_]];
      double base = c < 2 * n_ ? startValue_[c % n_] : guess;
      double scale = nominal;
      if (!(scale > 0.0) || !std::isfinite(scale))
        scale = std::abs(base) > 0.0 ? std::abs(base) : 1.0;
      double lo = -inf, hi = inf;
      if (c < n_ || c >= 2 * n_) {
        if (v.min) lo = evalParameters(*v.min);
        if (v.max) hi = evalParameters(*v.max);
      }
      guess_.push_back(guess);
      scale_.push_back(scale);
      lower_.push_back(lo);
      upper_.push_back(hi);
    }
  }

  // CSC pattern over the compact rows (system rows, start rows, steady rows) and columns.
  void setUpPattern() {
    structure::InitialPattern pattern = structure::initialPattern(cm_, st_);
    std::vector<int> colPtr = std::move(pattern.colPtr), rowIdx = pattern.rowIdx;
    source_ = std::move(pattern.source);
    nzColumn_ = std::move(pattern.colOf);
    rowIndex_ = std::move(pattern.rowIdx);
    values_.resize(rowIndex_.size());
    if (size_ > 0) lu_ = std::make_unique<SparseLu>(size_, std::move(colPtr), std::move(rowIdx));
  }

  // The unknowns into the tape banks.
  void load(const std::vector<double>& z) {
    for (int j = 0; j < size_; ++j) {
      int c = st_.columns[j];
      if (c < n_) {
        y_[c] = z[j];
      } else if (c < 2 * n_) {
        yp_[c - n_] = z[j];
      } else {
        params_[ip_.freeParameters[c - 2 * n_]] = z[j];
      }
    }
  }

  // r = residuals of the compact system at z; false when one is not finite.
  bool residual(const std::vector<double>& z, double lambda, bool blended, std::vector<double>& r) {
    load(z);
    scalars_[1] = lambda;
    (blended ? ip_.homotopyResidualTape : ip_.residualTape)
        .eval(banks_.data(), rowsAll_.data(), work_.data());
    std::size_t i = 0;
    for (int row : st_.rows) r[i++] = rowsAll_[row];
    for (int k : st_.startRows) r[i++] = y_[k] - startValue_[k];
    for (int k : st_.steadyRows) r[i++] = yp_[k];
    return std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); });
  }

  // values_ = J S (columns scaled by the nominal values) at z; w = 1 / largest entry of each row.
  void jacobian(const std::vector<double>& z, double lambda, bool blended, std::vector<double>& w) {
    load(z);
    scalars_[1] = lambda;
    (blended ? ip_.homotopyJacobianTape : ip_.jacobianTape)
        .eval(banks_.data(), entriesAll_.data(), work_.data());
    std::fill(w.begin(), w.end(), 0.0);
    for (std::size_t p = 0; p < values_.size(); ++p) {
      double v = (source_[p] >= 0 ? entriesAll_[source_[p]] : 1.0) * scale_[nzColumn_[p]];
      values_[p] = v;
      if (std::isfinite(v)) w[rowIndex_[p]] = std::max(w[rowIndex_[p]], std::abs(v));
    }
    for (double& v : w) v = v > 0.0 ? 1.0 / v : 1.0;
  }

  static double maxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  }

  // Damped Newton from z at the given lambda; z holds the last accepted point.
  Outcome newton(std::vector<double>& z, double lambda, bool blended, double tol,
                 int maxIterations) {
    Outcome out;
    const std::size_t N = static_cast<std::size_t>(size_);
    std::vector<double> r(N), rTrial(N), dx(N), zTrial(N), w(N);
    if (!residual(z, lambda, blended, r)) {
      out.reason = "a residual is not finite (NaN or infinity) at the start values";
      out.residual = out.scaledResidual = r;
      return out;
    }
    for (int it = 0;; ++it) {
      out.iterations = it;
      jacobian(z, lambda, blended, w);
      out.scaledResidual.resize(N);
      double phi0 = 0.0;
      for (std::size_t i = 0; i < N; ++i) {
        out.scaledResidual[i] = w[i] * r[i];
        phi0 += 0.5 * out.scaledResidual[i] * out.scaledResidual[i];
      }
      out.residual = r;
      if (maxAbs(out.scaledResidual) <= tol) {
        out.converged = true;
        return out;
      }
      if (it == maxIterations) {
        out.reason = "still not converged after " + std::to_string(it) + " iterations";
        return out;
      }
      if (!lu_->factor(values_)) {
        out.singularColumn = lu_->singularColumn();
        out.reason =
            "the Jacobian is singular" +
            (out.singularColumn >= 0
                 ? ": '" + structure::initialColumnName(cm_, st_.columns[out.singularColumn]) +
                       "' is not determined at this point"
                 : std::string(" at this point"));
        return out;
      }
      for (std::size_t i = 0; i < N; ++i) dx[i] = -r[i];
      lu_->solve(dx);
      out.lastStep = dx;
      if (!std::all_of(dx.begin(), dx.end(), [](double v) { return std::isfinite(v); })) {
        out.reason = "the Newton step is not finite";
        return out;
      }
      // A correction below rounding: as converged as the arithmetic allows.
      bool negligible = true;
      for (std::size_t j = 0; j < N; ++j)
        negligible = negligible && std::abs(dx[j]) <= 1e-14 * (1.0 + std::abs(z[j]) / scale_[j]);
      if (negligible && maxAbs(out.scaledResidual) <= 1e-6) {
        out.converged = true;
        return out;
      }
      // Stay inside min/max, then backtrack until the scaled residual norm decreases enough.
      double alpha = 1.0;
      out.boundColumn = -1;
      for (std::size_t j = 0; j < N; ++j) {
        double dz = scale_[j] * dx[j];
        double limit = 1.0;
        if (dz < 0.0 && z[j] > lower_[j]) limit = kFractionToBound * (z[j] - lower_[j]) / -dz;
        if (dz > 0.0 && z[j] < upper_[j]) limit = kFractionToBound * (upper_[j] - z[j]) / dz;
        if (limit < alpha) {
          alpha = limit;
          out.boundColumn = static_cast<int>(j);
        }
      }
      bool accepted = false;
      while (alpha >= kMinAlpha) {
        for (std::size_t j = 0; j < N; ++j) zTrial[j] = z[j] + alpha * scale_[j] * dx[j];
        if (residual(zTrial, lambda, blended, rTrial)) {
          double phi = 0.0;
          for (std::size_t i = 0; i < N; ++i) phi += 0.5 * (w[i] * rTrial[i]) * (w[i] * rTrial[i]);
          if (phi <= (1.0 - 2.0 * kArmijo * alpha) * phi0) {
            accepted = true;
            break;
          }
          // Minimum of the quadratic through phi0, its slope -2 phi0 and phi, kept in [0.1, 0.5]
          // alpha.
          double curvature = (phi - phi0 + 2.0 * phi0 * alpha) / (alpha * alpha);
          double next = curvature > 0.0 ? phi0 / curvature : 0.5 * alpha;
          alpha = std::clamp(next, 0.1 * alpha, 0.5 * alpha);
        } else {
          alpha *= 0.25;
        }
      }
      if (!accepted) {
        out.reason =
            "no step along the Newton direction reduces the residuals (a local minimum of their "
            "norm, a kink, or a nearly singular point)";
        load(z);
        return out;
      }
      for (std::size_t j = 0; j < N; ++j) out.lastStep[j] = alpha * dx[j];
      z = zTrial;
      r = rTrial;
    }
  }

  // Follows lambda from 0 (the simplified model) to 1 with adaptive steps; z ends at lambda = 1.
  int continuation(std::vector<double>& z, const Outcome& plain, InitResult& result) {
    Outcome start = newton(z, 0.0, true, options_.tolerance, options_.maxIterations);
    result.newtonIterations += start.iterations;
    if (!start.converged) {
      fail(start,
           "Newton's method did not converge (" + plain.reason +
               "), nor on the simplified model of homotopy() at lambda = 0 (" + start.reason + ")",
           result);
    }
    double lambda = 0.0, step = kFirstLambdaStep, lambdaPrev = 0.0;
    std::vector<double> zPrev;
    int steps = 0;
    while (lambda < 1.0) {
      double next = std::min(1.0, lambda + step);
      std::vector<double> trial = z;
      // Secant predictor along the path.
      if (!zPrev.empty()) {
        double f = (next - lambda) / (lambda - lambdaPrev);
        for (std::size_t j = 0; j < z.size(); ++j) trial[j] += f * (z[j] - zPrev[j]);
      }
      Outcome o = newton(trial, next, true, std::max(options_.tolerance, 1e-8), kStepIterations);
      result.newtonIterations += o.iterations;
      ++steps;
      if (o.converged) {
        zPrev = z;
        lambdaPrev = lambda;
        z = trial;
        lambda = next;
        if (o.iterations <= 3) step = std::min(2.0 * step, 0.5);
        if (o.iterations > 6) step *= 0.5;
      } else {
        step *= 0.3;
        if (step < kMinLambdaStep || steps >= kMaxLambdaSteps) {
          fail(o,
               "Newton's method did not converge (" + plain.reason +
                   "), and homotopy continuation stopped at lambda = " + num(lambda) + " (" +
                   o.reason + ")",
               result);
        }
      }
    }
    return steps;
  }

  // Virtual row number (initialRowNote) of compact row i.
  int virtualRow(std::size_t i) const {
    int numRows = ip_.numRows(n_);
    if (i < st_.rows.size()) return st_.rows[i];
    i -= st_.rows.size();
    if (i < st_.startRows.size()) return numRows + st_.startRows[i];
    return numRows + n_ + st_.steadyRows[i - st_.startRows.size()];
  }

  [[noreturn]] void fail(const Outcome& o, const std::string& what, const InitResult& result) {
    std::vector<Note> notes;
    std::vector<std::size_t> order(o.scaledResidual.size());
    std::iota(order.begin(), order.end(), 0);
    auto bad = [&](std::size_t i) {
      double v = o.scaledResidual[i];
      return !std::isfinite(v) ? std::numeric_limits<double>::infinity() : std::abs(v);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return bad(a) > bad(b); });
    for (std::size_t k = 0; k < order.size() && k < kMaxListed; ++k) {
      std::size_t i = order[k];
      if (!(bad(i) > options_.tolerance)) break;
      Note note = structure::initialRowNote(cm_, virtualRow(i));
      note.message = "not converged (residual " + num(o.residual[i]) + ", scaled " +
                     num(o.scaledResidual[i]) + "): " + note.message;
      notes.push_back(note);
    }
    if (o.singularColumn >= 0) {
      Note note = structure::initialColumnNote(cm_, st_.columns[o.singularColumn]);
      note.message = "singular column: " + note.message;
      notes.push_back(note);
    }
    if (o.boundColumn >= 0) {
      int c = st_.columns[o.boundColumn];
      const flat::Variable& v = columnVariable(c);
      bool low = o.lastStep[o.boundColumn] < 0.0;
      notes.push_back({v.loc, "the last Newton step was cut short by the " +
                                  std::string(low ? "minimum " : "maximum ") +
                                  num(low ? lower_[o.boundColumn] : upper_[o.boundColumn]) +
                                  " of '" + structure::initialColumnName(cm_, c) +
                                  "': the solution may lie outside its declared bounds"});
    }
    if (!o.lastStep.empty()) {
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return std::abs(o.lastStep[a]) > std::abs(o.lastStep[b]);
      });
      for (std::size_t k = 0; k < order.size() && k < kMaxListed; ++k) {
        std::size_t j = order[k];
        if (!(std::abs(o.lastStep[j]) > 0.0)) break;
        int c = st_.columns[j];
        const flat::Variable& v = columnVariable(c);
        double value = c < n_       ? y_[c]
                       : c < 2 * n_ ? yp_[c - n_]
                                    : params_[ip_.freeParameters[c - 2 * n_]];
        notes.push_back({v.loc, "large update: '" + structure::initialColumnName(cm_, c) +
                                    "' = " + num(value) + ", last Newton step " +
                                    num(o.lastStep[j] * scale_[j]) + " (nominal " + num(scale_[j]) +
                                    ")"});
      }
    }
    if (!result.defaultedStates.empty()) {
      std::string names;
      for (const std::string& s : result.defaultedStates) names += (names.empty() ? "" : ", ") + s;
      notes.push_back(
          {{}, "held at their start values (no fixed = true, no initial equation): " + names});
    }
    throw ModelError(cm_.flat.loc,
                     "the initialisation of model '" + cm_.flat.name +
                         "' failed at t = " + num(options_.time) + ": " + what,
                     notes);
  }

  // Free parameters must respect their declared bounds.
  void checkParameterBounds() {
    for (int slot : ip_.freeParameters) {
      const flat::Variable& v = cm_.flat.variables[cm_.parameterVar[slot]];
      double value = params_[slot];
      if (v.min && value < evalParameters(*v.min)) {
        throw ModelError(v.loc, "the initialisation gives parameter '" + v.name +
                                    "' = " + num(value) + ", below its minimum " +
                                    num(evalParameters(*v.min)));
      }
      if (v.max && value > evalParameters(*v.max)) {
        throw ModelError(v.loc, "the initialisation gives parameter '" + v.name +
                                    "' = " + num(value) + ", above its maximum " +
                                    num(evalParameters(*v.max)));
      }
    }
  }

  const CompiledModel& cm_;
  const InitialProblem& ip_;
  const InitOptions& options_;
  InitialStructure st_;
  int n_, size_;
  std::vector<double> y_, yp_, params_;
  double scalars_[3] = {0.0, 1.0, 1.0};
  std::vector<const double*> banks_;
  std::vector<std::vector<double>> zeros_;
  std::vector<double> work_, rowsAll_, entriesAll_;
  std::vector<double> startValue_, guess_, scale_, lower_, upper_;
  std::vector<int> source_, nzColumn_, rowIndex_;
  std::vector<double> values_;
  std::unique_ptr<SparseLu> lu_;
};

}  // namespace

InitResult initialize(const CompiledModel& model, std::vector<double> parameters,
                      const InitOptions& options) {
  InitialStructure structure = structure::analyzeInitial(model, options.steady);
  Solver solver(model, std::move(parameters), options, std::move(structure));
  return solver.solve();
}

}  // namespace pneumo::sim
