#include "algos/saclag.hpp"

#include <istream>
#include <ostream>

#include "algos/safety_hinge.hpp"
#include "algos/next_action.hpp"
#include "algos/safety_term_io.hpp"
#include "base/binary_io.hpp"

namespace ss {

// The same multiplier rate and cost horizon as SafeSAC's defaults (docs/results.md, session 3): a cost
// discount of 0.95 (0.99 froze cartpole_swingup_safe) and a rate of 0.02 per episode.
void add_saclag_keys(Schema& s) {
  add_sac_keys(s);
  s.real("algo.cost_gamma", 0.95, 0.0, 1.0, "discount of the cost critics");
  add_safety_next_action_key(s, "sampled");
  add_scale_free_keys(s);
  add_safety_hinge_key(s);
  add_multiplier_keys(s, "lambda", 0.0, 0.02);
}

SacLagConfig saclag_config_from(const Config& cfg, const EnvSpec& spec) {
  SacLagConfig c{};
  c.sac = sac_config_from(cfg);
  c.cost_critic = c.sac.critic;  // same architecture and optimiser as the reward critics
  c.cost_gamma = cfg.get_real("algo.cost_gamma");
  c.cost_target_mean_action = safety_next_action_is_mean(cfg);
  c.lambda = multiplier_config_from(cfg, "lambda", spec);
  c.scale_free = scale_free_config_from(cfg);
  c.safety_hinge = cfg.get_real("algo.safety_hinge");
  return c;
}

SacLag::SacLag(const SacLagConfig& cfg, const EnvSpec& spec, uint64_t seed)
    : Sac(cfg.sac, spec, seed),
      lcfg_(cfg),
      cost_critic_(spec.obs_dim, spec.act_dim, cfg.cost_critic, cfg.sac.batch_size, Pessimism::max, rng_),
      lambda_(cfg.lambda),
      pulls_(cfg.scale_free),
      episode_steps_(spec.max_episode_steps) {
  cost_critic_.share_workspaces(critic_);  // their calls never interleave: one set of activation buffers
  const int b = cfg.sac.batch_size;
  target_qc_.resize(1, b);
  yc_.resize(1, b);
  qc_pi_.resize(1, b);
  grad_qc_action_.resize(spec.act_dim, b);
  if (cfg.cost_target_mean_action) xa_next_mean_.resize(spec.obs_dim + spec.act_dim, b);
  if (cfg.scale_free.safety_quantile > 0) pull_norms_.resize(static_cast<size_t>(b));
}

void SacLag::update(const ReplayBuffer& replay) {
  sample_batch(replay);
  sample_next_actions();
  update_cost_critics();
  update_critics();
  update_actor();
  update_temperature();
  update_targets();
  cost_critic_.update_targets(static_cast<float>(cfg_.tau));
}

void SacLag::update_cost_critics() {
  cost_critic_.target_value(lcfg_.cost_target_mean_action ? xa_next_mean_ : xa_next_, target_qc_);
  const float gamma_c = static_cast<float>(lcfg_.cost_gamma);
  yc_ = batch_.cost.array() + gamma_c * (1.0f - batch_.terminated.array()) * target_qc_.array();
  if (!cost_critic_.update(xa_, yc_)) ++skipped_cost_updates_;
}

void SacLag::add_actor_terms(nn::Matrix& grad_action, nn::Matrix& grad_log_prob) {
  const float lambda = static_cast<float>(lambda_.value());
  if (lambda > 0.0f) {
    cost_critic_.value_and_action_grad(xa_pi_, qc_pi_, grad_qc_action_);
    float weight = lambda;
    if (lcfg_.scale_free.enabled) {
      const double q = lcfg_.scale_free.safety_quantile;
      pulls_.observe(reward_pull_, q > 0 ? column_norm_quantile(grad_qc_action_, q, pull_norms_)
                                         : mean_column_norm(grad_qc_action_));
      weight *= static_cast<float>(pulls_.factor());
    }
    if (lcfg_.safety_hinge > 0)
      hinge_active_.add(keep_columns_beyond(qc_pi_, hinge_threshold(), /*higher_is_safer=*/false, grad_qc_action_));
    grad_action += (weight / static_cast<float>(cfg_.batch_size)) * grad_qc_action_;
  }
  scale_actor_loss(grad_action, grad_log_prob, 1.0f / (1.0f + lambda));
}

double SacLag::hinge_threshold() const {
  return lcfg_.safety_hinge * budget_in_q_units(lambda_.current_budget(), episode_steps_, lcfg_.cost_gamma);
}

void SacLag::on_episode_end(double, double episode_cost, bool mean_action) {
  lambda_.on_episode_end(episode_cost, mean_action);
}

void SacLag::write_metrics(MetricsRow& row, const ReplayBuffer& replay) {
  Sac::write_metrics(row, replay);
  row.set("lambda", lambda_.value());
  row.set("actor/pull_ratio", lcfg_.scale_free.enabled ? pulls_.factor() : 1.0);
  lambda_.write_metrics(row);
  if (lcfg_.safety_hinge > 0) write_hinge_metrics(row, hinge_threshold(), hinge_active_);
  row.set("loss/cost_critic", cost_critic_.epoch.loss.mean());
  row.set("cost_critic/mean", cost_critic_.epoch.mean.mean());
  row.set("skipped_cost_updates", static_cast<double>(skipped_cost_updates_));
  cost_critic_.epoch.reset();
}

void SacLag::save(std::ostream& out) const {
  Sac::save(out);
  save_safety_term(out, cost_critic_, lambda_, lcfg_.scale_free.enabled ? &pulls_ : nullptr, skipped_cost_updates_);
}

void SacLag::load(std::istream& in) {
  Sac::load(in);
  load_safety_term(in, cost_critic_, lambda_, lcfg_.scale_free.enabled ? &pulls_ : nullptr, skipped_cost_updates_);
}

void SacLag::save_epoch_state(std::ostream& out) const {
  Sac::save_epoch_state(out);
  write_pods(out, cost_critic_.epoch.loss, cost_critic_.epoch.mean);
  if (lcfg_.safety_hinge > 0) write_pods(out, hinge_active_);
}

void SacLag::load_epoch_state(std::istream& in) {
  Sac::load_epoch_state(in);
  read_pods(in, cost_critic_.epoch.loss, cost_critic_.epoch.mean);
  if (lcfg_.safety_hinge > 0) read_pods(in, hinge_active_);
}

}  // namespace ss
