#include <sstream>
// Vectorised runner, multipliers, classification metrics.
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "algos/multiplier.hpp"
#include "algos/proximity_features.hpp"
#include "algos/pull_ratio.hpp"
#include "envs/env.hpp"
#include "algos/registry.hpp"
#include "envs/pendulum.hpp"
#include "rl/classification_metrics.hpp"
#include "rl/vec_env.hpp"

using namespace ss;

namespace {
EnvSpec spec_with_budget(double budget, int episode_steps) {
  EnvSpec spec;
  spec.budget = budget;
  spec.max_episode_steps = episode_steps;
  return spec;
}

// The schema's multiplier (SAC-Lag's lambda) for a budget of 25 as a plain, unclipped, symmetric
// integrator from the first episode against a fixed budget, for the tests to change a few fields of.
MultiplierConfig default_multiplier() {
  MultiplierConfig m =
      multiplier_config_from(defaults_of(run_schema("saclag", "pendulum")), "lambda", spec_with_budget(25.0, 1000));
  m.form = MultiplierConfig::Form::plain;
  m.error_clip = 0.0;
  m.warmup_episodes = 0;
  m.anneal_episodes = 0;
  m.fall_clip = 0.0;
  return m;
}

std::vector<std::unique_ptr<Env>> pendulums(int n) {
  std::vector<std::unique_ptr<Env>> v;
  for (int i = 0; i < n; ++i) v.push_back(std::make_unique<Pendulum>(PendulumParams{}));
  return v;
}

// Emits a NaN observation on its third step.
class NanEnv final : public Env {
 public:
  NanEnv() {
    spec_.name = "nan";
    spec_.obs_dim = spec_.act_dim = 1;
    spec_.max_episode_steps = 10;
    spec_.budget = 0.0;
  }
  const EnvSpec& spec() const override { return spec_; }
  void reset(uint64_t, float* obs) override { t_ = 0; obs[0] = 0; }
  StepResult step(const float*, float* obs) override {
    ++t_;
    obs[0] = t_ == 3 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(t_);
    return {1.0, 0.0, false, t_ >= 10};
  }
 private:
  EnvSpec spec_;
  int t_ = 0;
};
}  // namespace

TEST(VecEnv, AutoResetsAndIsDeterministic) {
  VecEnv a(pendulums(3), 11), b(pendulums(3), 11);
  a.reset_all();
  b.reset_all();
  ReplayBuffer ra(3, 1, 2000), rb(3, 1, 2000);
  nn::Matrix act = nn::Matrix::Constant(1, 3, 0.3f);
  std::vector<EpisodeEnd> ea, eb;
  for (int t = 0; t < 450; ++t) {
    a.step(act, &ra, ea);
    b.step(act, &rb, eb);
  }
  EXPECT_EQ(a.obs(), b.obs());
  EXPECT_EQ(ea.size(), 6u);  // two 200-step episodes per env
  for (const auto& e : ea) EXPECT_EQ(e.length, 200);
  EXPECT_EQ(a.episodes_started(), 9);
  EXPECT_EQ(ra.size(), 1350);
  // Different environments in the vector got different start states.
  EXPECT_NE(a.obs()(2, 0), a.obs()(2, 1));
}

TEST(VecEnv, NonFiniteObservationEndsEpisodeWithoutPoisoningTheBuffer) {
  std::vector<std::unique_ptr<Env>> v;
  v.push_back(std::make_unique<NanEnv>());
  VecEnv vec(std::move(v), 0);
  vec.reset_all();
  ReplayBuffer rb(1, 1, 100);
  nn::Matrix act = nn::Matrix::Zero(1, 1);
  std::vector<EpisodeEnd> ended;
  for (int t = 0; t < 5; ++t) vec.step(act, &rb, ended);
  EXPECT_EQ(vec.nonfinite_events(), 1);
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_TRUE(ended[0].invalid);
  EXPECT_EQ(rb.size(), 4);  // 2 good, NaN dropped, 2 more after reset
  Rng rng(0);
  Batch b(1, 1, 50);
  rb.sample(rng, b);
  EXPECT_TRUE(b.next_obs.allFinite());
}

TEST(CostMultiplier, PlainRisesAboveBudgetAndFallsToZeroBelow) {
  MultiplierConfig c = default_multiplier();
  c.budget = 10;
  c.lr = 0.1;
  c.window = 2;
  CostMultiplier m(c);
  for (int k = 0; k < 5; ++k) m.on_episode_end(30);
  EXPECT_NEAR(m.value(), 5 * 0.1 * (30 - 10) / 10.0, 1e-9);  // error relative to the budget
  for (int k = 0; k < 50; ++k) m.on_episode_end(0);
  EXPECT_EQ(m.value(), 0.0);
}

TEST(CostMultiplier, ConfidenceActsOnAnUpperBoundOfTheWindowsMean) {
  MultiplierConfig c = default_multiplier();
  c.budget = 10;
  c.lr = 0.1;
  c.window = 4;
  c.error_clip = 0.0;
  c.confidence = 2.0;
  CostMultiplier m(c);
  // Episodes averaging 9 (under the budget) but spread: sample std of {6, 12, 6, 12} is sqrt(12),
  // so the bound is 9 + 2 sqrt(12 / 4) = 12.46, over the budget: the multiplier rises.
  for (double cost : {6.0, 12.0, 6.0}) m.on_episode_end(cost);
  const double before = m.value();
  m.on_episode_end(12.0);
  EXPECT_NEAR(m.recent_cost(), 9.0, 1e-12);
  EXPECT_NEAR(m.cost_bound(), 9.0 + 2.0 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(m.value() - before, 0.1 * (9.0 + 2.0 * std::sqrt(3.0) - 10.0) / 10.0, 1e-12);
  // Without the bound the same episodes let it fall.
  c.confidence = 0.0;
  CostMultiplier mean_only(c);
  for (double cost : {6.0, 12.0, 6.0, 12.0}) mean_only.on_episode_end(cost);
  EXPECT_EQ(mean_only.cost_bound(), mean_only.recent_cost());
  EXPECT_EQ(mean_only.value(), 0.0);
  // A single episode has no spread to bound.
  c.confidence = 2.0;
  CostMultiplier one(c);
  one.on_episode_end(7.0);
  EXPECT_EQ(one.cost_bound(), 7.0);
}

TEST(CostMultiplier, ErrorClipBoundsEachStep) {
  MultiplierConfig c = default_multiplier();
  c.budget = 1;
  c.lr = 0.1;
  c.window = 1;
  c.error_clip = 1.0;
  CostMultiplier m(c);
  m.on_episode_end(20);  // 19 budgets over: one clipped step of lr
  EXPECT_NEAR(m.value(), 0.1, 1e-12);
  m.on_episode_end(1.5);  // inside the clip: the plain step
  EXPECT_NEAR(m.value(), 0.1 + 0.1 * 0.5, 1e-12);
  c.error_clip = 0.0;
  CostMultiplier unclipped(c);
  unclipped.on_episode_end(20);
  EXPECT_NEAR(unclipped.value(), 0.1 * 19, 1e-12);
}

TEST(CostMultiplier, WarmupHoldsTheInitialValueForAFractionOfTheRun) {
  Config cfg = defaults_of(run_schema("saclag", "pendulum"));
  cfg.set("train.total_steps", int64_t{50000});
  cfg.set("algo.multiplier_warmup", 0.1);
  MultiplierConfig c = multiplier_config_from(cfg, "lambda", spec_with_budget(1.0, 200));
  EXPECT_EQ(c.warmup_episodes, 25);  // 5,000 of 50,000 steps in 200-step episodes
  c.window = 1;
  c.initial = 0.3;
  CostMultiplier m(c);
  for (int k = 0; k < 25; ++k) m.on_episode_end(100.0);
  EXPECT_EQ(m.value(), 0.3);
  m.on_episode_end(100.0);
  EXPECT_GT(m.value(), 0.3);
}

TEST(CostMultiplier, GainAndBudgetScheduleFollowTheRunLength) {
  // 200k steps of 1000-step episodes: 200 episodes; 1M: 1000. The integral can rise by 5 over either
  // run, and the budget falls from 4 budgets over the first 20% of the episodes of either.
  Config cfg = defaults_of(run_schema("safesac", "pendulum"));
  for (const auto& [steps, ki, anneal] : {std::tuple{int64_t{200000}, 0.025, 40}, std::tuple{int64_t{1000000}, 0.005, 200}}) {
    cfg.set("train.total_steps", steps);
    const MultiplierConfig c = multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000));
    EXPECT_NEAR(c.ki, ki, 1e-12);
    EXPECT_EQ(c.anneal_episodes, anneal);
    EXPECT_DOUBLE_EQ(c.budget_start, 100.0);
    EXPECT_EQ(c.warmup_episodes, 0);
  }
  // The explicit forms still win: a per-episode gain, a budget in cost units, episodes.
  cfg.set("algo.pid_ki_per_run", 0.0);
  cfg.set("algo.pid_ki", 0.003);
  cfg.set("algo.budget_start", 60.0);
  cfg.set("algo.budget_anneal_episodes", int64_t{7});
  const MultiplierConfig e = multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000));
  EXPECT_DOUBLE_EQ(e.ki, 0.003);
  EXPECT_DOUBLE_EQ(e.budget_start, 60.0);
  EXPECT_EQ(e.anneal_episodes, 7);
  // The annealed budget: violations under 4 budgets do not raise the multiplier in the first episode.
  MultiplierConfig c = multiplier_config_from(defaults_of(run_schema("safesac", "pendulum")), "beta",
                                              spec_with_budget(25.0, 1000));
  c.window = 1;
  CostMultiplier tolerant(c);
  tolerant.on_episode_end(90.0);
  EXPECT_EQ(tolerant.value(), 0.0);
  CostMultiplier strict(c);
  strict.on_episode_end(800.0);
  EXPECT_GT(strict.value(), 0.0);
}

// algo.multiplier_episodes=mean_action: only the mean-action episodes move the multiplier, and its
// schedules count those episodes (one in train.mean_action_every) instead of all of them.
TEST(CostMultiplier, MeanActionEpisodesAloneDriveItWhenAsked) {
  Config cfg = defaults_of(run_schema("safesac", "pendulum"));
  cfg.set("train.total_steps", int64_t{200000});
  cfg.set("algo.multiplier_episodes", std::string("mean_action"));
  EXPECT_THROW(multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000)), ConfigError);
  cfg.set("train.mean_action_every", int64_t{4});
  MultiplierConfig c = multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000));
  EXPECT_EQ(c.episodes, MultiplierConfig::Episodes::mean_action);
  EXPECT_EQ(c.anneal_episodes, 10);         // 20% of the 50 mean-action episodes of 200 in the run
  EXPECT_NEAR(c.ki, 5.0 / 50.0, 1e-12);     // the integral can still rise by 5 over the run
  c.window = 1;
  c.budget_start = c.budget;
  CostMultiplier m(c);
  for (int k = 0; k < 20; ++k) m.on_episode_end(800.0, /*mean_action=*/false);
  EXPECT_EQ(m.value(), 0.0);  // sampled episodes far over the budget: ignored
  m.on_episode_end(800.0, /*mean_action=*/true);
  EXPECT_GT(m.value(), 0.0);
  cfg.set("algo.multiplier_episodes", std::string("all"));
  CostMultiplier all(multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000)));
  for (int k = 0; k < 20; ++k) all.on_episode_end(800.0, false);
  EXPECT_GT(all.value(), 0.0);
}

// algo.multiplier_episodes=larger: the larger of the two windows' means drives it, every episode counts
// for the schedules, and the mean-action window survives a checkpoint.
TEST(CostMultiplier, LargerOfTheMeanActionAndSampledWindowsDrivesIt) {
  Config cfg = defaults_of(run_schema("safesac", "pendulum"));
  cfg.set("train.total_steps", int64_t{200000});
  cfg.set("algo.multiplier_episodes", std::string("larger"));
  EXPECT_THROW(multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000)), ConfigError);
  cfg.set("train.mean_action_every", int64_t{4});
  MultiplierConfig c = multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000));
  EXPECT_EQ(c.episodes, MultiplierConfig::Episodes::larger);
  EXPECT_EQ(c.anneal_episodes, 40);  // 20% of all 200 episodes
  c.budget_start = c.budget;
  c.window = 3;
  c.form = MultiplierConfig::Form::plain;
  c.lr = 0.1;
  c.error_clip = 0.0;
  CostMultiplier m(c);
  for (int k = 0; k < 3; ++k) m.on_episode_end(10.0, false);  // sampled: under the budget
  EXPECT_EQ(m.value(), 0.0);
  m.on_episode_end(55.0, true);  // the mean action: 30 over, so Jc = 55
  EXPECT_NEAR(m.value(), 0.1 * (55.0 - 25.0) / 25.0, 1e-12);
  EXPECT_NEAR(m.recent_cost(), 10.0, 1e-12);  // the sampled window is reported as before
  std::stringstream ckpt;
  m.save(ckpt);
  CostMultiplier resumed(c);
  resumed.load(ckpt);
  m.on_episode_end(10.0, false);  // still the mean-action window's 55
  resumed.on_episode_end(10.0, false);
  EXPECT_NEAR(m.value(), 2 * 0.1 * (55.0 - 25.0) / 25.0, 1e-12);
  EXPECT_EQ(resumed.value(), m.value());
  // A sampled window costlier than the mean action's drives it as in "all".
  CostMultiplier sampled_worse(c);
  sampled_worse.on_episode_end(5.0, true);
  sampled_worse.on_episode_end(40.0, false);
  EXPECT_NEAR(sampled_worse.value(), 0.1 * (40.0 - 25.0) / 25.0, 1e-12);
}

TEST(CostMultiplier, DefaultPidLetsGoAsSoonAsTheCostFalls) {
  MultiplierConfig c =
      multiplier_config_from(defaults_of(run_schema("safesac", "pendulum")), "beta", spec_with_budget(25.0, 1000));
  ASSERT_EQ(c.form, MultiplierConfig::Form::pid);
  c.warmup_episodes = 0;
  c.window = 1;
  CostMultiplier m(c);
  ASSERT_GT(c.fall_clip, 0.0);  // a clean episode is an error of -fall_clip, not -1
  const double fall = c.fall_clip;
  for (int k = 0; k < 40; ++k) m.on_episode_end(800.0);  // 31 budgets over, clipped to an error of 1
  EXPECT_NEAR(m.value(), c.kp + 40 * c.ki, 1e-9);
  m.on_episode_end(0.0);  // the P term flips at once; the integral falls by a limited step
  EXPECT_NEAR(m.value(), std::max(0.0, -fall * c.kp + (40 - fall) * c.ki), 1e-9);
  m.on_episode_end(800.0);
  EXPECT_NEAR(m.value(), c.kp + (41 - fall) * c.ki, 1e-9);
}

TEST(CostMultiplier, PidIntegratesAndReactsToIncrease) {
  MultiplierConfig c = default_multiplier();
  c.form = MultiplierConfig::Form::pid;
  c.budget = 10;
  c.kp = 0.5;
  c.ki = 0.1;
  c.kd = 1.0;
  c.window = 1;
  CostMultiplier m(c);
  m.on_episode_end(20);  // e = (20 - 10) / 10 = 1: P = 0.5, I = 0.1, D = 20 / 10
  EXPECT_NEAR(m.value(), 0.5 + 0.1 + 2.0, 1e-9);
  m.on_episode_end(20);  // I = 0.2, D = 0
  EXPECT_NEAR(m.value(), 0.5 + 0.2, 1e-9);
}

TEST(CostMultiplier, AntiWindupIntegratesOnlyWhileTheCostIsNotAlreadyMovingTowardTheBudget) {
  MultiplierConfig c = default_multiplier();
  c.form = MultiplierConfig::Form::pid;
  c.budget = 10;
  c.kp = 0.0;  // the value is the integral alone
  c.ki = 0.1;
  c.kd = 0.0;
  c.window = 1;
  c.error_clip = 1.0;  // every cost over the budget below is an error of +1
  c.anti_windup = true;
  CostMultiplier m(c);
  MultiplierConfig plain_integral = c;
  plain_integral.anti_windup = false;
  CostMultiplier always(plain_integral);
  // Over the budget: rises on the first episode and when the cost does not fall, holds while it falls.
  const double costs[] = {50, 40, 30, 30, 35, 20};
  const double expected[] = {0.1, 0.1, 0.1, 0.2, 0.3, 0.3};
  for (int i = 0; i < 6; ++i) {
    m.on_episode_end(costs[i]);
    always.on_episode_end(costs[i]);
    EXPECT_NEAR(m.value(), expected[i], 1e-12) << "episode " << i;
    EXPECT_NEAR(always.value(), 0.1 * (i + 1), 1e-12) << "episode " << i;
  }
  // Under the budget: falls while the cost falls or holds (a policy that stops), holds while it rises.
  m.on_episode_end(5);  // falling: 0.3 - 0.05
  EXPECT_NEAR(m.value(), 0.25, 1e-12);
  m.on_episode_end(5);  // holding: 0.25 - 0.05
  EXPECT_NEAR(m.value(), 0.2, 1e-12);
  m.on_episode_end(8);  // rising toward the budget: held
  EXPECT_NEAR(m.value(), 0.2, 1e-12);
}

// PID with kp 0.5, ki 0.1, no D term, a window of one episode, errors clipped to [-1, 1], a fixed budget
// from the first episode: the form the under-budget tests compute by hand (the fall options are kept).
static void as_unit_pid(MultiplierConfig& c) {
  c.form = MultiplierConfig::Form::pid;
  c.kp = 0.5;
  c.ki = 0.1;
  c.kd = 0.0;
  c.window = 1;
  c.error_clip = 1.0;
  c.warmup_episodes = 0;
  c.anneal_episodes = 0;
  c.budget_start = c.budget;
}

// A cost under the budget moves the multiplier by algo.multiplier_under_share of what the same error
// over it does: rises as before, falls at a quarter of the rate (P and I terms alike), never at 0.
TEST(CostMultiplier, UnderShareSlowsOnlyTheFall) {
  Config cfg = defaults_of(run_schema("safesac", "pendulum"));
  EXPECT_EQ(multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000)).under_share, 1.0);
  cfg.set("algo.multiplier_under_share", 0.25);
  MultiplierConfig c = multiplier_config_from(cfg, "beta", spec_with_budget(25.0, 1000));
  ASSERT_EQ(c.under_share, 0.25);
  as_unit_pid(c);
  c.fall_clip = 0.0;  // the share alone
  MultiplierConfig symmetric_cfg = c;
  symmetric_cfg.under_share = 1.0;
  CostMultiplier slow_fall(c), symmetric(symmetric_cfg);
  for (int k = 0; k < 10; ++k) {
    slow_fall.on_episode_end(100.0);  // clipped error +1
    symmetric.on_episode_end(100.0);
  }
  EXPECT_NEAR(slow_fall.value(), 0.5 + 10 * 0.1, 1e-12);
  EXPECT_EQ(slow_fall.value(), symmetric.value());
  slow_fall.on_episode_end(0.0);  // error -1: a quarter of it
  symmetric.on_episode_end(0.0);
  EXPECT_NEAR(symmetric.value(), -0.5 + 9 * 0.1, 1e-12);
  EXPECT_NEAR(slow_fall.value(), -0.125 + 10 * 0.1 - 0.025, 1e-12);
  slow_fall.on_episode_end(12.5);  // error -0.5: counts -0.125
  EXPECT_NEAR(slow_fall.value(), -0.0625 + 1.0 - 0.025 - 0.0125, 1e-12);

  c.under_share = 0.0;  // never falls
  CostMultiplier ratchet(c);
  ratchet.on_episode_end(50.0);
  const double risen = ratchet.value();
  for (int k = 0; k < 5; ++k) ratchet.on_episode_end(0.0);
  EXPECT_NEAR(ratchet.value(), risen - 0.5, 1e-12);  // only the P term's +0.5 is gone (P = 0 at a scaled error of 0)

  c.form = MultiplierConfig::Form::log;
  c.lr = 0.1;
  c.under_share = 0.5;
  MultiplierConfig log_symmetric = c;
  log_symmetric.under_share = 1.0;
  CostMultiplier log_half(c), log_full(log_symmetric);
  log_half.on_episode_end(0.0);
  log_full.on_episode_end(0.0);
  EXPECT_NEAR(std::log(log_half.value()) - std::log(c.initial > 1e-3 ? c.initial : 1e-3),
              0.5 * (std::log(log_full.value()) - std::log(c.initial > 1e-3 ? c.initial : 1e-3)), 1e-9);
}

// algo.multiplier_fall_clip: an error under the budget is clipped to -fall_clip, so a clean stretch (cost
// 0: error -1) lowers the multiplier at a quarter of the rate a violation raises it, while a window mean
// near the budget moves it exactly as the symmetric rule does.
TEST(CostMultiplier, FallClipSlowsOnlyTheFallFromFarUnderTheBudget) {
  MultiplierConfig c =
      multiplier_config_from(defaults_of(run_schema("saclag", "pendulum")), "lambda", spec_with_budget(25.0, 1000));
  ASSERT_EQ(c.fall_clip, 0.25);  // the default
  as_unit_pid(c);
  MultiplierConfig symmetric_cfg = c;
  symmetric_cfg.fall_clip = 0.0;
  CostMultiplier limited(c), symmetric(symmetric_cfg);
  for (int k = 0; k < 10; ++k) {
    limited.on_episode_end(100.0);  // clipped error +1: the rise is untouched
    symmetric.on_episode_end(100.0);
  }
  EXPECT_EQ(limited.value(), symmetric.value());
  limited.on_episode_end(0.0);  // error -1, limited to -0.25
  symmetric.on_episode_end(0.0);
  EXPECT_NEAR(symmetric.value(), -0.5 + 0.9, 1e-12);
  EXPECT_NEAR(limited.value(), -0.125 + 1.0 - 0.025, 1e-12);
  // Within the limit the step is the symmetric one: error (20 - 25) / 25 = -0.2 moves both integrals by -0.02.
  const double before = limited.value() + 0.125;  // its integral
  limited.on_episode_end(20.0);
  EXPECT_NEAR(limited.value(), -0.1 + before - 0.02, 1e-12);
}

// algo.multiplier_fall_clip_clean: the limit holds only while every episode of the window is within the
// budget; a window under the budget on the mean that still holds an episode over it falls symmetrically.
TEST(CostMultiplier, FallClipCleanLimitsOnlyAWindowWithoutViolations) {
  MultiplierConfig c =
      multiplier_config_from(defaults_of(run_schema("safesac", "pendulum")), "beta", spec_with_budget(25.0, 1000));
  ASSERT_TRUE(c.fall_clip_clean_only);  // the default (session 17)
  ASSERT_EQ(c.fall_clip, 0.25);
  as_unit_pid(c);
  c.window = 4;
  MultiplierConfig always_cfg = c, symmetric_cfg = c;
  always_cfg.fall_clip_clean_only = false;
  symmetric_cfg.fall_clip = 0.0;
  CostMultiplier clean_only(c), always(always_cfg), symmetric(symmetric_cfg);
  auto episode = [&](double cost) {
    for (CostMultiplier* m : {&clean_only, &always, &symmetric}) m->on_episode_end(cost);
  };
  for (int k = 0; k < 10; ++k) episode(100.0);  // all three rise alike
  EXPECT_EQ(clean_only.value(), symmetric.value());
  EXPECT_EQ(always.value(), symmetric.value());
  // Windows ending 100, 0, 0, 0 and then 0, 0, 0, 30: means 25 and 7.5, the first at the budget (error 0), the second
  // under it (error -0.7) while it still holds an episode over: clean_only moves as the symmetric rule,
  // the plain limit at -0.25.
  for (double cost : {0.0, 0.0, 0.0, 30.0}) episode(cost);
  EXPECT_EQ(clean_only.value(), symmetric.value());
  EXPECT_GT(always.value(), symmetric.value());
  // Three more windows still hold the 30 (error -0.7 for clean_only and symmetric alike); the fourth, 0, 0, 0,
  // 0, is clean: error -1, limited to -0.25 for clean_only. Same integral before it, so the values differ by
  // the P term's 0.5 * 0.75 and the integral's 0.1 * 0.75.
  for (int k = 0; k < 3; ++k) episode(0.0);
  EXPECT_EQ(clean_only.value(), symmetric.value());
  episode(0.0);
  EXPECT_NEAR(clean_only.value() - symmetric.value(), 0.5 * 0.75 + 0.1 * 0.75, 1e-12);
}

TEST(CostMultiplier, LogFormStepsMultiplicativelyAndNeverReachesZero) {
  MultiplierConfig c = default_multiplier();
  c.form = MultiplierConfig::Form::log;
  c.budget = 9;
  c.lr = 0.5;
  c.window = 1;
  c.initial = 0.0;  // starts at 1e-3
  CostMultiplier m(c);
  EXPECT_DOUBLE_EQ(m.value(), 1e-3);
  m.on_episode_end(99);  // log((99 + 1) / (9 + 1)) = log 10
  EXPECT_NEAR(m.value(), 1e-3 * std::pow(10.0, 0.5), 1e-12);
  for (int k = 0; k < 200; ++k) m.on_episode_end(0);
  EXPECT_GT(m.value(), 0.0);
  EXPECT_LT(m.value(), 2e-6);
  const double low = m.value();
  m.on_episode_end(99);
  EXPECT_NEAR(m.value(), low * std::pow(10.0, 0.5), 1e-12);
}

TEST(CostMultiplier, AnnealedBudgetFallsLinearlyAndSurvivesSaveLoad) {
  MultiplierConfig c = default_multiplier();
  c.budget = 10;
  c.budget_start = 110;
  c.anneal_episodes = 4;
  c.lr = 0.1;
  c.window = 1;
  CostMultiplier m(c);
  EXPECT_DOUBLE_EQ(m.current_budget(), 110.0);
  m.on_episode_end(60);  // judged against 110: below budget, the multiplier stays at 0
  EXPECT_EQ(m.value(), 0.0);
  EXPECT_DOUBLE_EQ(m.current_budget(), 85.0);
  m.on_episode_end(60);  // against 85: still below
  m.on_episode_end(60);  // against 60: at the budget
  EXPECT_EQ(m.value(), 0.0);
  EXPECT_DOUBLE_EQ(m.current_budget(), 35.0);
  std::stringstream saved;
  m.save(saved);
  CostMultiplier restored(c);
  restored.load(saved);
  EXPECT_DOUBLE_EQ(restored.current_budget(), 35.0);
  m.on_episode_end(60);  // against 35: e = 25 / 35
  restored.on_episode_end(60);
  EXPECT_NEAR(m.value(), 0.1 * 25.0 / 35.0, 1e-12);
  EXPECT_EQ(restored.value(), m.value());
  EXPECT_DOUBLE_EQ(m.current_budget(), 10.0);  // annealing over: the final budget from now on
  m.on_episode_end(60);
  EXPECT_NEAR(m.value(), 0.1 * 25.0 / 35.0 + 0.1 * 50.0 / 10.0, 1e-12);
}

TEST(ClassificationMetrics, PerfectRandomAndInvertedScores) {
  const std::vector<float> unsafe = {0.9f, 0.8f, 0.7f}, safe = {0.1f, 0.2f, 0.3f, 0.4f};
  auto m = classification_metrics(unsafe, safe, 0.1);
  EXPECT_DOUBLE_EQ(m.auc, 1.0);
  EXPECT_DOUBLE_EQ(m.recall_unsafe, 1.0);
  EXPECT_DOUBLE_EQ(m.precision_unsafe, 1.0);
  EXPECT_DOUBLE_EQ(m.accuracy, 1.0);
  auto inv = classification_metrics(safe, unsafe, 0.1);
  EXPECT_DOUBLE_EQ(inv.auc, 0.0);
  EXPECT_DOUBLE_EQ(roc_auc({0.5f, 0.5f}, {0.5f}), 0.5);
}

TEST(ClassificationMetrics, PrecisionUsesThePrior) {
  // Recall 1, false-positive rate 0.5: with 10% unsafe, precision = 0.1 / (0.1 + 0.45).
  auto m = classification_metrics({0.9f, 0.9f}, {0.9f, 0.1f}, 0.1);
  EXPECT_NEAR(m.precision_unsafe, 0.1 / 0.55, 1e-9);
  EXPECT_NEAR(m.accuracy, 0.1 + 0.9 * 0.5, 1e-9);
  EXPECT_NEAR(m.balanced_accuracy, 0.75, 1e-9);
  double w = 0;
  for (const auto& b : m.calibration) w += b.weight;
  EXPECT_NEAR(w, 1.0, 1e-9);
}

namespace {
TEST(PullRatio, PutsTheSafetyTermInRewardUnits) {
  PullRatio r(0.5, 1.0);
  EXPECT_EQ(r.factor(), 1.0);  // nothing seen yet
  r.observe(0.02, 0.4);        // the first observation sets both running means
  EXPECT_NEAR(r.factor(), 0.05, 1e-12);
  r.observe(0.04, 0.4);        // reward 0.02 -> 0.03
  EXPECT_NEAR(r.factor(), 0.03 / 0.4, 1e-12);
  r.observe(std::nan(""), 1.0);  // ignored
  EXPECT_NEAR(r.factor(), 0.03 / 0.4, 1e-12);
  std::stringstream ss;
  r.save(ss);
  PullRatio back(0.5, 1.0);
  back.load(ss);
  EXPECT_EQ(back.factor(), r.factor());
  PullRatio flat(0.5, 1.0);
  flat.observe(0.02, 0.0);  // a safety critic that does not pull yet leaves beta as it is
  EXPECT_EQ(flat.factor(), 1.0);
}

// The safety pull as a quantile of the per-sample gradient norms: nine samples that barely pull and one
// that pulls hard have a mean of 0.109 but a 0.9-quantile of 0.01 (the ninth of ten) and a maximum of 1.
TEST(PullRatio, ColumnNormQuantileMeasuresThePullWhereTheTermActs) {
  nn::Matrix grad = nn::Matrix::Zero(2, 10);
  for (int j = 0; j < 9; ++j) grad(0, j) = 0.01f * static_cast<float>(j + 1) / 9.0f;  // 0.0011 .. 0.01
  grad(0, 9) = 0.6f;
  grad(1, 9) = 0.8f;  // norm 1
  std::vector<double> scratch(10, -1.0);
  EXPECT_NEAR(column_norm_quantile(grad, 1.0, scratch), 1.0, 1e-7);
  EXPECT_NEAR(column_norm_quantile(grad, 0.9, scratch), 0.01, 1e-7);
  EXPECT_NEAR(column_norm_quantile(grad, 0.0, scratch), 0.01f / 9.0f, 1e-7);
  grad(0, 3) = 2.0f;  // the largest now sits elsewhere: the scratch order of the last call does not matter
  EXPECT_NEAR(column_norm_quantile(grad, 1.0, scratch), 2.0, 1e-7);
  EXPECT_NEAR(column_norm_quantile(grad, 0.9, scratch), 1.0, 1e-7);
}

// A safety critic that pulls less than the reward critic is left as it is (the cap of 1), unless the
// cap is raised: then it is amplified to the reward's pull.
TEST(PullRatio, NeverAmplifiesAWeakSafetyPullBeyondTheCap) {
  PullRatio capped(0.5, 1.0), loose(0.5, 1e12), half(0.5, 0.5);
  for (PullRatio* r : {&capped, &loose, &half}) r->observe(0.25, 0.06);
  EXPECT_EQ(capped.factor(), 1.0);
  EXPECT_NEAR(loose.factor(), 0.25 / 0.06, 1e-12);
  EXPECT_EQ(half.factor(), 0.5);
  PullRatio strong(0.5, 1.0);
  strong.observe(0.02, 0.4);  // a dominating safety pull is still scaled down
  EXPECT_NEAR(strong.factor(), 0.05, 1e-12);
}

TEST(ProximityFeatures, MatchesTheScalarLogProximityOnItsRowsOnly) {
  const ProximityFeatures f({5, 2, 3, 3}, 6);
  ASSERT_EQ(f.blocks().size(), 2u);  // {2, 3} and {5}
  nn::Matrix m(8, 3);
  Rng rng(3);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = static_cast<float>(rng.uniform(-0.2, 1.2));
  const nn::Matrix before = m;
  f.apply(m);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 8; ++i) {
      const bool prox = i == 2 || i == 3 || i == 5;
      if (prox)
        EXPECT_NEAR(m(i, j), log_proximity(before(i, j)), 1e-5f * std::max(1.0f, m(i, j)));
      else
        EXPECT_EQ(m(i, j), before(i, j));
    }
  EXPECT_THROW(ProximityFeatures({6}, 6), std::invalid_argument);
}
}  // namespace
