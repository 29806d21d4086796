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
  CellState found = CellState::pending;
  bool run = false;  // launched by this invocation
};

std::vector<PlannedCell> plan_sweep(const std::vector<Cell>& cells, const std::filesystem::path& out_dir,
                                    bool retry_failed);

// The `safesac train` command of one cell. --overwrite is added when the folder already holds
// (part of) a run, which is exactly the interrupted or retried case.
std::vector<std::string> train_command(const std::string& exe, const PlannedCell& pc, const SweepSpec& spec);

// Makes the cell's folder ready for an attempt: creates it, removes the previous exit record and
// appends a header to log.txt so attempts stay apart in the log.
void prepare_attempt(const PlannedCell& pc, const std::vector<std::string>& command, const std::string& how);

}  // namespace ss::exp
