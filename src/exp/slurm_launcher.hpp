#pragma once
// Runs the planned cells as one Slurm job array: an sbatch script whose task N reads line N+1 of
// a tasks file (the cell's folder and command), submitted with `sbatch --parsable` and followed
// with squeue (and sacct when accounting is on). The cells' run directories on the shared
// filesystem are the only channel back: the tasks write them, this process only reads them.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "exp/sweep_spec.hpp"
#include "exp/sweep_status.hpp"

namespace ss::exp {

// A job submitted by an earlier invocation (from sweep.json), followed again instead of resubmitted.
struct PreviousJob {
  std::string job_id;
  std::vector<std::string> tasks;  // cell name of each array index
};

struct SlurmOptions {
  std::string exe;           // absolute path of this binary, as the compute nodes see it
  int max_parallel = 0;      // array throttle (%N); 0 = no limit
  double poll_seconds = 5.0;
  double grace_seconds = 15.0;  // how long an ended task may take to show its result on disk
  std::optional<PreviousJob> previous;
};

struct SlurmScriptInput {
  std::string job_name;
  int tasks = 0;
  int max_parallel = 0;
  std::filesystem::path tasks_file, output_dir, workdir, config_dir;
  SlurmResources resources;
};

// The sbatch script text (pure, for tests and for --dry-run).
std::string sbatch_script(const SlurmScriptInput& in);

// One line of the tasks file: the cell folder, then the command, shell-quoted.
std::string task_line(const std::filesystem::path& cell_dir, const std::vector<std::string>& command);

// Array indices in squeue's %i forms: "12_3" -> {3}, "12_[0-2,5%2]" -> {0,1,2,5}; other jobs -> {}.
std::vector<int> array_indices(const std::string& id, const std::string& job_id);

// Scheduler view of one array job: index -> state (PENDING, RUNNING, COMPLETED, FAILED, ...).
// nullopt when squeue could not be asked; `error` then says why.
std::optional<std::map<int, std::string>> squeue_states(const std::string& job_id, std::string* error = nullptr);

// True for states after which a task will not run again (COMPLETED, FAILED, TIMEOUT, ...).
bool terminal_state(const std::string& state);

// Submits and follows. Returns false if a signal asked to stop (the job keeps running).
bool run_slurm(SweepStatus& status, const SweepSpec& spec, const SlurmOptions& options);

}  // namespace ss::exp
