#include "exp/slurm_launcher.hpp"

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "base/atomic_file.hpp"
#include "base/config.hpp"
#include "exp/interrupt.hpp"
#include "exp/local_launcher.hpp"
#include "exp/subprocess.hpp"

namespace ss::exp {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string task_line(const fs::path& cell_dir, const std::vector<std::string>& command) {
  std::vector<std::string> all = {cell_dir.string()};
  all.insert(all.end(), command.begin(), command.end());
  return shell_join(all);
}

std::string sbatch_script(const SlurmScriptInput& in) {
  const SlurmResources& r = in.resources;
  std::string s = "#!/bin/bash\n";
  s += fmt::format("#SBATCH --job-name={}\n", in.job_name);
  s += fmt::format("#SBATCH --array=0-{}{}\n", in.tasks - 1, in.max_parallel > 0 ? fmt::format("%{}", in.max_parallel) : "");
  s += fmt::format("#SBATCH --output={}\n", (in.output_dir / "%A_%a.out").string());
  s += "#SBATCH --open-mode=append\n";
  s += fmt::format("#SBATCH --chdir={}\n", in.workdir.string());
  s += fmt::format("#SBATCH --cpus-per-task={}\n", r.cpus_per_task);
  s += "#SBATCH --ntasks=1\n";
  if (!r.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", r.partition);
  if (!r.time.empty()) s += fmt::format("#SBATCH --time={}\n", r.time);
  if (!r.mem.empty()) s += fmt::format("#SBATCH --mem={}\n", r.mem);
  if (!r.account.empty()) s += fmt::format("#SBATCH --account={}\n", r.account);
  if (!r.qos.empty()) s += fmt::format("#SBATCH --qos={}\n", r.qos);
  for (const auto& e : r.extra) s += fmt::format("#SBATCH {}\n", e);
  s += R"SH(
# Written by `safesac sweep`. Array task N runs line N+1 of the tasks file: a cell folder, then
# its `safesac train` command. The task writes only that folder; exit.json (tagged with this
# task's id) tells the sweep how the attempt ended, even when the run died before summary.json.
set -u
)SH";
  s += fmt::format("export SAFESAC_CONFIG_DIR={}\n", shell_quote(in.config_dir.string()));
  s += fmt::format("tasks={}\n", shell_quote(in.tasks_file.string()));
  s += R"SH(task_id=${SLURM_ARRAY_TASK_ID:?this script runs as a Slurm array task}
job="${SLURM_ARRAY_JOB_ID:-0}_${task_id}"
line=$(sed -n "$((task_id + 1))p" "$tasks")
if [ -z "$line" ]; then
  echo "safesac sweep: no line $((task_id + 1)) in $tasks" >&2
  exit 2
fi
eval "set -- $line"
cell=$1
shift
mkdir -p "$cell" || exit 2
rm -f "$cell/exit.json"
record() {
  printf '{"exit_code": %d, "signal": %d, "reason": "%s", "slurm_job": "%s", "host": "%s"}\n' \
    "$1" "$2" "$3" "$job" "$(hostname)" > "$cell/exit.json.tmp" && mv -f "$cell/exit.json.tmp" "$cell/exit.json"
}
{
  printf '### safesac sweep: slurm task %s on %s at %s\n' "$job" "$(hostname)" "$(date '+%F %T')"
  printf '### %s\n' "$*"
} >> "$cell/log.txt"
echo "safesac sweep: task $job runs $cell"
"$@" >> "$cell/log.txt" 2>&1 < /dev/null &
child=$!
trap 'kill -TERM "$child" 2>/dev/null; wait "$child"; record 143 15 "stopped by Slurm (time limit, scancel or preemption)"; exit 143' TERM INT
wait "$child"
rc=$?
if [ "$rc" -eq 0 ] && [ -f "$cell/summary.json" ]; then
  record 0 0 "finished"
elif [ "$rc" -gt 128 ]; then
  record "$rc" $((rc - 128)) "killed by signal $((rc - 128))"
else
  record "$rc" 0 "exit code $rc"
fi
echo "safesac sweep: task $job ended with $rc"
exit "$rc"
)SH";
  return s;
}

std::vector<int> array_indices(const std::string& id, const std::string& job_id) {
  std::vector<int> out;
  const std::string prefix = job_id + "_";
  if (id.rfind(prefix, 0) != 0) return out;
  std::string rest = id.substr(prefix.size());
  if (rest.empty()) return out;
  if (rest.front() != '[') {
    try {
      size_t pos = 0;
      const int v = std::stoi(rest, &pos);
      if (pos == rest.size()) out.push_back(v);
    } catch (const std::exception&) {
    }
    return out;
  }
  // "[0-3,7%2]": ranges and single indices, an optional throttle after '%'.
  rest = rest.substr(1, rest.find(']') == std::string::npos ? std::string::npos : rest.find(']') - 1);
  rest = rest.substr(0, rest.find('%'));
  std::stringstream ss(rest);
  std::string part;
  while (std::getline(ss, part, ',')) {
    try {
      const size_t dash = part.find('-');
      const int a = std::stoi(part.substr(0, dash));
      const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
      for (int k = a; k <= b && k - a < 1000000; ++k) out.push_back(k);
    } catch (const std::exception&) {
    }
  }
  return out;
}

namespace {

std::map<int, std::string> parse_state_lines(const std::string& text, const std::string& job_id) {
  std::map<int, std::string> states;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    const size_t bar = line.find('|');
    if (bar == std::string::npos) continue;
    std::string state = line.substr(bar + 1);
    state = state.substr(0, state.find_first_of(" |\r"));  // "CANCELLED by 0" -> CANCELLED
    for (int k : array_indices(line.substr(0, bar), job_id)) states[k] = state;
  }
  return states;
}

// sacct only knows jobs when accounting storage is configured; without it, it fails and we rely
// on squeue (which keeps ended jobs for MinJobAge) and the run directories.
std::optional<std::map<int, std::string>> sacct_states(const std::string& job_id) {
  const auto r = run_capture({"sacct", "-n", "-P", "-X", "-j", job_id, "-o", "JobID,State"}, false);
  if (r.exit_code != 0) return std::nullopt;
  return parse_state_lines(r.output, job_id);
}

bool waiting_state(const std::string& s) {
  static const std::set<std::string> w = {"PENDING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING",
                                          "SUSPENDED", "STOPPED", "RESV_DEL_HOLD", "SPECIAL_EXIT"};
  return w.count(s) != 0;
}

bool running_state(const std::string& s) {
  static const std::set<std::string> r = {"RUNNING", "CONFIGURING", "COMPLETING", "STAGE_OUT", "SIGNALING"};
  return r.count(s) != 0;
}

void nap(double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until && !InterruptGuard::requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

// Follows one array job until each of its tasks is finished or failed.
bool follow_job(SweepStatus& status, const std::string& job_id, const std::map<int, size_t>& tasks,
                const SlurmOptions& opt) {
  const fs::path out_dir = status.out_dir();
  std::map<int, Clock::time_point> ended_since;
  std::optional<Clock::time_point> squeue_failing_since;
  bool sacct_usable = true;
  auto is_final = [&](size_t i) {
    const RunStatus s = status.cell(i).status;
    return s == RunStatus::finished || s == RunStatus::failed || s == RunStatus::interrupted;
  };

  while (true) {
    bool all_final = true;
    for (const auto& [k, i] : tasks) all_final = all_final && is_final(i);
    if (all_final) return true;
    if (InterruptGuard::requested()) {
      status.print(fmt::format("detached: job {} keeps running; run the same command again to follow it, or "
                               "`scancel {}` to stop it",
                               job_id, job_id));
      return false;
    }

    std::string err;
    const auto queue = squeue_states(job_id, &err);
    if (!queue) {
      if (!squeue_failing_since) {
        squeue_failing_since = Clock::now();
        status.print("squeue failed (will keep trying): " + err);
      } else if (Clock::now() - *squeue_failing_since > std::chrono::minutes(5)) {
        throw std::runtime_error(fmt::format("squeue has failed for 5 minutes ({}); job {} may still be running", err,
                                             job_id));
      }
      nap(opt.poll_seconds);
      continue;
    }
    if (squeue_failing_since) status.print("squeue answers again");
    squeue_failing_since.reset();

    std::optional<std::map<int, std::string>> accounting;
    bool asked_sacct = false;
    for (const auto& [k, i] : tasks) {
      if (is_final(i)) continue;
      CellStatus& c = status.cell(i);
      const std::string task = fmt::format("{}_{}", job_id, k);
      const fs::path dir = c.planned.dir;
      if (cell_state(dir) == RunStatus::finished) {
        status.set(i, RunStatus::finished, "");
        continue;
      }
      if (const auto rec = read_exit_record(dir); rec && rec->slurm_job == task) {
        // After a plain exit code the log's last line is usually train's one-line error.
        const std::string last = rec->signal == 0 && rec->exit_code > 0 ? last_log_line(dir / kLogFile) : std::string();
        if (rec->signal != 0)
          status.set(i, RunStatus::interrupted, rec->reason + "; the next invocation continues it from its checkpoint");
        else
          status.set(i, RunStatus::failed, last.empty() ? rec->reason : fmt::format("{}: {}", rec->reason, last));
        continue;
      }
      std::string state;
      if (auto it = queue->find(k); it != queue->end()) {
        state = it->second;
      } else {
        if (!asked_sacct && sacct_usable) {
          asked_sacct = true;
          accounting = sacct_states(job_id);
          if (!accounting) sacct_usable = false;
        }
        if (accounting)
          if (auto it = accounting->find(k); it != accounting->end()) state = it->second;
      }
      if (waiting_state(state)) {
        status.set(i, RunStatus::pending, "queued as " + task);
      } else if (running_state(state)) {
        status.set(i, RunStatus::running, "on Slurm as " + task);
      } else {
        // Ended (or forgotten by the scheduler) without a result on disk yet: give the shared
        // filesystem a moment before calling it a failure.
        const auto first = ended_since.emplace(k, Clock::now()).first->second;
        if (Clock::now() - first >= std::chrono::duration<double>(opt.grace_seconds)) {
          const std::string where = (out_dir / "slurm" / (task + ".out")).string();
          status.set(i, RunStatus::failed,
                     state.empty() ? fmt::format("left the queue without summary.json or exit.json (see {})", where)
                                   : fmt::format("Slurm state {} without summary.json (see {})", state, where));
        }
      }
    }
    nap(opt.poll_seconds);
  }
}

}  // namespace

bool terminal_state(const std::string& s) { return !s.empty() && !waiting_state(s) && !running_state(s); }

std::optional<std::map<int, std::string>> squeue_states(const std::string& job_id, std::string* error) {
  const auto r = run_capture({"squeue", "-h", "-r", "-j", job_id, "--states=all", "-o", "%i|%T"});
  if (r.exit_code != 0) {
    // A job purged from the controller's memory is no error: it simply has no tasks left to show.
    if (r.output.find("Invalid job id") != std::string::npos) return std::map<int, std::string>{};
    if (error) *error = r.output.empty() ? fmt::format("exit code {}", r.exit_code) : r.output;
    while (error && !error->empty() && (error->back() == '\n' || error->back() == '\r')) error->pop_back();
    return std::nullopt;
  }
  return parse_state_lines(r.output, job_id);
}

bool run_slurm(SweepStatus& status, const SweepSpec& spec, const SlurmOptions& opt) {
  const fs::path out_dir = status.out_dir();
  std::set<size_t> attached;

  if (opt.previous) {
    std::map<int, size_t> tasks;
    for (size_t k = 0; k < opt.previous->tasks.size(); ++k)
      for (size_t i = 0; i < status.size(); ++i)
        if (status.cell(i).planned.cell.name == opt.previous->tasks[k] && status.cell(i).planned.run) {
          tasks[static_cast<int>(k)] = i;
          attached.insert(i);
          status.cell(i).slurm_task = fmt::format("{}_{}", opt.previous->job_id, k);
        }
    status.set_meta("slurm", {{"job_id", opt.previous->job_id}, {"tasks", opt.previous->tasks}});
    status.print(fmt::format("following job {} submitted earlier ({} of its cells still to report)",
                             opt.previous->job_id, tasks.size()));
    if (!follow_job(status, opt.previous->job_id, tasks, opt)) return false;
  }

  std::vector<size_t> todo;
  for (size_t i = 0; i < status.size(); ++i)
    if (status.cell(i).planned.run && !attached.count(i) && status.cell(i).status == RunStatus::pending) todo.push_back(i);
  if (todo.empty()) return true;

  const fs::path slurm_dir = out_dir / "slurm";
  const std::string out_text = slurm_dir.string();
  if (out_text.find_first_of(" \t\n%") != std::string::npos)
    throw std::runtime_error(fmt::format("--launcher slurm: the output directory {} must not contain spaces or '%' "
                                         "(sbatch reads #SBATCH paths unquoted)",
                                         out_dir.string()));
  fs::create_directories(slurm_dir);
  std::string stamp = timestamp();
  for (int n = 2; fs::exists(slurm_dir / ("job-" + stamp + ".sbatch")); ++n) stamp = timestamp() + fmt::format("-{}", n);
  const fs::path tasks_file = slurm_dir / ("job-" + stamp + ".tasks");
  const fs::path script_file = slurm_dir / ("job-" + stamp + ".sbatch");

  std::string lines;
  std::vector<std::string> names;
  for (size_t i : todo) {
    CellStatus& c = status.cell(i);
    c.command = train_command(opt.exe, c.planned, spec);
    lines += task_line(c.planned.dir, c.command) + "\n";
    names.push_back(c.planned.cell.name);
  }
  write_file_atomic(tasks_file, lines);
  SlurmScriptInput in;
  in.job_name = "safesac-" + spec.name;
  in.tasks = static_cast<int>(todo.size());
  in.max_parallel = opt.max_parallel;
  in.tasks_file = tasks_file;
  in.output_dir = slurm_dir;
  in.workdir = fs::current_path();
  in.config_dir = fs::absolute(default_config_dir());
  in.resources = spec.slurm;
  write_file_atomic(script_file, sbatch_script(in));

  const auto r = run_capture({"sbatch", "--parsable", script_file.string()});
  std::string out = r.output;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r' || out.back() == ' ')) out.pop_back();
  if (r.exit_code != 0)
    throw std::runtime_error(fmt::format("sbatch {} failed ({}): {}", script_file.string(),
                                         r.exit_code < 0 ? "could not run sbatch" : fmt::format("exit code {}", r.exit_code),
                                         out));
  // --parsable prints "<job id>[;<cluster>]", possibly after warnings on earlier lines.
  std::string job_id = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
  job_id = job_id.substr(0, job_id.find(';'));
  if (job_id.empty() || job_id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error(fmt::format("sbatch --parsable printed no job id: {}", out));

  std::map<int, size_t> tasks;
  for (size_t k = 0; k < todo.size(); ++k) {
    tasks[static_cast<int>(k)] = todo[k];
    status.cell(todo[k]).slurm_task = fmt::format("{}_{}", job_id, k);
  }
  status.set_meta("slurm", {{"job_id", job_id}, {"script", script_file.string()}, {"tasks", names}});
  status.print(fmt::format("submitted job {} with {} array task(s): {}", job_id, todo.size(), script_file.string()));
  for (size_t k = 0; k < todo.size(); ++k) status.set(todo[k], RunStatus::pending, fmt::format("queued as {}_{}", job_id, k));
  return follow_job(status, job_id, tasks, opt);
}

}  // namespace ss::exp
