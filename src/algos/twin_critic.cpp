#include "algos/twin_critic.hpp"

#include <istream>
#include <ostream>

namespace ss {

namespace {
nn::MlpShape critic_shape(int obs_dim, int act_dim, const CriticConfig& cfg) {
  nn::MlpShape shape;
  shape.sizes.push_back(obs_dim + act_dim);
  for (int h : cfg.hidden) shape.sizes.push_back(h);
  shape.sizes.push_back(1);
  shape.hidden = cfg.activation;
  shape.output = nn::Activation::identity;
  return shape;
}
}  // namespace

TwinCritic::TwinCritic(int obs_dim, int act_dim, const CriticConfig& cfg, int batch, Pessimism pessimism, Rng& rng)
    : obs_dim_(obs_dim), act_dim_(act_dim), pessimism_(pessimism) {
  const nn::MlpShape shape = critic_shape(obs_dim, act_dim, cfg);
  for (int k = 0; k < 2; ++k) {
    q_[k] = nn::MlpParams(shape);
    nn::init_default(q_[k], rng);
    target_[k] = nn::MlpParams(shape);
    nn::copy_params(target_[k], q_[k]);
    grad_[k] = nn::MlpParams(shape);
    adam_[k] = nn::Adam(shape, cfg.adam);
    ws_[k] = nn::MlpWorkspace(shape, batch);
    target_ws_[k] = nn::MlpWorkspace(shape, batch);
    dout_[k].resize(1, batch);
    grad_in_[k].resize(obs_dim + act_dim, batch);
  }
}

void TwinCritic::combine(const nn::Matrix& a, const nn::Matrix& b, nn::Matrix& out) const {
  if (pessimism_ == Pessimism::min)
    out = a.cwiseMin(b);
  else
    out = a.cwiseMax(b);
}

void TwinCritic::target_value(nn::ConstMatrixRef xa, nn::Matrix& out) {
  const nn::Matrix& t1 = nn::forward(target_[0], target_ws_[0], xa);
  const nn::Matrix& t2 = nn::forward(target_[1], target_ws_[1], xa);
  combine(t1, t2, out);
}

bool TwinCritic::update(nn::ConstMatrixRef xa, nn::ConstMatrixRef y) {
  const float inv_b = 1.0f / static_cast<float>(y.cols());
  double loss = 0.0, mean = 0.0;
  for (int k = 0; k < 2; ++k) {
    const nn::Matrix& q = nn::forward(q_[k], ws_[k], xa);
    dout_[k] = (q - y) * (2.0f * inv_b);
    loss += static_cast<double>((q - y).squaredNorm()) * inv_b;
    mean += static_cast<double>(q.sum()) * inv_b * 0.5;
    nn::backward(q_[k], ws_[k], dout_[k], &grad_[k], nullptr);
  }
  if (!nn::all_finite(grad_[0]) || !nn::all_finite(grad_[1])) return false;
  for (int k = 0; k < 2; ++k) adam_[k].step(q_[k], grad_[k]);
  last_loss_ = loss * 0.5;  // mean over the two critics
  last_mean_ = mean;
  return true;
}

void TwinCritic::value_and_action_grad(nn::ConstMatrixRef xa, nn::Matrix& value, nn::Matrix& grad_action) {
  const nn::Matrix& q1 = nn::forward(q_[0], ws_[0], xa);
  const nn::Matrix& q2 = nn::forward(q_[1], ws_[1], xa);
  combine(q1, q2, value);
  // The gradient of min/max flows only into the critic that was selected for each sample.
  const bool take_min = pessimism_ == Pessimism::min;
  for (int j = 0; j < q1.cols(); ++j) {
    const bool first = take_min ? q1(0, j) <= q2(0, j) : q1(0, j) >= q2(0, j);
    dout_[0](0, j) = first ? 1.0f : 0.0f;
    dout_[1](0, j) = first ? 0.0f : 1.0f;
  }
  nn::backward(q_[0], ws_[0], dout_[0], nullptr, &grad_in_[0]);
  nn::backward(q_[1], ws_[1], dout_[1], nullptr, &grad_in_[1]);
  grad_action = grad_in_[0].bottomRows(act_dim_) + grad_in_[1].bottomRows(act_dim_);
}

void TwinCritic::update_targets(float tau) {
  for (int k = 0; k < 2; ++k) nn::polyak_update(target_[k], q_[k], tau);
}

void TwinCritic::save(std::ostream& out) const {
  for (int k = 0; k < 2; ++k) {
    nn::save(out, q_[k]);
    nn::save(out, target_[k]);
    nn::save(out, adam_[k]);
  }
}

void TwinCritic::load(std::istream& in) {
  for (int k = 0; k < 2; ++k) {
    nn::load(in, q_[k]);
    nn::load(in, target_[k]);
    nn::load(in, adam_[k]);
  }
}

}  // namespace ss
