// train.mean_action_every: every Nth training episode acts with the mean action for all of its steps, and
// the agent hears which episodes those were; with one environment only.
#include <gtest/gtest.h>

#include <vector>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "forwarding_agent.hpp"
#include "rl/trainer.hpp"
#include "test_learning_util.hpp"

using namespace ss;

namespace {

// Records the action mode of every act() and the flag of every episode end.
class RecordingAgent final : public test::ForwardingAgent {
 public:
  using ForwardingAgent::ForwardingAgent;
  void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) override {
    acts.push_back(deterministic);
    ForwardingAgent::act(obs, action, deterministic);
  }
  void on_episode_end(double r, double c, bool mean_action) override {
    ends.push_back(mean_action);
    ForwardingAgent::on_episode_end(r, c, mean_action);
  }
  std::vector<bool> acts, ends;
};

Config config(int every, int num_envs = 1) {
  return test::learning_config({"algo=safesac", "env=pendulum_safe", "train.total_steps=1000", "train.warmup_steps=0",
                                "train.update_after=100000", "train.eval_every=1000", "train.eval_episodes=1",
                                "train.mean_action_every=" + std::to_string(every),
                                "train.num_envs=" + std::to_string(num_envs)});
}

}  // namespace

TEST(MeanActionEpisodes, EveryNthEpisodeTakesTheMeanActionThroughout) {
  const Config cfg = config(2);
  auto env = make_env(cfg);
  const int length = env->spec().max_episode_steps;  // 200: five episodes in 1000 steps
  auto inner = make_agent(cfg, env->spec());
  RecordingAgent agent(*inner);
  train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, agent, [](const MetricsRow&) {});
  ASSERT_EQ(agent.ends, (std::vector<bool>{false, true, false, true, false}));
  // The first 1000 calls are the training steps (the evaluation's follow, all mean action).
  ASSERT_GE(agent.acts.size(), 1000u);
  for (int step = 0; step < 1000; ++step)
    EXPECT_EQ(agent.acts[static_cast<size_t>(step)], (step / length) % 2 == 1) << "step " << step;
}

TEST(MeanActionEpisodes, OffByDefaultAndRefusedWithSeveralEnvironments) {
  const Config cfg = config(0);
  auto env = make_env(cfg);
  auto inner = make_agent(cfg, env->spec());
  RecordingAgent agent(*inner);
  train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, agent, [](const MetricsRow&) {});
  EXPECT_EQ(agent.ends, std::vector<bool>(5, false));
  for (int step = 0; step < 1000; ++step) EXPECT_FALSE(agent.acts[static_cast<size_t>(step)]);
  EXPECT_THROW(trainer_config_from(config(2, 2)), ConfigError);
}
