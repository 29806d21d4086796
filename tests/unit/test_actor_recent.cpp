// algo.actor_recent: the actor's batch states come from the newest transitions only, while the critics
// keep learning from the whole replay.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "envs/env.hpp"
#include "nn/tensor.hpp"
#include "rl/replay_buffer.hpp"
#include "synthetic_world.hpp"
#include "test_learning_util.hpp"

namespace {

using namespace ss;

constexpr int kObs = 2, kAct = 1, kOld = 3000, kNew = 1000;


// One-step bandit (gamma 0, so Q = r): the old transitions have obs[0] = +1 and reward +a, the newest
// obs[0] = -1 and reward -a. An actor trained on both learns a = +1 at the old states; one trained on
// the newest states alone never sees a reason to.
void fill(ReplayBuffer& rb) {
  Rng rng(8);
  for (int t = 0; t < kOld + kNew; ++t) {
    const float sign = t < kOld ? 1.0f : -1.0f;
    const float o[kObs] = {sign, static_cast<float>(rng.normal())};
    const float a[kAct] = {static_cast<float>(rng.uniform(-1.0, 1.0))};
    rb.add(o, a, sign * a[0], 0.0, o, false, false, t / 100);
  }
}

// The deterministic action at an old state (obs[0] = +1) after training with actor_recent = window.
float action_at_old_state(int64_t window) {
  const std::vector<std::string> o = {"algo=sac", "env=pendulum", "seed=4", "algo.actor_hidden=[16,16]",
                                      "algo.critic_hidden=[32,32]", "algo.batch_size=64", "algo.gamma=0",
                                      "algo.learn_alpha=false", "algo.init_alpha=0.01", "algo.actor_lr=1e-3",
                                      "algo.critic_lr=1e-3", "algo.actor_recent=" + std::to_string(window)};
  std::unique_ptr<Agent> agent = make_agent(test::learning_config(o), test::synthetic_spec(kObs, kAct, 100, false));
  ReplayBuffer replay(kObs, kAct, kOld + kNew);
  fill(replay);
  for (int i = 0; i < 1500; ++i) agent->update(replay);
  nn::Matrix obs(kObs, 1), action(kAct, 1);
  obs << 1.0f, 0.0f;
  agent->act(obs, action, true);
  return action(0, 0);
}

TEST(ActorRecent, TheActorLearnsFromTheNewestStatesOnly) {
  const float whole = action_at_old_state(0);
  const float newest = action_at_old_state(kNew);
  EXPECT_GT(whole, 0.5f) << "trained on the old states too, the actor pushes +1 there";
  EXPECT_LT(newest, whole - 0.5f) << "the newest states' -1 carries over; the old states' +1 was never taught";
}

}  // namespace
