// The initialisation of a run (initialization.h): damped Newton on the compact system, block by
// block where it is causal, homotopy continuation, and messages naming what failed.
#include "engine/sim/initialization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/lang/diagnostics.h"
#include "engine/lang/number_text.h"
#include "engine/sim/sparse_lu.h"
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
// Homotopy: first step, smallest step and most steps in lambda; Newton iterations per step.
constexpr double kFirstLambdaStep = 0.1;
constexpr double kMinLambdaStep = 1e-7;
constexpr int kMaxLambdaSteps = 2000;
constexpr int kStepIterations = 10;
// A redundant initial equation holds when its scaled residual at the solution is below this.
constexpr double kRedundantTolerance = 1e-8;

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

// A square part of the compact system: the whole of it, or one BLT block.
struct Subsystem {
  // Compact rows and the compact columns they determine.
  std::vector<int> rows, columns;
  // Positions in the whole system's CSC values of the part's entries, in the part's CSC order,
  // and the part's row (local index) of each.
  std::vector<int> entries, entryRow;
  std::unique_ptr<SparseLu> lu;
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
    if (size_ > 0 && ip_.hasHomotopy && options_.homotopy) {
      // A model with homotopy() starts along it: where the actual model has several solutions
      // (a Schmitt trigger inside its hysteresis band), the simplified one says which is
      // meant. When the continuation fails, the plain Newton below (and the continuation again,
      // for its messages) follow as for any model.
      InitResult along = result;
      try {
        along.homotopySteps = continuation(z, Outcome{}, along);
        Outcome last = newton(z, 1.0, false, options_.tolerance, options_.maxIterations, whole_);
        along.newtonIterations += last.iterations;
        if (last.converged) {
          along.residualNorm = maxAbs(last.scaledResidual);
          load(z);
          finish(along);
          return along;
        }
      } catch (const ModelError&) {
      }
      z = guess_;
    }
    if (size_ > 0) {
      // The whole system from the start values first (the points models initialised at before
      // the causal solve, to the last bit); when that fails, block by block in causal order,
      // each block from the values computed before it; then homotopy.
      Outcome plain = newton(z, 1.0, false, options_.tolerance, options_.maxIterations, whole_);
      result.newtonIterations = plain.iterations;
      if (!plain.converged) {
        z = guess_;
        Outcome causal = solveCausally(z, result);
        if (causal.converged) {
          result.residualNorm = maxAbs(causal.scaledResidual);
          load(z);
          finish(result);
          return result;
        }
        if (!ip_.hasHomotopy || !options_.homotopy)
          fail(causal,
               "Newton's method did not converge" + blockWords(causal) + " (" + causal.reason + ")",
               result);
      }
      if (!plain.converged) {
        z = guess_;
        result.homotopySteps = continuation(z, plain, result);
        Outcome last = newton(z, 1.0, false, options_.tolerance, options_.maxIterations, whole_);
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
    finish(result);
    return result;
  }

 private:
  // After the unknowns are loaded: dependent parameters, bounds, redundant rows, the result.
  void finish(InitResult& result) {
    // Integer and Boolean unknowns take the whole number Newton's method converged to.
    for (int slot : ip_.discreteUnknowns) {
      if (cm_.flat.variables[cm_.parameterVar[slot]].type != flat::BaseType::Real)
        params_[slot] = std::round(params_[slot]);
    }
    // Parameters computed from free ones follow them.
    for (std::size_t k = 0; k < ip_.dependentSlots.size(); ++k) {
      params_[ip_.dependentSlots[k]] = evalParameters(ip_.dependentValues[k]);
    }
    checkParameterBounds();
    for (int k = 0; k < n_; ++k) {
      if (!cm_.differential[k]) yp_[k] = 0.0;
    }
    checkRedundantRows(result);
    result.y = y_;
    result.yp = yp_;
    result.parameters = params_;
  }

  // The BLT blocks in order; the first one that fails stops (its outcome is returned).
  Outcome solveCausally(std::vector<double>& z, InitResult& result) {
    Outcome all;
    all.converged = true;
    all.scaledResidual.assign(static_cast<std::size_t>(size_), 0.0);
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      Outcome o = newton(z, 1.0, false, options_.tolerance, options_.maxIterations, blocks_[b]);
      result.newtonIterations += o.iterations;
      if (!o.converged) {
        failedBlock_ = static_cast<int>(b);
        return o;
      }
      for (int i : blocks_[b].rows) all.scaledResidual[i] = o.scaledResidual[i];
    }
    return all;
  }

  // " on the block of 2 equations solving x, y" for a block outcome of a system of several.
  std::string blockWords(const Outcome&) const {
    if (failedBlock_ < 0 || blocks_.size() < 2) return "";
    const Subsystem& b = blocks_[failedBlock_];
    std::string names;
    for (std::size_t k = 0; k < b.columns.size() && k < kMaxListed; ++k)
      names += (k ? ", " : "") + structure::initialColumnName(cm_, st_.columns[b.columns[k]]);
    if (b.columns.size() > kMaxListed) names += ", ...";
    std::size_t m = b.rows.size();
    return " on the " +
           (m == 1 ? std::string("equation") : "block of " + std::to_string(m) + " equations") +
           " solving " + names + ", with the values of the blocks before it";
  }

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
    if (column >= 2 * n_) return cm_.flat.variables[cm_.parameterVar[ip_.slotOfColumn(n_, column)]];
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
                                  : params_[ip_.slotOfColumn(n_, c)];
      // A start expression that cannot be evaluated at the start (a derivative's guess that
      // divides by a variable without a start value) is no guess.
      if (!std::isfinite(guess)) guess = nominal > 0.0 && std::isfinite(nominal) ? nominal : 0.0;
      double base = c < 2 * n_ ? startValue_[c % n_] : guess;
      double scale = nominal;
      if (!(scale > 0.0) || !std::isfinite(scale))
        scale = std::abs(base) > 0.0 ? std::abs(base) : 1.0;
      double lo = -inf, hi = inf;
      if (c < n_ || (c >= 2 * n_ && !ip_.isDiscreteColumn(n_, c))) {
        if (v.min) lo = evalParameters(*v.min);
        if (v.max) hi = evalParameters(*v.max);
      }
      guess_.push_back(guess);
      scale_.push_back(scale);
      lower_.push_back(lo);
      upper_.push_back(hi);
    }
  }

  // CSC pattern over the compact rows (system rows, start rows, steady rows) and columns; the
  // whole system and each BLT block as subsystems of it.
  void setUpPattern() {
    structure::InitialPattern pattern = structure::initialPattern(cm_, st_);
    std::vector<int> colPtr = std::move(pattern.colPtr), rowIdx = pattern.rowIdx;
    source_ = std::move(pattern.source);
    nzColumn_ = std::move(pattern.colOf);
    rowIndex_ = std::move(pattern.rowIdx);
    values_.resize(rowIndex_.size());
    if (size_ == 0) return;
    whole_.rows.resize(static_cast<std::size_t>(size_));
    std::iota(whole_.rows.begin(), whole_.rows.end(), 0);
    whole_.columns = whole_.rows;
    whole_.entries.resize(rowIndex_.size());
    std::iota(whole_.entries.begin(), whole_.entries.end(), 0);
    whole_.entryRow = rowIndex_;
    whole_.lu = std::make_unique<SparseLu>(size_, colPtr, std::move(rowIdx));
    std::vector<int> localRow(static_cast<std::size_t>(size_), -1), localCol(localRow);
    for (const structure::InitialStructure::Block& block : st_.blocks) {
      Subsystem sub;
      sub.rows = block.rows;
      sub.columns = block.columns;
      const int m = static_cast<int>(sub.rows.size());
      for (int i = 0; i < m; ++i) localRow[sub.rows[i]] = i;
      std::vector<int> subColPtr{0}, subRowIdx;
      for (int c : sub.columns) {
        std::vector<std::pair<int, int>> column;  // local row, position
        for (int p = colPtr[c]; p < colPtr[c + 1]; ++p) {
          if (localRow[rowIndex_[p]] >= 0) column.push_back({localRow[rowIndex_[p]], p});
        }
        std::sort(column.begin(), column.end());
        for (auto [row, p] : column) {
          sub.entries.push_back(p);
          sub.entryRow.push_back(row);
          subRowIdx.push_back(row);
        }
        subColPtr.push_back(static_cast<int>(subRowIdx.size()));
      }
      for (int r : sub.rows) localRow[r] = -1;
      sub.lu = std::make_unique<SparseLu>(m, std::move(subColPtr), std::move(subRowIdx));
      blocks_.push_back(std::move(sub));
    }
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
        params_[ip_.slotOfColumn(n_, c)] = z[j];
      }
    }
  }

  // r = residuals of the compact system at z; false when one of the rows is not finite.
  bool residual(const std::vector<double>& z, double lambda, bool blended, std::vector<double>& r,
                const std::vector<int>& rows) {
    load(z);
    scalars_[1] = lambda;
    (blended ? ip_.homotopyResidualTape : ip_.residualTape)
        .eval(banks_.data(), rowsAll_.data(), work_.data());
    std::size_t i = 0;
    for (int row : st_.rows) r[i++] = rowsAll_[row];
    for (int k : st_.startRows) r[i++] = y_[k] - startValue_[k];
    for (int k : st_.steadyRows) r[i++] = yp_[k];
    return std::all_of(rows.begin(), rows.end(), [&r](int row) { return std::isfinite(r[row]); });
  }

  // values_ = J S (columns scaled by the nominal values) at z.
  void jacobian(const std::vector<double>& z, double lambda, bool blended) {
    load(z);
    scalars_[1] = lambda;
    (blended ? ip_.homotopyJacobianTape : ip_.jacobianTape)
        .eval(banks_.data(), entriesAll_.data(), work_.data());
    for (std::size_t p = 0; p < values_.size(); ++p)
      values_[p] = (source_[p] >= 0 ? entriesAll_[source_[p]] : 1.0) * scale_[nzColumn_[p]];
  }

  static double maxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  }

  // Damped Newton on the subsystem s from z at the given lambda, the other unknowns held;
  // z holds the last accepted point. Vectors of the outcome are over the whole compact system.
  Outcome newton(std::vector<double>& z, double lambda, bool blended, double tol, int maxIterations,
                 Subsystem& s) {
    Outcome out;
    const std::size_t N = static_cast<std::size_t>(size_);
    const std::size_t M = s.rows.size();
    std::vector<double> r(N), rTrial(N), dx(M), zTrial(N), w(M), sub(s.entries.size());
    out.residual.assign(N, 0.0);
    out.scaledResidual.assign(N, 0.0);
    auto keepResidual = [&](const std::vector<double>& from) {
      for (int row : s.rows) out.residual[row] = from[row];
    };
    if (!residual(z, lambda, blended, r, s.rows)) {
      out.reason = "a residual is not finite (NaN or infinity) at the start values";
      keepResidual(r);
      for (int row : s.rows) out.scaledResidual[row] = r[row];
      return out;
    }
    for (int it = 0;; ++it) {
      out.iterations = it;
      jacobian(z, lambda, blended);
      // The part's entries; w = 1 / largest entry of each of its rows.
      std::fill(w.begin(), w.end(), 0.0);
      for (std::size_t q = 0; q < sub.size(); ++q) {
        double v = values_[s.entries[q]];
        sub[q] = v;
        if (std::isfinite(v)) w[s.entryRow[q]] = std::max(w[s.entryRow[q]], std::abs(v));
      }
      for (double& v : w) v = v > 0.0 ? 1.0 / v : 1.0;
      double phi0 = 0.0, largest = 0.0;
      for (std::size_t i = 0; i < M; ++i) {
        double scaled = w[i] * r[s.rows[i]];
        out.scaledResidual[s.rows[i]] = scaled;
        phi0 += 0.5 * scaled * scaled;
        largest = std::max(largest, std::abs(scaled));
      }
      keepResidual(r);
      if (largest <= tol) {
        out.converged = true;
        return out;
      }
      if (it == maxIterations) {
        out.reason = "still not converged after " + std::to_string(it) + " iterations";
        return out;
      }
      if (!s.lu->factor(sub)) {
        int local = s.lu->singularColumn();
        out.singularColumn = local >= 0 ? s.columns[local] : -1;
        out.reason =
            "the Jacobian is singular" +
            (out.singularColumn >= 0
                 ? ": '" + structure::initialColumnName(cm_, st_.columns[out.singularColumn]) +
                       "' is not determined at this point"
                 : std::string(" at this point"));
        return out;
      }
      for (std::size_t i = 0; i < M; ++i) dx[i] = -r[s.rows[i]];
      s.lu->solve(dx);
      out.lastStep.assign(N, 0.0);
      for (std::size_t jj = 0; jj < M; ++jj) out.lastStep[s.columns[jj]] = dx[jj];
      if (!std::all_of(dx.begin(), dx.end(), [](double v) { return std::isfinite(v); })) {
        out.reason = "the Newton step is not finite";
        return out;
      }
      // A correction below rounding: as converged as the arithmetic allows.
      bool negligible = true;
      for (std::size_t jj = 0; jj < M; ++jj) {
        int j = s.columns[jj];
        negligible = negligible && std::abs(dx[jj]) <= 1e-14 * (1.0 + std::abs(z[j]) / scale_[j]);
      }
      if (negligible && largest <= 1e-6) {
        out.converged = true;
        return out;
      }
      // Stay inside min/max, then backtrack until the scaled residual norm decreases enough.
      double alpha = 1.0;
      out.boundColumn = -1;
      for (std::size_t jj = 0; jj < M; ++jj) {
        int j = s.columns[jj];
        double dz = scale_[j] * dx[jj];
        double limit = 1.0;
        if (dz < 0.0 && z[j] > lower_[j]) limit = kFractionToBound * (z[j] - lower_[j]) / -dz;
        if (dz > 0.0 && z[j] < upper_[j]) limit = kFractionToBound * (upper_[j] - z[j]) / dz;
        if (limit < alpha) {
          alpha = limit;
          out.boundColumn = j;
        }
      }
      bool accepted = false;
      zTrial = z;
      while (alpha >= kMinAlpha) {
        for (std::size_t jj = 0; jj < M; ++jj) {
          int j = s.columns[jj];
          zTrial[j] = z[j] + alpha * scale_[j] * dx[jj];
        }
        if (residual(zTrial, lambda, blended, rTrial, s.rows)) {
          double phi = 0.0;
          for (std::size_t i = 0; i < M; ++i) {
            double scaled = w[i] * rTrial[s.rows[i]];
            phi += 0.5 * scaled * scaled;
          }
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
      for (std::size_t jj = 0; jj < M; ++jj) out.lastStep[s.columns[jj]] = alpha * dx[jj];
      z = zTrial;
      r = rTrial;
    }
  }

  // Follows lambda from 0 (the simplified model) to 1 with adaptive steps; z ends at lambda = 1.
  int continuation(std::vector<double>& z, const Outcome& plain, InitResult& result) {
    Outcome start = newton(z, 0.0, true, options_.tolerance, options_.maxIterations, whole_);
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
      Outcome o =
          newton(trial, next, true, std::max(options_.tolerance, 1e-8), kStepIterations, whole_);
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
                   "), and homotopy continuation stopped at lambda = " + lang::shortNumber(lambda) +
                   " (" + o.reason + ")",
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
      note.message = "not converged (residual " + lang::shortNumber(o.residual[i]) + ", scaled " +
                     lang::shortNumber(o.scaledResidual[i]) + "): " + note.message;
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
      notes.push_back(
          {v.loc, "the last Newton step was cut short by the " +
                      std::string(low ? "minimum " : "maximum ") +
                      lang::shortNumber(low ? lower_[o.boundColumn] : upper_[o.boundColumn]) +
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
        double value = c < n_ ? y_[c] : c < 2 * n_ ? yp_[c - n_] : params_[ip_.slotOfColumn(n_, c)];
        notes.push_back({v.loc, "large update: '" + structure::initialColumnName(cm_, c) +
                                    "' = " + lang::shortNumber(value) + ", last Newton step " +
                                    lang::shortNumber(o.lastStep[j] * scale_[j]) + " (nominal " +
                                    lang::shortNumber(scale_[j]) + ")"});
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
                         "' failed at t = " + lang::shortNumber(options_.time) + ": " + what,
                     notes);
  }

  // Rows set aside as redundant must hold at the solution: then a warning, else the
  // over-determined error. Scaled like the other rows (by their largest Jacobian entry).
  void checkRedundantRows(InitResult& result) {
    if (st_.redundantRows.empty()) return;
    ip_.residualTape.eval(banks_.data(), rowsAll_.data(), work_.data());
    ip_.jacobianTape.eval(banks_.data(), entriesAll_.data(), work_.data());
    std::vector<int> colPos(static_cast<std::size_t>(ip_.numColumns(n_)), -1);
    for (int j = 0; j < size_; ++j) colPos[st_.columns[j]] = j;
    std::vector<Note> inconsistent;
    for (int row : st_.redundantRows) {
      double largest = 0.0;
      for (std::size_t k = 0; k < ip_.entryRow.size(); ++k) {
        if (ip_.entryRow[k] != row || colPos[ip_.entryCol[k]] < 0) continue;
        double v = entriesAll_[k] * scale_[colPos[ip_.entryCol[k]]];
        if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
      }
      double r = rowsAll_[row];
      double scaled = largest > 0.0 ? r / largest : r;
      Note note = structure::initialRowNote(cm_, row);
      if (std::abs(scaled) <= kRedundantTolerance) {
        note.message = "redundant and dropped: " + note.message +
                       " holds at the initial solution, where the other equations already "
                       "determine what it involves";
        result.warnings.push_back(note);
      } else {
        note.message = "does not hold at the solution of the others (residual " +
                       lang::shortNumber(r) + ", scaled " + lang::shortNumber(scaled) +
                       "): " + note.message;
        inconsistent.push_back(note);
      }
    }
    if (inconsistent.empty()) return;
    std::vector<Note> notes = st_.redundantNotes;
    notes.insert(notes.end(), inconsistent.begin(), inconsistent.end());
    throw ModelError(cm_.flat.loc, st_.redundantError, notes);
  }

  // Free parameters must respect their declared bounds.
  void checkParameterBounds() {
    for (int slot : ip_.freeParameters) {
      const flat::Variable& v = cm_.flat.variables[cm_.parameterVar[slot]];
      double value = params_[slot];
      if (v.min && value < evalParameters(*v.min)) {
        throw ModelError(v.loc, "the initialisation gives parameter '" + v.name +
                                    "' = " + lang::shortNumber(value) + ", below its minimum " +
                                    lang::shortNumber(evalParameters(*v.min)));
      }
      if (v.max && value > evalParameters(*v.max)) {
        throw ModelError(v.loc, "the initialisation gives parameter '" + v.name +
                                    "' = " + lang::shortNumber(value) + ", above its maximum " +
                                    lang::shortNumber(evalParameters(*v.max)));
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
  Subsystem whole_;
  std::vector<Subsystem> blocks_;
  // The block whose Newton solve failed in solveCausally, or -1.
  int failedBlock_ = -1;
};

}  // namespace

InitResult initialize(const CompiledModel& model, std::vector<double> parameters,
                      const InitOptions& options) {
  InitialStructure structure = structure::analyzeInitial(model, options.steady);
  Solver solver(model, std::move(parameters), options, std::move(structure));
  return solver.solve();
}

}  // namespace pneumo::sim
