// algo.safety_next_action: SafeSAC's safety critics and SAC-Lag's cost critics bootstrap from the
// policy's mean action at x' (mean, SafeSAC's default) instead of the reward critics' sample (sampled,
// SAC-Lag's default).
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



// The safety critics' mean prediction (SAC-Lag: minus its cost critics', so both read as discounted
// log P with kappa 1) after `updates` updates with the safety term off (the actor is SAC's, its entropy
// keeps the samples wide and its mean near 0, as at initialisation); next_action "" leaves the key at
// its default.
double safety_critic_mean(const std::string& next_action, int updates = 1600, const std::string& algo = "safesac") {
  std::vector<std::string> o = {"algo=" + algo, "env=pendulum", "seed=1", "algo.actor_hidden=[16,16]",
                                "algo.critic_hidden=[32,32]", "algo.batch_size=64", "algo.learn_alpha=false",
                                "algo.init_alpha=1", "algo.critic_lr=1e-3"};
  if (algo == "safesac")
    for (const char* kv : {"algo.safety_model=exp_cost", "algo.beta_mode=fixed", "algo.beta=0",
                           "algo.safety_discount=0.9", "algo.safety_tau=0.05"})
      o.push_back(kv);
  else
    for (const char* kv : {"algo.multiplier=plain", "algo.lambda_lr=0", "algo.lambda_init=0", "algo.cost_gamma=0.9",
                           "algo.tau=0.05"})
      o.push_back(kv);
  if (!next_action.empty()) o.push_back("algo.safety_next_action=" + next_action);
  std::unique_ptr<Agent> agent = make_agent(test::learning_config(o), test::synthetic_spec(kObs, kAct, 1000, true));
  ReplayBuffer replay(kObs, kAct, 4000);
  test::fill_large_action_transitions(replay, 4000, /*flag_is_reward=*/false, 4);  // a large action costs 1
  for (int i = 0; i < updates - 50; ++i) agent->update(replay);
  MetricsRow skip;
  agent->write_metrics(skip, replay);  // resets the epoch means: the value below is of the last 50 updates
  for (int i = 0; i < 50; ++i) agent->update(replay);
  MetricsRow row;
  agent->write_metrics(row, replay);
  return algo == "safesac" ? row.get("safety_critic/mean") : -row.get("cost_critic/mean");
}

TEST(SafetyNextAction, TheMeanActionTargetValuesTheDeterministicPolicy) {
  // With a' sampled the critics learn the cost of the exploring policy (about half of its samples are
  // large, so each later step costs ~0.5): Qs -> about -(0.5 + 0.9 * 0.5 / 0.1) = -5. With its mean
  // a' ~ 0 only the first, stored action can cost: Qs -> between -0.5 and 0. (Measured at 1600 updates:
  // -5.6 and -0.21; at 400 still -4.8 and -2.0 on the way.)
  const double sampled = safety_critic_mean("sampled");
  const double mean = safety_critic_mean("mean");
  ASSERT_TRUE(std::isfinite(sampled) && std::isfinite(mean));
  EXPECT_LT(sampled, -4.0) << "the samples keep costing";
  EXPECT_LT(mean, 0.0);
  EXPECT_GT(mean, -1.0) << "after a safe mean action nothing more costs";
}

TEST(SafetyNextAction, SacLagsCostCriticsTooWithTheSameKey) {
  // SAC-Lag's twin cost critics take the max (pessimism) where SafeSAC's take the min of log P: the
  // same limits, -5 and between -0.5 and 0, in log P units.
  const double sampled = safety_critic_mean("sampled", 1600, "saclag");
  const double mean = safety_critic_mean("mean", 1600, "saclag");
  ASSERT_TRUE(std::isfinite(sampled) && std::isfinite(mean));
  EXPECT_LT(sampled, -4.0);
  EXPECT_LT(mean, 0.0);
  EXPECT_GT(mean, -1.0);
}

TEST(SafetyNextAction, SafeSacDefaultsToTheMeanAndSacLagToTheSample) {
  EXPECT_EQ(safety_critic_mean("", 60), safety_critic_mean("mean", 60));
  EXPECT_NE(safety_critic_mean("", 60), safety_critic_mean("sampled", 60));
  EXPECT_EQ(safety_critic_mean("", 60, "saclag"), safety_critic_mean("sampled", 60, "saclag"));
  EXPECT_NE(safety_critic_mean("", 60, "saclag"), safety_critic_mean("mean", 60, "saclag"));
}

}  // namespace
