#include "algos/gaussian_actor.hpp"

#include <cmath>
#include <istream>
#include <ostream>

#include "base/binary_io.hpp"

namespace ss {

GaussianActor::GaussianActor(int obs_dim, int act_dim, const ActorConfig& cfg, int batch, Rng& rng)
    : obs_dim_(obs_dim), act_dim_(act_dim), cfg_(cfg) {
  // The head: the mean and the log standard deviation of each action.
  const nn::MlpShape shape = nn::MlpShape::of(obs_dim, cfg.hidden, 2 * act_dim, cfg.activation);
  params_ = nn::MlpParams(shape);
  nn::init_default(params_, rng);
  grad_ = nn::MlpParams(shape);
  adam_ = nn::Adam(shape, cfg.adam);
  ws_ = nn::MlpWorkspace(shape, batch);
  work_ = nn::SquashedGaussianWork(act_dim, batch);
  grad_head_.resize(2 * act_dim, batch);
}

namespace {
void fill_normal(nn::Matrix& m, Rng& rng) {
  float* p = m.data();
  for (Eigen::Index k = 0; k < m.size(); ++k) p[k] = static_cast<float>(rng.normal());
}
}  // namespace

void GaussianActor::sample(nn::ConstMatrixRef obs, Rng& rng) {
  const nn::Matrix& head = nn::forward(params_, ws_, obs);
  fill_normal(work_.eps, rng);
  nn::sample(cfg_.head, head, work_);
}

void GaussianActor::mean_of_last_sample(nn::MatrixRef action) const { nn::mean_action(ws_.output(), action); }

bool GaussianActor::step(nn::ConstMatrixRef grad_action, nn::ConstMatrixRef grad_log_prob) {
  nn::backward(cfg_.head, ws_.output(), work_, grad_action, grad_log_prob, grad_head_);
  nn::backward(params_, ws_, grad_head_, &grad_, nullptr);
  const nn::GradStats stats = nn::grad_stats(grad_);
  if (!stats.finite) return false;
  adam_.step(params_, grad_, stats.norm);
  return true;
}

void GaussianActor::act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic, Rng& rng) {
  const int n = static_cast<int>(obs.cols());
  auto it = act_ws_.find(n);
  if (it == act_ws_.end())
    it = act_ws_.emplace(n, ActWorkspace{nn::MlpWorkspace(params_.shape(), n), nn::SquashedGaussianWork(act_dim_, n)})
             .first;
  ActWorkspace& w = it->second;
  const nn::Matrix& head = nn::forward(params_, w.net, obs);
  if (deterministic) {
    nn::mean_action(head, action);
    return;
  }
  fill_normal(w.head.eps, rng);
  nn::sample(cfg_.head, head, w.head);
  action = w.head.action;
}

void GaussianActor::save(std::ostream& out) const {
  nn::save(out, params_);
  nn::save(out, adam_);
}

void GaussianActor::load(std::istream& in) {
  nn::load(in, params_);
  nn::load(in, adam_);
}

Temperature::Temperature(double initial_alpha, double target_entropy_, bool learn_, nn::AdamConfig adam_cfg)
    : log_alpha(std::log(initial_alpha)), target_entropy(target_entropy_), learn(learn_) {
  adam.config = adam_cfg;
  adam.config.grad_clip_norm = 0.0f;
}

double Temperature::alpha() const { return std::exp(log_alpha); }

void Temperature::update(const nn::Matrix& log_prob) {
  if (!learn) return;
  // d/d log_alpha of -log_alpha * mean(log_prob + H_target).
  const double grad = -(static_cast<double>(log_prob.mean()) + target_entropy);
  if (std::isfinite(grad)) adam.step(log_alpha, grad);
}

void Temperature::save(std::ostream& out) const { write_pods(out, log_alpha, adam.t, adam.m, adam.v); }

void Temperature::load(std::istream& in) { read_pods(in, log_alpha, adam.t, adam.m, adam.v); }

}  // namespace ss
