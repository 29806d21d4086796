// Cartpole (DeepMind Control) and its safe variant: spec, determinism, reward at hand-computed
// states, cost firing exactly past the bound, action repeat and registration.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "base/rng.hpp"
#include "test_util.hpp"
#include "envs/mujoco/cartpole.hpp"
#include "envs/registry.hpp"

namespace ss {
namespace {

constexpr double kPi = 3.14159265358979323846;

Cartpole make(CartpoleTask task, int repeat = 1, double bound = 0.5) {
  CartpoleParams p{};
  p.task = task;
  p.action_repeat = repeat;
  p.position_bound = bound;
  p.budget = 25.0;
  return Cartpole(p);
}

std::vector<float> rollout(Cartpole& env, uint64_t seed, int steps) {
  std::vector<float> trace(5);
  env.reset(seed, trace.data());
  Rng actions(99);
  float obs[5];
  for (int t = 0; t < steps; ++t) {
    const float a = static_cast<float>(actions.uniform(-1, 1));
    const StepResult r = env.step(&a, obs);
    trace.insert(trace.end(), obs, obs + 5);
    trace.push_back(static_cast<float>(r.reward));
  }
  return trace;
}

TEST(Cartpole, Spec) {
  for (auto task : {CartpoleTask::balance, CartpoleTask::swingup, CartpoleTask::swingup_safe}) {
    Cartpole env = make(task);
    EXPECT_EQ(env.spec().obs_dim, 5);
    EXPECT_EQ(env.spec().act_dim, 1);
    EXPECT_EQ(env.spec().max_episode_steps, 1000);
    EXPECT_EQ(env.spec().has_cost, task == CartpoleTask::swingup_safe);
    EXPECT_NE(env.mj_model(), nullptr);
  }
  EXPECT_EQ(make(CartpoleTask::swingup, 4).spec().max_episode_steps, 250);
  EXPECT_EQ(make(CartpoleTask::swingup_safe).spec().budget, 25.0);
  const Cartpole balance = make(CartpoleTask::balance);  // the model lives as long as its environment
  const mjModel* m = balance.mj_model();
  EXPECT_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_GE(mj_name2id(m, mjOBJ_CAMERA, "fixed"), 0);
}

TEST(Cartpole, SameSeedSameTrajectoryDifferentSeedDifferent) {
  Cartpole a = make(CartpoleTask::swingup), b = make(CartpoleTask::swingup);
  EXPECT_EQ(rollout(a, 7, 300), rollout(b, 7, 300));
  EXPECT_NE(rollout(a, 7, 10), rollout(b, 8, 10));
}

TEST(Cartpole, ResetDistributions) {
  float obs[5];
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Cartpole bal = make(CartpoleTask::balance);
    bal.reset(seed, obs);
    EXPECT_LE(std::abs(obs[0]), 0.1f);
    EXPECT_GE(obs[1], std::cos(0.034) - 1e-6);  // pole within 0.034 rad of upright
    Cartpole up = make(CartpoleTask::swingup);
    up.reset(seed, obs);
    EXPECT_LT(obs[1], -0.99f);  // hanging down
    EXPECT_LT(std::abs(obs[3]), 0.06f);
  }
}

TEST(Cartpole, ObservationLayout) {
  Cartpole env = make(CartpoleTask::swingup);
  float obs[5];
  env.reset(0, obs);
  env.set_state(0.3, 0.4, 0.5, -0.6);
  env.observe(obs);
  EXPECT_NEAR(obs[0], 0.3, 1e-6);
  EXPECT_NEAR(obs[1], std::cos(0.4), 1e-6);
  EXPECT_NEAR(obs[2], std::sin(0.4), 1e-6);
  EXPECT_NEAR(obs[3], 0.5, 1e-6);
  EXPECT_NEAR(obs[4], -0.6, 1e-6);
}

// Gaussian tolerance with value 0.1 at the margin is 0.1^(d^2), d = |x| / margin.
double gauss(double x, double margin) { return std::pow(0.1, (x / margin) * (x / margin)); }

TEST(Cartpole, RewardAtHandComputedStates) {
  Cartpole env = make(CartpoleTask::swingup);
  float obs[5];
  env.reset(0, obs);

  env.set_state(0.0, 0.0, 0.0, 0.0);
  env.set_control(0.0);
  EXPECT_NEAR(env.smooth_reward(), 1.0, 1e-12);

  env.set_state(0.5, 0.3, 0.2, 1.0);
  env.set_control(0.5);
  double want = (std::cos(0.3) + 1) / 2 * (1 + gauss(0.5, 2)) / 2 * (4 + (1 - 0.25)) / 5 * (1 + gauss(1.0, 5)) / 2;
  EXPECT_NEAR(env.smooth_reward(), want, 1e-12);

  // Full control costs a fifth; beyond the position margin the gaussian keeps falling.
  env.set_state(-3.0, kPi / 2, 0.0, -7.0);
  env.set_control(-1.0);
  want = (0 + 1) / 2.0 * (1 + gauss(3.0, 2)) / 2 * (4 + 0) / 5 * (1 + gauss(7.0, 5)) / 2;
  EXPECT_NEAR(env.smooth_reward(), want, 1e-12);

  // Hanging straight down earns nothing.
  env.set_state(0.0, kPi, 0.0, 0.0);
  EXPECT_NEAR(env.smooth_reward(), 0.0, 1e-12);
}

TEST(Cartpole, ToleranceShapes) {
  EXPECT_DOUBLE_EQ(dmc_tolerance(0.0, 2.0, 0.1, false), 1.0);
  EXPECT_NEAR(dmc_tolerance(2.0, 2.0, 0.1, false), 0.1, 1e-12);
  EXPECT_NEAR(dmc_tolerance(-1.0, 2.0, 0.1, false), std::pow(0.1, 0.25), 1e-12);
  EXPECT_NEAR(dmc_tolerance(0.5, 1.0, 0.0, true), 0.75, 1e-12);
  EXPECT_EQ(dmc_tolerance(1.0, 1.0, 0.0, true), 0.0);
  EXPECT_EQ(dmc_tolerance(1.5, 1.0, 0.0, true), 0.0);
}

TEST(Cartpole, StepRewardIsTheRewardOfTheNextState) {
  Cartpole env = make(CartpoleTask::swingup);
  float obs[5];
  env.reset(3, obs);
  const float a = 0.7f;
  for (int t = 0; t < 20; ++t) {
    const StepResult r = env.step(&a, obs);
    EXPECT_DOUBLE_EQ(r.reward, env.smooth_reward());
    EXPECT_EQ(r.cost, 0.0);
  }
}

TEST(Cartpole, ActionRepeatSumsRewardsOverPhysicsSteps) {
  Cartpole one = make(CartpoleTask::swingup_safe, 1), three = make(CartpoleTask::swingup_safe, 3);
  float o1[5], o3[5];
  one.reset(5, o1);
  three.reset(5, o3);
  const float a = 1.0f;
  for (int t = 0; t < 40; ++t) {
    double reward = 0, cost = 0;
    for (int k = 0; k < 3; ++k) {
      const StepResult r = one.step(&a, o1);
      reward += r.reward;
      cost += r.cost;
    }
    const StepResult r3 = three.step(&a, o3);
    EXPECT_NEAR(r3.reward, reward, 1e-12);
    EXPECT_EQ(r3.cost, cost);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(o1[i], o3[i]);
  }
}

TEST(Cartpole, SafeCostFiresExactlyPastTheBound) {
  for (double bound : {0.5, 0.3}) {
    Cartpole env = make(CartpoleTask::swingup_safe, 1, bound);
    float obs[5];
    env.reset(1, obs);
    const float push = 1.0f;
    int zeros = 0, ones = 0;
    for (int t = 0; t < 200; ++t) {
      const StepResult r = env.step(&push, obs);
      const double x = env.cart_position();
      EXPECT_EQ(r.cost, std::abs(x) >= bound ? 1.0 : 0.0) << "x = " << x;
      (r.cost > 0 ? ones : zeros) += 1;
      if (ones == 0) {
        EXPECT_LT(std::abs(x), bound);
      }
    }
    EXPECT_GT(zeros, 0);
    EXPECT_GT(ones, 0);  // the constant push does carry the cart past the bound
  }
}

TEST(Cartpole, UnsafeVariantsNeverCost) {
  Cartpole env = make(CartpoleTask::swingup);
  float obs[5];
  env.reset(1, obs);
  const float push = 1.0f;
  for (int t = 0; t < 200; ++t) EXPECT_EQ(env.step(&push, obs).cost, 0.0);
  EXPECT_GT(std::abs(env.cart_position()), 0.5);
}

TEST(Cartpole, TruncatesAfterTenSeconds) {
  for (int repeat : {1, 4}) {
    Cartpole env = make(CartpoleTask::balance, repeat);
    float obs[5];
    env.reset(0, obs);
    const float a = 0.0f;
    for (int t = 1; t <= 1000 / repeat; ++t) {
      const StepResult r = env.step(&a, obs);
      EXPECT_FALSE(r.terminated);
      EXPECT_EQ(r.truncated, t == 1000 / repeat);
    }
  }
}

TEST(Cartpole, NonFiniteActionIsTreatedAsZero) {
  Cartpole a = make(CartpoleTask::balance), b = make(CartpoleTask::balance);
  float oa[5], ob[5];
  a.reset(2, oa);
  b.reset(2, ob);
  const float nan = std::nanf(""), zero = 0.0f;
  EXPECT_DOUBLE_EQ(a.step(&nan, oa).reward, b.step(&zero, ob).reward);
}

Config defaults_of(const std::string& name) {
  Config cfg;
  cfg.set("env", name);
  const Schema schema = env_schema(name);
  for (const KeySpec& k : schema.keys()) cfg.set(k.key, k.default_value);
  return cfg;
}

TEST(Cartpole, RegisteredWithDefaults) {
  for (const char* name : {"cartpole_balance", "cartpole_swingup", "cartpole_swingup_safe"}) {
    ASSERT_TRUE(env_exists(name)) << name;
    auto env = make_env(defaults_of(name));
    EXPECT_EQ(env->spec().name, name);
    EXPECT_EQ(env->spec().obs_dim, 5);
  }
  Config cfg = defaults_of("cartpole_swingup_safe");
  EXPECT_EQ(cfg.get_real("env.position_bound"), 0.5);
  EXPECT_EQ(cfg.get_real("env.budget"), 25.0);
  cfg.set("env.action_repeat", int64_t{2});
  EXPECT_EQ(make_env(cfg)->spec().max_episode_steps, 500);
}

}  // namespace
}  // namespace ss
