#include "engine/optim/transcription.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

namespace pneumo::optim {

namespace {

// Adds the CPU time of the calling thread during a scope to a counter (CPU time, so that
// the figures hold on a loaded machine).
class Stopwatch {
 public:
  Stopwatch(double& total, long& count) : total_(total), start_(now()) { ++count; }
  ~Stopwatch() { total_ += now() - start_; }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }

 private:
  double& total_;
  double start_;
};

}  // namespace

Transcription::Transcription(const Problem& problem, CollocationScheme scheme, int intervals)
    : problem_(problem), scheme_(std::move(scheme)), intervals_(intervals) {
  build({});
}

Transcription::Transcription(const Problem& problem, CollocationScheme scheme, const FitTerms& fit)
    : problem_(problem),
      scheme_(std::move(scheme)),
      intervals_(static_cast<int>(fit.mesh.size()) - 1),
      fit_(fit) {
  build(fit.mesh);
}

void Transcription::build(const std::vector<double>& mesh) {
  const Problem& p = problem_;
  const int K = scheme_.points;
  numPoints_ = intervals_ * K + 1;
  // A uniform mesh keeps its points at (i + c_k) / N exactly.
  const double uniformH = 1.0 / intervals_;
  for (int i = 0; i < intervals_; ++i) {
    const double h = mesh.empty() ? uniformH : mesh[i + 1] - mesh[i];
    intervalH_.push_back(h);
    for (int k = (i == 0 ? 0 : 1); k <= K; ++k)
      pointTau_.push_back(mesh.empty() ? (i + scheme_.c[k]) * uniformH
                                       : mesh[i] + scheme_.c[k] * h);
  }
  pointTau_.back() = 1.0;
  const bool radau = scheme_.name == "radau";
  const int inputPoints = radau ? numPoints_ - 1 : numPoints_;
  uBase_ = numPoints_ * (p.n + p.nd);
  globalBase_ = uBase_ + inputPoints * p.nu;
  numVars_ = globalBase_ + p.np + (p.freeFinalTime ? 1 : 0);

  // Variable bounds from the local bounds.
  xLower_.assign(numVars_, -std::numeric_limits<double>::infinity());
  xUpper_.assign(numVars_, std::numeric_limits<double>::infinity());
  for (int pt = 0; pt < numPoints_; ++pt) {
    for (int l = 0; l < p.numLocal(); ++l) {
      int gi = globalOf(pt, l);
      xLower_[gi] = p.localLower[l];
      xUpper_[gi] = p.localUpper[l];
    }
  }

  // Quadrature weight of the Lagrange integrand at every point.
  std::vector<double> weight(numPoints_, 0.0);
  for (int i = 0; i < intervals_; ++i) {
    for (int k = 0; k <= K; ++k) weight[i * K + k] += intervalH_[i] * scheme_.b[k];
  }

  // Local function groups, point by point.
  for (int pt = 0; pt < numPoints_; ++pt) {
    addEvaluation(p.dae, pt, numRows_, 0.0);
    addEvaluation(p.path, pt, numRows_, 0.0);
    if (pt == 0) addEvaluation(p.start, pt, numRows_, 0.0);
    if (pt == numPoints_ - 1) addEvaluation(p.final, pt, numRows_, 0.0);
    if (p.hasLagrange && weight[pt] != 0.0) addEvaluation(p.lagrange, pt, -1, weight[pt]);
    if (p.hasMayer && pt == numPoints_ - 1) addEvaluation(p.mayer, pt, -1, 1.0);
  }
  addLeastSquares();

  // Collocation equations, after the point rows.
  defectRow_ = numRows_;
  defectJacStart_ = static_cast<int>(jacRows_.size());
  for (int i = 0; i < intervals_; ++i) {
    for (int j = 1; j <= K; ++j) {
      for (int d = 0; d < p.nd; ++d) {
        int row = numRows_++;
        rowEval_.push_back(-1);
        gLower_.push_back(0.0);
        gUpper_.push_back(0.0);
        int k = p.differentialUnknown[d];
        jacRows_.push_back(row);
        jacCols_.push_back(yIndex(i * K + j, k));
        jacRows_.push_back(row);
        jacCols_.push_back(yIndex(i * K, k));
        for (int m = 0; m <= K; ++m) {
          if (scheme_.A[j][m] == 0.0) continue;
          jacRows_.push_back(row);
          jacCols_.push_back(ypIndex(i * K + m, d));
          if (p.freeFinalTime)
            defectHessTarget_.push_back(hessianEntry(tfIndex(), ypIndex(i * K + m, d)));
        }
        if (p.freeFinalTime) {
          jacRows_.push_back(row);
          jacCols_.push_back(tfIndex());
        }
      }
    }
  }
  hessIndex_.clear();

  for (std::uint32_t b = 0; b < kNumLocalBanks; ++b) banks_[b].assign(1, 0.0);
  banks_[kLocalScalars].assign(2, 0.0);
  banks_[kLocalY].assign(std::max(p.n, 1), 0.0);
  banks_[kLocalYp].assign(std::max(p.n, 1), 0.0);
  banks_[kLocalParams] = p.parameters;
  if (banks_[kLocalParams].empty()) banks_[kLocalParams].assign(1, 0.0);
  for (std::uint32_t b = 0; b < kNumLocalBanks; ++b) bankPtr_[b] = banks_[b].data();
  std::size_t work = problem_.outputs.value.workSize();
  std::size_t out = problem_.outputs.size();
  for (const LocalFunctions* f :
       {&p.dae, &p.path, &p.start, &p.final, &p.mayer, &p.lagrange, &p.measured}) {
    work = std::max(work, f->workSize());
    out = std::max({out, f->value.numOutputs(), f->jacobian.numOutputs(), f->hessian.numOutputs()});
  }
  work_.assign(std::max<std::size_t>(work, 1), 0.0);
  out_.assign(std::max<std::size_t>(out, 1), 0.0);
  measuredValue_.assign(std::max<std::size_t>(p.measured.value.numOutputs(), 1), 0.0);
  measuredJacValue_.assign(std::max<std::size_t>(p.measured.jacobian.numOutputs(), 1), 0.0);
  measuredHessValue_.assign(std::max<std::size_t>(p.measured.hessian.numOutputs(), 1), 0.0);
}

void Transcription::addLeastSquares() {
  const LocalFunctions& m = problem_.measured;
  std::stable_sort(
      fit_.squares.begin(), fit_.squares.end(),
      [](const LeastSquaresTerm& a, const LeastSquaresTerm& b) { return a.point < b.point; });
  measuredJac_.assign(m.size(), {});
  measuredHess_.assign(m.size(), {});
  for (std::size_t k = 0; k < m.jacRow.size(); ++k) measuredJac_[m.jacRow[k]].push_back(int(k));
  for (std::size_t k = 0; k < m.hessRow.size(); ++k) measuredHess_[m.hessRow[k]].push_back(int(k));
  for (const LeastSquaresTerm& t : fit_.squares) {
    squareHessStart_.push_back(static_cast<int>(hessTarget_.size()));
    const std::vector<int>& jac = measuredJac_[t.measured];
    for (std::size_t a = 0; a < jac.size(); ++a) {
      for (std::size_t b = 0; b <= a; ++b) {
        hessTarget_.push_back(
            hessianEntry(globalOf(t.point, m.jacVar[jac[a]]), globalOf(t.point, m.jacVar[jac[b]])));
      }
    }
    if (fit_.gaussNewton) continue;
    for (int k : measuredHess_[t.measured]) {
      hessTarget_.push_back(
          hessianEntry(globalOf(t.point, m.hessVarA[k]), globalOf(t.point, m.hessVarB[k])));
    }
  }
}

void Transcription::evalMeasured(const double* x, int point, bool jacobian, bool hessian) {
  const LocalFunctions& m = problem_.measured;
  fillBanks(x, point);
  m.value.eval(bankPtr_, measuredValue_.data(), work_.data());
  if (jacobian) m.jacobian.eval(bankPtr_, measuredJacValue_.data(), work_.data());
  if (hessian) m.hessian.eval(bankPtr_, measuredHessValue_.data(), work_.data());
}

int Transcription::uIndex(int point, int j) const {
  int inputPoint = scheme_.name == "radau" ? std::max(point, 1) - 1 : point;
  return uBase_ + inputPoint * problem_.nu + j;
}

int Transcription::globalOf(int point, int local) const {
  const Problem& p = problem_;
  if (local < p.n + p.nd) return yIndex(point, 0) + local;
  if (local < p.n + p.nd + p.nu) return uIndex(point, local - p.n - p.nd);
  if (local < p.n + p.nd + p.nu + p.np) return pIndex(local - p.n - p.nd - p.nu);
  return tfIndex();
}

int Transcription::hessianEntry(int a, int b) {
  if (a < b) std::swap(a, b);
  long long key = static_cast<long long>(a) * numVars_ + b;
  auto [it, inserted] = hessIndex_.emplace(key, static_cast<int>(hessRows_.size()));
  if (inserted) {
    hessRows_.push_back(a);
    hessCols_.push_back(b);
  }
  return it->second;
}

void Transcription::addEvaluation(const LocalFunctions& f, int point, int row, double weight) {
  if (f.size() == 0) return;
  Evaluation e{&f, point, row, weight, 0, static_cast<int>(hessTarget_.size())};
  if (row >= 0) {
    e.jacStart = static_cast<int>(jacTarget_.size());
    for (std::size_t r = 0; r < f.size(); ++r) {
      rowEval_.push_back(static_cast<int>(evals_.size()));
      gLower_.push_back(f.lower[r]);
      gUpper_.push_back(f.upper[r]);
    }
    numRows_ += static_cast<int>(f.size());
    for (std::size_t k = 0; k < f.jacRow.size(); ++k) {
      jacTarget_.push_back(static_cast<int>(jacRows_.size()));
      jacRows_.push_back(row + f.jacRow[k]);
      jacCols_.push_back(globalOf(point, f.jacVar[k]));
    }
  } else {
    e.jacStart = static_cast<int>(gradTarget_.size());
    for (std::size_t k = 0; k < f.jacRow.size(); ++k)
      gradTarget_.push_back(globalOf(point, f.jacVar[k]));
  }
  for (std::size_t k = 0; k < f.hessRow.size(); ++k) {
    hessTarget_.push_back(
        hessianEntry(globalOf(point, f.hessVarA[k]), globalOf(point, f.hessVarB[k])));
  }
  evals_.push_back(e);
}

double Transcription::finalTime(const double* x) const {
  return problem_.freeFinalTime ? x[tfIndex()] : problem_.finalTime;
}

double Transcription::time(const double* x, int point) const {
  return problem_.startTime + pointTau_[point] * (finalTime(x) - problem_.startTime);
}

void Transcription::fillBanks(const double* x, int point) {
  const Problem& p = problem_;
  banks_[kLocalScalars][0] = pointTau_[point];
  banks_[kLocalScalars][1] = finalTime(x);
  const double* y = x + yIndex(point, 0);
  std::copy(y, y + p.n, banks_[kLocalY].begin());
  for (int d = 0; d < p.nd; ++d) banks_[kLocalYp][p.differentialUnknown[d]] = y[p.n + d];
  double* params = banks_[kLocalParams].data();
  for (int j = 0; j < p.nu; ++j) params[p.inputSlot[j]] = x[uIndex(point, j)];
  for (int j = 0; j < p.np; ++j) params[p.freeSlot[j]] = x[pIndex(j)];
}

double Transcription::objective(const double* x) {
  Stopwatch watch(functionSeconds_, evaluations_);
  double f = 0.0;
  int filled = -1;
  for (const Evaluation& e : evals_) {
    if (e.row >= 0) continue;
    if (e.point != filled) fillBanks(x, filled = e.point);
    e.f->value.eval(bankPtr_, out_.data(), work_.data());
    f += e.weight * out_[0];
  }
  int measuredAt = -1;
  for (const LeastSquaresTerm& t : fit_.squares) {
    if (t.point != measuredAt) evalMeasured(x, measuredAt = t.point, false, false);
    const double r = measuredValue_[t.measured] - t.target;
    f += t.weight * r * r;
  }
  return f;
}

void Transcription::gradient(const double* x, double* grad) {
  Stopwatch watch(functionSeconds_, evaluations_);
  std::fill(grad, grad + numVars_, 0.0);
  int filled = -1;
  for (const Evaluation& e : evals_) {
    if (e.row >= 0) continue;
    if (e.point != filled) fillBanks(x, filled = e.point);
    e.f->jacobian.eval(bankPtr_, out_.data(), work_.data());
    for (std::size_t k = 0; k < e.f->jacRow.size(); ++k)
      grad[gradTarget_[e.jacStart + k]] += e.weight * out_[k];
  }
  const LocalFunctions& m = problem_.measured;
  int measuredAt = -1;
  for (const LeastSquaresTerm& t : fit_.squares) {
    if (t.point != measuredAt) evalMeasured(x, measuredAt = t.point, true, false);
    const double r = measuredValue_[t.measured] - t.target;
    for (int k : measuredJac_[t.measured])
      grad[globalOf(t.point, m.jacVar[k])] += 2.0 * t.weight * r * measuredJacValue_[k];
  }
}

void Transcription::constraints(const double* x, double* g) {
  Stopwatch watch(functionSeconds_, evaluations_);
  int filled = -1;
  for (const Evaluation& e : evals_) {
    if (e.row < 0) continue;
    if (e.point != filled) fillBanks(x, filled = e.point);
    e.f->value.eval(bankPtr_, g + e.row, work_.data());
  }
  const Problem& p = problem_;
  const int K = scheme_.points;
  const double H = finalTime(x) - p.startTime;
  int row = defectRow_;
  for (int i = 0; i < intervals_; ++i) {
    for (int j = 1; j <= K; ++j) {
      for (int d = 0; d < p.nd; ++d) {
        int k = p.differentialUnknown[d];
        double sum = 0.0;
        for (int m = 0; m <= K; ++m) sum += scheme_.A[j][m] * x[ypIndex(i * K + m, d)];
        g[row++] = x[yIndex(i * K + j, k)] - x[yIndex(i * K, k)] - intervalH_[i] * H * sum;
      }
    }
  }
}

void Transcription::jacobian(const double* x, double* values) {
  Stopwatch watch(functionSeconds_, evaluations_);
  int filled = -1;
  for (const Evaluation& e : evals_) {
    if (e.row < 0) continue;
    if (e.point != filled) fillBanks(x, filled = e.point);
    e.f->jacobian.eval(bankPtr_, out_.data(), work_.data());
    for (std::size_t k = 0; k < e.f->jacRow.size(); ++k)
      values[jacTarget_[e.jacStart + k]] = out_[k];
  }
  const Problem& p = problem_;
  const int K = scheme_.points;
  const double H = finalTime(x) - p.startTime;
  int at = defectJacStart_;
  for (int i = 0; i < intervals_; ++i) {
    for (int j = 1; j <= K; ++j) {
      for (int d = 0; d < p.nd; ++d) {
        values[at++] = 1.0;
        values[at++] = -1.0;
        double sum = 0.0;
        for (int m = 0; m <= K; ++m) {
          if (scheme_.A[j][m] == 0.0) continue;
          values[at++] = -intervalH_[i] * H * scheme_.A[j][m];
          sum += scheme_.A[j][m] * x[ypIndex(i * K + m, d)];
        }
        if (p.freeFinalTime) values[at++] = -intervalH_[i] * sum;
      }
    }
  }
}

void Transcription::hessian(const double* x, double sigma, const double* lambda, double* values) {
  Stopwatch watch(functionSeconds_, evaluations_);
  std::fill(values, values + hessRows_.size(), 0.0);
  int filled = -1;
  for (const Evaluation& e : evals_) {
    if (e.f->hessRow.empty()) continue;
    if (e.row < 0 && sigma == 0.0) continue;
    if (e.point != filled) fillBanks(x, filled = e.point);
    e.f->hessian.eval(bankPtr_, out_.data(), work_.data());
    const std::vector<int>& rows = e.f->hessRow;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      double factor = e.row >= 0 ? lambda[e.row + rows[k]] : sigma * e.weight;
      values[hessTarget_[e.hessStart + k]] += factor * out_[k];
    }
  }
  if (sigma != 0.0) {
    int measuredAt = -1;
    for (std::size_t s = 0; s < fit_.squares.size(); ++s) {
      const LeastSquaresTerm& t = fit_.squares[s];
      if (t.point != measuredAt) evalMeasured(x, measuredAt = t.point, true, !fit_.gaussNewton);
      const double factor = 2.0 * sigma * t.weight;
      int at = squareHessStart_[s];
      const std::vector<int>& jac = measuredJac_[t.measured];
      for (std::size_t a = 0; a < jac.size(); ++a) {
        for (std::size_t b = 0; b <= a; ++b)
          values[hessTarget_[at++]] +=
              factor * measuredJacValue_[jac[a]] * measuredJacValue_[jac[b]];
      }
      if (fit_.gaussNewton) continue;
      const double r = measuredValue_[t.measured] - t.target;
      for (int k : measuredHess_[t.measured])
        values[hessTarget_[at++]] += factor * r * measuredHessValue_[k];
    }
  }
  if (!problem_.freeFinalTime) return;
  // d2/dtf dx'_{i,m} of the collocation equation is -h A_jm.
  const Problem& p = problem_;
  const int K = scheme_.points;
  int row = defectRow_, at = 0;
  for (int i = 0; i < intervals_; ++i) {
    for (int j = 1; j <= K; ++j) {
      for (int d = 0; d < p.nd; ++d, ++row) {
        for (int m = 0; m <= K; ++m) {
          if (scheme_.A[j][m] == 0.0) continue;
          values[defectHessTarget_[at++]] += lambda[row] * (-intervalH_[i] * scheme_.A[j][m]);
        }
      }
    }
  }
}

std::vector<double> Transcription::initialPoint(const GuessFunction& guess, double finalTime,
                                                const std::vector<double>& freeParameters) const {
  const Problem& p = problem_;
  std::vector<double> x(numVars_, 0.0);
  std::vector<double> y(std::max(p.n, 1)), yp(std::max(p.n, 1)), u(std::max(p.nu, 1));
  double tf = p.freeFinalTime ? finalTime : p.finalTime;
  for (int pt = 0; pt < numPoints_; ++pt) {
    double t = p.startTime + pointTau_[pt] * (tf - p.startTime);
    std::fill(y.begin(), y.end(), 0.0);
    std::fill(yp.begin(), yp.end(), 0.0);
    std::fill(u.begin(), u.end(), 0.0);
    guess(t, y.data(), yp.data(), u.data());
    for (int k = 0; k < p.n; ++k) x[yIndex(pt, k)] = y[k];
    for (int d = 0; d < p.nd; ++d) x[ypIndex(pt, d)] = yp[p.differentialUnknown[d]];
    for (int j = 0; j < p.nu; ++j) x[uIndex(pt, j)] = u[j];
  }
  for (int j = 0; j < p.np; ++j) x[pIndex(j)] = freeParameters[j];
  if (p.freeFinalTime) x[tfIndex()] = tf;
  // Inside the bounds (Ipopt moves the point a little further in).
  for (int i = 0; i < numVars_; ++i) x[i] = std::clamp(x[i], xLower_[i], xUpper_[i]);
  return x;
}

std::vector<double> Transcription::variableNominal() const {
  std::vector<double> nominal(numVars_, 1.0);
  for (int pt = 0; pt < numPoints_; ++pt) {
    for (int l = 0; l < problem_.numLocal(); ++l)
      nominal[globalOf(pt, l)] = problem_.localNominal[l];
  }
  return nominal;
}

bool Transcription::isUserRow(int row) const {
  int e = rowEval_[row];
  if (e < 0) return false;
  const LocalFunctions* f = evals_[e].f;
  if (f == &problem_.path || f == &problem_.final) return true;
  // Start rows: the user's x(startTime) constraints come after the model's initial residuals.
  return f == &problem_.start &&
         row - evals_[e].row >= static_cast<int>(problem_.model.initial.residuals.size());
}

RowSource Transcription::rowSource(int row, const double* x, double* time) const {
  int e = rowEval_[row];
  if (e >= 0) {
    const Evaluation& ev = evals_[e];
    *time = this->time(x, ev.point);
    return ev.f->source[row - ev.row];
  }
  // A collocation equation: interval, point and state.
  const Problem& p = problem_;
  int r = row - defectRow_;
  int d = r % p.nd;
  int point = (r / p.nd) + 1;  // i K + j with j = 1..K
  *time = this->time(x, point);
  int var = p.model.unknownVar[p.differentialUnknown[d]];
  const flat::Variable& v = p.model.flat.variables[var];
  return {"collocation equation of state '" + v.name + "'", v.loc};
}

void Transcription::outputs(const double* x, int point, double* out) {
  fillBanks(x, point);
  problem_.outputs.value.eval(bankPtr_, out, work_.data());
}

double Transcription::squareResidual(const double* x, std::size_t term,
                                     std::vector<std::pair<int, double>>& gradient) {
  const LeastSquaresTerm& t = fit_.squares[term];
  const LocalFunctions& m = problem_.measured;
  evalMeasured(x, t.point, true, false);
  gradient.clear();
  for (int k : measuredJac_[t.measured])
    gradient.push_back({globalOf(t.point, m.jacVar[k]), measuredJacValue_[k]});
  return measuredValue_[t.measured] - t.target;
}

}  // namespace pneumo::optim
