#pragma once
// The live state of a sweep: one status per cell, a progress line on every change, and
// DIR/sweep.json rewritten (atomically) on every change so another shell can follow along.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exp/sweep_plan.hpp"

namespace ss::exp {

struct CellStatus {
  PlannedCell planned;
  RunStatus status = RunStatus::pending;
  std::string note;                  // why it failed, or that it was skipped
  std::vector<std::string> command;  // the last command launched for it
  long pid = 0;                      // local launcher, while running
  std::string slurm_task;            // "<job>_<index>"
  std::chrono::steady_clock::time_point started{};
  double seconds = 0.0;  // of this invocation's attempt
};

struct StatusCounts {
  int finished = 0, failed = 0, running = 0, pending = 0, interrupted = 0;
};

class SweepStatus {
 public:
  // `meta` is stored at the top of sweep.json (sweep file, launcher, ...). Progress goes to `log`.
  SweepStatus(std::filesystem::path out_dir, nlohmann::ordered_json meta, const std::vector<PlannedCell>& plan,
              std::FILE* log = stderr);

  size_t size() const { return cells_.size(); }
  const std::filesystem::path& out_dir() const { return out_dir_; }
  CellStatus& cell(size_t i) { return cells_[i]; }
  const std::vector<CellStatus>& cells() const { return cells_; }
  StatusCounts counts() const;

  // Changes one cell; prints "<counts> | <cell> <event>" and rewrites sweep.json when it changed.
  void set(size_t i, RunStatus s, const std::string& note = "");
  // Extra top-level data for sweep.json (e.g. the Slurm job); written at the next change.
  void set_meta(const std::string& key, nlohmann::ordered_json value);
  void write() const;
  void print(const std::string& line) const;
  std::string counts_text() const;

 private:
  std::filesystem::path out_dir_;
  nlohmann::ordered_json meta_;
  std::vector<CellStatus> cells_;
  std::FILE* log_;
};

// Reads DIR/sweep.json, checked (null if there is none). Throws std::runtime_error naming the file
// if it is damaged: it is the only record of a Slurm job the sweep may still be following.
nlohmann::json read_sweep_json(const std::filesystem::path& out_dir);

}  // namespace ss::exp
