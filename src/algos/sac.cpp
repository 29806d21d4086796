#include "algos/sac.hpp"

#include <istream>
#include <ostream>
#include <stdexcept>

#include "algos/next_action.hpp"
#include "base/binary_io.hpp"

namespace ss {

void add_sac_keys(Schema& s) {
  s.int_list("algo.actor_hidden", {128, 128}, 1, 4096, "actor hidden layer sizes");
  s.int_list("algo.critic_hidden", {128, 128}, 1, 4096, "critic hidden layer sizes");
  s.string("algo.activation", "relu", {"relu", "tanh", "elu"}, "hidden activation of actor and critics");
  s.integer("algo.batch_size", 256, 1, 65536, "mini-batch size");
  s.real("algo.gamma", 0.99, 0.0, 1.0, "reward discount");
  s.real("algo.tau", 0.005, 0.0, 1.0, "Polyak rate of the target critics");
  s.real("algo.actor_lr", 3e-4, 0.0, 1.0, "actor Adam learning rate");
  s.real("algo.critic_lr", 3e-4, 0.0, 1.0, "critic Adam learning rate");
  s.real("algo.alpha_lr", 3e-4, 0.0, 1.0, "temperature Adam learning rate");
  s.real("algo.adam_eps", 1e-5, 0.0, 1.0, "Adam epsilon");
  s.real("algo.grad_clip", 0.5, 0.0, 1e9, "global gradient-norm clip per network (0: off)");
  s.real("algo.init_alpha", 1.0, 1e-8, 1e6, "initial entropy temperature");
  s.boolean("algo.learn_alpha", true, "learn the temperature toward the target entropy");
  s.real("algo.target_entropy_scale", 1.0, -100.0, 100.0, "target entropy = -scale * |A|");
  s.real("algo.log_std_min", -5.0, -30.0, 0.0, "lower bound of the policy log-std");
  s.real("algo.log_std_max", 2.0, -5.0, 10.0, "upper bound of the policy log-std");
  s.boolean("algo.log_proximity", true,
            "every network reads the environment's lidar proximities s as -log(1 - s): contact and a body length "
            "away differ by 0.02-0.07 in s, several units in the log (docs/results.md, session 4)");
  s.legacy("algo.log_proximity", false);
  // The hypothesis it tests: the replay keeps the first episodes for the whole run (a million slots),
  // on cartpole_swingup_safe half of the first 40k transitions are beyond the bound, and an actor
  // trained at those states might learn to brake where the current policy no longer goes. Measured in
  // session 13 (docs/results.md): it does not stop the freeze (a smaller replay for the critics too helps
  // more), so it is off.
  s.integer("algo.actor_recent", 0, 0, 1e12,
            "the actor's (policy and temperature) batch states are drawn from this many most recent transitions, "
            "the critics' from the whole replay (0: the actor uses the critics' batch)");
  s.legacy("algo.actor_recent", 0);  // runs before session 13
  add_reward_next_action_key(s);
}

namespace {
std::vector<int> to_ints(const std::vector<int64_t>& v) { return {v.begin(), v.end()}; }
}  // namespace

SacConfig sac_config_from(const Config& cfg) {
  SacConfig c{};
  c.log_proximity = cfg.get_bool("algo.log_proximity");
  const nn::Activation act = nn::parse_activation(cfg.get_string("algo.activation"));
  nn::AdamConfig adam;
  adam.eps = static_cast<float>(cfg.get_real("algo.adam_eps"));
  adam.grad_clip_norm = static_cast<float>(cfg.get_real("algo.grad_clip"));
  c.actor.hidden = to_ints(cfg.get_int_list("algo.actor_hidden"));
  c.actor.activation = act;
  c.actor.adam = adam;
  c.actor.adam.lr = static_cast<float>(cfg.get_real("algo.actor_lr"));
  c.actor.head.log_std_min = static_cast<float>(cfg.get_real("algo.log_std_min"));
  c.actor.head.log_std_max = static_cast<float>(cfg.get_real("algo.log_std_max"));
  if (c.actor.head.log_std_max <= c.actor.head.log_std_min)
    throw ConfigError("algo.log_std_max: must be greater than algo.log_std_min");
  c.critic.hidden = to_ints(cfg.get_int_list("algo.critic_hidden"));
  c.critic.activation = act;
  c.critic.adam = adam;
  c.critic.adam.lr = static_cast<float>(cfg.get_real("algo.critic_lr"));
  c.batch_size = static_cast<int>(cfg.get_int("algo.batch_size"));
  c.actor_recent = cfg.get_int("algo.actor_recent");
  c.reward_target_mean_action = reward_next_action_is_mean(cfg);
  c.gamma = cfg.get_real("algo.gamma");
  c.tau = cfg.get_real("algo.tau");
  c.init_alpha = cfg.get_real("algo.init_alpha");
  c.learn_alpha = cfg.get_bool("algo.learn_alpha");
  c.target_entropy_scale = cfg.get_real("algo.target_entropy_scale");
  c.alpha_adam = adam;
  c.alpha_adam.lr = static_cast<float>(cfg.get_real("algo.alpha_lr"));
  return c;
}

Sac::Sac(const SacConfig& cfg, const EnvSpec& spec, uint64_t seed)
    : cfg_(cfg), spec_(spec), rng_(seed),
      actor_(spec.obs_dim, spec.act_dim, cfg.actor, cfg.batch_size, rng_),
      critic_(spec.obs_dim, spec.act_dim, cfg.critic, cfg.batch_size, Pessimism::min, rng_),
      temperature_(cfg.init_alpha, -cfg.target_entropy_scale * spec.act_dim, cfg.learn_alpha, cfg.alpha_adam),
      batch_(spec.obs_dim, spec.act_dim, cfg.batch_size) {
  if (cfg.log_proximity) features_ = ProximityFeatures(spec.proximity_obs, spec.obs_dim);
  const int b = cfg.batch_size, d = spec.obs_dim, a = spec.act_dim;
  next_log_prob_.resize(1, b);
  xa_.resize(d + a, b);
  xa_next_.resize(d + a, b);
  xa_pi_.resize(d + a, b);
  target_q_.resize(1, b);
  y_.resize(1, b);
  q_pi_.resize(1, b);
  grad_action_.resize(a, b);
  grad_log_prob_.resize(1, b);
  if (cfg.actor_recent > 0) actor_obs_.resize(d, b);
  if (cfg.reward_target_mean_action) xa_next_mean_.resize(d + a, b);
}

void Sac::stack(const nn::Matrix& obs, const nn::Matrix& act, nn::Matrix& dst) {
  // Column by column (the row blocks are a few floats tall: too short for Eigen's block copies).
  const Eigen::Index d = obs.rows(), a = act.rows();
  const float* o = obs.data();
  const float* x = act.data();
  float* out = dst.data();
  for (Eigen::Index j = 0; j < dst.cols(); ++j) {
    for (Eigen::Index i = 0; i < d; ++i) out[j * (d + a) + i] = o[j * d + i];
    for (Eigen::Index i = 0; i < a; ++i) out[j * (d + a) + d + i] = x[j * a + i];
  }
}

double Sac::mean_column_norm(const nn::Matrix& m) {
  double total = 0.0;
  for (Eigen::Index j = 0; j < m.cols(); ++j) total += static_cast<double>(m.col(j).norm());
  return m.cols() > 0 ? total / static_cast<double>(m.cols()) : 0.0;
}

void Sac::act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) {
  if (features_.empty()) {
    actor_.act(obs, action, deterministic, rng_);
    return;
  }
  auto it = act_features_.find(static_cast<int>(obs.cols()));
  if (it == act_features_.end()) it = act_features_.emplace(static_cast<int>(obs.cols()), nn::Matrix(obs.rows(), obs.cols())).first;
  nn::Matrix& x = it->second;
  x = obs;
  features_.apply(x);
  actor_.act(x, action, deterministic, rng_);
}

// ---------------------------------------------------------------------------------------------
// One update, as in the SAC paper's pseudocode.
void Sac::update(const ReplayBuffer& replay) {
  sample_batch(replay);
  sample_next_actions();
  update_critics();
  update_actor();
  update_temperature();
  update_targets();
}

void Sac::sample_batch(const ReplayBuffer& replay) {
  replay.sample(rng_, batch_);
  features_.apply(batch_.obs);
  features_.apply(batch_.next_obs);
  stack(batch_.obs, batch_.act, xa_);
  if (cfg_.actor_recent > 0) {
    replay.sample_recent_obs(rng_, cfg_.actor_recent, actor_obs_);
    features_.apply(actor_obs_);
  }
  ++updates_;
}

void Sac::sample_next_actions() {
  actor_.sample(batch_.next_obs, rng_);
  next_log_prob_ = actor_.log_prob();
  stack(batch_.next_obs, actor_.action(), xa_next_);  // a' goes straight into [x'; a']
  // Once per update for every critic pair whose target follows the mean action (sized only then).
  if (xa_next_mean_.size() > 0) stack_mean_next_actions(actor_, xa_next_, xa_next_mean_);
}

void Sac::update_critics() {
  critic_.target_value(cfg_.reward_target_mean_action ? xa_next_mean_ : xa_next_, target_q_);
  const float alpha = static_cast<float>(temperature_.alpha());
  const float gamma = static_cast<float>(cfg_.gamma);
  y_ = batch_.reward.array() +
       gamma * (1.0f - batch_.terminated.array()) * (target_q_.array() - alpha * next_log_prob_.array());
  if (!critic_.update(xa_, y_)) ++skipped_updates_;
}

void Sac::update_actor() {
  const nn::Matrix& obs = cfg_.actor_recent > 0 ? actor_obs_ : batch_.obs;
  actor_.sample(obs, rng_);
  stack(obs, actor_.action(), xa_pi_);
  critic_.value_and_action_grad(xa_pi_, q_pi_, grad_action_);
  reward_pull_ = mean_column_norm(grad_action_);
  const float alpha = static_cast<float>(temperature_.alpha());
  const float inv_b = 1.0f / static_cast<float>(cfg_.batch_size);
  grad_action_ *= -inv_b;
  grad_log_prob_.setConstant(alpha * inv_b);
  add_actor_terms(grad_action_, grad_log_prob_);
  if (!actor_.step(grad_action_, grad_log_prob_)) {
    ++skipped_updates_;
    return;
  }
  actor_loss_.add(static_cast<double>((alpha * actor_.log_prob().array() - q_pi_.array()).mean()));
  entropy_.add(-static_cast<double>(actor_.log_prob().mean()));
}

void Sac::scale_actor_loss(nn::Matrix& grad_action, nn::Matrix& grad_log_prob, float factor) {
  grad_action *= factor;
  grad_log_prob *= factor;
}

void Sac::update_temperature() { temperature_.update(actor_.log_prob()); }

void Sac::update_targets() { critic_.update_targets(static_cast<float>(cfg_.tau)); }

void Sac::write_metrics(MetricsRow& row, const ReplayBuffer&) {
  row.set("loss/critic", critic_.epoch.loss.mean());
  row.set("loss/actor", actor_loss_.mean());
  row.set("q_mean", critic_.epoch.mean.mean());
  row.set("entropy", entropy_.mean());
  row.set("alpha", temperature_.alpha());
  row.set("updates", static_cast<double>(updates_));
  row.set("skipped_updates", static_cast<double>(skipped_updates_));
  critic_.epoch.reset();
  actor_loss_.reset();
  entropy_.reset();
}

void Sac::save(std::ostream& out) const {
  actor_.save(out);
  critic_.save(out);
  temperature_.save(out);
  write_rng(out, rng_);
  write_pods(out, updates_, skipped_updates_);
}

void Sac::load(std::istream& in) {
  actor_.load(in);
  critic_.load(in);
  temperature_.load(in);
  rng_ = read_rng(in);
  read_pods(in, updates_, skipped_updates_);
}

// The epoch's accumulators are not part of save/load (agent.bin): only checkpoints carry them.
void Sac::save_epoch_state(std::ostream& out) const {
  write_pods(out, critic_.epoch.loss, actor_loss_, critic_.epoch.mean, entropy_);
}
void Sac::load_epoch_state(std::istream& in) { read_pods(in, critic_.epoch.loss, actor_loss_, critic_.epoch.mean, entropy_); }

}  // namespace ss
