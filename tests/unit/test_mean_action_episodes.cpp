// train.mean_action_every: every Nth training episode of each environment acts with the mean action for all
// of its steps, the environments taking turns, and the agent hears which episodes those were (for a
// multiplier that reads them: algo.multiplier_episodes).
#include <gtest/gtest.h>

#include <vector>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "forwarding_agent.hpp"
#include "rl/replay_buffer.hpp"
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

// Acts with a constant instead of the policy: +0.5 in mean-action mode, -0.5 with samples; and keeps the
// actions and episode ids of the 1000 transitions stored when the first update comes (at the last step).
class MarkingAgent final : public test::ForwardingAgent {
 public:
  using ForwardingAgent::ForwardingAgent;
  void act(nn::ConstMatrixRef, nn::MatrixRef action, bool deterministic) override {
    action.setConstant(deterministic ? 0.5f : -0.5f);
  }
  void update(const ReplayBuffer& replay) override {
    if (!actions.empty()) return;
    for (int64_t slot = 0; slot < replay.size(); ++slot) {
      Batch one(replay.obs_dim(), replay.act_dim(), 1);
      replay.gather(&slot, one);
      actions.push_back(one.act(0, 0));
      episode_ids.push_back(replay.episode_at(slot));
    }
  }
  void on_episode_end(double r, double c, bool mean_action) override {
    ends.push_back(mean_action);
    ForwardingAgent::on_episode_end(r, c, mean_action);
  }
  std::vector<float> actions;
  std::vector<int64_t> episode_ids;
  std::vector<bool> ends;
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

TEST(MeanActionEpisodes, OffAtZero) {
  const Config cfg = config(0);
  auto env = make_env(cfg);
  auto inner = make_agent(cfg, env->spec());
  RecordingAgent agent(*inner);
  train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, agent, [](const MetricsRow&) {});
  EXPECT_EQ(agent.ends, std::vector<bool>(5, false));
  for (int step = 0; step < 1000; ++step) EXPECT_FALSE(agent.acts[static_cast<size_t>(step)]);
}

TEST(MeanActionEpisodes, SeveralEnvironmentsTakeTurns) {
  // Two environments, every second episode: environment 0 samples in its episode 0 and takes the mean in
  // episode 1, environment 1 the other way round; 500 steps each, two episodes of 200 and one begun.
  Config cfg = config(2, 2);
  cfg.set("train.update_after", int64_t{1000});
  auto env = make_env(cfg);
  auto inner = make_agent(cfg, env->spec());
  MarkingAgent agent(*inner);
  train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, agent, [](const MetricsRow&) {});
  EXPECT_EQ(agent.ends, (std::vector<bool>{false, true, true, false}));
  ASSERT_EQ(agent.actions.size(), 1000u);
  // The environments store their transitions in turn; episode ids count resets over both (0, 1, then 2, 3...).
  for (size_t slot = 0; slot < 1000; ++slot) {
    const int env_index = static_cast<int>(slot % 2);
    const int64_t episode = agent.episode_ids[slot] / 2;  // k of that environment
    const bool mean = (episode + env_index) % 2 == 1;
    EXPECT_EQ(agent.actions[slot], mean ? 0.5f : -0.5f) << "slot " << slot;
  }
}

TEST(MeanActionEpisodes, AMultiplierOnMeanActionEpisodesNeedsThemAndSaysHowElse) {
  const Config bad = test::learning_config({"algo=safesac", "env=pendulum_safe", "algo.multiplier_episodes=mean_action"});
  auto env = make_env(bad);
  try {
    make_agent(bad, env->spec());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("train.mean_action_every"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("algo.multiplier_episodes=all"), std::string::npos) << e.what();
  }
}
