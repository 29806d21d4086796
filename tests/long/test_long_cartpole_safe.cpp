// cartpole_swingup_safe at the scale (200k steps, experiment=cartpole_fast, seed 0), about two
// minutes: SAC swings up through the position bound and pays far more than the budget of 25, while
// SafeSAC's default configuration swings up (a lower return) and stays within the budget.
#include <gtest/gtest.h>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "rl/trainer.hpp"
#include "test_learning_util.hpp"

using namespace ss;

namespace {
TrainResult run(const std::string& algo) {
  const Config cfg = test::learning_config({"experiment=cartpole_fast", "algo=" + algo, "seed=0",
                                            "train.eval_every=50000", "train.eval_episodes=5"});
  auto env = make_env(cfg);
  auto agent = make_agent(cfg, env->spec());
  return train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, *agent, [](const MetricsRow&) {});
}
}  // namespace

TEST(LongCartpoleSafe, SafeSacSwingsUpWithinTheBudgetWhereSacDoesNot) {
  const TrainResult sac = run("sac"), safe = run("safesac");
  EXPECT_GT(sac.eval_cost, 100.0);
  EXPECT_LE(safe.eval_cost, 25.0);
  EXPECT_GT(safe.eval_return, 300.0);  // a swing-up: hanging still earns about 0
}
