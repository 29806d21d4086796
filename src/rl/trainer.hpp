#pragma once
// The off-policy training loop: random-action warm-up, environment steps into the replay buffer,
// gradient updates after a prefill, periodic evaluation with the mean action, one metrics row per
// epoch. The bookkeeping it shares with the on-policy loop lives in rl/training_session.hpp.
#include <cstdint>

#include "base/config.hpp"
#include "rl/agent.hpp"
#include "rl/training_session.hpp"

namespace ss {

// The keys of both loops (LoopConfig) and the replay loop's own; the schema (add_loop_keys,
// add_trainer_keys) holds their defaults, ranges and help.
struct TrainerConfig : LoopConfig {
  int64_t warmup_steps;   // uniform random actions before this many env steps
  int64_t update_after;   // no gradient step before this many transitions
  int updates_per_step;   // gradient steps per environment step
  int steps_per_update;   // > 1: the updates happen on every steps_per_update-th environment step only
  int64_t replay_size;
  int mean_action_every;  // every Nth training episode acts with the mean action (0: none)
};

// The train.* keys only the replay loop reads (add_loop_keys declares the shared ones).
void add_trainer_keys(Schema& s);
TrainerConfig trainer_config_from(const Config& cfg);

TrainResult train(const TrainerConfig& cfg, const EnvFactory& make_env, Agent& agent, const MetricsSink& sink,
                  const TrainHooks& hooks = {});

}  // namespace ss
