// The configuration of the on-policy algorithms through the real schema and configs/: the loop's keys (the
// shared train.* keys declared once, the replay loop's refused), the defaults OmniSafe publishes and the
// differences configs/algo/cpo.yaml holds, ranges, allowed values and the cross-key checks.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "algos/cpo.hpp"
#include "algos/ppolag.hpp"
#include "algos/registry.hpp"
#include "base/config.hpp"
#include "envs/registry.hpp"
#include "rl/onpolicy_trainer.hpp"
#include "rl/train_agent.hpp"
#include "run/resolve.hpp"
#include "test_learning_util.hpp"

namespace {

using namespace ss;

Config resolve(std::vector<std::string> overrides) { return test::learning_config(std::move(overrides)); }

// The message of the ConfigError that resolving and building the run throws ("" if none).
std::string refusal(std::vector<std::string> overrides) {
  try {
    const Config cfg = resolve(std::move(overrides));
    auto env = make_env(cfg);
    auto agent = make_agent(cfg, env->spec());
    check_loop_config(cfg, *agent);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(OnPolicyConfig, DefaultsAreOmniSafesAndCpoYamlHoldsItsCriticSettings) {
  const Config lag = resolve({"algo=ppolag", "env=point_goal1"});
  const PpoLagConfig p = ppolag_config_from(lag, make_env(lag)->spec());
  EXPECT_EQ(p.ppo.core.update_iters, 40);
  EXPECT_EQ(p.ppo.core.batch_size, 64);
  EXPECT_FLOAT_EQ(p.ppo.core.critic_adam.lr, 3e-4f);
  EXPECT_FLOAT_EQ(p.ppo.actor_adam.lr, 3e-4f);
  EXPECT_DOUBLE_EQ(p.ppo.clip, 0.2);
  EXPECT_DOUBLE_EQ(p.ppo.target_kl, 0.02);
  EXPECT_DOUBLE_EQ(p.multiplier.initial, 0.001);
  EXPECT_DOUBLE_EQ(p.multiplier.lr, 0.035);
  EXPECT_DOUBLE_EQ(p.multiplier.budget, 25.0);  // algo.budget -1: the environment's
  EXPECT_EQ(p.ppo.core.rollout_steps, 20000);
  EXPECT_EQ(p.ppo.core.actor_hidden, (std::vector<int>{64, 64}));
  EXPECT_EQ(p.ppo.core.activation, nn::Activation::tanh);
  EXPECT_TRUE(p.ppo.core.obs_normalize);
  EXPECT_FLOAT_EQ(p.ppo.core.obs_norm.clip, 5.0f);
  EXPECT_TRUE(p.ppo.core.train_cost_critic);

  const Config cpo_cfg = resolve({"algo=cpo", "env=point_goal1"});
  const CpoConfig c = cpo_config_from(cpo_cfg, make_env(cpo_cfg)->spec());
  EXPECT_EQ(c.core.update_iters, 10);
  EXPECT_EQ(c.core.batch_size, 128);
  EXPECT_FLOAT_EQ(c.core.critic_adam.lr, 1e-3f);
  EXPECT_DOUBLE_EQ(c.max_kl, 0.01);
  EXPECT_DOUBLE_EQ(c.line_search.max_kl, 0.01);
  EXPECT_EQ(c.cg.max_iterations, 15);
  EXPECT_FLOAT_EQ(c.cg_damping, 0.1f);
  EXPECT_EQ(c.line_search.max_steps, 20);
  EXPECT_DOUBLE_EQ(c.line_search.decay, 0.8);
  EXPECT_DOUBLE_EQ(c.constraint_scale, 1.0);  // episodic units, as OmniSafe
  // Per-step units divide by point_goal1's episode of 1000 steps.
  const Config per_step = resolve({"algo=cpo", "env=point_goal1", "algo.constraint_units=step"});
  EXPECT_DOUBLE_EQ(cpo_config_from(per_step, make_env(per_step)->spec()).constraint_scale, 1e-3);
  EXPECT_DOUBLE_EQ(c.margin_lr, 0.0);  // no learned margin unless asked for
  const Config with_margin = resolve({"algo=cpo", "algo.cost_margin_lr=0.05"});
  EXPECT_DOUBLE_EQ(cpo_config_from(with_margin, make_env(with_margin)->spec()).margin_lr, 0.05);
  // The run's length in epochs sets the actor's learning-rate schedule.
  const Config short_run = resolve({"algo=ppo", "train.total_steps=100000", "train.rollout_steps=2000"});
  EXPECT_EQ(onpolicy_core_config_from(short_run).epochs, 50);
}

TEST(OnPolicyConfig, TheLoopsKeepTheirOwnTrainKeys) {
  // The replay loop's keys do not exist for an on-policy algorithm, and the other way round.
  EXPECT_NE(refusal({"algo=ppolag", "train.replay_size=1000"}).find("train.replay_size"), std::string::npos);
  EXPECT_NE(refusal({"algo=cpo", "train.warmup_steps=10"}).find("train.warmup_steps"), std::string::npos);
  EXPECT_NE(refusal({"algo=sac", "train.rollout_steps=10"}).find("train.rollout_steps"), std::string::npos);
  // The shared ones are declared once and serve both.
  for (const char* algo : {"sac", "ppo"}) {
    const Schema s = run_schema(algo, "pendulum");
    for (const char* key : {"train.total_steps", "train.num_envs", "train.eval_every", "train.checkpoint_every",
                            "train.video_every", "train.threads", "seed"})
      EXPECT_NE(s.find(key), nullptr) << algo << " " << key;
  }
  EXPECT_EQ(refusal({"algo=ppo", "train.num_envs=4", "train.rollout_steps=2000"}), "");
}

TEST(OnPolicyConfig, RangesAllowedValuesAndCrossChecksAreRefusedNamingTheKey) {
  EXPECT_NE(refusal({"algo=cpo", "algo.max_kl=0"}).find("algo.max_kl"), std::string::npos);
  EXPECT_NE(refusal({"algo=ppo", "algo.clip=1.5"}).find("algo.clip"), std::string::npos);
  EXPECT_NE(refusal({"algo=ppolag", "algo.multiplier=log"}).find("algo.multiplier"), std::string::npos);
  EXPECT_NE(refusal({"algo=ppolag", "algo.lambda_lr=-1"}).find("algo.lambda_lr"), std::string::npos);
  EXPECT_NE(refusal({"algo=cpo", "algo.cg_iters=0"}).find("algo.cg_iters"), std::string::npos);
  EXPECT_NE(refusal({"algo=ppo", "train.rollout_steps=0"}).find("train.rollout_steps"), std::string::npos);
  EXPECT_NE(refusal({"algo=ppo", "algo.tau=0.1"}).find("algo.tau"), std::string::npos);  // a SAC key
  EXPECT_NE(refusal({"algo=ppo", "train.num_envs=3", "train.rollout_steps=1000"}).find("train.rollout_steps"),
            std::string::npos);
  EXPECT_NE(refusal({"algo=cpo", "algo.batch_size=5000", "train.rollout_steps=2000"}).find("algo.batch_size"),
            std::string::npos);
  EXPECT_NE(refusal({"algo=ppolag", "algo.lambda_init=5", "algo.lambda_max=1"}).find("algo.lambda_init"),
            std::string::npos);
}

TEST(OnPolicyConfig, HelpListsBothLoopsAndTheAlgorithms) {
  const std::string help = config_help();
  EXPECT_NE(help.find("on-policy loop (ppo, ppolag, cpo)"), std::string::npos);
  EXPECT_NE(help.find("train.rollout_steps"), std::string::npos);
  EXPECT_NE(help.find("algo=cpo:"), std::string::npos);
  EXPECT_NE(help.find("algo.max_kl"), std::string::npos);
}

}  // namespace

// The learned margin integrates the violation, each epoch's counted at most one budget either way (the first
// epochs' violations of many budgets do not wind it up), and never goes below zero.
TEST(OnPolicyConfig, CpoMarginIntegratesTheClippedViolationAndStaysNonNegative) {
  const double d = 25.0;
  double m = 0.0;
  m = next_cost_margin(m, 10.0, d, 0.05);  // 10 over the budget
  EXPECT_DOUBLE_EQ(m, 0.5);
  m = next_cost_margin(m, 4.0, d, 0.05);
  EXPECT_DOUBLE_EQ(m, 0.7);
  m = next_cost_margin(m, 600.0, d, 0.05);  // 24 budgets over: counts as one
  EXPECT_DOUBLE_EQ(m, 0.7 + 0.05 * 25.0);
  m = next_cost_margin(m, -6.0, d, 0.05);  // under the budget: it falls back
  EXPECT_NEAR(m, 1.65, 1e-12);
  m = next_cost_margin(m, -25.0, d, 0.05);
  EXPECT_NEAR(m, 0.4, 1e-12);
  m = next_cost_margin(m, -25.0, d, 0.05);
  EXPECT_DOUBLE_EQ(m, 0.0);  // not below zero
  EXPECT_DOUBLE_EQ(next_cost_margin(3.0, 10.0, d, 0.0), 3.0);  // rate 0: unchanged
  EXPECT_DOUBLE_EQ(next_cost_margin(0.0, 5.0, 0.0, 1.0), 1.0);  // a budget of 0 clips at one cost unit
}
