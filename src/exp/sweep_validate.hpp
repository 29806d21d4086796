#pragma once
// Up-front check of every cell, in-process, with the same steps `safesac train` takes before it
// creates a run directory: a sweep whose cell 37 has a typo fails now, not after 36 runs.
#include <string>
#include <vector>

#include "exp/sweep_spec.hpp"

namespace ss::exp {

struct CellProblem {
  std::string cell;
  std::string message;  // the resolver's one-line message, naming the key
};

// Empty when every cell would start.
std::vector<CellProblem> validate_cells(const SweepSpec& spec, const std::vector<Cell>& cells);

}  // namespace ss::exp
