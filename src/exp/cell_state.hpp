#pragma once
// What a cell's run directory says about it. The directory is the only record that survives the
// sweep process (and the only channel from a Slurm task), so state is always re-read from disk.
//   finished:    summary.json exists (train writes it last)
//   failed:      no summary, and exit.json records that the last attempt exited with an error
//   interrupted: a run was started (config.yaml or metrics) and either nothing recorded its end or
//                exit.json records a signal (killed, stopped by Slurm): it continues from its checkpoint
//   pending:     nothing yet (an empty folder or one with only log.txt)
#include <filesystem>
#include <optional>
#include <string>

namespace ss::exp {

// One status for a cell, read from disk (cell_state) or held live by a sweep (sweep_status.hpp).
// The disk never says running: a run that is not finished, failed or pending reads as interrupted.
// Held live, interrupted means this invocation's attempt was stopped by a signal (killed, Slurm's time
// limit); either way the next invocation continues it from its checkpoint.
enum class RunStatus { pending, running, finished, failed, interrupted };

const char* to_string(RunStatus s);

inline constexpr const char* kExitFile = "exit.json";
inline constexpr const char* kLogFile = "log.txt";

struct ExitRecord {
  int exit_code = 0;
  int signal = 0;
  std::string reason;     // free text, e.g. "killed by signal 9 (SIGKILL)"
  std::string slurm_job;  // "<job>_<index>" when a Slurm task wrote it: tells this attempt's record from an older one
};

RunStatus cell_state(const std::filesystem::path& dir);

std::optional<ExitRecord> read_exit_record(const std::filesystem::path& dir);
void write_exit_record(const std::filesystem::path& dir, const ExitRecord& rec);

}  // namespace ss::exp
