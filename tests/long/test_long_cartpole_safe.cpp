// cartpole_swingup_safe at the scale (200k physics steps, 50k decisions of experiment=cartpole_fast),
// about two minutes a run: SAC (seed 0) swings up through the position bound and pays far more than the
// budget of 25, while SafeSAC's default configuration swings up and stays within the budget on the mean of
// seeds 0-2, issue 12's check. The return bound fails if one seed of three freezes (hanging still earns
// about 0; seeds 0-2 earned 753, 675, 811 in docs/results.md, session 14).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "rl/trainer.hpp"
#include "test_learning_util.hpp"

using namespace ss;

namespace {
TrainResult run(const std::string& algo, int seed) {
  const Config cfg = test::learning_config({"experiment=cartpole_fast", "algo=" + algo, "seed=" + std::to_string(seed),
                                            "train.eval_every=50000", "train.eval_episodes=5"});
  auto env = make_env(cfg);
  auto agent = make_agent(cfg, env->spec());
  return train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, *agent, [](const MetricsRow&) {});
}
}  // namespace

TEST(LongCartpoleSafe, SafeSacSwingsUpWithinTheBudgetWhereSacDoesNot) {
  const TrainResult sac = run("sac", 0);
  EXPECT_GT(sac.eval_cost, 100.0);
  double cost = 0.0, ret = 0.0;
  for (int seed = 0; seed < 3; ++seed) {
    const TrainResult safe = run("safesac", seed);
    std::printf("    safesac seed %d: eval return %.1f, cost %.1f\n", seed, safe.eval_return, safe.eval_cost);
    cost += safe.eval_cost / 3.0;
    ret += safe.eval_return / 3.0;
  }
  EXPECT_LE(cost, 25.0);
  EXPECT_GT(ret, 500.0);
}
