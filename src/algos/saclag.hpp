#pragma once
// SAC-Lagrangian: SAC plus a twin cost critic and a multiplier lambda driven by recent episodic cost
// against the budget. Actor loss (alpha log pi - min Q + lambda Qc) / (1 + lambda), OmniSafe's
// normalised form; Qc is the pessimistic (max) of the two cost critics.
#include "algos/multiplier.hpp"
#include "algos/pull_ratio.hpp"
#include "algos/sac.hpp"

namespace ss {

// The typed form of the algo.* keys of add_saclag_keys (their defaults, ranges and help live there only).
struct SacLagConfig {
  SacConfig sac;
  CriticConfig cost_critic;
  double cost_gamma;
  bool cost_target_mean_action;  // the cost target follows the mean action a' = tanh(mu(x')), not a sample
  MultiplierConfig lambda;
  ScaleFreeConfig scale_free;  // lambda multiplies dQc/da rescaled to the reward critic's pull
  double safety_hinge;         // > 0: the cost term acts only above this many budgets in Q units
};

void add_saclag_keys(Schema& s);
SacLagConfig saclag_config_from(const Config& cfg, const EnvSpec& spec);

class SacLag final : public Sac {
 public:
  SacLag(const SacLagConfig& cfg, const EnvSpec& spec, uint64_t seed);

  void update(const ReplayBuffer& replay) override;
  void on_episode_end(double episode_return, double episode_cost, bool mean_action) override;
  void write_metrics(MetricsRow& row, const ReplayBuffer& replay) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void save_epoch_state(std::ostream& out) const override;
  void load_epoch_state(std::istream& in) override;

 private:
  // yc = c + gamma_c (1 - terminated) max_j Qc_targ_j(x', a'), a' the reward critics' sample or
  // (algo.safety_next_action=mean) the policy's mean action at x'.
  void update_cost_critics();
  // Adds lambda * s * d max_j Qc_j / da (s: the pull ratio, or 1); with algo.safety_hinge only for the
  // actions whose Qc is above hinge_threshold().
  void add_actor_terms(nn::Matrix& grad_action, nn::Matrix& grad_log_prob) override;
  // safety_hinge times the budget in force in Q units of the cost discount.
  double hinge_threshold() const;

  SacLagConfig lcfg_;
  TwinCritic cost_critic_;
  CostMultiplier lambda_;
  PullRatio pulls_;
  nn::Matrix target_qc_, yc_, qc_pi_, grad_qc_action_;
  std::vector<double> pull_norms_;  // per-sample |dQc/da|, with scale_free.safety_quantile only
  int64_t skipped_cost_updates_ = 0;
  MeanAccumulator hinge_active_;  // with safety_hinge only: the share of the batch the cost term acts on
  int episode_steps_;             // T of the budget's per-step share
};

}  // namespace ss
