#pragma once
// Exact Fisher-vector products of the diagonal Gaussian policy of nn/diag_gaussian.hpp (mean from an MLP,
// state-independent log-std), over the flat parameter vector theta = [MLP parameters ; log_std]
// (nn/flat_params.hpp):
//   F v = (1/B) sum_b J_b^T M J_b v,   M = diag(1 / sigma^2 on the mean, 2 on the log-std),
// with J_b the Jacobian of (mu(s_b), log_std) with respect to theta. It is the Hessian of the mean
// KL(pi_old || pi_theta) at theta = old, computed without second derivatives: a forward-mode pass gives J v
// (nn/mlp_jvp.hpp), M weights it, and the MLP's backward pass gives J^T (M J v). The log-std block is exactly
// 2 v_log_std. CPO's conjugate gradient calls apply() about 15 times per update, so apply() never allocates.
#include "nn/mlp.hpp"
#include "nn/mlp_jvp.hpp"

namespace ss::nn {

class GaussianFisher {
 public:
  // The mean network's shape (output = action dimension) and the number of observations the metric averages over.
  GaussianFisher(const MlpShape& mean_shape, int batch);

  Eigen::Index size() const { return static_cast<Eigen::Index>(params_.size()) + act_dim_; }  // flat vector length
  int batch() const { return ws_.batch(); }

  // Fixes the point theta_old: copies the mean network's parameters, log_std (act_dim) and the observations
  // (input_size x batch), and runs the forward pass there. The arguments need not outlive this call.
  void linearize(const MlpParams& mean_params, ConstVectorRef log_std, ConstMatrixRef obs);

  // out = (F + damping I) v for v, out of size(); out must not alias v. Throws std::logic_error before
  // linearize(), std::invalid_argument on a size mismatch.
  void apply(ConstVectorRef v, VectorRef out, float damping);

 private:
  int act_dim_ = 0;
  bool linearized_ = false;
  MlpParams params_, grad_;
  Matrix obs_;
  MlpWorkspace ws_;
  MlpJvpWorkspace jvp_;
  Matrix weighted_;     // M J v / B on the mean, act_dim x batch
  Vector mean_weight_;  // 1 / (sigma^2 B), act_dim
};

}  // namespace ss::nn
