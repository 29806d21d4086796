// algo.safety_hinge: SafeSAC's safety term (SAC-Lag's cost term) acts only on actions whose predicted
// discounted log P(safe) is below (cost above) the budget's share in Q units, and not at all elsewhere.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "envs/env.hpp"
#include "nn/tensor.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"
#include "synthetic_world.hpp"
#include "test_learning_util.hpp"

namespace {

using namespace ss;

constexpr int kObs = 4, kAct = 2, kSteps = 1000;



struct Trained {
  std::unique_ptr<Agent> agent;
  MetricsRow metrics;
  nn::Matrix mean_action;  // the deterministic action on a fixed set of observations
};

// An agent after `updates` updates on the same data and seed: SafeSAC with a fixed beta, or SAC-Lag
// with lambda held at `beta` (a plain multiplier that does not move).
Trained train(double beta, const std::string& hinge, int updates = 60, const std::string& algo = "safesac") {
  std::vector<std::string> o = {"algo=" + algo, "env=pendulum", "seed=2", "algo.actor_hidden=[32,32]",
                                "algo.critic_hidden=[32,32]", "algo.batch_size=64", "algo.budget_start_ratio=1"};
  if (algo == "safesac") {
    for (const std::string kv : {"algo.safety_model=exp_cost", "algo.beta_mode=fixed"}) o.push_back(kv);
    o.push_back("algo.beta=" + std::to_string(beta));
  } else {
    for (const std::string kv : {"algo.multiplier=plain", "algo.lambda_lr=0"}) o.push_back(kv);
    o.push_back("algo.lambda_init=" + std::to_string(beta));
  }
  if (!hinge.empty()) o.push_back("algo.safety_hinge=" + hinge);
  Trained t;
  t.agent = make_agent(test::learning_config(o), test::synthetic_spec(kObs, kAct, kSteps, true));
  ReplayBuffer replay(kObs, kAct, 4000);
  test::fill_random_transitions(replay, 4000, 0.2, 5);
  for (int i = 0; i < updates; ++i) t.agent->update(replay);
  t.agent->write_metrics(t.metrics, replay);
  nn::Matrix obs(kObs, 16);
  Rng rng(9);
  for (Eigen::Index j = 0; j < obs.cols(); ++j)
    for (int i = 0; i < kObs; ++i) obs(i, j) = static_cast<float>(rng.normal());
  t.mean_action.resize(kAct, obs.cols());
  t.agent->act(obs, t.mean_action, true);
  return t;
}

TEST(SafetyHinge, BelowEveryPredictionItLeavesTheActorAsWithoutTheSafetyTerm) {
  const Trained none = train(0.0, "");
  const Trained unhinged = train(1.0, "");
  const Trained far = train(1.0, "1e6");  // threshold -5e5: no action is predicted that unsafe
  ASSERT_GT(none.mean_action.cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_GT((unhinged.mean_action - none.mean_action).cwiseAbs().maxCoeff(), 1e-4f)
      << "the safety term should move the actor when it acts everywhere";
  EXPECT_EQ((far.mean_action - none.mean_action).cwiseAbs().maxCoeff(), 0.0f)
      << "a hinge below every prediction must switch the safety term off";
  EXPECT_EQ(far.metrics.get("actor/hinge_active"), 0.0);
}

TEST(SafetyHinge, ActsOnTheActionsPredictedUnsafeEnoughOnly) {
  // A hinge just below zero acts on nearly every action (the critics learn negative log P everywhere);
  // the default budget's hinge acts on a part of them.
  const Trained tight = train(1.0, "1e-6");
  const Trained unhinged = train(1.0, "");
  const double tight_share = tight.metrics.get("actor/hinge_active");
  EXPECT_GT(tight_share, 0.5);
  EXPECT_LE(tight_share, 1.0);
  EXPECT_GT((tight.mean_action - train(0.0, "").mean_action).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_TRUE(std::isnan(unhinged.metrics.get("actor/hinge_active"))) << "reported only when the hinge is on";
}

TEST(SafetyHingeThreshold, IsTheBudgetsShareInQUnits) {
  // k = 2, kappa 1, budget 25 in 1000 steps, gamma_s 0.95: -2 * 0.025 * (1 - 0.95^1000) / 0.05.
  const Trained t = train(1.0, "2", 1);
  EXPECT_NEAR(t.metrics.get("actor/hinge_threshold"), -2.0 * 0.025 * (1.0 - std::pow(0.95, 1000)) / 0.05, 1e-12);
}

TEST(SafetyHinge, SacLagsCostTermActsAboveItOnly) {
  // Above every prediction the cost term is off, wherever the hinge is; just above zero it acts on the
  // costly actions (a fifth of the transitions cost 1) and moves the actor.
  const Trained far = train(1.0, "1e5", 60, "saclag");
  const Trained farther = train(1.0, "1e6", 60, "saclag");
  const Trained tight = train(1.0, "1e-6", 60, "saclag");
  EXPECT_EQ((far.mean_action - farther.mean_action).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ(far.metrics.get("actor/hinge_active"), 0.0);
  EXPECT_GT(tight.metrics.get("actor/hinge_active"), 0.5);
  EXPECT_GT((tight.mean_action - far.mean_action).cwiseAbs().maxCoeff(), 1e-4f);
  // k = 1, budget 25 in 1000 steps, cost discount 0.95: the threshold is positive, in cost units.
  EXPECT_NEAR(train(1.0, "1", 1, "saclag").metrics.get("actor/hinge_threshold"),
              0.025 * (1.0 - std::pow(0.95, 1000)) / 0.05, 1e-12);
}

}  // namespace
