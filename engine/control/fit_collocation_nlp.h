// The NLP of a fit by collocation as an Ipopt TNLP: one transcription per experiment (its
// trajectory block), stacked, with the free parameters shared by all of them. Variables: each
// block's trajectory variables in turn, then the parameters; constraints: each block's rows in
// turn. Structures merge the blocks' (the parameters' Hessian entries summed over the blocks).
#pragma once

#include <vector>

#include "IpTNLP.hpp"
#include "engine/optim/transcription.h"

namespace pneumo::control {

class StackedFitNlp : public Ipopt::TNLP {
 public:
  // Every block has the same free parameters (Problem::np of them) and no free final time.
  // constraintHessians false drops the constraints' second derivatives from the Hessian of the
  // Lagrangian (the Gauss-Newton-only Hessian).
  StackedFitNlp(std::vector<optim::Transcription*> blocks,
                const std::vector<std::vector<double>>& starts, bool constraintHessians);

  int numVariables() const { return numVars_; }
  int numConstraints() const { return numRows_; }
  int parameterIndex(int j) const { return parameterBase_ + j; }
  // The block's part of a stacked vector of variables, in the block's own layout.
  std::vector<double> blockVariables(std::size_t block, const double* x) const;
  const std::vector<double>& start() const { return start_; }
  const std::vector<double>& solution() const { return x_; }
  Ipopt::SolverReturn status() const { return status_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index m,
                              Ipopt::Number* g_scaling) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  struct Block {
    optim::Transcription* nlp;
    int varBase, rowBase;
    // Stacked index of each of the block's variables.
    std::vector<int> map;
    // Per Jacobian and Hessian entry of the block: its entry in the merged structure.
    std::vector<int> jacTarget, hessTarget;
    std::vector<double> x, values;
  };
  void load(const double* x);

  std::vector<Block> blocks_;
  bool constraintHessians_ = true;
  int numVars_ = 0, numRows_ = 0, parameterBase_ = 0;
  std::vector<int> jacRows_, jacCols_, hessRows_, hessCols_;
  std::vector<double> start_, x_, grad_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
};

}  // namespace pneumo::control
