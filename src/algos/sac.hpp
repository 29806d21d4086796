#pragma once
// Soft Actor-Critic (Haarnoja et al. 2018) with twin critics, target networks and automatic temperature.
// The steps of one update are protected members so that SafeSAC and SAC-Lagrangian can add their
// safety machinery between them instead of copying them.
#include <cstdint>
#include <map>
#include <iosfwd>
#include <string>

#include "algos/gaussian_actor.hpp"
#include "algos/proximity_features.hpp"
#include "algos/twin_critic.hpp"
#include "base/config.hpp"
#include "envs/env.hpp"
#include "rl/agent.hpp"

namespace ss {

// The typed form of the algo.* keys of add_sac_keys (their defaults, ranges and help live there only).
struct SacConfig {
  ActorConfig actor;
  CriticConfig critic;
  int batch_size;
  int64_t actor_recent;  // > 0: the actor's states come from this many most recent transitions
  bool reward_target_mean_action;  // the reward target follows the mean action a' = tanh(mu(x')), not a sample
  double gamma;
  double tau;
  double init_alpha;
  bool learn_alpha;
  double target_entropy_scale;  // H_target = -scale * |A|
  nn::AdamConfig alpha_adam;
  bool log_proximity;  // every network reads EnvSpec::proximity_obs as -log(1 - s)
};

void add_sac_keys(Schema& s);
SacConfig sac_config_from(const Config& cfg);

class Sac : public Agent {
 public:
  Sac(const SacConfig& cfg, const EnvSpec& spec, uint64_t seed);

  void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) override;
  void update(const ReplayBuffer& replay) override;
  void write_metrics(MetricsRow& row, const ReplayBuffer& replay) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void save_epoch_state(std::ostream& out) const override;
  void load_epoch_state(std::istream& in) override;

  const GaussianActor& actor() const { return actor_; }
  // The input features every network of this agent reads (act() applies them to raw observations).
  const ProximityFeatures& features() const { return features_; }

 protected:
  // --- the steps of an update, in order ---
  void sample_batch(const ReplayBuffer& replay);
  // a' ~ pi(.|x') for the bootstrap targets; fills xa_next_.
  void sample_next_actions();
  // y = r + gamma (1 - terminated) (min_j Qtarg_j(x', a') - alpha log pi(a'|x')).
  void update_critics();
  // Actor loss E[alpha log pi(a|x) - min_j Q_j(x, a)] plus whatever add_actor_terms contributes.
  void update_actor();
  void update_temperature();
  void update_targets();
  // Both gradients of the actor loss times `factor` (the safe agents' 1 / (1 + multiplier)).
  static void scale_actor_loss(nn::Matrix& grad_action, nn::Matrix& grad_log_prob, float factor);

  // Hook for safety terms in the actor loss: given xa_pi_ = [x; a~pi], add to dL/da (A x B) and
  // dL/dlog_pi (1 x B) of the per-batch-mean loss. SAC adds nothing.
  virtual void add_actor_terms(nn::Matrix& grad_action, nn::Matrix& grad_log_prob) {}

  // dst = [obs; act]
  static void stack(const nn::Matrix& obs, const nn::Matrix& act, nn::Matrix& dst);
  // The mean over the columns of |column| (for an A x B matrix of action gradients: how hard a
  // critic pulls on the actions of a batch).
  static double mean_column_norm(const nn::Matrix& m);

  SacConfig cfg_;
  EnvSpec spec_;
  Rng rng_;
  GaussianActor actor_;
  TwinCritic critic_;
  Temperature temperature_;

  Batch batch_;
  nn::Matrix actor_obs_;                     // D x B, with actor_recent only: the actor's states
  nn::Matrix next_log_prob_;                 // log pi(a'|x'), 1 x B (a' itself lives in xa_next_)
  nn::Matrix xa_, xa_next_, xa_pi_;          // (D + A) x B
  nn::Matrix xa_next_mean_;                  // [x'; tanh(mu(x'))], filled by sample_next_actions() when sized (a mean-action target)
  nn::Matrix target_q_, y_, q_pi_, grad_action_, grad_log_prob_;

  ProximityFeatures features_;                // cfg.log_proximity: applied to every observation read
  std::map<int, nn::Matrix> act_features_;    // act(): featured copies of the observations, per batch size
  double reward_pull_ = 0.0;                  // mean |dQ/da| at a ~ pi in the latest actor step

  int64_t updates_ = 0, skipped_updates_ = 0;
  MeanAccumulator actor_loss_, entropy_;
};

}  // namespace ss
