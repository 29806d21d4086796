#include "nn/losses.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::nn {

using Eigen::Index;

namespace {

void check_same(ConstMatrixRef a, ConstMatrixRef b, const char* what, const char* name) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw std::invalid_argument(std::string(what) + ": " + name + " is " + std::to_string(b.rows()) + " x " +
                                std::to_string(b.cols()) + ", expected " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()));
}

void check_grad(ConstMatrixRef a, const MatrixRef& g, const char* what) {
  if (a.rows() != g.rows() || a.cols() != g.cols())
    throw std::invalid_argument(std::string(what) + ": grad must have the shape of the prediction");
}

// Numerically stable BCE term and its derivative for one element.
inline double bce_term(float x, float y, float& dx) {
  const double xd = x;
  const double e = std::exp(-std::abs(xd));                            // in (0, 1]
  const double sig = xd >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);    // sigmoid(x) without overflow
  dx = static_cast<float>(sig - y);
  return std::max(xd, 0.0) - xd * y + std::log1p(e);
}

template <bool Weighted>
float bce_impl(ConstMatrixRef x, ConstMatrixRef y, const float* w_data, Index w_ld, MatrixRef g) {
  const Index R = x.rows(), C = x.cols();
  const double n = static_cast<double>(R * C);
  if (R * C == 0) return 0.0f;
  const float inv_n = static_cast<float>(1.0 / n);
  double sum = 0.0;
  for (Index j = 0; j < C; ++j)
    for (Index i = 0; i < R; ++i) {
      float d;
      const double l = bce_term(x(i, j), y(i, j), d);
      const float w = Weighted ? w_data[j * w_ld + i] : 1.0f;
      sum += static_cast<double>(w) * l;
      g(i, j) = w * d * inv_n;
    }
  return static_cast<float>(sum / n);
}

template <bool Weighted>
float mse_impl(ConstMatrixRef p, ConstMatrixRef t, const float* w_data, Index w_ld, MatrixRef g) {
  const Index R = p.rows(), C = p.cols();
  const double n = static_cast<double>(R * C);
  if (R * C == 0) return 0.0f;
  const float two_over_n = static_cast<float>(2.0 / n);
  double sum = 0.0;
  for (Index j = 0; j < C; ++j)
    for (Index i = 0; i < R; ++i) {
      const float r = p(i, j) - t(i, j);
      const float w = Weighted ? w_data[j * w_ld + i] : 1.0f;
      sum += static_cast<double>(w) * static_cast<double>(r) * static_cast<double>(r);
      g(i, j) = two_over_n * w * r;
    }
  return static_cast<float>(sum / n);
}

}  // namespace

float bce_with_logits(ConstMatrixRef logits, ConstMatrixRef targets, ConstMatrixRef weights, MatrixRef grad) {
  check_same(logits, targets, "bce_with_logits", "targets");
  check_same(logits, weights, "bce_with_logits", "weights");
  check_grad(logits, grad, "bce_with_logits");
  return bce_impl<true>(logits, targets, weights.data(), weights.outerStride(), grad);
}

float bce_with_logits(ConstMatrixRef logits, ConstMatrixRef targets, MatrixRef grad) {
  check_same(logits, targets, "bce_with_logits", "targets");
  check_grad(logits, grad, "bce_with_logits");
  return bce_impl<false>(logits, targets, nullptr, 0, grad);
}

float mse(ConstMatrixRef pred, ConstMatrixRef target, ConstMatrixRef weights, MatrixRef grad) {
  check_same(pred, target, "mse", "target");
  check_same(pred, weights, "mse", "weights");
  check_grad(pred, grad, "mse");
  return mse_impl<true>(pred, target, weights.data(), weights.outerStride(), grad);
}

float mse(ConstMatrixRef pred, ConstMatrixRef target, MatrixRef grad) {
  check_same(pred, target, "mse", "target");
  check_grad(pred, grad, "mse");
  return mse_impl<false>(pred, target, nullptr, 0, grad);
}

}  // namespace ss::nn
