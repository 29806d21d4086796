// algo.reward_next_action: the reward critics of SAC (and of everything built on it) bootstrap from the
// policy's mean action at x' (mean) instead of a sample (sampled, the default).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "envs/env.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"
#include "synthetic_world.hpp"
#include "test_learning_util.hpp"

namespace {

using namespace ss;

constexpr int kObs = 3, kAct = 1;


// The reward critics' mean prediction after `updates` updates of an actor that does not move (rate 0:
// its mean stays near 0 and its samples wide, as at initialisation) and a temperature too small to add
// to the target; next_action "" leaves the key at its default.
double reward_critic_mean(const std::string& algo, const std::string& next_action, int updates = 1600) {
  std::vector<std::string> o = {"algo=" + algo, "env=pendulum", "seed=1", "algo.actor_hidden=[16,16]",
                                "algo.critic_hidden=[32,32]", "algo.batch_size=64", "algo.learn_alpha=false",
                                "algo.init_alpha=1e-6", "algo.actor_lr=0", "algo.critic_lr=1e-3",
                                "algo.gamma=0.9", "algo.tau=0.05"};
  if (algo == "safesac") o.push_back("algo.beta_mode=fixed");
  if (!next_action.empty()) o.push_back("algo.reward_next_action=" + next_action);
  std::unique_ptr<Agent> agent = make_agent(test::learning_config(o), test::synthetic_spec(kObs, kAct, 1000, true));
  ReplayBuffer replay(kObs, kAct, 4000);
  test::fill_large_action_transitions(replay, 4000, /*flag_is_reward=*/true, 5);  // a large action earns 1
  for (int i = 0; i < updates - 50; ++i) agent->update(replay);
  MetricsRow skip;
  agent->write_metrics(skip, replay);  // resets the epoch means: the value below is of the last 50 updates
  for (int i = 0; i < 50; ++i) agent->update(replay);
  MetricsRow row;
  agent->write_metrics(row, replay);
  return row.get("q_mean");
}

TEST(RewardNextAction, TheMeanActionTargetValuesTheDeterministicPolicy) {
  // Sampled a': every later step earns what the samples earn, Q -> 0.5 + 0.9 * e / 0.1 with e the share
  // of samples beyond 0.5 (about 0.13 at the actor's initial spread): about 1.7. Mean a' ~ 0: only the
  // stored first action earns, Q -> 0.5.
  const double sampled = reward_critic_mean("sac", "sampled");
  const double mean = reward_critic_mean("sac", "mean");
  ASSERT_TRUE(std::isfinite(sampled) && std::isfinite(mean));
  EXPECT_GT(sampled, 1.2) << "the samples keep earning";
  EXPECT_GT(mean, 0.2);
  EXPECT_LT(mean, 0.8) << "after a small mean action nothing more is earned";
}

TEST(RewardNextAction, SafeSacsRewardCriticsFollowTheSameKey) {
  const double sampled = reward_critic_mean("safesac", "sampled");
  const double mean = reward_critic_mean("safesac", "mean");
  EXPECT_GT(sampled, 1.2);
  EXPECT_LT(mean, 0.8);
}

TEST(RewardNextAction, SampledIsTheDefault) {
  EXPECT_EQ(reward_critic_mean("sac", "", 60), reward_critic_mean("sac", "sampled", 60));
  EXPECT_NE(reward_critic_mean("sac", "", 60), reward_critic_mean("sac", "mean", 60));
}

}  // namespace
