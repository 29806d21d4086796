// safesac sweep FILE.yaml [--launcher local|slurm] [--workers N] [--out DIR] [--retry-failed]
// A grid of ordinary `safesac train` runs, one run directory per cell; see docs/sweeps.md.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/file.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <fmt/format.h>

#include "base/config.hpp"
#include "cli/commands.hpp"
#include "exp/interrupt.hpp"
#include "exp/local_launcher.hpp"
#include "exp/slurm_launcher.hpp"
#include "exp/subprocess.hpp"
#include "exp/sweep_plan.hpp"
#include "exp/sweep_spec.hpp"
#include "exp/sweep_status.hpp"
#include "exp/sweep_validate.hpp"

namespace ss::cli {

namespace {

namespace fs = std::filesystem;
using namespace ss::exp;

struct SweepArgs {
  std::string file;
  std::string launcher = "local";
  int workers = 0;
  bool workers_given = false;
  std::string out;
  bool retry_failed = false;
  bool dry_run = false;
  double poll_seconds = 5.0;
};

// Held for the life of the process and inherited by the runs it starts, so neither a second
// sweep nor a restart of an "interrupted" cell can race a run that is still alive.
void lock_out_dir(const fs::path& out) {
  const fs::path lock = out / ".sweep.lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot create {}: {}", lock.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error(fmt::format("another `safesac sweep` (or a run it started) is still using {}; wait for "
                                         "it to end",
                                         out.string()));
}

std::optional<PreviousJob> active_previous_job(const fs::path& out) {
  const nlohmann::json prev = read_sweep_json(out);
  if (!prev.is_object() || !prev.contains("slurm") || !prev["slurm"].is_object()) return std::nullopt;
  const auto& s = prev["slurm"];
  if (!s.contains("job_id") || !s.contains("tasks") || !in_path("squeue")) return std::nullopt;
  PreviousJob job{s["job_id"].get<std::string>(), s["tasks"].get<std::vector<std::string>>()};
  const auto states = squeue_states(job.job_id);
  if (!states) return std::nullopt;
  for (const auto& [k, state] : *states)
    if (!terminal_state(state)) return job;
  return std::nullopt;
}

void print_plan(const std::vector<PlannedCell>& plan, const SweepSpec& spec) {
  for (const auto& p : plan) {
    const char* action = p.run ? (resumes(p, spec)                      ? "resume"
                                  : p.found == RunStatus::interrupted ? "restart"
                                  : p.found == RunStatus::failed      ? "retry"
                                                                      : "run")
                               : (p.found == RunStatus::finished ? "skip (finished)" : "skip (failed; --retry-failed reruns it)");
    std::printf("%-40s %-12s %s\n", p.cell.name.c_str(), to_string(p.found), action);
    if (p.run) std::printf("    %s\n", shell_join(train_command("safesac", p, spec)).c_str());
  }
}

void run_sweep(const SweepArgs& args) {
  if (args.launcher != "local" && args.launcher != "slurm")
    throw ConfigError(fmt::format("--launcher: '{}' is not local or slurm", args.launcher));
  const SweepSpec spec = load_sweep_file(args.file);
  const std::vector<Cell> cells = expand_cells(spec);
  const auto problems = validate_cells(spec, cells);
  if (!problems.empty()) {
    std::string msg = fmt::format("{} of {} cells of {} are invalid; nothing was launched:", problems.size(),
                                  cells.size(), args.file);
    for (const auto& p : problems) msg += fmt::format("\n  {}: {}", p.cell, p.message);
    throw ConfigError(msg);
  }
  const fs::path out = fs::absolute(!args.out.empty() ? fs::path(args.out)
                                    : !spec.out.empty() ? fs::path(spec.out)
                                                        : fs::path("runs") / ("sweep-" + spec.name))
                           .lexically_normal();
  const auto plan = plan_sweep(cells, out, args.retry_failed);
  if (args.dry_run) {
    std::printf("%zu cells in %s (launcher %s):\n", cells.size(), out.string().c_str(), args.launcher.c_str());
    print_plan(plan, spec);
    return;
  }
  if (args.launcher == "slurm")
    for (const char* tool : {"sbatch", "squeue"})
      if (!in_path(tool)) throw std::runtime_error(fmt::format("--launcher slurm needs `{}` in PATH", tool));

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", out.string(), ec.message()));
  lock_out_dir(out);
  const auto previous = active_previous_job(out);
  if (previous && args.launcher == "local")
    throw std::runtime_error(fmt::format("Slurm job {} of an earlier `--launcher slurm` is still queued or running "
                                         "in {}; follow it with --launcher slurm or `scancel {}`",
                                         previous->job_id, out.string(), previous->job_id));

  const nlohmann::ordered_json meta = {{"sweep_file", fs::absolute(args.file).lexically_normal().string()},
                               {"name", spec.name},
                               {"launcher", args.launcher}};
  SweepStatus status(out, meta, plan);
  int earlier_finished = 0, earlier_failed = 0, to_run = 0, resumed = 0, restarts = 0;
  for (const auto& p : plan) {
    earlier_finished += p.found == RunStatus::finished;
    earlier_failed += p.found == RunStatus::failed && !p.run;
    to_run += p.run;
    // A cell still in an earlier Slurm job is followed, not restarted.
    const bool in_previous_job =
        previous && std::find(previous->tasks.begin(), previous->tasks.end(), p.cell.name) != previous->tasks.end();
    if (p.run && p.found == RunStatus::interrupted && !in_previous_job) (resumes(p, spec) ? resumed : restarts) += 1;
  }
  std::string continued;
  if (resumed) continued += fmt::format("{} interrupted, resumed from their checkpoints", resumed);
  if (restarts) continued += fmt::format("{}{} interrupted, restarted", continued.empty() ? "" : "; ", restarts);
  status.print(fmt::format("{} cells in {}: {} finished earlier, {} failed earlier{}, {} to run{}", cells.size(),
                           out.string(), earlier_finished, earlier_failed,
                           earlier_failed ? " (kept; --retry-failed reruns them)" : "", to_run,
                           continued.empty() ? "" : " (" + continued + ")"));
  status.write();

  bool completed = true;
  {
    InterruptGuard guard;
    if (args.launcher == "local") {
      LocalOptions lo;
      lo.workers = args.workers > 0 ? args.workers : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      completed = run_local(status, spec, lo);
    } else {
      SlurmOptions so;
      so.exe = fs::read_symlink("/proc/self/exe").string();
      so.max_parallel = args.workers_given ? args.workers : 0;
      so.poll_seconds = args.poll_seconds;
      so.grace_seconds = std::max(3 * args.poll_seconds, 15.0);
      so.previous = previous;
      completed = run_slurm(status, spec, so);
    }
  }
  status.write();
  status.print("done: " + status.counts_text());
  const StatusCounts n = status.counts();
  if (!completed) {
    status.print("interrupted; run the same command again to resume");
    throw CLI::RuntimeError(130);
  }
  std::string msg;
  if (n.failed > 0) {
    msg = fmt::format("{} of {} cells failed:", n.failed, status.size());
    for (const auto& c : status.cells())
      if (c.status == RunStatus::failed)
        msg += fmt::format("\n  {}: {} (log: {})", c.planned.cell.name, c.note, (c.planned.dir / kLogFile).string());
    msg += "\nrun again with --retry-failed to retry them";
  }
  if (n.interrupted > 0) {
    msg += fmt::format("{}{} of {} cells were interrupted:", msg.empty() ? "" : "\n", n.interrupted, status.size());
    for (const auto& c : status.cells())
      if (c.status == RunStatus::interrupted) msg += fmt::format("\n  {}: {}", c.planned.cell.name, c.note);
    msg += "\nrun the same command again to continue them from their checkpoints";
  }
  if (!msg.empty()) throw std::runtime_error(msg);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a grid of training runs (algos x envs x grid x seeds); see docs/sweeps.md");
  cmd->add_option("file", args->file, "the sweep file (YAML)")->required();
  cmd->add_option("--launcher", args->launcher, "local (a pool of processes here) or slurm (one job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  auto* workers = cmd->add_option("--workers", args->workers,
                                  "local: parallel runs (default: number of cores); slurm: most array tasks at once");
  workers->check(CLI::Range(1, 4096));
  cmd->add_option("--out", args->out, "output directory (default: the file's `out:`, else runs/sweep-<name>)");
  cmd->add_flag("--retry-failed", args->retry_failed, "run cells whose earlier attempt failed again");
  cmd->add_flag("--dry-run", args->dry_run, "validate, list the cells and their commands, run nothing");
  cmd->add_option("--poll-seconds", args->poll_seconds, "slurm: seconds between squeue polls")->check(CLI::Range(0.1, 3600.0));
  cmd->callback([args, workers] {
    args->workers_given = workers->count() > 0;
    run_sweep(*args);
  });
}

}  // namespace ss::cli
