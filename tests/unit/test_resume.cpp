// Resuming a run from its checkpoint gives exactly the run done in one go: metrics (except the
// wall-time columns) and the final agent.bin, bit for bit; also after SIGKILL and after SIGINT.
#include <fcntl.h>

#include <chrono>
#include <random>
#include <thread>

#include "ckpt_test_util.hpp"

namespace ss::test {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kPendulumSafeSac = {
    "algo=safesac", "env=pendulum_safe", "seed=3", "train.eval_every=1000", "train.eval_episodes=2",
    "train.warmup_steps=500", "train.update_after=500", "train.replay_size=10000", "algo.actor_hidden=[32,32]",
    "algo.critic_hidden=[32,32]", "algo.batch_size=32", "train.checkpoint_every=700"};

const std::vector<std::string> kCartpoleSac = {
    "algo=sac", "env=cartpole_swingup_safe", "env.action_repeat=4", "seed=5", "train.eval_every=1000",
    "train.eval_episodes=1", "train.warmup_steps=500", "train.update_after=500", "train.replay_size=10000",
    "algo.actor_hidden=[32,32]", "algo.critic_hidden=[32,32]", "algo.batch_size=32", "train.checkpoint_every=0"};

std::vector<std::string> with(std::vector<std::string> keys, const std::vector<std::string>& more) {
  keys.insert(keys.end(), more.begin(), more.end());
  return keys;
}

void check_resume(const std::string& name, const std::vector<std::string>& keys) {
  const TempDir dir(name);
  const fs::path whole = dir / "whole", split_run = dir / "split";
  // Both planned for 4000 steps, so that the schedules set as fractions of a run agree from the start.
  auto r = train(whole, with(keys, {"train.total_steps=4000", "train.schedule_steps=4000"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = train(split_run, with(keys, {"train.total_steps=2000", "train.schedule_steps=4000"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(split_run / "checkpoint.bin"));
  r = run_command(safesac() + "train --resume " + split_run.string() + " train.total_steps=4000 train.progress=off");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("resuming"), std::string::npos) << r.output;
  expect_same_run(whole, split_run);
  EXPECT_TRUE(fs::exists(split_run / "summary.json"));
}

TEST(Resume, PendulumSafeSacIsBitExact) { check_resume("resume-pendulum", kPendulumSafeSac); }

// The state that options add (input standardiser, annealed budget, SAC-Lag's multiplier) is checkpointed too.
TEST(Resume, SafeSacWithOptionsAndSacLagAreBitExact) {
  check_resume("resume-options", with(kPendulumSafeSac, {"algo.classifier_normalize=true", "algo.budget_start=20",
                                                         "algo.budget_anneal_episodes=12", "algo.normalize_actor_loss=true"}));
  std::vector<std::string> lag = kPendulumSafeSac;
  lag[0] = "algo=saclag";
  check_resume("resume-saclag", with(lag, {"algo.budget_start=20", "algo.budget_anneal_episodes=12"}));
}

TEST(Resume, CartpoleSacIsBitExact) { check_resume("resume-cartpole", kCartpoleSac); }

TEST(Resume, ALongerRunKeepsTheScheduleItStartedWith) {
  const TempDir dir("resume-schedule");
  auto r = train(dir / "run", with(kPendulumSafeSac, {"train.total_steps=2000"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(safesac() + "train --resume " + (dir / "run").string() + " train.total_steps=3000 train.progress=off");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string config = read_text(dir / "run" / "config.yaml");
  EXPECT_NE(config.find("\n  schedule_steps: 2000\n"), std::string::npos) << config;
  EXPECT_NE(config.find("\n  total_steps: 3000\n"), std::string::npos) << config;
}

TEST(Resume, RefusesOverridesThatChangeTheRun) {
  const TempDir dir("resume-refuse");
  auto r = train(dir / "run", with(kPendulumSafeSac, {"train.total_steps=600"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(safesac() + "train --resume " + (dir / "run").string() + " algo.gamma=0.5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("only train.total_steps"), std::string::npos) << r.output;
  r = run_command(safesac() + "train --resume " + (dir / "nothing").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no run"), std::string::npos) << r.output;
}

// Waits until `file` exists (or the child exits); false on timeout.
bool wait_for(const fs::path& file, pid_t pid, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (fs::exists(file)) return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

const std::vector<std::string> kKillRun = {
    "algo=sac", "env=pendulum_safe", "seed=11", "train.eval_every=500", "train.eval_episodes=1",
    "train.warmup_steps=300", "train.update_after=300", "train.replay_size=10000", "algo.actor_hidden=[32,32]",
    "algo.critic_hidden=[32,32]", "algo.batch_size=32", "train.checkpoint_every=300", "train.total_steps=3000",
    "train.progress=off"};

void interrupted_run_matches(const std::string& name, int sig) {
  const TempDir dir(name);
  const fs::path whole = dir / "whole", run = dir / "run";
  auto r = train(whole, kKillRun);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::mt19937 gen(std::random_device{}());
  const pid_t pid = spawn_train(with({"--out", run.string()}, kKillRun), dir / "log.txt");
  ASSERT_GT(pid, 0);
  const bool started = wait_for(run / "checkpoint.bin", pid, 30.0);
  if (started) std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 400)(gen)));
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(started) << read_text(dir / "log.txt");
  if (sig == SIGKILL) {
    EXPECT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0));
  } else {
    // A clean stop: checkpoint written, status 128 + signal (or 0 if it had already finished).
    ASSERT_TRUE(WIFEXITED(status)) << read_text(dir / "log.txt");
    const int code = WEXITSTATUS(status);
    EXPECT_TRUE(code == 128 + sig || code == 0) << code << "\n" << read_text(dir / "log.txt");
    if (code != 0) {
      EXPECT_NE(read_text(dir / "log.txt").find("--resume"), std::string::npos);
    }
  }
  // The checkpoint left behind (the latest complete one) is intact and its rows are on disk.
  r = run_command(safesac() + "eval " + run.string() + " --episodes 1 --out " + (dir / "e.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(safesac() + "train --resume " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_run(whole, run);
}

TEST(Resume, AfterSigkillAtARandomMoment) { interrupted_run_matches("resume-kill", SIGKILL); }

TEST(Resume, SigintWritesACheckpointAndStops) { interrupted_run_matches("resume-int", SIGINT); }

TEST(Resume, SigtermWritesACheckpointAndStops) { interrupted_run_matches("resume-term", SIGTERM); }

}  // namespace
}  // namespace ss::test
