#pragma once
// The training loop: random-action warm-up, environment steps into the replay buffer, gradient
// updates after a prefill, periodic evaluation with the mean action, one metrics row per epoch.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "envs/env.hpp"
#include "io/config.hpp"
#include "rl/agent.hpp"
#include "rl/metrics.hpp"

namespace ss {

struct TrainerConfig {
  int64_t total_steps = 10000;
  int64_t warmup_steps = 1000;   // uniform random actions before this many env steps
  int64_t update_after = 1000;   // no gradient step before this many transitions
  int updates_per_step = 1;      // gradient steps per environment step
  int num_envs = 1;
  int64_t eval_every = 5000;     // env steps between evaluations; each closes an epoch
  int eval_episodes = 5;
  int64_t replay_size = 1000000;
  uint64_t seed = 0;
  std::string progress = "auto";
};

void add_trainer_keys(Schema& s);
TrainerConfig trainer_config_from(const Config& cfg);

struct TrainResult {
  int64_t env_steps = 0;
  double wall_seconds = 0.0;
  double eval_return = 0.0;
  double eval_cost = 0.0;
  double train_cost_rate = 0.0;
  int64_t train_episodes = 0;
};

using EnvFactory = std::function<std::unique_ptr<Env>()>;
using MetricsSink = std::function<void(const MetricsRow&)>;

struct EvalResult {
  double mean_return = 0.0, mean_cost = 0.0, std_return = 0.0, std_cost = 0.0;
  double cost_rate = 0.0;
};

// Runs `episodes` episodes with the agent's mean action on fresh environments seeded by `seed`.
EvalResult evaluate(Agent& agent, const EnvFactory& make_env, int episodes, uint64_t seed);

TrainResult train(const TrainerConfig& cfg, const EnvFactory& make_env, Agent& agent, const MetricsSink& sink);

}  // namespace ss
