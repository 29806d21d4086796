#pragma once
// SafeSAC: Soft Actor-Critic extended by probabilistic inference (the report's Algorithm 1, twin-Q
// form). Objective E[sum_t r_t + beta log P(S_t | x_t, a_t) + alpha H(pi(.|x_t))]: a model of
// P(safe | x, a) enters as log P, and twin safety critics Qs estimate sum_t gamma_s^t log P(S_t).
//   P(safe | x, a): a learned classifier (safety_model=classifier) or exp(-kappa c) (exp_cost).
//   beta: a fixed number, tied to alpha (the literal derivation), or adapted like a Lagrange
//   multiplier so that recent episodic cost meets the budget.
#include <memory>
#include <vector>

#include "algos/multiplier.hpp"
#include "algos/pull_ratio.hpp"
#include "algos/sac.hpp"
#include "algos/safety_classifier.hpp"

namespace ss {

// The typed form of the algo.* keys of add_safesac_keys (their defaults, ranges and help live there only).
struct SafeSacConfig {
  SacConfig sac;
  enum class SafetyModel { classifier, exp_cost } safety_model;
  ClassifierConfig classifier;
  int classifier_steps;     // classifier gradient steps per update
  int64_t retrain_every;    // > 0: retrain the classifier from scratch every this many updates
  int retrain_steps;        // gradient steps of each retrain
  double kappa;             // exp_cost: log P = -kappa * c
  CriticConfig safety_critic;
  double safety_discount;
  bool safety_target_mean_action;  // the safety target follows the mean action a' = tanh(mu(x')), not a sample
  double safety_tau;
  double p_min;
  enum class BetaMode { fixed, tied, budget } beta_mode;
  double beta;                // fixed mode
  bool normalize_actor_loss;  // actor loss / (1 + beta)
  ScaleFreeConfig scale_free;  // beta multiplies dQs/da rescaled to the reward critic's pull
  double safety_hinge;         // > 0: the safety term acts only below this many budgets in Q units
  MultiplierConfig beta_multiplier;
};

void add_safesac_keys(Schema& s);
SafeSacConfig safesac_config_from(const Config& cfg, const EnvSpec& spec);

class SafeSac final : public Sac {
 public:
  SafeSac(const SafeSacConfig& cfg, const EnvSpec& spec, uint64_t seed);
  // The weight of the safety term now (fixed, alpha, or the multiplier's value).
  double beta() const;

  void update(const ReplayBuffer& replay) override;
  void write_metrics(MetricsRow& row, const ReplayBuffer& replay) override;
  // beta_mode budget: the episode's cost moves beta toward meeting the budget (other modes ignore it).
  void on_episode_end(double episode_return, double episode_cost, bool mean_action) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void save_epoch_state(std::ostream& out) const override;
  void load_epoch_state(std::istream& in) override;

 private:
  void update_classifier(const ReplayBuffer& replay);
  // ys = log clip(P(S | x, a), p_min, 1) + gamma_s (1 - terminated) min_j Qs_targ_j(x', a'), a' the
  // policy's mean action at x' (algo.safety_next_action=mean, the default) or the reward critics' sample.
  void update_safety_critics(const ReplayBuffer& replay);
  // Adds -beta * s * d min_j Qs_j(x, a) / da to the actor's gradient (s: the pull ratio, or 1); with
  // algo.safety_hinge only for the actions whose min Qs is below hinge_threshold() (the gradient of
  // beta * s * max(0, threshold - min Qs)).
  void add_actor_terms(nn::Matrix& grad_action, nn::Matrix& grad_log_prob) override;
  // -safety_hinge times the budget in force, per step and in log P units, summed over gamma_s's horizon.
  double hinge_threshold() const;

  SafeSacConfig scfg_;
  Rng diagnostics_rng_;  // held-out sampling for metrics, kept apart so it never alters training
  std::unique_ptr<SafetyClassifier> classifier_;  // null for exp_cost
  TwinCritic safety_critic_;
  CostMultiplier beta_multiplier_;
  PullRatio pulls_;
  nn::Matrix log_p_, target_qs_, ys_, qs_pi_, grad_qs_action_;
  std::vector<double> pull_norms_;  // per-sample |dQs/da|, with scale_free.safety_quantile only
  MeanAccumulator classifier_loss_, mean_p_safe_;
  MeanAccumulator reward_pull_mean_, safety_pull_mean_;  // with scale_free only
  MeanAccumulator hinge_active_;  // with safety_hinge only: the share of the batch the safety term acts on
  int episode_steps_;             // T of the budget's per-step share
  int64_t skipped_safety_updates_ = 0;
};

}  // namespace ss
