#pragma once
// The one evaluation loop, used by training (each epoch's eval/* metrics) and by `safesac eval`:
// episodes of the agent's mean action (or, for `safesac eval --sampled`, of sampled actions) on fresh
// environments, all stepped together, episode k starting from derive_seed(seed, k).
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "envs/env.hpp"
#include "rl/agent.hpp"

namespace ss {

using EnvFactory = std::function<std::unique_ptr<Env>()>;

// Sees the episodes of an evaluation as they run, e.g. to record one of them as a video. It must not
// change the environments.
class EpisodeWatcher {
 public:
  virtual ~EpisodeWatcher() = default;
  // After every step of episode `episode` (its environment holds the state the step reached).
  virtual void after_step(int episode, const Env& env) = 0;
  // After the evaluation's last step.
  virtual void finish() {}
};

struct EpisodeStats {
  double episode_return = 0.0, episode_cost = 0.0;
  int64_t length = 0;               // steps with a finite reward and cost
  bool finite = true;               // false: ended early by a non-finite reward or cost
  std::vector<double> action_sum;   // per action dimension, over the counted steps
};

struct EvalResult {
  double mean_return = 0.0, mean_cost = 0.0, std_return = 0.0, std_cost = 0.0;  // population std
  double cost_rate = 0.0;  // cost per counted step over all episodes
  std::vector<EpisodeStats> episodes;
};

// The seed of a run's evaluation environments (episode k starts from derive_seed(evaluation_seed(seed), k)).
uint64_t evaluation_seed(uint64_t run_seed);

// Which actions an evaluation takes: the policy's mean (the default everywhere), or samples from it
// as in training (the policy the multipliers measure; the samples draw on the agent's own RNG).
enum class EvalActions { mean, sampled };

// Runs `episodes` episodes of the agent's actions on fresh environments from `make_env`.
EvalResult evaluate(Agent& agent, const EnvFactory& make_env, int episodes, uint64_t seed,
                    EpisodeWatcher* watcher = nullptr, EvalActions actions = EvalActions::mean);

}  // namespace ss
