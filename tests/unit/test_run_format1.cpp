// A run directory written before run.json existed (format 1): tests/data/run-format1 was written by
// the safesac binary of main at dca6d86 (SafeSAC, pendulum_safe, seed 4, 4-unit networks, 400 steps,
// checkpoints every 200). Everything that reads run directories either loads it or says why not.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run/run_reader.hpp"
#include "test_util.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::safesac;

const fs::path kFixture = fs::path(SAFESAC_SOURCE_DIR) / "tests" / "data" / "run-format1";

// A copy of the fixture in DIR/run of a fresh temporary DIR.
test::TempDir copy_of_fixture(const std::string& name) {
  test::TempDir tmp(name);
  fs::copy(kFixture, tmp / "run", fs::copy_options::recursive);
  return tmp;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(RunFormat1, TheReaderLoadsEverythingButRunJson) {
  const RunReader r(kFixture);
  EXPECT_EQ(r.state(), RunState::finished);
  EXPECT_FALSE(r.info().has_value());
  const auto s = r.summary();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->id.algo, "safesac");
  EXPECT_EQ(s->id.env, "pendulum_safe");
  EXPECT_EQ(s->id.seed, 4);
  EXPECT_EQ(s->env_steps, 400);
  EXPECT_EQ(s->budget, 1.0);
  const MetricsTable m = r.metrics();
  ASSERT_EQ(m.rows.size(), 2u);
  EXPECT_EQ(m.column("eval/return").back().second, -1342.409912);
  EXPECT_EQ(r.config().get_int_list("algo.actor_hidden"), (std::vector<int64_t>{4}));
}

TEST(RunFormat1, EvalOfItsCheckpointRepeatsItsLastEvaluation) {
#ifndef SAFESAC_RECORDED_NUMERICS
  GTEST_SKIP() << "the recording holds the exact numbers of a Release -march=native build; this build rounds "
                  "differently (see CMakeLists.txt)";
#endif
  const test::TempDir tmp = copy_of_fixture("format1-eval");
  const fs::path dir = tmp / "run";
  const auto r = run_command(safesac() + "eval " + dir.string() + " --episodes 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto eval = read_json(dir / "eval.json");
  const auto summary = read_json(dir / "summary.json");
  // The same policy on the same start states; the recording's CPU (AVX-512) and another one's -march=native
  // (AVX2: other vector widths, other summation order) agree to about 1e-9 relative, not to the bit.
  const double recorded = summary["eval_return"].get<double>();
  EXPECT_NEAR(eval["return_mean"].get<double>(), recorded, 1e-6 * std::abs(recorded));
  EXPECT_EQ(eval["cost_mean"].get<double>(), summary["eval_cost"].get<double>());
}

TEST(RunFormat1, ItResumesFromItsCheckpointAndGainsRunJson) {
  const test::TempDir tmp = copy_of_fixture("format1-resume");
  const fs::path dir = tmp / "run";
  const auto r = run_command(safesac() + "train --resume " + dir.string() + " train.total_steps=600");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(RunReader(dir).metrics().rows.size(), 3u);
  const auto info = RunReader(dir).info();
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->environment.episode_steps, 200);
  EXPECT_EQ(info->environment.budget, 1.0);
  EXPECT_TRUE(info->environment.has_cost);
}

TEST(RunFormat1, ReportAndExportReadIt) {
  const test::TempDir tmp = copy_of_fixture("format1-report");
  const fs::path dir = tmp / "run";
  const auto report = run_command(safesac() + "report " + dir.string() + " --no-png --out " + (dir / "r").string());
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("1 runs"), std::string::npos) << report.output;
  const auto exported = run_command(safesac() + "export " + dir.string() + " --out " + (dir / "p.hpp").string());
  EXPECT_EQ(exported.exit_code, 0) << exported.output;
}

TEST(RunFormat1, ARunJsonOfANewerFormatIsRefusedSayingSo) {
  const test::TempDir tmp = copy_of_fixture("format1-newer");
  const fs::path dir = tmp / "run";
  std::ofstream(dir / "run.json") << "{\"format\": 99}\n";
  try {
    (void)RunReader(dir).info();
    FAIL() << "a run.json of format 99 was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format 99 is newer"), std::string::npos) << e.what();
  }
  const auto report = run_command(safesac() + "report " + dir.string() + " --no-png --out " + (dir / "r").string());
  EXPECT_NE(report.exit_code, 0);
  EXPECT_NE(report.output.find("format 99 is newer"), std::string::npos) << report.output;
}

}  // namespace
}  // namespace ss
