#pragma once
// What the trainer needs from a learning algorithm.
#include <iosfwd>

#include "nn/tensor.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"

namespace ss {

class Agent {
 public:
  virtual ~Agent() = default;
  // Actions in [-1, 1] for a batch of observations (obs_dim x N -> act_dim x N).
  // deterministic: the policy's mean action (evaluation); otherwise a sample.
  virtual void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) = 0;
  // One gradient step on data from the replay buffer.
  virtual void update(const ReplayBuffer& replay) = 0;
  // Called by the trainer at the end of every training episode (multipliers use episodic cost);
  // mean_action: the episode acted with the mean action (train.mean_action_every), not with samples.
  virtual void on_episode_end(double /*episode_return*/, double /*episode_cost*/, bool /*mean_action*/) {}
  // Adds this epoch's averaged losses and diagnostics to `row`, then resets the accumulators.
  virtual void write_metrics(MetricsRow& row, const ReplayBuffer& replay) = 0;
  // Complete learner state (networks, optimisers, temperatures, multipliers, RNG).
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
  // The epoch's metric accumulators (not part of save/load, hence not of agent.bin); checkpoints
  // store them so that a resumed run reports exactly the metrics of an uninterrupted one.
  virtual void save_epoch_state(std::ostream& /*out*/) const {}
  virtual void load_epoch_state(std::istream& /*in*/) {}
};

}  // namespace ss
