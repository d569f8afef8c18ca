#include "engine/optim/ipopt_nlp.h"

#include <algorithm>
#include <cmath>

namespace pneumo::optim {

using Ipopt::Index;
using Ipopt::Number;

namespace {

// 1 / the largest magnitude, kept within [1e-8, 1e8]; 1 when everything is zero.
double scaleFor(double largest) {
  if (!(largest > 1e-300) || !std::isfinite(largest)) return 1.0;
  return std::clamp(1.0 / largest, 1e-8, 1e8);
}

}  // namespace

IpoptProblem::IpoptProblem(Transcription& nlp, std::vector<double> start)
    : nlp_(nlp), start_(std::move(start)) {}

bool IpoptProblem::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                                IndexStyleEnum& index_style) {
  n = nlp_.numVariables();
  m = nlp_.numConstraints();
  nnz_jac_g = static_cast<Index>(nlp_.jacobianRows().size());
  nnz_h_lag = static_cast<Index>(nlp_.hessianRows().size());
  index_style = C_STYLE;
  return true;
}

bool IpoptProblem::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                                   Number* g_u) {
  // Ipopt reads values beyond +-1e19 as no bound.
  auto clip = [](double v) { return std::clamp(v, -2e19, 2e19); };
  for (Index i = 0; i < n; ++i) {
    x_l[i] = clip(nlp_.variableLower()[i]);
    x_u[i] = clip(nlp_.variableUpper()[i]);
  }
  for (Index i = 0; i < m; ++i) {
    g_l[i] = clip(nlp_.constraintLower()[i]);
    g_u[i] = clip(nlp_.constraintUpper()[i]);
  }
  return true;
}

// Variables by 1/nominal; each constraint row and the objective so that their largest
// derivative with respect to a nominal-scaled variable is 1 at the starting point.
bool IpoptProblem::get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n,
                                          Number* x_scaling, bool& use_g_scaling, Index m,
                                          Number* g_scaling) {
  std::vector<double> nominal = nlp_.variableNominal();
  for (Index i = 0; i < n; ++i) x_scaling[i] = 1.0 / nominal[i];
  use_x_scaling = true;
  std::vector<double> grad(n), jac(nlp_.jacobianRows().size());
  nlp_.gradient(start_.data(), grad.data());
  nlp_.jacobian(start_.data(), jac.data());
  double largest = 0.0;
  for (Index i = 0; i < n; ++i) largest = std::max(largest, std::fabs(grad[i] * nominal[i]));
  obj_scaling = scaleFor(largest);
  std::vector<double> rowMax(m, 0.0);
  for (std::size_t k = 0; k < jac.size(); ++k) {
    int r = nlp_.jacobianRows()[k];
    rowMax[r] = std::max(rowMax[r], std::fabs(jac[k] * nominal[nlp_.jacobianCols()[k]]));
  }
  for (Index r = 0; r < m; ++r) g_scaling[r] = scaleFor(rowMax[r]);
  use_g_scaling = true;
  return true;
}

bool IpoptProblem::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*,
                                      Number*, Index, bool init_lambda, Number*) {
  if (init_z || init_lambda) return false;
  if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
  return true;
}

bool IpoptProblem::eval_f(Index, const Number* x, bool, Number& obj_value) {
  obj_value = nlp_.objective(x);
  return std::isfinite(obj_value);
}

bool IpoptProblem::eval_grad_f(Index, const Number* x, bool, Number* grad_f) {
  nlp_.gradient(x, grad_f);
  return true;
}

bool IpoptProblem::eval_g(Index, const Number* x, bool, Index, Number* g) {
  nlp_.constraints(x, g);
  return true;
}

bool IpoptProblem::eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* iRow,
                              Index* jCol, Number* values) {
  if (!values) {
    for (Index k = 0; k < nele_jac; ++k) {
      iRow[k] = nlp_.jacobianRows()[k];
      jCol[k] = nlp_.jacobianCols()[k];
    }
    return true;
  }
  nlp_.jacobian(x, values);
  return true;
}

bool IpoptProblem::eval_h(Index, const Number* x, bool, Number obj_factor, Index,
                          const Number* lambda, bool, Index nele_hess, Index* iRow, Index* jCol,
                          Number* values) {
  if (!values) {
    for (Index k = 0; k < nele_hess; ++k) {
      iRow[k] = nlp_.hessianRows()[k];
      jCol[k] = nlp_.hessianCols()[k];
    }
    return true;
  }
  nlp_.hessian(x, obj_factor, lambda, values);
  return true;
}

void IpoptProblem::finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x,
                                     const Number*, const Number*, Index m, const Number*,
                                     const Number* lambda, Number obj_value,
                                     const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  status_ = status;
  x_.assign(x, x + n);
  lambda_.assign(lambda, lambda + m);
  objective_ = obj_value;
}

bool IpoptProblem::intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number,
                                         Number, Number, Number, Number, Number, Index,
                                         const Ipopt::IpoptData*,
                                         Ipopt::IpoptCalculatedQuantities*) {
  iterations_ = iter;
  return true;
}

}  // namespace pneumo::optim
