// safesac sweep: the sweep file, cell naming, planning from run directories, the Slurm task
// script (run here by bash, without Slurm), and end-to-end local sweeps through the binary.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/config.hpp"
#include "exp/cell_state.hpp"
#include "exp/slurm_launcher.hpp"
#include "exp/subprocess.hpp"
#include "exp/sweep_plan.hpp"
#include "exp/sweep_spec.hpp"
#include "exp/sweep_validate.hpp"
#include "ckpt_test_util.hpp"

using namespace ss::test;
using namespace ss::exp;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string parse_error(const std::string& yaml) {
  try {
    parse_sweep_yaml(yaml, "s.yaml");
  } catch (const ss::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> names(const std::vector<Cell>& cells) {
  std::vector<std::string> n;
  for (const auto& c : cells) n.push_back(c.name);
  return n;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

const char* kFast = "  train.eval_episodes: 1\n  train.warmup_steps: 100\n  train.update_after: 100\n";

}  // namespace

TEST(SweepSpec, ExpandsTheGridInAFixedOrderWithReadableNames) {
  const SweepSpec spec = parse_sweep_yaml(R"(
algos: [sac, safesac]
envs: [pendulum]
seeds: [0, 1]
experiment: pendulum_fast
overrides: {train: {total_steps: 2000}, algo.grad_clip: 0}
grid:
  algo.batch_size: [64, 128]
  algo.actor_hidden: [[64, 64], [32]]
)", "s.yaml");
  EXPECT_EQ(spec.name, "s");
  const auto cells = expand_cells(spec);
  ASSERT_EQ(cells.size(), 16u);
  EXPECT_EQ(cells[0].name, "sac-pendulum-batch_size64-actor_hidden64x64-s0");
  EXPECT_EQ(cells[1].name, "sac-pendulum-batch_size64-actor_hidden64x64-s1");
  EXPECT_EQ(cells[2].name, "sac-pendulum-batch_size64-actor_hidden32-s0");
  EXPECT_EQ(cells[15].name, "safesac-pendulum-batch_size128-actor_hidden32-s1");
  const std::vector<std::string> want = {"algo=sac",           "env=pendulum",           "seed=0",
                                         "experiment=pendulum_fast", "train.total_steps=2000", "algo.grad_clip=0",
                                         "algo.batch_size=64", "algo.actor_hidden=[64,64]"};
  EXPECT_EQ(cells[0].train_overrides, want);
  EXPECT_TRUE(validate_cells(spec, cells).empty());
}

TEST(SweepSpec, WithoutAGridNamesAreAlgoEnvSeed) {
  const auto cells = expand_cells(parse_sweep_yaml("algos: [saclag]\nenvs: [pendulum, pendulum_safe]\nseeds: 2\n", "x.yaml"));
  EXPECT_EQ(names(cells), (std::vector<std::string>{"saclag-pendulum-s0", "saclag-pendulum-s1", "saclag-pendulum_safe-s0",
                                                    "saclag-pendulum_safe-s1"}));
}

TEST(SweepSpec, TwoAxesWithTheSameLastPartUseTheFullKey) {
  const auto cells = expand_cells(parse_sweep_yaml(
      "algos: [saclag]\nenvs: [pendulum_safe]\nseeds: [0]\ngrid: {algo.lagrange.lr: [0.1], algo.lr: [0.01]}\n", "x.yaml"));
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].name, "saclag-pendulum_safe-algo_lagrange_lr0.1-algo_lr0.01-s0");
}

TEST(SweepSpec, RefusesUnknownKeysAndMisuseNamingTheKey) {
  const std::string base = "algos: [sac]\nenvs: [pendulum]\nseeds: [0]\n";
  std::string e = parse_error(base + "overides: {train.total_steps: 10}\n");
  EXPECT_NE(e.find("unknown key 'overides'"), std::string::npos) << e;
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  e = parse_error(base + "slurm: {partition: a, gpus: 1}\n");
  EXPECT_NE(e.find("unknown key 'gpus' in slurm"), std::string::npos) << e;
  e = parse_error("algos: [sac]\nenvs: [pendulum]\n");
  EXPECT_NE(e.find("missing required key 'seeds'"), std::string::npos) << e;
  e = parse_error(base + "overrides: {seed: 3}\n");
  EXPECT_NE(e.find("'seed' cannot be set here"), std::string::npos) << e;
  e = parse_error(base + "grid: {algo: [sac, saclag]}\n");
  EXPECT_NE(e.find("'algo' cannot be set here"), std::string::npos) << e;
  e = parse_error(base + "overrides: {algo.batch_size: 64}\ngrid: {algo.batch_size: [32, 64]}\n");
  EXPECT_NE(e.find("algo.batch_size"), std::string::npos) << e;
  e = parse_error(base + "grid: {algo.batch_size: 64}\n");
  EXPECT_NE(e.find("must be a non-empty list"), std::string::npos) << e;
  e = parse_error("algos: [sac, sac]\nenvs: [pendulum]\nseeds: [0]\n");
  EXPECT_NE(e.find("listed twice"), std::string::npos) << e;
}

TEST(SweepSpec, ValidationNamesTheBadCellAndKey) {
  const SweepSpec spec = parse_sweep_yaml(
      "algos: [sac]\nenvs: [pendulum]\nseeds: [0]\ngrid: {algo.batch_size: [64, -3], train.total_steps: [100]}\n"
      "overrides: {train.nonexistent: 1}\n",
      "s.yaml");
  const auto problems = validate_cells(spec, expand_cells(spec));
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].message.find("train.nonexistent"), std::string::npos) << problems[0].message;
  const SweepSpec spec2 = parse_sweep_yaml("algos: [sac]\nenvs: [pendulum]\nseeds: [0]\ngrid: {algo.batch_size: [64, -3]}\n", "s.yaml");
  const auto p2 = validate_cells(spec2, expand_cells(spec2));
  ASSERT_EQ(p2.size(), 1u);
  EXPECT_EQ(p2[0].cell, "sac-pendulum-batch_size-3-s0");
  EXPECT_NE(p2[0].message.find("algo.batch_size"), std::string::npos) << p2[0].message;
  EXPECT_NE(p2[0].message.find("sweep file"), std::string::npos) << p2[0].message;
}

TEST(SweepPlan, RunDirectoriesDecideWhatRuns) {
  const TempDir out("sweep-plan");
  const SweepSpec spec = parse_sweep_yaml("algos: [sac]\nenvs: [pendulum]\nseeds: 4\n", "p.yaml");
  const auto cells = expand_cells(spec);
  write(out / "sac-pendulum-s0" / "config.yaml", "x: 1\n");  // finished
  write(out / "sac-pendulum-s0" / "summary.json", "{}\n");
  write(out / "sac-pendulum-s1" / "config.yaml", "x: 1\n");  // failed
  write_exit_record(out / "sac-pendulum-s1", {1, 0, "exit code 1", ""});
  write(out / "sac-pendulum-s2" / "config.yaml", "x: 1\n");  // interrupted
  write(out / "sac-pendulum-s3" / "log.txt", "only a log\n");  // pending: a log is not a run

  auto plan = plan_sweep(cells, out, false);
  EXPECT_EQ(plan[0].found, RunStatus::finished);
  EXPECT_EQ(plan[1].found, RunStatus::failed);
  EXPECT_EQ(plan[2].found, RunStatus::interrupted);
  EXPECT_EQ(plan[3].found, RunStatus::pending);
  EXPECT_FALSE(plan[0].run);
  EXPECT_FALSE(plan[1].run);
  EXPECT_TRUE(plan[2].run);
  EXPECT_TRUE(plan[3].run);
  plan = plan_sweep(cells, out, true);
  EXPECT_FALSE(plan[0].run);
  EXPECT_TRUE(plan[1].run);

  const auto restart = train_command("safesac", plan[2], spec);
  EXPECT_NE(std::find(restart.begin(), restart.end(), "--overwrite"), restart.end());
  const auto fresh = train_command("safesac", plan[3], spec);
  EXPECT_EQ(std::find(fresh.begin(), fresh.end(), "--overwrite"), fresh.end());
  EXPECT_EQ(fresh[1], "train");
  EXPECT_EQ(fresh[3], (out / "sac-pendulum-s3").string());
}

TEST(SlurmLauncher, ParsesArrayIdsFromSqueue) {
  EXPECT_EQ(array_indices("12_3", "12"), (std::vector<int>{3}));
  EXPECT_EQ(array_indices("12_[0-2,5%2]", "12"), (std::vector<int>{0, 1, 2, 5}));
  EXPECT_TRUE(array_indices("13_1", "12").empty());
  EXPECT_TRUE(array_indices("123_1", "12").empty());
  EXPECT_TRUE(terminal_state("COMPLETED"));
  EXPECT_TRUE(terminal_state("TIMEOUT"));
  EXPECT_FALSE(terminal_state("PENDING"));
  EXPECT_FALSE(terminal_state("RUNNING"));
}

TEST(SlurmLauncher, ScriptRunsTheIndexedTaskAndRecordsHowItEnded) {
  // The array-task script is plain bash: run it here with the variables Slurm would set.
  const TempDir dir("sweep-script");
  SlurmScriptInput in;
  in.job_name = "safesac-t";
  in.tasks = 2;
  in.max_parallel = 1;
  in.tasks_file = dir / "job.tasks";
  in.output_dir = dir / "slurm";
  in.workdir = dir;
  in.config_dir = dir / "configs";
  in.resources.partition = "debug";
  in.resources.time = "01:00:00";
  in.resources.mem = "2G";
  in.resources.cpus_per_task = 2;
  in.resources.extra = {"--constraint=avx2"};
  const std::string script = sbatch_script(in);
  for (const char* line : {"#SBATCH --array=0-1%1\n", "#SBATCH --partition=debug\n", "#SBATCH --time=01:00:00\n",
                           "#SBATCH --mem=2G\n", "#SBATCH --cpus-per-task=2\n", "#SBATCH --constraint=avx2\n"})
    EXPECT_NE(script.find(line), std::string::npos) << line;
  write(dir / "job.sbatch", script);
  const fs::path ok = dir / "cell ok", bad = dir / "cell-bad";
  write(in.tasks_file,
        task_line(ok, {"sh", "-c", "echo \"it's $1\"; echo '{}' > \"$2/summary.json\"", "sh", "fine", ok.string()}) + "\n" +
            task_line(bad, {"sh", "-c", "echo broken >&2; exit 3"}) + "\n");
  for (int task = 0; task < 2; ++task) {
    const auto r = run_command("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " SLURM_ARRAY_JOB_ID=77 bash " +
                               shell_quote((dir / "job.sbatch").string()));
    EXPECT_EQ(r.exit_code, task == 0 ? 0 : 3) << r.output;
  }
  EXPECT_EQ(cell_state(ok), RunStatus::finished);
  EXPECT_NE(slurp(ok / "log.txt").find("it's fine"), std::string::npos);
  EXPECT_EQ(cell_state(bad), RunStatus::failed);
  const auto rec = read_exit_record(bad);
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->exit_code, 3);
  EXPECT_EQ(rec->slurm_job, "77_1");
  EXPECT_NE(slurp(bad / "log.txt").find("broken"), std::string::npos);
  EXPECT_NE(run_command("SLURM_ARRAY_TASK_ID=5 bash " + shell_quote((dir / "job.sbatch").string())).exit_code, 0);
}

TEST(SweepCli, BadCellRefusesTheWholeSweepBeforeLaunching) {
  const TempDir dir("sweep-bad");
  write(dir / "bad.yaml", "algos: [sac]\nenvs: [pendulum]\nseeds: [0]\ngrid: {algo.batch_size: [64, abc]}\n");
  const auto r = run_command(safesac() + "sweep " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("sac-pendulum-batch_sizeabc-s0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("algo.batch_size"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing was launched"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));

  write(dir / "typo.yaml", "algos: [sac]\nenvs: [pendulum]\nseed: [0]\n");
  const auto t = run_command(safesac() + "sweep " + (dir / "typo.yaml").string());
  EXPECT_NE(t.exit_code, 0);
  EXPECT_NE(t.output.find("unknown key 'seed'"), std::string::npos) << t.output;
}

// The acceptance check: 2 algorithms x 2 seeds on pendulum, 2,000 steps each, resumed, reported.
TEST(SweepCli, LocalSweepRunsEveryCellResumesAndReports) {
  const TempDir dir("sweep-local");
  const fs::path out = dir / "out";
  write(dir / "demo.yaml", std::string("algos: [sac, safesac]\nenvs: [pendulum]\nseeds: [0, 1]\noverrides:\n"
                                       "  train.total_steps: 2000\n  train.eval_every: 1000\n") + kFast);
  const std::string sweep = safesac() + "sweep " + (dir / "demo.yaml").string() + " --workers 2 --out " + out.string();
  const auto r = run_command(sweep);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> cells = {"sac-pendulum-s0", "sac-pendulum-s1", "safesac-pendulum-s0", "safesac-pendulum-s1"};
  for (const auto& c : cells) {
    EXPECT_TRUE(fs::exists(out / c / "summary.json")) << c;
    EXPECT_TRUE(fs::exists(out / c / "log.txt")) << c;
    EXPECT_EQ(read_json(out / c / "summary.json")["env_steps"], 2000) << c;
  }
  EXPECT_NE(r.output.find("4/4 finished, 0 failed, 0 running, 0 pending"), std::string::npos) << r.output;
  const auto status = read_json(out / "sweep.json");
  ASSERT_EQ(status["cells"].size(), 4u);
  for (const auto& c : status["cells"]) EXPECT_EQ(c["status"], "finished") << c.dump();
  EXPECT_EQ(status["counts"]["finished"], 4);

  // Resume: finished cells are skipped; one whose summary is gone (interrupted) continues from its checkpoint.
  const auto stamp = fs::last_write_time(out / "sac-pendulum-s0" / "summary.json");
  fs::remove(out / "safesac-pendulum-s1" / "summary.json");
  const auto again = run_command(sweep);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("3 finished earlier"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("1 interrupted, resumed from their checkpoints"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(out / "sac-pendulum-s0" / "summary.json"), stamp);
  EXPECT_TRUE(fs::exists(out / "safesac-pendulum-s1" / "summary.json"));
  EXPECT_NE(slurp(out / "safesac-pendulum-s1" / "log.txt").find("train --resume"), std::string::npos);

  const auto third = run_command(sweep);
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("4 finished earlier, 0 failed earlier, 0 to run"), std::string::npos) << third.output;

  const fs::path report = dir / "report";
  const auto rep = run_command(safesac() + "report " + out.string() + " --out " + report.string());
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  EXPECT_TRUE(fs::exists(report / "index.html"));
  for (const char* plot : {"pendulum-eval_return", "pendulum-eval_cost", "pendulum-train_cost_rate", "pendulum-train_objective"}) {
    EXPECT_TRUE(fs::exists(report / "plots" / (std::string(plot) + ".svg"))) << plot;
    EXPECT_GT(fs::file_size(report / "plots" / (std::string(plot) + ".png")), 1000u) << plot;
  }
  std::ifstream csv(report / "summary.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);  // header + sac + safesac
  EXPECT_EQ(lines[1].rfind("sac pendulum,sac,pendulum,,2,2,2000,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("safesac pendulum,safesac,pendulum,,2,2,2000,", 0), 0u) << lines[2];
}

// A worker killed in the middle of a cell (as an OOM killer or a user would): the cell is
// interrupted, the other one finishes, and the next invocation continues the killed cell from its
// checkpoint. Every cell then holds exactly what an uninterrupted sweep computes.
TEST(SweepCli, AKilledCellIsResumedByTheNextInvocationWithTheSameResult) {
  const TempDir dir("sweep-kill");
  const fs::path out = dir / "out", reference = dir / "reference";
  write(dir / "k.yaml", std::string("algos: [sac]\nenvs: [pendulum]\nseeds: [0]\ngrid:\n  train.total_steps: [600, 8000]\n"
                                    "overrides:\n  train.eval_every: 500\n  train.checkpoint_every: 500\n"
                                    "  algo.actor_hidden: [16]\n  algo.critic_hidden: [16]\n") + kFast);
  const std::string sweep = safesac() + "sweep " + (dir / "k.yaml").string() + " --workers 2 --out ";
  const auto whole = run_command(sweep + reference.string());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  const std::string long_cell = "sac-pendulum-total_steps8000-s0";
  std::thread killer([&] {
    // Once the long cell has a checkpoint, kill its process.
    for (int i = 0; i < 3000; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      try {
        const nlohmann::json status = read_json(out / "sweep.json");
        for (const auto& c : status["cells"])
          if (c["name"] == long_cell && c["status"] == "running" && c.contains("pid") &&
              fs::exists(out / long_cell / "checkpoint.bin")) {
            ::kill(c["pid"].get<int>(), SIGKILL);
            return;
          }
      } catch (const std::exception&) {
        // sweep.json not written yet
      }
    }
  });
  const auto r = run_command(sweep + out.string());
  killer.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("1/2 finished, 0 failed, 0 running, 0 pending, 1 interrupted"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("killed by signal 9"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run the same command again to continue them from their checkpoints"), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(out / "sac-pendulum-total_steps600-s0" / "summary.json"));
  const fs::path killed = out / long_cell;
  ASSERT_FALSE(fs::exists(killed / "summary.json")) << "the cell finished before it was killed";
  EXPECT_EQ(cell_state(killed), RunStatus::interrupted);
  EXPECT_EQ(read_exit_record(killed)->signal, 9);

  const auto dry = run_command(sweep + out.string() + " --dry-run");
  EXPECT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_NE(dry.output.find("resume"), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("train --resume " + killed.string()), std::string::npos) << dry.output;

  const auto again = run_command(sweep + out.string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("1 finished earlier, 0 failed earlier, 1 to run (1 interrupted, resumed from their "
                              "checkpoints)"),
            std::string::npos)
      << again.output;
  EXPECT_NE(slurp(killed / "log.txt").find("resuming sac on pendulum from step"), std::string::npos);
  for (const char* cell : {"sac-pendulum-total_steps600-s0", "sac-pendulum-total_steps8000-s0"}) {
    SCOPED_TRACE(cell);
    expect_same_run(reference / cell, out / cell);
  }
}
