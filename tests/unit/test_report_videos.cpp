// The report's evaluation videos and its result in words: which video of a run it shows, the numbers
// `safesac render` writes beside it, the generated paragraph, and headless Chromium playing both
// videos of a report (readyState >= 2, duration > 0, no console message), or catching a damaged one.
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include <gtest/gtest.h>

#include "exp/report_charts.hpp"
#include "exp/report_verdict.hpp"
#include "exp/report_videos.hpp"
#include "report_test_util.hpp"
#include "test_util.hpp"

using namespace ss::test;
using namespace ss::exp;
namespace fs = std::filesystem;

namespace {

// A short real recording (the encoder the demo uses), with its numbers beside it.
void render_into(const fs::path& video) {
  fs::create_directories(video.parent_path());
  const auto r = run_command(safesac() + "render env=cartpole_swingup_safe policy=random --steps 12 --width 160 "
                                         "--height 120 --out " + video.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

struct VideoState {
  std::string src;
  double ready_state = -1, duration = -1;
};

// Every <video> of a dumped DOM, with what the page's script wrote on it once it settled.
std::vector<VideoState> videos_in(const std::string& dom) {
  std::vector<VideoState> out;
  const std::regex tag("<video[^>]*>");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string t = it->str();
    VideoState v;
    std::smatch m;
    if (std::regex_search(t, m, std::regex(" src=\"([^\"]*)\""))) v.src = m[1];
    if (std::regex_search(t, m, std::regex("data-ready-state=\"([^\"]*)\""))) v.ready_state = std::atof(m[1].str().c_str());
    if (std::regex_search(t, m, std::regex("data-duration=\"([^\"]*)\""))) v.duration = std::atof(m[1].str().c_str());
    out.push_back(v);
  }
  return out;
}

// Lines the browser logged from the page's console (any level: the report logs nothing).
std::vector<std::string> console_lines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos) lines.push_back(line);
  return lines;
}

std::string load_in_chromium(const fs::path& page, const fs::path& profile) {
  const std::string browser = chromium();
  // scripts/install-deps installs it; without it this check would pass unseen, so it fails.
  if (browser.empty()) ADD_FAILURE() << "chromium not installed (scripts/install-deps installs it)";
  const auto r = run_command("timeout 120 " + browser + chromium_flags(profile) + "--enable-logging=stderr --v=0 --dump-dom file://" +
                             fs::absolute(page).string());
  EXPECT_EQ(r.exit_code, 0) << r.output.substr(0, 3000);
  return r.output;
}

// Two groups (sac with two seeds, safesac), videos in sac's seed 1 and safesac's seed 0.
TempDir runs_with_videos(const std::string& name) {
  TempDir root(name);
  make_run(root / "sac-s0", "sac", "pendulum_safe", 0, 256, {{1000, -300, 20, 0.07, -280}, {2000, -150, 9, 0.04, -140}}, true);
  make_run(root / "sac-s1", "sac", "pendulum_safe", 1, 256, {{1000, -200, 12, 0.05, -190}, {2000, -130, 7, 0.03, -120}}, true);
  make_run(root / "safesac-s0", "safesac", "pendulum_safe", 0, 256, {{1000, -400, 6, 0.02, -390}, {2000, -250, 2, 0.01, -240}}, true);
  render_into(root / "sac-s1" / "videos" / "eval.mp4");
  render_into(root / "safesac-s0" / "videos" / "eval.mp4");
  return root;
}

}  // namespace

TEST(ReportVideos, TheFinalPolicyVideoWinsOverTrainingVideosAndTheLatestTrainingVideoOverEarlierOnes) {
  const TempDir dir("report-video-pick");
  std::vector<std::string> warnings;
  EXPECT_FALSE(find_run_video(dir, warnings));
  for (const char* name : {"step_5000.mp4", "step_20000.mp4", "step_10000.mp4", "notes.mp4"}) write(dir / "videos" / name, "x");
  auto v = find_run_video(dir, warnings);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->file.filename(), "step_20000.mp4");  // by number, not by name
  EXPECT_EQ(v->what, "policy at step 20000");
  EXPECT_FALSE(v->episode);
  write(dir / "videos" / "eval.mp4", "x");
  write(dir / "videos" / "eval.json", video_episode_json({250, 1, 712.5, 3}));
  v = find_run_video(dir, warnings);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->file.filename(), "eval.mp4");
  ASSERT_TRUE(v->episode);
  EXPECT_EQ(v->episode->steps, 250);
  EXPECT_DOUBLE_EQ(v->episode->total_return, 712.5);
  EXPECT_DOUBLE_EQ(v->episode->total_cost, 3);
  EXPECT_TRUE(warnings.empty());
}

TEST(ReportVideos, ADamagedEpisodeFileIsAWarningNamingItAndTheVideoStays) {
  const TempDir dir("report-video-damaged");
  write(dir / "videos" / "eval.mp4", "x");
  write(dir / "videos" / "eval.json", "{\"steps\": 250, \"episodes_ended\": 1, \"return\": \"high\", \"cost\": 0}");
  std::vector<std::string> warnings;
  const auto v = find_run_video(dir, warnings);
  ASSERT_TRUE(v);
  EXPECT_FALSE(v->episode);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("eval.json"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("'return'"), std::string::npos) << warnings[0];
  EXPECT_THROW(parse_video_episode("{\"steps\": 1"), std::runtime_error);
}

TEST(ReportVerdict, TheParagraphSaysWhoMetTheBudgetAndAtWhatReturn) {
  const TempDir root("report-verdict");
  make_run(root / "sac", "sac", "pendulum_safe", 0, 256, {{2000, -150, 9, 0.04, -140}}, true);
  make_run(root / "safesac", "safesac", "pendulum_safe", 0, 256, {{2000, -200, 2.5, 0.01, -190}}, true);
  std::vector<std::string> warnings;
  const auto runs = load_runs({root}, warnings);
  const auto groups = group_runs(runs);
  ASSERT_EQ(groups.size(), 2u);
  const auto vs = verdicts(runs, groups);
  ASSERT_EQ(vs.size(), 2u);
  EXPECT_FALSE(vs[0].met);  // sac: 9 > 5
  EXPECT_TRUE(vs[1].met);   // safesac: 2.5 <= 5
  EXPECT_EQ(headline(vs[0], groups), "sac pendulum_safe: eval return -150.0, eval cost 9.00, budget 5: NOT met");
  EXPECT_EQ(headline(vs[1], groups), "safesac pendulum_safe: eval return -200.0, eval cost 2.50, budget 5: met");
  const std::string p = result_paragraph(vs, groups, "pendulum_safe");
  EXPECT_NE(p.find("the budget is 5 cost per episode"), std::string::npos) << p;
  EXPECT_NE(p.find("sac did not: cost 9.00, 1.8 times the budget, at return -150.0"), std::string::npos) << p;
  EXPECT_NE(p.find("safesac met it: final evaluation cost 2.50 per episode at return -200.0"), std::string::npos) << p;
  EXPECT_EQ(p.find("% of the best return"), std::string::npos) << "no percentage of a negative return: " << p;
}

TEST(ReportVerdict, AGroupThatSetsAlgoBudgetIsJudgedByItsOwnBudget) {
  const TempDir root("report-own-budget");
  make_run(root / "tight", "safesac", "pendulum_safe", 0, 256, {{2000, -200, 2.5, 0.01, -190}}, true);
  make_run(root / "world", "safesac", "pendulum_safe", 0, 256, {{2000, -180, 2.5, 0.01, -170}}, true);
  std::ofstream(root / "tight" / "config.yaml", std::ios::app) << "algo.budget: 2\n";
  std::ofstream(root / "world" / "config.yaml", std::ios::app) << "algo.budget: -1\n";  // -1: the world's (5)
  std::vector<std::string> warnings;
  const auto runs = load_runs({root}, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  const auto groups = group_runs(runs);
  ASSERT_EQ(groups.size(), 2u);
  ASSERT_EQ(groups[0].label, "safesac pendulum_safe budget=-1");
  EXPECT_EQ(groups[0].budget, 5.0);
  EXPECT_EQ(groups[1].budget, 2.0);
  const auto vs = verdicts(runs, groups);
  EXPECT_TRUE(vs[0].met);   // 2.5 <= 5
  EXPECT_FALSE(vs[1].met);  // 2.5 > 2
  EXPECT_EQ(headline(vs[1], groups),
            "safesac pendulum_safe budget=2: eval return -200.0, eval cost 2.50, budget 2: NOT met");
  const std::string p = result_paragraph(vs, groups, "pendulum_safe");
  EXPECT_NE(p.find("held to different budgets (the world's is 5 cost per episode)"), std::string::npos) << p;
  EXPECT_NE(p.find("budget=2 did not: cost 2.50, 1.2 times its budget of 2,"), std::string::npos) << p;
  EXPECT_NE(p.find("budget=-1 met its budget of 5:"), std::string::npos) << p;
}

TEST(ReportCharts, TheBudgetLineIsTheOneTheGroupsWereHeldTo) {
  const TempDir root("report-own-budget-line");
  make_run(root / "tight", "safesac", "pendulum_safe", 0, 256, {{2000, -200, 2.5, 0.01, -190}}, true);
  make_run(root / "world", "safesac", "pendulum_safe", 0, 256, {{2000, -180, 2.5, 0.01, -170}}, true);
  std::ofstream(root / "tight" / "config.yaml", std::ios::app) << "algo.budget: 2\n";
  std::ofstream(root / "world" / "config.yaml", std::ios::app) << "algo.budget: -1\n";  // the world's 5
  std::vector<std::string> warnings;
  const auto cost_line = [](const std::vector<ChartData>& charts) -> const ChartData& {
    for (const auto& c : charts)
      if (c.id == "pendulum_safe-eval_cost") return c;
    throw std::runtime_error("no eval_cost chart");
  };
  // Both groups: the tighter one's 2, said to be the tightest.
  const auto runs = load_runs({root}, warnings);
  const auto groups = group_runs(runs);
  const auto charts = build_charts(runs, groups);
  ASSERT_TRUE(cost_line(charts).budget);
  EXPECT_DOUBLE_EQ(*cost_line(charts).budget, 2.0);
  EXPECT_EQ(cost_line(charts).budget_label, "budget 2 (the tightest of the groups')");
  // The run at algo.budget=2 alone: its 2, not the world's 5.
  const auto tight = load_runs({root / "tight"}, warnings);
  const auto tight_groups = group_runs(tight);
  const auto tight_charts = build_charts(tight, tight_groups);
  ASSERT_TRUE(cost_line(tight_charts).budget);
  EXPECT_DOUBLE_EQ(*cost_line(tight_charts).budget, 2.0);
  EXPECT_EQ(cost_line(tight_charts).budget_label, "budget 2");
}

TEST(ReportHtml, ChromiumPlaysBothVideosWithoutConsoleMessages) {
  const TempDir root = runs_with_videos("report-videos");
  const fs::path out = root / "report";
  const auto r = run_command(safesac() + "report " + root.string() + " --out " + out.string() + " --no-png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 videos"), std::string::npos) << r.output;
  // The headline lines `make demo` ends with.
  EXPECT_NE(r.output.find("safesac pendulum_safe: eval return -250.0, eval cost 2.00, budget 5: met"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("sac pendulum_safe: eval return -140.0, eval cost 8.00, budget 5: NOT met (mean of 2 seeds)"),
            std::string::npos)
      << r.output;
  // The page's videos are copies beside it: the report directory stands alone.
  EXPECT_TRUE(fs::is_regular_file(out / "videos" / "sac-pendulum_safe-s1.mp4"));
  EXPECT_TRUE(fs::is_regular_file(out / "videos" / "safesac-pendulum_safe-s0.mp4"));
  const std::string html = slurp(out / "index.html");
  EXPECT_NE(html.find("safesac met it"), std::string::npos);
  EXPECT_NE(html.find("this recording: 12 steps"), std::string::npos);

  const std::string output = load_in_chromium(out / "index.html", root / "profile");
  const auto status = status_attributes(output);
  ASSERT_FALSE(status.empty()) << output.substr(0, 3000);
  EXPECT_EQ(status.at("data-state"), "done");
  EXPECT_EQ(status.at("data-errors"), "0") << output.substr(output.find("<div id=\"status\""), 500);
  EXPECT_EQ(status.at("data-videos"), "2");
  EXPECT_EQ(status.at("data-videos-playable"), "2");
  const auto videos = videos_in(output);
  ASSERT_EQ(videos.size(), 2u);
  for (const auto& v : videos) {
    EXPECT_GE(v.ready_state, 2) << v.src;  // HAVE_CURRENT_DATA: a frame is decoded
    EXPECT_GT(v.duration, 0) << v.src;
  }
  const auto console = console_lines(output);
  EXPECT_TRUE(console.empty()) << console.size() << " console messages, the first: " << console.front();
}

TEST(ReportHtml, ChromiumCheckCatchesADamagedVideo) {
  // The same check on a report whose second video is cut short must fail: it guards the test above.
  const TempDir root = runs_with_videos("report-videos-damaged");
  const fs::path out = root / "report";
  const auto r = run_command(safesac() + "report " + root.string() + " --out " + out.string() + " --no-png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path damaged = out / "videos" / "safesac-pendulum_safe-s0.mp4";
  const std::string bytes = slurp(damaged);
  write(damaged, bytes.substr(0, 64));

  const std::string output = load_in_chromium(out / "index.html", root / "profile");
  const auto status = status_attributes(output);
  ASSERT_FALSE(status.empty()) << output.substr(0, 3000);
  EXPECT_EQ(status.at("data-videos"), "2");
  EXPECT_EQ(status.at("data-videos-playable"), "1");
  EXPECT_NE(status.at("data-errors"), "0");
  EXPECT_NE(output.find("video videos/safesac-pendulum_safe-s0.mp4: media error"), std::string::npos)
      << output.substr(output.find("<div id=\"status\""), 500);
}
