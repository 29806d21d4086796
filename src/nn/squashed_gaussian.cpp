// GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512 packet code
// (_mm512_undefined_* operands); silence them for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "nn/squashed_gaussian.hpp"

#include <stdexcept>
#include <string>

namespace ss::nn {

using Eigen::Index;

namespace {
constexpr float kHalfLog2Pi = 0.918938533204672741780f;  // 0.5 * log(2 pi)
constexpr float kLog2 = 0.693147180559945309417f;

void check_head(ConstMatrixRef head_out, Index A, Index B, const char* what) {
  if (head_out.rows() != 2 * A || head_out.cols() != B)
    throw std::invalid_argument(std::string(what) + ": head_out must be 2A x B = " + std::to_string(2 * A) + " x " +
                                std::to_string(B) + ", got " + std::to_string(head_out.rows()) + " x " +
                                std::to_string(head_out.cols()));
}
}  // namespace

SquashedGaussianWork::SquashedGaussianWork(int act_dim, int batch) {
  if (act_dim <= 0 || batch <= 0) throw std::invalid_argument("SquashedGaussianWork: sizes must be positive");
  mean.setZero(act_dim, batch);
  log_std.setZero(act_dim, batch);
  std.setZero(act_dim, batch);
  eps.setZero(act_dim, batch);
  u.setZero(act_dim, batch);
  action.setZero(act_dim, batch);
  log_prob.setZero(1, batch);
}

void sample_noise(SquashedGaussianWork& work, Rng& rng) {
  float* e = work.eps.data();
  for (Index i = 0; i < work.eps.size(); ++i) e[i] = static_cast<float>(rng.normal());
}

void sample(const SquashedGaussianConfig& cfg, ConstMatrixRef head_out, SquashedGaussianWork& work) {
  const Index A = work.mean.rows(), B = work.mean.cols();
  check_head(head_out, A, B, "squashed gaussian sample");
  const float half = 0.5f * (cfg.log_std_max - cfg.log_std_min);
  const float mid = cfg.log_std_min + half;

  work.mean = head_out.topRows(A);
  // log_std = min + (max - min) * (tanh(raw) + 1) / 2 = mid + half * tanh(raw)
  work.log_std.array() = mid + half * head_out.bottomRows(A).array().tanh();
  work.std.array() = work.log_std.array().exp();
  work.u.array() = work.mean.array() + work.std.array() * work.eps.array();
  work.action.array() = work.u.array().tanh();

  // log N(u; mean, std) = -eps^2/2 - log_std - log(2 pi)/2 since (u - mean)/std = eps exactly, and
  // log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)), softplus(x) = max(x, 0) + log1p(exp(-|x|)).
  const auto u = work.u.array();
  const auto softplus_m2u = (-2.0f * u).max(0.0f) + (-2.0f * u.abs()).exp().log1p();
  work.log_prob.array() =
      (-0.5f * work.eps.array().square() - work.log_std.array() - 2.0f * (kLog2 - u - softplus_m2u))
          .colwise()
          .sum() -
      static_cast<float>(A) * kHalfLog2Pi;
}

void mean_action(ConstMatrixRef head_out, MatrixRef action) {
  const Index A = action.rows();
  check_head(head_out, A, action.cols(), "squashed gaussian mean_action");
  action.array() = head_out.topRows(A).array().tanh();
}

void backward(const SquashedGaussianConfig& cfg, ConstMatrixRef head_out, const SquashedGaussianWork& work,
              ConstMatrixRef grad_action, ConstMatrixRef grad_log_prob, MatrixRef grad_head) {
  const Index A = work.mean.rows(), B = work.mean.cols();
  check_head(head_out, A, B, "squashed gaussian backward");
  if (grad_action.rows() != A || grad_action.cols() != B)
    throw std::invalid_argument("squashed gaussian backward: grad_action must be A x B");
  if (grad_log_prob.rows() != 1 || grad_log_prob.cols() != B)
    throw std::invalid_argument("squashed gaussian backward: grad_log_prob must be 1 x B");
  if (grad_head.rows() != 2 * A || grad_head.cols() != B)
    throw std::invalid_argument("squashed gaussian backward: grad_head must be 2A x B");
  const float half = 0.5f * (cfg.log_std_max - cfg.log_std_min);

  const auto a = work.action.array();
  const auto glp = grad_log_prob.row(0).array();  // 1 x B, broadcast down the rows
  // dL/du = dL/da (1 - a^2) + dL/dlogp * d(-log(1 - tanh(u)^2))/du = ... + dL/dlogp * 2 tanh(u).
  // mean enters only through u (the Gaussian term is a function of eps alone): dL/dmean = dL/du.
  auto gmean = grad_head.topRows(A);
  gmean.array() = grad_action.array() * (1.0f - a.square()) + (2.0f * a).rowwise() * glp;
  // dL/dlog_std = dL/du * std * eps - dL/dlogp;  dlog_std/draw = half * (1 - tanh(raw)^2).
  grad_head.bottomRows(A).array() = ((gmean.array() * work.std.array() * work.eps.array()).rowwise() - glp) * half *
                                    (1.0f - head_out.bottomRows(A).array().tanh().square());
}

}  // namespace ss::nn
