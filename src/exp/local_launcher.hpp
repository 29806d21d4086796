#pragma once
// Runs the planned cells on this machine: a pool of worker processes, each a `safesac train`
// child whose output goes to the cell's log.txt. One cell's failure is recorded and the pool
// moves on.
#include <string>

#include "exp/sweep_spec.hpp"
#include "exp/sweep_status.hpp"

namespace ss::exp {

struct LocalOptions {
  int workers = 1;
  std::string exe = "/proc/self/exe";  // the same binary, whatever its path or name
};

// Returns false if a signal asked the sweep to stop (the cells it cut short stay interrupted).
bool run_local(SweepStatus& status, const SweepSpec& spec, const LocalOptions& options);

// The last non-empty line of a log (usually train's one-line error), at most `max_chars` long.
std::string last_log_line(const std::filesystem::path& log, size_t max_chars = 200);

}  // namespace ss::exp
