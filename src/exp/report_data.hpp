#pragma once
// The data behind `safesac report`: run directories found under the given paths, grouped by
// algorithm, environment and whatever configuration differs within that pair, and the per-step
// mean and std over each group's seeds.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "run/metrics_table.hpp"
#include "run/run_info.hpp"

namespace ss::exp {

struct RunData {
  std::filesystem::path dir;
  std::string algo, env, experiment;
  int64_t seed = 0;
  std::map<std::string, std::string> config;  // dotted key -> value text, of the resolved config.yaml
  MetricsTable metrics;
  std::optional<RunInfo> info;                // run.json (none in a directory of format 1)
  bool finished = false;                      // summary.json present
  double env_steps = 0, wall_seconds = NAN, eval_return = NAN, eval_cost = NAN, train_cost_rate = NAN;
  double summary_budget = NAN;
  double algo_budget = NAN;  // algo.budget where the algorithm has the key and sets it (algos' budget_from)

  // (env_steps, value) for the finite values of one column.
  std::vector<std::pair<double, double>> column(const std::string& name) const;
};

// Every directory at or below `roots` holding config.yaml and metrics.csv, in path order.
// Unreadable runs (and those whose config.yaml this build no longer resolves) are skipped with a
// warning in `warnings`.
std::vector<RunData> load_runs(const std::vector<std::filesystem::path>& roots, std::vector<std::string>& warnings);
// Throws std::runtime_error naming the damaged or missing file; what it read around (a damaged
// summary.json: the run reads as unfinished) goes to `warnings`.
RunData load_run(const std::filesystem::path& dir, std::vector<std::string>& warnings);

struct EnvFacts {
  bool known = false;  // the run's config still resolves to an environment
  bool has_cost = false;
  int episode_steps = 0;
  double budget = NAN;  // NaN when there is no cost to limit
};

struct Group {
  std::string algo, env;
  std::vector<std::pair<std::string, std::string>> tags;  // config keys that set this group apart
  std::string label;                                      // "safesac pendulum_safe batch_size=64"
  std::string id;                                         // file-name safe
  std::vector<size_t> runs;                               // indices into the run list, by seed
  EnvFacts env_facts;
  // The limit on episodic cost the group's agents were held to: algo.budget where the algorithm has one
  // and it is set (>= 0), else the world's; NaN without a cost. Verdicts and tables compare with it.
  double budget = NAN;
  bool has_budget() const { return env_facts.has_cost && std::isfinite(budget); }
};

std::vector<Group> group_runs(const std::vector<RunData>& runs);

// What the environment says about cost (budget, episode length): the run's run.json, else (format 1)
// the budget of its summary.json.
EnvFacts env_facts_of(const RunData& run);

struct Aggregate {
  std::vector<double> x;            // env steps present in any run, ascending
  std::vector<double> mean, std;    // NaN where no run has a value
  std::vector<int> n;               // runs contributing at each step
};

// Mean and (population) std over the group's runs at each env step of `column`.
Aggregate aggregate(const std::vector<RunData>& runs, const Group& g, const std::string& column);

struct Stat {
  double mean = NAN, std = NAN;
  int n = 0;
};
Stat stat_of(const std::vector<double>& values);  // over the finite values

// The final numbers of a group (from summary.json, or the last metrics row of an unfinished run).
struct GroupSummary {
  Stat eval_return, eval_cost, train_cost_rate, wall_seconds, env_steps;
  int runs = 0, finished = 0;
};
GroupSummary summarize(const std::vector<RunData>& runs, const Group& g);

// The curves a report draws, in order.
struct MetricInfo {
  std::string column, id, title, y_label;
  enum class Budget { none, episode, per_step } budget = Budget::none;
};
const std::vector<MetricInfo>& report_metrics();

}  // namespace ss::exp
