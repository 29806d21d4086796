#pragma once
// Which cells this invocation runs, decided from their run directories (cell_state.hpp):
// finished cells are skipped, failed ones too unless --retry-failed, interrupted ones restart.
#include <filesystem>
#include <string>
#include <vector>

#include "exp/cell_state.hpp"
#include "exp/sweep_spec.hpp"

namespace ss::exp {

struct PlannedCell {
  Cell cell;
  std::filesystem::path dir;  // absolute
  RunStatus found = RunStatus::pending;
  bool run = false;  // launched by this invocation
};

std::vector<PlannedCell> plan_sweep(const std::vector<Cell>& cells, const std::filesystem::path& out_dir,
                                    bool retry_failed);

// Whether an interrupted or retried cell continues from its own checkpoint: its folder holds a
// run (config.yaml intact) of exactly the cell's configuration, but for the keys a resume may
// change. `why` gets the reason when it does not.
bool resumes(const PlannedCell& pc, const SweepSpec& spec, std::string* why = nullptr);

// The `safesac train` command of one cell: `train --resume DIR` when it resumes (above), else
// `train --out DIR ...`, with --overwrite when the folder already holds (part of) a run of another
// configuration (or a damaged one).
std::vector<std::string> train_command(const std::string& exe, const PlannedCell& pc, const SweepSpec& spec);

// Makes the cell's folder ready for an attempt: creates it, removes the previous exit record and
// appends a header to log.txt so attempts stay apart in the log.
void prepare_attempt(const PlannedCell& pc, const std::vector<std::string>& command, const std::string& how);

}  // namespace ss::exp
