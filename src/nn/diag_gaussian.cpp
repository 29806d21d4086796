#include "nn/diag_gaussian.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::nn {

using Eigen::Index;

namespace {

constexpr double kHalfLog2Pi = 0.91893853320467274178;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("diag_gaussian: ") + what);
}

// mean / action / eps-like matrices are A x B with A = log_std.size().
void require_batch(ConstMatrixRef m, ConstVectorRef log_std, Index cols, const char* what) {
  if (m.rows() != log_std.size() || m.cols() != cols)
    throw std::invalid_argument(std::string("diag_gaussian: ") + what + " must be " + std::to_string(log_std.size()) +
                                " x " + std::to_string(cols) + ", got " + std::to_string(m.rows()) + " x " +
                                std::to_string(m.cols()));
}

// The (mean, log_std, action) triple of the log-density functions.
void require_density_args(ConstMatrixRef mean, ConstVectorRef log_std, ConstMatrixRef action) {
  require_batch(mean, log_std, mean.cols(), "mean");
  require_batch(action, log_std, mean.cols(), "action");
}

// The two policies of the KL functions.
void require_kl_args(ConstMatrixRef mean_old, ConstVectorRef log_std_old, ConstMatrixRef mean, ConstVectorRef log_std) {
  require_batch(mean, log_std, mean.cols(), "mean");
  require_batch(mean_old, log_std, mean.cols(), "mean_old");
  require(log_std_old.size() == log_std.size(), "log_std_old must have one entry per action dimension");
}

}  // namespace

void diag_gaussian_sample(ConstMatrixRef mean, ConstVectorRef log_std, ConstMatrixRef eps, MatrixRef action) {
  const Index B = mean.cols();
  require_batch(mean, log_std, B, "mean");
  require_batch(eps, log_std, B, "eps");
  require_batch(action, log_std, B, "action");
  for (Index j = 0; j < B; ++j)
    for (Index i = 0; i < mean.rows(); ++i) action(i, j) = mean(i, j) + std::exp(log_std[i]) * eps(i, j);
}

void diag_gaussian_log_prob(ConstMatrixRef mean, ConstVectorRef log_std, ConstMatrixRef action, MatrixRef log_prob) {
  const Index A = mean.rows(), B = mean.cols();
  require_density_args(mean, log_std, action);
  require(log_prob.rows() == 1 && log_prob.cols() == B, "log_prob must be 1 x batch");
  double log_norm = 0.0;  // sum_i (log sigma_i + log(2 pi) / 2), the same for every sample
  for (Index i = 0; i < A; ++i) log_norm += static_cast<double>(log_std[i]) + kHalfLog2Pi;
  for (Index j = 0; j < B; ++j) {
    double quad = 0.0;
    for (Index i = 0; i < A; ++i) {
      const double z = (static_cast<double>(action(i, j)) - mean(i, j)) * std::exp(-static_cast<double>(log_std[i]));
      quad += z * z;
    }
    log_prob(0, j) = static_cast<float>(-0.5 * quad - log_norm);
  }
}

void diag_gaussian_log_prob_backward(ConstMatrixRef mean, ConstVectorRef log_std, ConstMatrixRef action,
                                     ConstMatrixRef grad_log_prob, MatrixRef grad_mean, VectorRef grad_log_std) {
  const Index A = mean.rows(), B = mean.cols();
  require_density_args(mean, log_std, action);
  require_batch(grad_mean, log_std, B, "grad_mean");
  require(grad_log_prob.rows() == 1 && grad_log_prob.cols() == B, "grad_log_prob must be 1 x batch");
  require(grad_log_std.size() == A, "grad_log_std must have one entry per action dimension");
  for (Index i = 0; i < A; ++i) {
    const double inv_var = std::exp(-2.0 * static_cast<double>(log_std[i]));
    double g_log_std = 0.0;
    for (Index j = 0; j < B; ++j) {
      const double g = grad_log_prob(0, j);
      const double diff = static_cast<double>(action(i, j)) - mean(i, j);
      grad_mean(i, j) = static_cast<float>(g * diff * inv_var);
      g_log_std += g * (diff * diff * inv_var - 1.0);
    }
    grad_log_std[i] = static_cast<float>(g_log_std);
  }
}

namespace {
// Action dimension i of KL(pi_old || pi): 1 / sigma^2 and sigma_old^2.
struct KlVariances {
  double inv_var, var_old;
};
KlVariances kl_variances(ConstVectorRef log_std_old, ConstVectorRef log_std, Index i) {
  return {std::exp(-2.0 * static_cast<double>(log_std[i])), std::exp(2.0 * static_cast<double>(log_std_old[i]))};
}
}  // namespace

double diag_gaussian_mean_kl(ConstMatrixRef mean_old, ConstVectorRef log_std_old, ConstMatrixRef mean,
                             ConstVectorRef log_std) {
  const Index A = mean.rows(), B = mean.cols();
  require_kl_args(mean_old, log_std_old, mean, log_std);
  double sum = 0.0;
  for (Index i = 0; i < A; ++i) {
    const auto [inv_var, var_old] = kl_variances(log_std_old, log_std, i);
    double sq = 0.0;
    for (Index j = 0; j < B; ++j) {
      const double d = static_cast<double>(mean_old(i, j)) - mean(i, j);
      sq += d * d;
    }
    sum += B * (static_cast<double>(log_std[i]) - log_std_old[i] + 0.5 * var_old * inv_var - 0.5) +
           0.5 * sq * inv_var;
  }
  return sum / static_cast<double>(B);
}

void diag_gaussian_mean_kl_backward(ConstMatrixRef mean_old, ConstVectorRef log_std_old, ConstMatrixRef mean,
                                    ConstVectorRef log_std, MatrixRef grad_mean, VectorRef grad_log_std) {
  const Index A = mean.rows(), B = mean.cols();
  require_kl_args(mean_old, log_std_old, mean, log_std);
  require_batch(grad_mean, log_std, B, "grad_mean");
  require(grad_log_std.size() == A, "grad_log_std must have one entry per action dimension");
  const double inv_b = 1.0 / static_cast<double>(B);
  for (Index i = 0; i < A; ++i) {
    const auto [inv_var, var_old] = kl_variances(log_std_old, log_std, i);
    double sq = 0.0;
    for (Index j = 0; j < B; ++j) {
      const double d = static_cast<double>(mean(i, j)) - mean_old(i, j);
      grad_mean(i, j) = static_cast<float>(d * inv_var * inv_b);
      sq += d * d;
    }
    // d/d log sigma of [log sigma + (sigma_old^2 + d^2) / (2 sigma^2)] = 1 - (sigma_old^2 + d^2) / sigma^2.
    grad_log_std[i] = static_cast<float>(1.0 - var_old * inv_var - sq * inv_var * inv_b);
  }
}

void diag_gaussian_fisher_mean_weight(ConstVectorRef log_std, VectorRef weight) {
  require(weight.size() == log_std.size(), "weight must have one entry per action dimension");
  for (Index i = 0; i < log_std.size(); ++i) weight[i] = std::exp(-2.0f * log_std[i]);
}

}  // namespace ss::nn
