#pragma once
// Runs N environments in lockstep with auto-reset. Episode k of environment i is seeded with
// derive_seed(seed, i, k), so one seed decides every episode regardless of timing.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "envs/env.hpp"
#include "nn/tensor.hpp"
#include "rl/replay_buffer.hpp"

namespace ss {

struct EpisodeEnd {
  int env = 0;
  double episode_return = 0.0;
  double episode_cost = 0.0;
  int length = 0;
  bool invalid = false;  // ended early because the environment produced a non-finite value
};

class VecEnv {
 public:
  VecEnv(std::vector<std::unique_ptr<Env>> envs, uint64_t seed);

  const EnvSpec& spec() const { return envs_.front()->spec(); }
  int num_envs() const { return static_cast<int>(envs_.size()); }
  Env& env(int i) { return *envs_[i]; }

  void reset_all();
  const nn::Matrix& obs() const { return obs_; }  // obs_dim x N

  // Steps each environment with its column of `action` (act_dim x N). Valid transitions go to
  // `replay` (if not null); finished episodes are appended to `ended`. Returns the summed cost.
  double step(const nn::Matrix& action, ReplayBuffer* replay, std::vector<EpisodeEnd>& ended);

  // What the last step() gave each environment, for loops that store every step themselves (on-policy
  // rollouts). A transition dropped for a non-finite value reads as terminated with reward and cost 0.
  const StepResult& last_result(int i) const { return last_result_[i]; }
  // The observation each environment reached in the last step(), before an auto-reset replaced it in obs():
  // the true final observation of an episode that ended there (obs_dim x N).
  const nn::Matrix& reached_obs() const { return next_obs_; }

  int64_t episodes_started() const { return next_episode_id_; }
  // k of the episode environment i is running (episode k of environment i: the seeding above).
  int64_t episode_index(int i) const { return episode_count_[i] - 1; }
  int64_t nonfinite_events() const { return nonfinite_events_; }

  // Everything above plus each environment's mid-episode state (Env::save_state), for checkpoints.
  // load_state throws on a mismatch; a failed load may leave environments changed.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);

 private:
  void reset_env(int i);

  std::vector<std::unique_ptr<Env>> envs_;
  uint64_t seed_;
  nn::Matrix obs_, next_obs_;
  std::vector<int64_t> episode_count_, episode_id_;
  std::vector<double> ep_return_, ep_cost_;
  std::vector<int> ep_length_;
  std::vector<StepResult> last_result_;
  int64_t next_episode_id_ = 0;
  int64_t nonfinite_events_ = 0;
};

}  // namespace ss
