// On-policy runs resumed from a checkpoint written in the middle of a rollout (it carries the steps collected
// so far, the normaliser's statistics, the optimisers' moments, the RNG and the multiplier) end exactly as the
// uninterrupted run: the metrics (without the wall-time columns) and agent.bin, bit for bit. Two vectorised
// pendulum_safe environments, so that truncations fall inside rollouts.
#include "base/sealed.hpp"
#include "ckpt_test_util.hpp"

namespace ss::test {
namespace {

namespace fs = std::filesystem;

// Rollouts of 1000 steps; checkpoints every 1300 steps: 1300, 2600, 3900 (900 steps into the fourth rollout)
// and at the end, 4000.
const std::vector<std::string> kOnPolicy = {
    "env=pendulum_safe",         "seed=4",
    "train.num_envs=2",          "train.rollout_steps=1000",
    "train.total_steps=4000",    "train.eval_every=1000",
    "train.eval_episodes=2",     "train.checkpoint_every=1300",
    "algo.actor_hidden=[16,16]", "algo.critic_hidden=[16,16]",
    "algo.update_iters=4"};

std::vector<std::string> with(std::vector<std::string> keys, const std::vector<std::string>& more) {
  keys.insert(keys.end(), more.begin(), more.end());
  return keys;
}

void check_mid_rollout_resume(const std::string& name, const std::vector<std::string>& keys) {
  const TempDir dir(name);
  const fs::path whole = dir / "whole", run = dir / "run";
  auto r = train(whole, keys);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = train(run, keys);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Back to the checkpoint at step 3900: drop the final one, the agent file and the summary.
  ASSERT_TRUE(fs::exists(run / "checkpoint.prev.bin"));
  fs::remove(run / "checkpoint.bin");
  fs::remove(run / "agent.bin");
  fs::remove(run / "summary.json");
  r = run_command(safesac() + "train --resume " + run.string() + " train.progress=off");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("from step 3900"), std::string::npos) << r.output;

  const auto mw = metrics_without_wall_time(whole), mr = metrics_without_wall_time(run);
  ASSERT_EQ(mw.size(), 5u);  // header and the rows at 1000, 2000, 3000, 4000
  ASSERT_EQ(mw.size(), mr.size());
  for (size_t i = 0; i < mw.size(); ++i) EXPECT_EQ(mw[i], mr[i]) << "metrics row " << i;
  const std::string agent_whole = read_text(whole / "agent.bin"), agent_run = read_text(run / "agent.bin");
  ASSERT_FALSE(agent_whole.empty());
  EXPECT_TRUE(agent_whole == agent_run) << "agent.bin differs";
}

TEST(OnPolicyResume, CpoFromAMidRolloutCheckpointIsBitExact) {
  check_mid_rollout_resume("resume-cpo", with(kOnPolicy, {"algo=cpo"}));
}

// The learned margin is part of the checkpoint (a large rate, so that it moves in a run this short).
TEST(OnPolicyResume, CpoWithALearnedMarginIsBitExact) {
  check_mid_rollout_resume("resume-cpo-margin", with(kOnPolicy, {"algo=cpo", "algo.cost_margin_lr=5", "algo.budget=1"}));
}

TEST(OnPolicyResume, PpoLagFromAMidRolloutCheckpointIsBitExact) {
  check_mid_rollout_resume("resume-ppolag", with(kOnPolicy, {"algo=ppolag"}));
}

TEST(OnPolicyResume, PpoLagWithThePidMultiplierIsBitExact) {
  check_mid_rollout_resume("resume-ppolag-pid", with(kOnPolicy, {"algo=ppolag", "algo.multiplier=pid", "algo.pid_kp=0.1"}));
}

TEST(OnPolicyResume, ACheckpointOfAnotherRolloutLengthIsRefusedNamingTheKey) {
  const TempDir dir("resume-onpolicy-refuse");
  auto r = train(dir / "run", with(kOnPolicy, {"algo=ppo", "train.total_steps=1000"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The signature of the checkpoint names the rollout length, so a config rewritten behind the run's back is caught.
  std::string cfg = read_text(dir / "run" / "config.yaml");
  const auto at = cfg.find("rollout_steps: 1000");
  ASSERT_NE(at, std::string::npos) << cfg;
  cfg.replace(at, 19, "rollout_steps: 500");
  cfg.erase(cfg.rfind("# crc32c"));  // and resealed, as if safesac had written it
  write_text(dir / "run" / "config.yaml", seal_commented_text(cfg));
  r = run_command(safesac() + "train --resume " + (dir / "run").string() + " train.total_steps=2000");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("train.rollout_steps"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace ss::test
