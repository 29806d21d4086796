// Short learning runs with fixed seeds: behaviour, not exact numbers.
#include <gtest/gtest.h>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "rl/trainer.hpp"
#include "test_learning_util.hpp"

using namespace ss;

TEST(LearningSac, PendulumReturnRisesWellAboveRandom) {
  const Config cfg = test::learning_config({"experiment=pendulum_fast", "seed=0"});
  auto env = make_env(cfg);
  auto agent = make_agent(cfg, env->spec());
  const EnvFactory factory = [&cfg] { return make_env(cfg); };
  const double before = evaluate(*agent, factory, 10, 99).mean_return;
  const TrainResult r = train(trainer_config_from(cfg), factory, *agent, [](const MetricsRow&) {});
  const double after = evaluate(*agent, factory, 10, 99).mean_return;
  // A random or untrained policy scores about -1200; a swing-up policy about -150.
  EXPECT_LT(before, -700);
  EXPECT_GT(after, -400);
  EXPECT_GT(r.eval_return, -400);
}
