#include "exp/local_launcher.hpp"

#include <cerrno>
#include <csignal>
#include <ctime>
#include <deque>
#include <fstream>
#include <map>
#include <sys/wait.h>

#include <fmt/format.h>

#include "exp/interrupt.hpp"
#include "exp/subprocess.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

std::string last_log_line(const fs::path& log, size_t max_chars) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line.rfind("###", 0) != 0) last = line;
  }
  if (last.size() > max_chars) last = last.substr(0, max_chars) + "...";
  return last;
}

namespace {

void nap_ms(long ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1000000L};
  ::nanosleep(&ts, nullptr);  // a signal cuts it short, which is what we want
}

// The signal that ended a run: killed by it, or (train's convention after SIGINT/SIGTERM, once its
// checkpoint is written) exited with 128 + it. 0 for an ordinary exit.
int ending_signal(int status) {
  if (WIFSIGNALED(status)) return WTERMSIG(status);
  if (WIFEXITED(status) && (WEXITSTATUS(status) == 128 + SIGINT || WEXITSTATUS(status) == 128 + SIGTERM))
    return WEXITSTATUS(status) - 128;
  return 0;
}

}  // namespace

bool run_local(SweepStatus& status, const SweepSpec& spec, const LocalOptions& options) {
  std::deque<size_t> queue;
  for (size_t i = 0; i < status.size(); ++i)
    if (status.cell(i).planned.run) queue.push_back(i);
  std::map<pid_t, size_t> running;
  bool forwarded = false;
  const int workers = std::max(1, options.workers);

  while (!queue.empty() || !running.empty()) {
    const bool stopping = InterruptGuard::requested();
    while (!stopping && !queue.empty() && static_cast<int>(running.size()) < workers) {
      const size_t i = queue.front();
      queue.pop_front();
      CellStatus& c = status.cell(i);
      c.command = train_command(options.exe, c.planned, spec);
      try {
        prepare_attempt(c.planned, c.command, "local run");
        const pid_t pid = spawn_logged(c.command, c.planned.dir / kLogFile);
        c.pid = pid;
        running[pid] = i;
        status.set(i, RunStatus::running, fmt::format("pid {}", pid));
      } catch (const std::exception& e) {
        // A cell that cannot even start (folder not writable, ...) is a failure of that cell only.
        std::error_code ec;
        if (fs::is_directory(c.planned.dir, ec)) write_exit_record(c.planned.dir, {-1, 0, e.what(), ""});
        status.set(i, RunStatus::failed, e.what());
      }
    }
    if (stopping && !forwarded) {
      forwarded = true;
      status.print(fmt::format("stopping on signal {}: waiting for {} running cell(s)", InterruptGuard::signal_number(),
                               running.size()));
      for (const auto& [pid, i] : running) ::kill(pid, SIGTERM);
    }

    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int ws = 0;
      const pid_t r = ::waitpid(it->first, &ws, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) {
        ++it;
        continue;
      }
      reaped = true;
      const size_t i = it->second;
      it = running.erase(it);
      CellStatus& c = status.cell(i);
      c.pid = 0;
      const RunStatus state = cell_state(c.planned.dir);
      if (r > 0 && WIFEXITED(ws) && WEXITSTATUS(ws) == 0 && state == RunStatus::finished) {
        status.set(i, RunStatus::finished);
      } else if (r > 0 && forwarded && (ending_signal(ws) == SIGINT || ending_signal(ws) == SIGTERM)) {
        // No exit record: the next invocation sees it interrupted and continues it.
        status.set(i, RunStatus::interrupted, "stopped with the sweep");
      } else if (r > 0 && ending_signal(ws) != 0) {
        // Killed from outside (a user, the OOM killer): recorded, and continued by the next invocation.
        const std::string how = describe_wait_status(ws);
        write_exit_record(c.planned.dir, {WIFEXITED(ws) ? WEXITSTATUS(ws) : -1, ending_signal(ws), how, ""});
        status.set(i, RunStatus::interrupted, how + "; run the sweep again to continue it from its checkpoint");
      } else {
        std::string how = r < 0 ? std::string("lost (waitpid failed)") : describe_wait_status(ws);
        if (r > 0 && WIFEXITED(ws) && WEXITSTATUS(ws) == 0) how = "exited 0 without writing summary.json";
        // After an exit code (not a signal) the log's last line is usually train's one-line error.
        const std::string last = r > 0 && WIFEXITED(ws) ? last_log_line(c.planned.dir / kLogFile) : std::string();
        ExitRecord rec{r > 0 && WIFEXITED(ws) ? WEXITSTATUS(ws) : -1, 0, how, ""};
        write_exit_record(c.planned.dir, rec);
        status.set(i, RunStatus::failed, last.empty() ? how : how + ": " + last);
      }
    }
    if (!reaped && (!running.empty() || (!queue.empty() && InterruptGuard::requested()))) nap_ms(100);
    if (InterruptGuard::requested() && running.empty()) break;
  }
  return !InterruptGuard::requested();
}

}  // namespace ss::exp
