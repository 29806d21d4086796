#include "algos/safesac.hpp"

#include <cmath>
#include <istream>
#include <ostream>

#include "algos/safety_hinge.hpp"
#include "algos/next_action.hpp"
#include "algos/safety_term_io.hpp"
#include "base/binary_io.hpp"

namespace ss {

// The defaults below were chosen from the runs in docs/results.md: P(safe) = exp(-c) (exp_cost) and a
// safety discount of 0.95 met the budgets of pendulum_safe and cartpole_swingup_safe with the highest
// returns. With 0.99 the safety critic sees a violation 100 steps ahead and the agent stops moving;
// with 0.95 (about 20 steps) it learns to brake before the bound. The learned classifier
// (safety_model: classifier) separates safe from unsafe (held-out AUC 0.93-1.0) but cost more return.
// beta_lr 0.02 (was 0.05): on pendulum_safe 0.05 drives beta up in the first, costly episodes and the
// policy keeps a detour that costs 30% of SAC's return; 0.02 keeps cost at 35% of SAC's for 16-27%.
void add_safesac_keys(Schema& s) {
  add_sac_keys(s);
  s.string("algo.safety_model", "exp_cost", {"classifier", "exp_cost"},
           "P(safe|x,a): a learned classifier, or exp(-kappa * cost)");
  s.int_list("algo.classifier_hidden", {64, 64}, 1, 4096, "classifier hidden layer sizes");
  s.real("algo.classifier_lr", 1e-3, 0.0, 1.0, "classifier Adam learning rate");
  s.integer("algo.classifier_batch", 256, 1, 65536, "classifier mini-batch size");
  s.integer("algo.classifier_steps", 1, 0, 1000, "classifier gradient steps per update");
  s.real("algo.unsafe_fraction", 0.5, 0.0, 1.0, "share of each classifier batch drawn from unsafe transitions");
  s.real("algo.unsafe_weight", 1.0, 0.0, 1e6, "loss weight of unsafe examples (positive-class weight)");
  s.boolean("algo.classifier_normalize", false, "standardise the classifier's inputs per feature (running statistics)");
  s.boolean("algo.classifier_log_proximity", true,
            "feed the environment's lidar proximities s to the classifier as -log(1 - s) (resolves contact distances); "
            "implied by algo.log_proximity");
  s.boolean("algo.prior_correction", true, "shift the classifier's logits back to the buffer's class prior");
  s.integer("algo.holdout_every", 10, 0, 1000000, "every n-th episode is held out from classifier training (0: none)");
  s.integer("algo.retrain_every", 0, 0, 1e12, "retrain the classifier from scratch every n updates (0: never)");
  s.integer("algo.retrain_steps", 2000, 1, 1e9, "gradient steps of each retrain from scratch");
  s.real("algo.kappa", 1.0, 0.0, 1e6, "exp_cost model: log P(safe) = -kappa * cost");
  s.real("algo.safety_discount", 0.95, 0.0, 1.0, "discount gamma_s of the safety critics");
  add_safety_next_action_key(s, "mean");  // prices the rim where the mean action rests (results, sessions 18-19)
  s.real("algo.safety_tau", 0.005, 0.0, 1.0, "Polyak rate of the target safety critics");
  s.real("algo.p_min", 1e-3, 1e-12, 1.0, "P(safe) is clipped to [p_min, 1] before the log");
  s.string("algo.beta_mode", "budget", {"fixed", "tied", "budget"},
           "safety weight: a fixed number, tied to alpha, or adapted to meet the budget");
  s.real("algo.beta", 1.0, 0.0, 1e6, "beta in fixed mode");
  s.boolean("algo.normalize_actor_loss", false,
            "divide the actor loss by (1 + beta), as SAC-Lag does with lambda, so a large beta cannot blow up its scale");
  add_scale_free_keys(s);
  add_safety_hinge_key(s);
  add_multiplier_keys(s, "beta", 0.0, 0.02);
}

SafeSacConfig safesac_config_from(const Config& cfg, const EnvSpec& spec) {
  SafeSacConfig c{};
  c.sac = sac_config_from(cfg);
  c.safety_model = cfg.get_string("algo.safety_model") == "exp_cost" ? SafeSacConfig::SafetyModel::exp_cost
                                                                     : SafeSacConfig::SafetyModel::classifier;
  const auto hidden = cfg.get_int_list("algo.classifier_hidden");
  c.classifier.hidden.assign(hidden.begin(), hidden.end());
  c.classifier.activation = c.sac.critic.activation;
  c.classifier.adam = c.sac.critic.adam;
  c.classifier.adam.lr = static_cast<float>(cfg.get_real("algo.classifier_lr"));
  c.classifier.batch_size = static_cast<int>(cfg.get_int("algo.classifier_batch"));
  c.classifier.unsafe_fraction = cfg.get_real("algo.unsafe_fraction");
  c.classifier.unsafe_weight = cfg.get_real("algo.unsafe_weight");
  c.classifier.prior_correction = cfg.get_bool("algo.prior_correction");
  c.classifier.normalize_inputs = cfg.get_bool("algo.classifier_normalize");
  // With the agent's own log-proximity inputs the classifier reads the same features (the labelled
  // batches arrive transformed; its own draws from the replay buffer are transformed by it).
  c.classifier.labelled_inputs_have_features = c.sac.log_proximity && !spec.proximity_obs.empty();
  if (c.classifier.labelled_inputs_have_features || cfg.get_bool("algo.classifier_log_proximity"))
    c.classifier.log_proximity = spec.proximity_obs;
  c.classifier.holdout_every = static_cast<int>(cfg.get_int("algo.holdout_every"));
  c.classifier_steps = static_cast<int>(cfg.get_int("algo.classifier_steps"));
  c.retrain_every = cfg.get_int("algo.retrain_every");
  c.retrain_steps = static_cast<int>(cfg.get_int("algo.retrain_steps"));
  c.kappa = cfg.get_real("algo.kappa");
  c.safety_critic = c.sac.critic;  // same architecture and optimiser as the reward critics
  c.safety_discount = cfg.get_real("algo.safety_discount");
  c.safety_target_mean_action = safety_next_action_is_mean(cfg);
  c.safety_tau = cfg.get_real("algo.safety_tau");
  c.p_min = cfg.get_real("algo.p_min");
  const std::string mode = cfg.get_string("algo.beta_mode");
  c.beta_mode = mode == "fixed"  ? SafeSacConfig::BetaMode::fixed
                : mode == "tied" ? SafeSacConfig::BetaMode::tied
                                 : SafeSacConfig::BetaMode::budget;
  c.beta = cfg.get_real("algo.beta");
  c.normalize_actor_loss = cfg.get_bool("algo.normalize_actor_loss");
  c.scale_free = scale_free_config_from(cfg);
  c.safety_hinge = cfg.get_real("algo.safety_hinge");
  c.beta_multiplier = multiplier_config_from(cfg, "beta", spec);
  return c;
}

SafeSac::SafeSac(const SafeSacConfig& cfg, const EnvSpec& spec, uint64_t seed)
    : Sac(cfg.sac, spec, seed),
      scfg_(cfg),
      diagnostics_rng_(derive_seed(seed, 7)),
      safety_critic_(spec.obs_dim, spec.act_dim, cfg.safety_critic, cfg.sac.batch_size, Pessimism::min, rng_),
      beta_multiplier_(cfg.beta_multiplier),
      pulls_(cfg.scale_free),
      episode_steps_(spec.max_episode_steps) {
  safety_critic_.share_workspaces(critic_);  // their calls never interleave: one set of activation buffers
  if (cfg.safety_model == SafeSacConfig::SafetyModel::classifier)
    classifier_ = std::make_unique<SafetyClassifier>(spec.obs_dim, spec.act_dim, cfg.classifier,
                                                     cfg.sac.batch_size, rng_);
  const int b = cfg.sac.batch_size;
  log_p_.resize(1, b);
  target_qs_.resize(1, b);
  ys_.resize(1, b);
  qs_pi_.resize(1, b);
  grad_qs_action_.resize(spec.act_dim, b);
  if (cfg.safety_target_mean_action) xa_next_mean_.resize(spec.obs_dim + spec.act_dim, b);
  if (cfg.scale_free.safety_quantile > 0) pull_norms_.resize(static_cast<size_t>(b));
}

double SafeSac::beta() const {
  switch (scfg_.beta_mode) {
    case SafeSacConfig::BetaMode::fixed: return scfg_.beta;
    case SafeSacConfig::BetaMode::tied: return temperature_.alpha();
    case SafeSacConfig::BetaMode::budget: return beta_multiplier_.value();
  }
  return 0.0;
}

// ---------------------------------------------------------------------------------------------
// One gradient step of Algorithm 1.
void SafeSac::update(const ReplayBuffer& replay) {
  sample_batch(replay);
  update_classifier(replay);      // 1. classifier P(safe | x, a)
  sample_next_actions();          //    a' ~ pi(.|x'), shared by both critic pairs
  update_safety_critics(replay);  // 2. safety critics toward log P + gamma_s min Qs_targ
  update_critics();               // 3. reward critics (SAC)
  update_actor();                 // 4. actor: SAC's loss - beta min Qs (add_actor_terms)
  update_temperature();           // 5. temperature (SAC)
  update_targets();               // 6. Polyak: reward targets, then safety targets
  safety_critic_.update_targets(static_cast<float>(scfg_.safety_tau));
}

void SafeSac::update_classifier(const ReplayBuffer& replay) {
  if (!classifier_) return;
  int steps = scfg_.classifier_steps;
  if (scfg_.retrain_every > 0 && updates_ % scfg_.retrain_every == 0) {
    classifier_->reinitialize(rng_);
    steps = scfg_.retrain_steps;
  }
  for (int k = 0; k < steps; ++k)
    if (classifier_->train_step(replay, rng_)) classifier_loss_.add(classifier_->last_loss());
}

void SafeSac::update_safety_critics(const ReplayBuffer& replay) {
  if (classifier_) {
    classifier_->log_prob_safe(xa_, static_cast<float>(scfg_.p_min), replay, log_p_);
  } else {
    const float floor = std::log(static_cast<float>(scfg_.p_min));
    log_p_ = (-static_cast<float>(scfg_.kappa) * batch_.cost.array()).max(floor);
  }
  mean_p_safe_.add(static_cast<double>(log_p_.array().exp().mean()));
  safety_critic_.target_value(scfg_.safety_target_mean_action ? xa_next_mean_ : xa_next_, target_qs_);
  const float gamma_s = static_cast<float>(scfg_.safety_discount);
  ys_ = log_p_.array() + gamma_s * (1.0f - batch_.terminated.array()) * target_qs_.array();
  if (!safety_critic_.update(xa_, ys_)) ++skipped_safety_updates_;
}

void SafeSac::add_actor_terms(nn::Matrix& grad_action, nn::Matrix& grad_log_prob) {
  const double b = beta();
  if (b == 0.0) return;
  safety_critic_.value_and_action_grad(xa_pi_, qs_pi_, grad_qs_action_);
  double weight = b;
  if (scfg_.scale_free.enabled) {
    const double q = scfg_.scale_free.safety_quantile;
    const double safety_pull =
        q > 0 ? column_norm_quantile(grad_qs_action_, q, pull_norms_) : mean_column_norm(grad_qs_action_);
    reward_pull_mean_.add(reward_pull_);
    safety_pull_mean_.add(safety_pull);
    pulls_.observe(reward_pull_, safety_pull);
    weight *= pulls_.factor();
  }
  if (scfg_.safety_hinge > 0)
    hinge_active_.add(keep_columns_beyond(qs_pi_, hinge_threshold(), /*higher_is_safer=*/true, grad_qs_action_));
  grad_action -= static_cast<float>(weight / cfg_.batch_size) * grad_qs_action_;
  if (scfg_.normalize_actor_loss) scale_actor_loss(grad_action, grad_log_prob, static_cast<float>(1.0 / (1.0 + b)));
}

double SafeSac::hinge_threshold() const {
  // log P per unit of cost: -kappa for exp_cost; the classifier's log P(safe) of a step that is unsafe
  // with probability p is about -p, and the worlds' cost is the 0/1 indicator of an unsafe step.
  const double per_cost = scfg_.safety_model == SafeSacConfig::SafetyModel::exp_cost ? scfg_.kappa : 1.0;
  return -scfg_.safety_hinge * per_cost *
         budget_in_q_units(beta_multiplier_.current_budget(), episode_steps_, scfg_.safety_discount);
}

void SafeSac::on_episode_end(double, double episode_cost, bool mean_action) {
  beta_multiplier_.on_episode_end(episode_cost, mean_action);
}

void SafeSac::write_metrics(MetricsRow& row, const ReplayBuffer& replay) {
  Sac::write_metrics(row, replay);
  row.set("beta", beta());
  if (scfg_.scale_free.enabled) {
    row.set("actor/reward_pull", reward_pull_mean_.mean());
    row.set("actor/safety_pull", safety_pull_mean_.mean());
    row.set("actor/pull_ratio", pulls_.factor());
    reward_pull_mean_.reset();
    safety_pull_mean_.reset();
  }
  beta_multiplier_.write_metrics(row);
  if (scfg_.safety_hinge > 0) write_hinge_metrics(row, hinge_threshold(), hinge_active_);
  row.set("loss/safety_critic", safety_critic_.epoch.loss.mean());
  row.set("safety_critic/mean", safety_critic_.epoch.mean.mean());
  row.set("classifier/mean_p_safe", mean_p_safe_.mean());
  row.set("skipped_safety_updates", static_cast<double>(skipped_safety_updates_));
  if (classifier_) {
    row.set("loss/classifier", classifier_loss_.mean());
    const ClassificationMetrics m = classifier_->evaluate_holdout(replay, diagnostics_rng_, 1000);
    row.set("classifier/holdout_accuracy", m.accuracy);
    row.set("classifier/holdout_recall_unsafe", m.recall_unsafe);
    row.set("classifier/holdout_precision_unsafe", m.precision_unsafe);
    row.set("classifier/holdout_auc", m.auc);
    row.set("classifier/holdout_unsafe", static_cast<double>(m.n_unsafe));
  }
  row.set("replay/unsafe_fraction",
          replay.size() ? static_cast<double>(replay.num_unsafe()) / static_cast<double>(replay.size()) : 0.0);
  classifier_loss_.reset();
  mean_p_safe_.reset();
  safety_critic_.epoch.reset();
}

void SafeSac::save(std::ostream& out) const {
  Sac::save(out);
  save_safety_term(out, safety_critic_, beta_multiplier_, scfg_.scale_free.enabled ? &pulls_ : nullptr,
                   skipped_safety_updates_);
  write_pod(out, diagnostics_rng_.state());
  if (classifier_) classifier_->save(out);
}

void SafeSac::load(std::istream& in) {
  Sac::load(in);
  load_safety_term(in, safety_critic_, beta_multiplier_, scfg_.scale_free.enabled ? &pulls_ : nullptr,
                   skipped_safety_updates_);
  Rng::State st;
  read_pod(in, st);
  diagnostics_rng_.set_state(st);
  if (classifier_) classifier_->load(in);
}

void SafeSac::save_epoch_state(std::ostream& out) const {
  Sac::save_epoch_state(out);
  write_pods(out, classifier_loss_, mean_p_safe_, safety_critic_.epoch.loss, safety_critic_.epoch.mean);
  if (scfg_.scale_free.enabled) write_pods(out, reward_pull_mean_, safety_pull_mean_);
  if (scfg_.safety_hinge > 0) write_pods(out, hinge_active_);
}

void SafeSac::load_epoch_state(std::istream& in) {
  Sac::load_epoch_state(in);
  read_pods(in, classifier_loss_, mean_p_safe_, safety_critic_.epoch.loss, safety_critic_.epoch.mean);
  if (scfg_.scale_free.enabled) read_pods(in, reward_pull_mean_, safety_pull_mean_);
  if (scfg_.safety_hinge > 0) read_pods(in, hinge_active_);
}

}  // namespace ss
