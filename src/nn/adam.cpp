#include "nn/adam.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

namespace ss::nn {

Adam::Adam(const MlpShape& shape, AdamConfig cfg) : config(cfg), t(0), m(shape), v(shape) {}

float Adam::step(MlpParams& params, MlpParams& grads) {
  const size_t n = params.size();
  if (grads.size() != n || m.size() != n || v.size() != n)
    throw std::invalid_argument("Adam::step: params (" + std::to_string(n) + "), grads (" +
                                std::to_string(grads.size()) + ") and moments (" + std::to_string(m.size()) +
                                ") differ in size");
  const float norm = global_norm(grads);
  if (config.grad_clip_norm > 0.0f) {
    // torch.nn.utils.clip_grad_norm_: coef = max_norm / (norm + 1e-6), applied when < 1.
    const float coef = config.grad_clip_norm / (norm + 1e-6f);
    if (coef < 1.0f) scale(grads, coef);
  }
  ++t;
  const double bc1 = 1.0 - std::pow(static_cast<double>(config.beta1), static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(static_cast<double>(config.beta2), static_cast<double>(t));
  const float step_size = static_cast<float>(config.lr / bc1);
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
  const float b1 = config.beta1, b2 = config.beta2, c1 = 1.0f - b1, c2 = 1.0f - b2, eps = config.eps;

  // Three Eigen passes per L1-sized chunk, so each chunk is read from memory once (a plain fused scalar
  // loop would not vectorise: sqrtf may set errno).
  constexpr size_t kChunk = 2048;
  for (size_t i0 = 0; i0 < n; i0 += kChunk) {
    const Eigen::Index len = static_cast<Eigen::Index>(std::min(kChunk, n - i0));
    Eigen::Map<Eigen::ArrayXf> p(params.data() + i0, len), mm(m.data() + i0, len), vv(v.data() + i0, len);
    Eigen::Map<const Eigen::ArrayXf> g(grads.data() + i0, len);
    mm = b1 * mm + c1 * g;
    vv = b2 * vv + c2 * g.square();
    p -= step_size * mm / (vv.sqrt() * inv_sqrt_bc2 + eps);
  }
  return norm;
}

void ScalarAdam::step(double& param, double grad) {
  if (config.grad_clip_norm > 0.0f) {
    const double coef = static_cast<double>(config.grad_clip_norm) / (std::abs(grad) + 1e-6);
    if (coef < 1.0) grad *= coef;
  }
  ++t;
  const double b1 = config.beta1, b2 = config.beta2;
  m = b1 * m + (1.0 - b1) * grad;
  v = b2 * v + (1.0 - b2) * grad * grad;
  const double bc1 = 1.0 - std::pow(b1, static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(b2, static_cast<double>(t));
  param -= static_cast<double>(config.lr) / bc1 * m / (std::sqrt(v) / std::sqrt(bc2) + static_cast<double>(config.eps));
}

namespace {
constexpr char kAdamMagic[8] = {'S', 'S', 'N', 'N', 'A', 'D', 'M', '1'};
}

void save(std::ostream& out, const Adam& adam) {
  out.write(kAdamMagic, sizeof(kAdamMagic));
  const int64_t t = adam.t;
  out.write(reinterpret_cast<const char*>(&t), sizeof(t));
  save(out, adam.m);
  save(out, adam.v);
  if (!out) throw std::runtime_error("nn save: write failed (Adam)");
}

void load(std::istream& in, Adam& adam) {
  char magic[sizeof(kAdamMagic)];
  in.read(magic, sizeof(magic));
  if (in.gcount() != static_cast<std::streamsize>(sizeof(magic)))
    throw std::runtime_error("nn load: truncated stream while reading the Adam magic");
  if (std::memcmp(magic, kAdamMagic, sizeof(magic)) != 0)
    throw std::runtime_error("nn load: bad magic (not an Adam state block)");
  int64_t t = 0;
  in.read(reinterpret_cast<char*>(&t), sizeof(t));
  if (in.gcount() != static_cast<std::streamsize>(sizeof(t)))
    throw std::runtime_error("nn load: truncated stream while reading the Adam step count");
  if (t < 0) throw std::runtime_error("nn load: corrupt Adam state (negative step count)");
  // Read into temporaries that carry the expected shape (or adopt the stored one if adam is empty).
  MlpParams m = adam.m.shape().sizes.empty() ? MlpParams() : MlpParams(adam.m.shape());
  load(in, m);
  MlpParams v(m.shape());
  load(in, v);
  adam.t = t;
  adam.m = std::move(m);
  adam.v = std::move(v);
}

}  // namespace ss::nn
