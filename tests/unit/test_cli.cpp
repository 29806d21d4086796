#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

using namespace ss::test;
namespace fs = std::filesystem;

namespace {
std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(Cli, BadOverridesFailWithOneLineNamingTheKeyAndWriteNothing) {
  const TempDir dir("bad");
  const std::pair<const char*, const char*> cases[] = {
      {"train.total_steps=-5", "train.total_steps"},
      {"algo=nope", "algo"},
      {"algo.batch_size=abc", "algo.batch_size"},
      {"algo.no_such_key=1", "algo.no_such_key"},
  };
  for (const auto& [override_text, key] : cases) {
    const fs::path out = dir / "run";
    const auto r = run_command(safesac() + "train " + override_text + " --out " + out.string());
    EXPECT_NE(r.exit_code, 0) << override_text;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << override_text;
  }
}

TEST(Cli, TrainWritesResolvedConfigMetricsAndSummaryAndRefusesOverwrite) {
  const TempDir tmp("train");
  const fs::path out = tmp / "run";
  const std::string cmd = safesac() + "train experiment=pendulum_fast train.total_steps=600 train.eval_every=300 " +
                          "train.eval_episodes=2 train.progress=off seed=3 --out " + out.string();
  const auto r = run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"config.yaml", "metrics.csv", "metrics.jsonl", "summary.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream sj(out / "summary.json");
  const auto summary = nlohmann::json::parse(sj);
  for (const char* k : {"algo", "env", "seed", "env_steps", "wall_seconds", "eval_return", "eval_cost",
                        "train_cost_rate"})
    EXPECT_TRUE(summary.contains(k)) << k;
  EXPECT_EQ(summary["env_steps"], 600);
  EXPECT_EQ(summary["seed"], 3);
  std::ifstream csv(out / "metrics.csv");
  std::string header, line;
  std::getline(csv, header);
  for (const char* col : {"env_steps", "wall_seconds", "train/objective", "train/cost_rate", "train/feasibility",
                          "eval/return", "eval/cost", "train/fps", "loss/critic", "loss/actor", "alpha"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);

  // Same command again: refused, the first run untouched.
  const auto again = run_command(cmd);
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.output.find("already holds a run"), std::string::npos) << again.output;

  // The resolved config reproduces the run exactly.
  const fs::path replay = out.parent_path() / "replay";
  const auto rerun = run_command(safesac() + "train --config " + (out / "config.yaml").string() + " --out " +
                                 replay.string());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  std::ifstream s2(replay / "summary.json");
  const auto summary2 = nlohmann::json::parse(s2);
  EXPECT_EQ(summary2["eval_return"], summary["eval_return"]);
}

TEST(Cli, SummaryAndEvalJudgeARunByTheBudgetItsAgentWasHeldTo) {
  const TempDir tmp("held-budget");
  const std::string common = "experiment=pendulum_fast env=pendulum_safe train.total_steps=400 train.eval_every=400 "
                             "train.eval_episodes=2 train.progress=off seed=1 ";
  struct Case {
    const char* overrides;
    double budget;  // pendulum_safe's own budget is 1
  } cases[] = {{"algo=saclag algo.budget=7", 7.0}, {"algo=saclag", 1.0}, {"algo=sac", 1.0}};
  for (const Case& c : cases) {
    const fs::path out = tmp / ("run" + std::to_string(&c - cases));
    const auto r = run_command(safesac() + "train " + common + c.overrides + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream sj(out / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(sj)["budget"], c.budget) << c.overrides;
    const auto e = run_command(safesac() + "eval " + out.string() + " --episodes 4");
    ASSERT_EQ(e.exit_code, 0) << e.output;
    std::ifstream ej(out / "eval.json");
    const auto ev = nlohmann::json::parse(ej);
    EXPECT_EQ(ev["budget"], c.budget) << c.overrides;
    int feasible = 0;
    for (const auto& cost : ev["episode_costs"]) feasible += cost.get<double>() <= c.budget ? 1 : 0;
    EXPECT_DOUBLE_EQ(ev["feasible_fraction"].get<double>(), feasible / 4.0) << c.overrides;
  }
}

TEST(Cli, EnvsListsTheCatalogue) {
  const auto r = run_command(safesac() + "envs");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pendulum "), std::string::npos);
  EXPECT_NE(r.output.find("pendulum_safe"), std::string::npos);
}

TEST(Cli, HelpListsKeysWithDefaults) {
  const auto r = run_command(safesac() + "train --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("train.total_steps"), std::string::npos);
  EXPECT_NE(r.output.find("algo.batch_size"), std::string::npos);
  EXPECT_NE(r.output.find("algo.safety_discount"), std::string::npos);
}

TEST(Cli, RenderWritesAnMp4WithOneFramePerStep) {
  const TempDir tmp("render");
  const fs::path out = tmp / "v.mp4";
  const auto r = run_command(safesac() + "render env=point_goal1 policy=random --steps 100 --width 320 --height 240 --out " +
                             out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto probe = run_command("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                 "stream=nb_read_frames,width,height -of csv=p=0 " + out.string());
  EXPECT_NE(probe.output.find("320,240,100"), std::string::npos) << probe.output;
  const auto bad = run_command(safesac() + "render env=pendulum --steps 5 --out " + out.string() + "2.mp4");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("no MuJoCo scene"), std::string::npos) << bad.output;
}

namespace {
// ffprobe's "width,height,frames" of an MP4 (empty if it cannot read it).
std::string probe_video(const fs::path& file) {
  return run_command("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                     "stream=width,height,nb_read_frames -of csv=p=0 " + file.string()).output;
}
}  // namespace

TEST(Cli, TrainingRecordsEvaluationVideosAndEvalAndRenderUseTheRun) {
  const TempDir dir("video-every");
  const fs::path run = dir / "run";
  const auto r = run_command(safesac() + "train algo=sac env=point_goal1 env.episode_steps=40 algo.actor_hidden=[8] "
                             "algo.critic_hidden=[8] algo.batch_size=16 train.total_steps=120 train.warmup_steps=40 "
                             "train.update_after=40 train.eval_every=40 train.eval_episodes=1 train.video_every=80 "
                             "train.progress=off --out " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Evaluations at 40, 80, 120: a video is due at 80 only (the next multiple of 80 is 160).
  EXPECT_FALSE(fs::exists(run / "videos" / "step_40.mp4"));
  EXPECT_FALSE(fs::exists(run / "videos" / "step_120.mp4"));
  ASSERT_TRUE(fs::exists(run / "videos" / "step_80.mp4"));
  EXPECT_NE(probe_video(run / "videos" / "step_80.mp4").find("640,480,40"), std::string::npos);

  const fs::path eval_video = dir / "eval.mp4";
  const auto e = run_command(safesac() + "eval " + run.string() + " --episodes 2 --video " + eval_video.string());
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(probe_video(eval_video).find(",40"), std::string::npos);
  std::ifstream ej(run / "eval.json");
  const auto ev = nlohmann::json::parse(ej);
  EXPECT_EQ(ev["episodes"], 2);
  EXPECT_EQ(ev["actions"], "mean");
  EXPECT_EQ(ev["video"], eval_video.string());
  EXPECT_EQ(ev["video_episode"], 0);

  // --video-episode films another of the episodes (another layout: other frames); one outside them is refused.
  const fs::path second_video = dir / "eval_episode1.mp4";
  const auto e1 = run_command(safesac() + "eval " + run.string() + " --episodes 2 --video " + second_video.string() +
                              " --video-episode 1 --out " + (dir / "eval1.json").string());
  ASSERT_EQ(e1.exit_code, 0) << e1.output;
  EXPECT_NE(probe_video(second_video).find(",40"), std::string::npos);
  EXPECT_NE(file_bytes(second_video), file_bytes(eval_video));
  const auto bad = run_command(safesac() + "eval " + run.string() + " --episodes 2 --video " +
                               (dir / "x.mp4").string() + " --video-episode 2");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--video-episode: 2 is not one of the 2 episodes (0 to 1)"), std::string::npos) << bad.output;

  // --sampled: the same start states with actions sampled as in training, into eval_sampled.json (eval.json
  // stays the mean action's).
  const auto es = run_command(safesac() + "eval " + run.string() + " --episodes 2 --sampled");
  ASSERT_EQ(es.exit_code, 0) << es.output;
  EXPECT_NE(es.output.find("of sampled actions"), std::string::npos) << es.output;
  std::ifstream sj(run / "eval_sampled.json");
  const auto sampled = nlohmann::json::parse(sj);
  EXPECT_EQ(sampled["actions"], "sampled");
  EXPECT_NE(sampled["mean_action"], ev["mean_action"]);  // a policy this young is far from deterministic
  std::ifstream ej2(run / "eval.json");
  EXPECT_EQ(nlohmann::json::parse(ej2)["actions"], "mean");

  const fs::path render_video = dir / "render.mp4";
  const auto rr = run_command(safesac() + "render --run " + run.string() + " --steps 30 --width 320 --height 240 --out " +
                              render_video.string());
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  EXPECT_NE(probe_video(render_video).find("320,240,30"), std::string::npos);
}

TEST(Cli, ClassifierStudySplitsByEpisodeAndLearnsOnPendulumSafe) {
  const TempDir dir("study");
  for (const char* policy : {"smooth", "uniform"}) {
    const fs::path out = dir / policy;
    const auto r = run_command(safesac() + "classifier-study env=pendulum_safe --steps 20000 --train-steps 3000 " +
                               "--eval-every 1000 --policy " + policy + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream f(out / "summary.json");
    const auto s = nlohmann::json::parse(f);
    for (const char* k : {"auc", "recall_unsafe", "precision_unsafe", "balanced_accuracy", "unsafe_fraction",
                          "calibration", "train_episodes_with_unsafe", "test_episodes_with_unsafe"})
      EXPECT_TRUE(s.contains(k)) << k;
    EXPECT_EQ(s["policy"], policy);
    EXPECT_GE(s["episodes"].get<int>(), 100);  // 200-step episodes (the count includes one just begun)
    EXPECT_GT(s["test_episodes_with_unsafe"].get<int>(), 0);
    EXPECT_GT(s["auc"].get<double>(), 0.9) << policy;  // the cost is a function of the next angle
  }
  const auto bad = run_command(safesac() + "classifier-study env=pendulum_safe --policy greedy --out " +
                               (dir / "bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--policy"), std::string::npos) << bad.output;
  const auto no_cost = run_command(safesac() + "classifier-study env=pendulum --steps 2000 --out " + (dir / "nc").string());
  EXPECT_NE(no_cost.exit_code, 0);
  EXPECT_NE(no_cost.output.find("no cost"), std::string::npos) << no_cost.output;
}
