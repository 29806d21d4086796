// train.steps_per_update: the gradient updates happen on every n-th environment step only.
#include <gtest/gtest.h>

#include <string>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "forwarding_agent.hpp"
#include "rl/trainer.hpp"
#include "test_learning_util.hpp"

using namespace ss;

namespace {

// Counts the updates the trainer asks for (without making them).
class CountingAgent final : public test::ForwardingAgent {
 public:
  using ForwardingAgent::ForwardingAgent;
  void update(const ReplayBuffer&) override { ++updates; }
  int updates = 0;
};

int updates_in_1000_steps(const std::string& steps_per_update, int num_envs = 1) {
  std::vector<std::string> o = {"algo=sac", "env=pendulum", "train.total_steps=1000", "train.warmup_steps=0",
                                "train.update_after=200", "train.eval_every=1000", "train.eval_episodes=1",
                                "train.num_envs=" + std::to_string(num_envs)};
  if (!steps_per_update.empty()) o.push_back("train.steps_per_update=" + steps_per_update);
  const Config cfg = test::learning_config(o);
  auto env = make_env(cfg);
  auto inner = make_agent(cfg, env->spec());
  CountingAgent agent(*inner);
  train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, agent, [](const MetricsRow&) {});
  return agent.updates;
}

}  // namespace

TEST(StepsPerUpdate, UpdatesOnEveryNthStepOnly) {
  // From the 200th transition on: steps 200..1000 are 801 steps, of which 201 are multiples of 4.
  EXPECT_EQ(updates_in_1000_steps(""), 801);
  EXPECT_EQ(updates_in_1000_steps("1"), 801);
  EXPECT_EQ(updates_in_1000_steps("4"), 201);
}

TEST(StepsPerUpdate, CountsLockstepStepsWithSeveralEnvironments) {
  // Two environments: 500 lockstep steps, two updates each once 200 transitions are stored (from the
  // 100th lockstep step: 401 of them, 2 x 401 = 802); every 4th lockstep step only: 101 of them (100, 104, ...).
  EXPECT_EQ(updates_in_1000_steps("1", 2), 802);
  EXPECT_EQ(updates_in_1000_steps("4", 2), 202);
}
