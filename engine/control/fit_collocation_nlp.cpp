#include "engine/control/fit_collocation_nlp.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace pneumo::control {

using Ipopt::Index;
using Ipopt::Number;

namespace {

// 1 / the largest magnitude, kept within [1e-8, 1e8]; 1 when everything is zero (as optimize).
double scaleFor(double largest) {
  if (!(largest > 1e-300) || !std::isfinite(largest)) return 1.0;
  return std::clamp(1.0 / largest, 1e-8, 1e8);
}

}  // namespace

StackedFitNlp::StackedFitNlp(std::vector<optim::Transcription*> blocks,
                             const std::vector<std::vector<double>>& starts,
                             bool constraintHessians)
    : constraintHessians_(constraintHessians) {
  const int np = blocks.front()->problem().np;
  for (optim::Transcription* t : blocks) {
    Block b;
    b.nlp = t;
    b.varBase = numVars_;
    b.rowBase = numRows_;
    numVars_ += t->pIndex(0);
    numRows_ += t->numConstraints();
    blocks_.push_back(std::move(b));
  }
  parameterBase_ = numVars_;
  numVars_ += np;
  std::map<std::pair<int, int>, int> jacIndex, hessIndex;
  auto entry = [](std::map<std::pair<int, int>, int>& index, std::vector<int>& rows,
                  std::vector<int>& cols, int r, int c) {
    auto [it, inserted] = index.emplace(std::make_pair(r, c), static_cast<int>(rows.size()));
    if (inserted) {
      rows.push_back(r);
      cols.push_back(c);
    }
    return it->second;
  };
  start_.assign(numVars_, 0.0);
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    Block& b = blocks_[k];
    const optim::Transcription& t = *b.nlp;
    const int pBase = t.pIndex(0);
    b.map.resize(t.numVariables());
    for (int i = 0; i < t.numVariables(); ++i)
      b.map[i] = i < pBase ? b.varBase + i : parameterBase_ + (i - pBase);
    for (int i = 0; i < t.numVariables(); ++i) start_[b.map[i]] = starts[k][i];
    for (std::size_t e = 0; e < t.jacobianRows().size(); ++e) {
      b.jacTarget.push_back(entry(jacIndex, jacRows_, jacCols_, b.rowBase + t.jacobianRows()[e],
                                  b.map[t.jacobianCols()[e]]));
    }
    // The map keeps the order of the variables, so the lower triangle stays the lower one.
    for (std::size_t e = 0; e < t.hessianRows().size(); ++e) {
      b.hessTarget.push_back(entry(hessIndex, hessRows_, hessCols_, b.map[t.hessianRows()[e]],
                                   b.map[t.hessianCols()[e]]));
    }
    b.x.assign(t.numVariables(), 0.0);
    b.values.assign(std::max(t.jacobianRows().size(), t.hessianRows().size()), 0.0);
  }
  grad_.assign(numVars_, 0.0);
}

std::vector<double> StackedFitNlp::blockVariables(std::size_t block, const double* x) const {
  const Block& b = blocks_[block];
  std::vector<double> out(b.map.size());
  for (std::size_t i = 0; i < b.map.size(); ++i) out[i] = x[b.map[i]];
  return out;
}

void StackedFitNlp::load(const double* x) {
  for (Block& b : blocks_) {
    for (std::size_t i = 0; i < b.map.size(); ++i) b.x[i] = x[b.map[i]];
  }
}

bool StackedFitNlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                                 IndexStyleEnum& index_style) {
  n = numVars_;
  m = numRows_;
  nnz_jac_g = static_cast<Index>(jacRows_.size());
  nnz_h_lag = static_cast<Index>(hessRows_.size());
  index_style = C_STYLE;
  return true;
}

bool StackedFitNlp::get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l,
                                    Number* g_u) {
  // Ipopt reads values beyond +-1e19 as no bound.
  auto clip = [](double v) { return std::clamp(v, -2e19, 2e19); };
  for (const Block& b : blocks_) {
    const optim::Transcription& t = *b.nlp;
    for (std::size_t i = 0; i < b.map.size(); ++i) {
      x_l[b.map[i]] = clip(t.variableLower()[i]);
      x_u[b.map[i]] = clip(t.variableUpper()[i]);
    }
    for (int r = 0; r < t.numConstraints(); ++r) {
      g_l[b.rowBase + r] = clip(t.constraintLower()[r]);
      g_u[b.rowBase + r] = clip(t.constraintUpper()[r]);
    }
  }
  return true;
}

// As pneumo optimize: variables by 1/nominal; each row and the objective so that their largest
// derivative with respect to a nominal-scaled variable is 1 at the starting point.
bool StackedFitNlp::get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n,
                                           Number* x_scaling, bool& use_g_scaling, Index,
                                           Number* g_scaling) {
  std::vector<double> nominal(n, 1.0);
  for (const Block& b : blocks_) {
    std::vector<double> blockNominal = b.nlp->variableNominal();
    for (std::size_t i = 0; i < b.map.size(); ++i) nominal[b.map[i]] = blockNominal[i];
  }
  for (Index i = 0; i < n; ++i) x_scaling[i] = 1.0 / nominal[i];
  use_x_scaling = true;
  load(start_.data());
  std::vector<double> grad(n, 0.0);
  for (Block& b : blocks_) {
    optim::Transcription& t = *b.nlp;
    std::vector<double> g(t.numVariables()), jac(t.jacobianRows().size());
    t.gradient(b.x.data(), g.data());
    for (std::size_t i = 0; i < b.map.size(); ++i) grad[b.map[i]] += g[i];
    t.jacobian(b.x.data(), jac.data());
    std::vector<double> rowMax(t.numConstraints(), 0.0);
    for (std::size_t e = 0; e < jac.size(); ++e) {
      const int r = t.jacobianRows()[e];
      rowMax[r] = std::max(rowMax[r], std::fabs(jac[e] * nominal[b.map[t.jacobianCols()[e]]]));
    }
    for (int r = 0; r < t.numConstraints(); ++r) g_scaling[b.rowBase + r] = scaleFor(rowMax[r]);
  }
  double largest = 0.0;
  for (Index i = 0; i < n; ++i) largest = std::max(largest, std::fabs(grad[i] * nominal[i]));
  obj_scaling = scaleFor(largest);
  use_g_scaling = true;
  return true;
}

bool StackedFitNlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*,
                                       Number*, Index, bool init_lambda, Number*) {
  if (init_z || init_lambda) return false;
  if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
  return true;
}

bool StackedFitNlp::eval_f(Index, const Number* x, bool, Number& obj_value) {
  load(x);
  obj_value = 0.0;
  for (Block& b : blocks_) obj_value += b.nlp->objective(b.x.data());
  return std::isfinite(obj_value);
}

bool StackedFitNlp::eval_grad_f(Index n, const Number* x, bool, Number* grad_f) {
  load(x);
  std::fill(grad_f, grad_f + n, 0.0);
  for (Block& b : blocks_) {
    grad_.assign(b.map.size(), 0.0);
    b.nlp->gradient(b.x.data(), grad_.data());
    for (std::size_t i = 0; i < b.map.size(); ++i) grad_f[b.map[i]] += grad_[i];
  }
  return true;
}

bool StackedFitNlp::eval_g(Index, const Number* x, bool, Index, Number* g) {
  load(x);
  for (Block& b : blocks_) b.nlp->constraints(b.x.data(), g + b.rowBase);
  return true;
}

bool StackedFitNlp::eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* iRow,
                               Index* jCol, Number* values) {
  if (!values) {
    for (Index k = 0; k < nele_jac; ++k) {
      iRow[k] = jacRows_[k];
      jCol[k] = jacCols_[k];
    }
    return true;
  }
  load(x);
  std::fill(values, values + nele_jac, 0.0);
  for (Block& b : blocks_) {
    b.nlp->jacobian(b.x.data(), b.values.data());
    for (std::size_t e = 0; e < b.jacTarget.size(); ++e) values[b.jacTarget[e]] += b.values[e];
  }
  return true;
}

bool StackedFitNlp::eval_h(Index, const Number* x, bool, Number obj_factor, Index,
                           const Number* lambda, bool, Index nele_hess, Index* iRow, Index* jCol,
                           Number* values) {
  if (!values) {
    for (Index k = 0; k < nele_hess; ++k) {
      iRow[k] = hessRows_[k];
      jCol[k] = hessCols_[k];
    }
    return true;
  }
  load(x);
  std::fill(values, values + nele_hess, 0.0);
  std::vector<double> noMultipliers;
  for (Block& b : blocks_) {
    const double* multipliers = lambda + b.rowBase;
    if (!constraintHessians_) {
      noMultipliers.assign(b.nlp->numConstraints(), 0.0);
      multipliers = noMultipliers.data();
    }
    b.nlp->hessian(b.x.data(), obj_factor, multipliers, b.values.data());
    for (std::size_t e = 0; e < b.hessTarget.size(); ++e) values[b.hessTarget[e]] += b.values[e];
  }
  return true;
}

void StackedFitNlp::finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x,
                                      const Number*, const Number*, Index, const Number*,
                                      const Number*, Number, const Ipopt::IpoptData*,
                                      Ipopt::IpoptCalculatedQuantities*) {
  status_ = status;
  x_.assign(x, x + n);
}

}  // namespace pneumo::control
