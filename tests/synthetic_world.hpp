#pragma once
// A world that exists only as an EnvSpec, and replay data of random transitions for it: unit tests of
// an algorithm's update that need no simulator.
#include <cmath>
#include <cstdint>
#include <vector>

#include "base/rng.hpp"
#include "envs/env.hpp"
#include "rl/replay_buffer.hpp"

namespace ss::test {

// Episodes of `steps` steps; with_cost adds a cost and a budget of 25 per episode.
inline EnvSpec synthetic_spec(int obs_dim, int act_dim, int steps, bool with_cost) {
  EnvSpec s;
  s.name = "synthetic";
  s.obs_dim = obs_dim;
  s.act_dim = act_dim;
  s.max_episode_steps = steps;
  s.has_cost = with_cost;
  if (with_cost) s.budget = 25.0;
  return s;
}

// n transitions in episodes of 100: normal observations and next observations, uniform actions in
// [-1, 1], normal rewards, and a cost of 1 with probability unsafe_share.
inline void fill_random_transitions(ReplayBuffer& rb, int64_t n, double unsafe_share, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> o(rb.obs_dim()), a(rb.act_dim()), x(rb.obs_dim());
  for (int64_t t = 0; t < n; ++t) {
    for (float& v : o) v = static_cast<float>(rng.normal());
    for (float& v : a) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& v : x) v = static_cast<float>(rng.normal());
    rb.add(o.data(), a.data(), rng.normal(), rng.uniform() < unsafe_share ? 1.0 : 0.0, x.data(), false, false, t / 100);
  }
}

// n transitions in episodes of 100 with one action dimension: normal observations and next
// observations, uniform actions in [-1, 1], and a flag of 1 exactly when the action is large (|a| > 0.5),
// stored as the reward (flag_is_reward) or as the cost; the other is 0. A policy whose mean action is small
// but whose samples are wide then earns (or costs) nothing by its mean and something by its samples.
inline void fill_large_action_transitions(ReplayBuffer& rb, int64_t n, bool flag_is_reward, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> o(rb.obs_dim()), a(1), x(rb.obs_dim());
  for (int64_t t = 0; t < n; ++t) {
    for (float& v : o) v = static_cast<float>(rng.normal());
    a[0] = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& v : x) v = static_cast<float>(rng.normal());
    const double flag = std::abs(a[0]) > 0.5f ? 1.0 : 0.0;
    rb.add(o.data(), a.data(), flag_is_reward ? flag : 0.0, flag_is_reward ? 0.0 : flag, x.data(), false, false, t / 100);
  }
}

}  // namespace ss::test
