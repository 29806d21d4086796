// algo.scale_safety_quantile: the scale-free factor divides by a quantile of the per-sample safety pull
// instead of its batch mean (SafeSAC and SAC-Lag read the key alike).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "envs/env.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"
#include "synthetic_world.hpp"
#include "test_learning_util.hpp"

namespace {

using namespace ss;

constexpr int kObs = 4, kAct = 2;

// The pull ratio an agent reports after `updates` updates with the safety term on (SafeSAC beta fixed at
// 1, SAC-Lag lambda held at 1).
MetricsRow after(const std::string& algo, double quantile, int updates) {
  std::vector<std::string> o = {"algo=" + algo, "env=pendulum", "seed=2", "algo.actor_hidden=[32,32]",
                                "algo.critic_hidden=[32,32]", "algo.batch_size=64", "algo.budget_start_ratio=1",
                                "algo.scale_safety_quantile=" + std::to_string(quantile)};
  if (algo == "safesac")
    for (const char* kv : {"algo.safety_model=exp_cost", "algo.beta_mode=fixed", "algo.beta=1"}) o.push_back(kv);
  else
    for (const char* kv : {"algo.multiplier=plain", "algo.lambda_lr=0", "algo.lambda_init=1"}) o.push_back(kv);
  std::unique_ptr<Agent> agent = make_agent(test::learning_config(o), test::synthetic_spec(kObs, kAct, 1000, true));
  ReplayBuffer replay(kObs, kAct, 2000);
  test::fill_random_transitions(replay, 2000, 0.2, 6);
  for (int i = 0; i < updates; ++i) agent->update(replay);
  MetricsRow row;
  agent->write_metrics(row, replay);
  return row;
}

TEST(ScaleSafetyQuantile, TheLargestPullGivesTheSmallestFactor) {
  // One update from the same initial state: the reward pull is the same, the safety pull is the batch
  // mean (0), the median (0.5) or the largest sample's (1), so the factor falls in that order.
  for (const std::string algo : {"safesac", "saclag"}) {
    const double mean = after(algo, 0.0, 1).get("actor/pull_ratio");
    const double median = after(algo, 0.5, 1).get("actor/pull_ratio");
    const double largest = after(algo, 1.0, 1).get("actor/pull_ratio");
    ASSERT_TRUE(std::isfinite(mean) && std::isfinite(largest)) << algo;
    EXPECT_LT(largest, median) << algo;
    EXPECT_LT(largest, 0.9 * mean) << algo << ": the largest pull must exceed the mean";
  }
}

}  // namespace
