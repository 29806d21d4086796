#pragma once
// Child processes for the sweep: started with posix_spawn (not system()) so the sweep knows each
// child's pid, can wait for several at once and never goes through a shell.
#include <filesystem>
#include <string>
#include <sys/types.h>
#include <vector>

namespace ss::exp {

// Starts argv[0] (searched in PATH if it has no '/') with stdin from /dev/null and stdout and
// stderr appended to `log`. Returns the pid; throws std::runtime_error if it cannot start.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::filesystem::path& log);

struct CaptureResult {
  int exit_code = -1;  // -1 when the program could not be started or was killed
  std::string output;  // stdout, then stderr when `merge_stderr`
};

// Runs argv to completion and collects its output: for short queries (sbatch, squeue, sacct).
CaptureResult run_capture(const std::vector<std::string>& argv, bool merge_stderr = true);

// "exit code 3", "killed by signal 9": how a waitpid status reads in a log or progress line.
std::string describe_wait_status(int status);

// One argument quoted for a POSIX shell ('...' with embedded quotes spliced), for scripts and logs.
std::string shell_quote(const std::string& arg);
std::string shell_join(const std::vector<std::string>& argv);

// True if `name` is an executable found in PATH.
bool in_path(const std::string& name);

}  // namespace ss::exp
