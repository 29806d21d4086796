#pragma once
// A sweep file (docs/sweeps.md): algorithms x environments x grid axes x seeds, each cell one
// ordinary `safesac train` run. Parsing only checks the sweep file's own structure; whether each
// cell's configuration is valid is decided by the run-config resolver (sweep_validate.hpp).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ss::exp {

struct SlurmResources {
  std::string partition, time, mem, account, qos;
  int cpus_per_task = 1;
  std::vector<std::string> extra;  // further #SBATCH options, verbatim ("--constraint=avx2")
};

struct GridAxis {
  std::string key;                  // dotted config key, e.g. "algo.batch_size"
  std::vector<std::string> values;  // override texts, e.g. "64", "[64,64]"
};

struct SweepSpec {
  std::filesystem::path file;  // where the spec came from (for messages), may be empty
  std::string name;            // job name and default output folder; defaults to the file's stem
  std::vector<std::string> algos, envs;
  std::vector<int64_t> seeds;
  std::string experiment;                            // empty: none
  std::optional<std::filesystem::path> config;       // absolute (resolved against the sweep file)
  std::vector<std::pair<std::string, std::string>> overrides;  // key, value text; file order
  std::vector<GridAxis> grid;                         // file order; the first axis varies slowest
  std::string out;                                    // default output directory (may be empty)
  SlurmResources slurm;
};

struct Cell {
  std::string name;  // folder under the sweep's output directory
  std::string algo, env;
  int64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> grid_values;  // this cell's point on each axis
  // The key=value arguments of `safesac train` (before --out/--overwrite/--config).
  std::vector<std::string> train_overrides;
};

// Throws ss::ConfigError naming the file, line and key on any structural problem.
SweepSpec parse_sweep_yaml(const std::string& text, const std::filesystem::path& file_for_messages);
SweepSpec load_sweep_file(const std::filesystem::path& file);

// Cells in a fixed order (algo, env, grid point, seed). Throws ConfigError if two cells would
// share a folder name.
std::vector<Cell> expand_cells(const SweepSpec& spec);

// The name fragment of one grid value, e.g. ("algo.batch_size", "64") -> "batch_size64".
std::string grid_tag(const std::string& short_key, const std::string& value);

}  // namespace ss::exp
