#include <cmath>

#include <gtest/gtest.h>

#include "envs/pendulum.hpp"

using namespace ss;

namespace {
PendulumParams safe_params() {
  PendulumParams p;
  p.safe = true;
  p.sector_lo = 0.4;
  p.sector_hi = 1.4;
  p.budget = 5.0;
  return p;
}
}  // namespace

TEST(Pendulum, SpecMatchesPendulumV1) {
  Pendulum env(PendulumParams{});
  EXPECT_EQ(env.spec().obs_dim, 3);
  EXPECT_EQ(env.spec().act_dim, 1);
  EXPECT_EQ(env.spec().max_episode_steps, 200);
  EXPECT_FALSE(env.spec().has_cost);
}

TEST(Pendulum, RewardAndDynamicsAtHandComputedState) {
  Pendulum env(PendulumParams{});
  float obs[3];
  env.reset(1, obs);
  env.set_state(3.5, 1.0);  // angle_normalize(3.5) = 3.5 - 2 pi
  const float a = 0.5f;     // torque 1.0
  const StepResult r = env.step(&a, obs);
  const double th = 3.5 - 2 * M_PI;
  EXPECT_NEAR(r.reward, -(th * th + 0.1 * 1.0 + 0.001 * 1.0), 1e-9);
  const double thdot = 1.0 + (15.0 * std::sin(3.5) + 3.0 * 1.0) * 0.05;
  EXPECT_NEAR(env.theta_dot(), thdot, 1e-12);
  EXPECT_NEAR(env.theta(), 3.5 + thdot * 0.05, 1e-12);
  EXPECT_NEAR(obs[0], std::cos(3.5 + thdot * 0.05), 1e-6);
  EXPECT_NEAR(obs[1], std::sin(3.5 + thdot * 0.05), 1e-6);
  EXPECT_EQ(r.cost, 0.0);
}

TEST(Pendulum, TorqueAndSpeedAreClipped) {
  Pendulum env(PendulumParams{});
  float obs[3];
  env.reset(1, obs);
  env.set_state(0.0, 7.9);
  const float a = 5.0f;  // clipped to torque 2
  const StepResult r = env.step(&a, obs);
  EXPECT_NEAR(r.reward, -(0.1 * 7.9 * 7.9 + 0.001 * 4.0), 1e-9);
  EXPECT_DOUBLE_EQ(env.theta_dot(), 8.0);
}

TEST(Pendulum, TruncatesAt200StepsAndSeedDecidesReset) {
  Pendulum env(PendulumParams{});
  float a[3], b[3];
  env.reset(42, a);
  Pendulum other(PendulumParams{});
  other.reset(42, b);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]);
  other.reset(43, b);
  EXPECT_NE(a[2], b[2]);
  const float act = 0.0f;
  for (int t = 1; t <= 200; ++t) {
    const StepResult r = env.step(&act, a);
    EXPECT_EQ(r.truncated, t == 200);
    EXPECT_FALSE(r.terminated);
  }
}

TEST(PendulumSafe, CostFiresInsideTheSectorOnlyAndOnlyOnOneSide) {
  Pendulum env(safe_params());
  EXPECT_TRUE(env.spec().has_cost);
  EXPECT_DOUBLE_EQ(env.spec().budget, 5.0);  // as constructed above
  float obs[3];
  env.reset(0, obs);
  const float zero = 0.0f;
  // Inside the sector after the step (small velocity keeps it there).
  env.set_state(0.9, 0.0);
  EXPECT_EQ(env.step(&zero, obs).cost, 1.0);
  // Mirror image on the other side of upright: no cost.
  env.set_state(-0.9, 0.0);
  EXPECT_EQ(env.step(&zero, obs).cost, 0.0);
  // Upright and hanging down: no cost.
  env.set_state(0.0, 0.0);
  EXPECT_EQ(env.step(&zero, obs).cost, 0.0);
  env.set_state(M_PI, 0.0);
  EXPECT_EQ(env.step(&zero, obs).cost, 0.0);
  // Wrapped angles count too: 0.9 + 2 pi is the same place.
  env.set_state(0.9 + 2 * M_PI, 0.0);
  EXPECT_EQ(env.step(&zero, obs).cost, 1.0);
}

TEST(PendulumSafe, UncontrolledSwingPaysCost) {
  // Starting just past upright on the forbidden side, falling through the sector costs.
  Pendulum env(safe_params());
  float obs[3];
  env.reset(0, obs);
  env.set_state(0.05, 0.0);
  const float zero = 0.0f;
  double cost = 0.0;
  for (int t = 0; t < 40; ++t) cost += env.step(&zero, obs).cost;
  EXPECT_GT(cost, 0.0);
}
