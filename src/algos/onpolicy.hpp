#pragma once
// The core PPO, PPO-Lag and CPO share (OmniSafe's on-policy base): a Gaussian policy with a state-independent
// log-std over a running observation normaliser, a value critic V_r and a cost-value critic V_c; the steps of
// the rollout (explore, values); GAE(lambda) for reward and cost with the advantages normalised as OmniSafe
// does (reward standardised, cost centred); and minibatch passes over the rollout that regress both critics on
// their lambda-returns (MSE plus an L2 penalty) and give each minibatch to the algorithm's own policy step.
// ppo.hpp, ppolag.hpp and cpo.hpp hold only what differs; their learn() reads like the papers' pseudocode.
// Defaults are OmniSafe's published configuration (docs/onpolicy-defaults.md). Nothing allocates per step or
// per update once the agent exists (act() on a batch size it has not seen makes a workspace for it).
#include <cstdint>
#include <iosfwd>
#include <map>
#include <vector>

#include "base/config.hpp"
#include "base/rng.hpp"
#include "envs/env.hpp"
#include "nn/adam.hpp"
#include "nn/mlp.hpp"
#include "nn/standardizer.hpp"
#include "rl/advantages.hpp"
#include "rl/onpolicy_agent.hpp"
#include "rl/rollout_buffer.hpp"

namespace ss {

// The typed form of the keys of add_onpolicy_keys (their defaults, ranges and help live there only).
struct OnPolicyCoreConfig {
  std::vector<int> actor_hidden, critic_hidden;
  nn::Activation activation;
  float log_std_init;
  GaeConfig reward_gae, cost_gae;
  nn::AdamConfig critic_adam;  // lr, eps and the gradient-norm clip of both critics
  double critic_l2;            // coefficient of sum(theta^2) added to each critic's loss
  int update_iters;            // passes over the rollout per update
  int batch_size;              // minibatch of those passes
  bool obs_normalize;
  nn::StandardizerConfig obs_norm;
  float grad_clip;   // max gradient norm (actor and critics); 0: none
  float adam_eps;
  // From the train.* keys: the rollout the agent learns from and the run's length in epochs.
  int num_envs;
  int rollout_steps;
  int64_t epochs;  // train.total_steps / train.rollout_steps (at least 1): the learning-rate schedule's length
  bool train_cost_critic = true;  // false for unconstrained PPO: V_c stays 0 and is never fitted
};

void add_onpolicy_keys(Schema& s);
OnPolicyCoreConfig onpolicy_core_config_from(const Config& cfg);

class OnPolicyCore : public OnPolicyAgent {
 public:
  OnPolicyCore(const OnPolicyCoreConfig& cfg, const EnvSpec& spec, uint64_t seed);

  void explore(nn::ConstMatrixRef raw_obs, ExploreBatch& out) override;
  // The mean action clipped to [-1, 1] (deterministic) or a clipped sample, at normalised observations; the
  // normaliser does not learn from them.
  void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) override;
  void values(nn::ConstMatrixRef raw_obs, nn::MatrixRef value, nn::MatrixRef cost_value) override;
  void write_learn_metrics(MetricsRow& row) override;

  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void save_epoch_state(std::ostream& out) const override;
  void load_epoch_state(std::istream& in) override;

  // For exported policies: action = clip(mean_net(normalise(obs)), -1, 1).
  const nn::MlpParams& policy_mean() const { return mean_; }
  const nn::Vector& log_std() const { return log_std_; }
  const nn::Standardizer& obs_normalizer() const { return normalizer_; }
  bool normalizes_obs() const { return cfg_.obs_normalize; }

 protected:
  // --- the steps of an update ---
  // GAE(lambda) of reward and cost from the rollout and the critics' values of `raw_last_obs`; the reward
  // advantage standardised, the cost advantage centred (OmniSafe's standardized_rew_adv / standardized_cost_adv).
  void estimate_advantages(RolloutBuffer& rollout, nn::ConstMatrixRef raw_last_obs);
  // cfg.update_iters passes over the rollout in shuffled minibatches of cfg.batch_size: each minibatch takes one
  // step of V_r (and V_c) on its lambda-return targets, then policy_minibatch_step with `policy_advantage`
  // (N*T entries, gathered per minibatch; null: no policy step). After each pass stop_after_pass() may end them.
  // Returns the passes made.
  int minibatch_passes(const RolloutBuffer& rollout, const float* policy_advantage);
  virtual void policy_minibatch_step(const RolloutMinibatch& mb, const nn::Matrix& advantage) {}
  virtual bool stop_after_pass(const RolloutBuffer& rollout) { return false; }

  // The policy's mean at every observation of the rollout (A x N*T), with the current parameters.
  const nn::Matrix& rollout_means(const RolloutBuffer& rollout);
  // Keeps the current policy as pi_old: its means over the rollout and its log-std.
  void remember_old_policy(const RolloutBuffer& rollout);
  // Mean KL(pi_old || pi) over the rollout's observations (after remember_old_policy).
  double kl_from_old(const RolloutBuffer& rollout);
  double entropy() const;  // of the Gaussian, nats per sample

  // Serialisation of what a derived algorithm adds (its optimisers, multipliers, accumulators).
  virtual void save_extra(std::ostream& out) const {}
  virtual void load_extra(std::istream& in) {}
  virtual void save_extra_epoch_state(std::ostream& out) const {}
  virtual void load_extra_epoch_state(std::istream& in) {}
  virtual void write_extra_metrics(MetricsRow& row) {}

  OnPolicyCoreConfig cfg_;
  EnvSpec spec_;
  Rng rng_;
  nn::Standardizer normalizer_;
  nn::MlpParams mean_;  // the policy's mean network
  nn::Vector log_std_;
  int64_t learn_calls_ = 0;  // updates so far, the current one included once estimate_advantages() ran

  // Scratch of the full rollout (batch N*T) for the policy network, and pi_old.
  nn::MlpWorkspace rollout_ws_;
  nn::Matrix old_means_;
  nn::Vector old_log_std_;

 private:
  struct Critic {
    Critic() = default;
    Critic(const nn::MlpShape& shape, const nn::AdamConfig& adam, int explore_batch, int batch, Rng& rng);
    nn::MlpParams params, grad;
    nn::Adam adam;
    nn::MlpWorkspace explore_ws, batch_ws;
  };
  // One regression step of `critic` toward `target` (1 x M) at mb.obs; returns the MSE (NaN: skipped, a
  // non-finite gradient).
  double fit(Critic& critic, const nn::Matrix& obs, const nn::Matrix& target);

  Critic value_, cost_value_;
  nn::MlpWorkspace explore_ws_;  // the policy at the N training environments
  nn::Matrix obs_scratch_, eps_, last_value_, last_cost_value_;
  struct ActWorkspace {
    nn::MlpWorkspace net;
    nn::Matrix obs;
  };
  std::map<int, ActWorkspace> act_ws_;
  RolloutMinibatch mb_;
  nn::Matrix mb_advantage_, critic_grad_;
  std::vector<int> perm_;

  int64_t skipped_critic_steps_ = 0;
  MeanAccumulator value_loss_, cost_value_loss_, value_mean_, passes_;
};

}  // namespace ss
