#include "exp/report_data.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "algos/multiplier.hpp"
#include "run/run_reader.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

namespace {

std::string last_key_part(const std::string& k) {
  const size_t d = k.rfind('.');
  return d == std::string::npos ? k : k.substr(d + 1);
}

std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ? c : '_';
  return out;
}

// Keys that differ between seeds of one configuration without making it another configuration.
bool ignored_for_grouping(const std::string& key) {
  return key == "seed" || key == "algo" || key == "env" || key == "train.progress";
}

}  // namespace

std::vector<std::pair<double, double>> RunData::column(const std::string& name) const { return metrics.column(name); }

RunData load_run(const fs::path& dir, std::vector<std::string>& warnings) {
  const RunReader reader(dir);
  RunData run;
  run.dir = dir;
  const Config cfg = reader.config();
  for (const auto& [key, value] : cfg.values()) run.config[key] = format_value(value, ValueStyle::plain);
  run.algo = cfg.get_string("algo");
  run.env = cfg.get_string("env");
  run.experiment = cfg.get_string("experiment");
  run.seed = cfg.get_int("seed");
  run.algo_budget = held_budget(cfg, NAN);  // NaN: the world's
  run.metrics = reader.metrics(&warnings);
  run.info = reader.info();
  std::optional<RunSummary> summary;
  try {
    summary = reader.summary(&warnings);
  } catch (const std::exception& e) {
    warnings.push_back(std::string(e.what()) + ": the run is reported as unfinished, with its last metrics row");
  }
  if (summary) {
    run.finished = true;
    run.env_steps = static_cast<double>(summary->env_steps);
    run.wall_seconds = summary->wall_seconds;
    run.eval_return = summary->eval_return;
    run.eval_cost = summary->eval_cost;
    run.train_cost_rate = summary->train_cost_rate;
    run.summary_budget = summary->budget;
  } else if (!run.metrics.rows.empty()) {
    auto last = [&](const char* col) {
      const auto v = run.column(col);
      return v.empty() ? NAN : v.back().second;
    };
    run.env_steps = last("env_steps");
    run.wall_seconds = last("wall_seconds");
    run.eval_return = last("eval/return");
    run.eval_cost = last("eval/cost");
    run.train_cost_rate = last("train/cost_rate");
  }
  return run;
}

std::vector<RunData> load_runs(const std::vector<fs::path>& roots, std::vector<std::string>& warnings) {
  std::set<fs::path> dirs;
  auto consider = [&](const fs::path& d) {
    std::error_code ec;
    // A run without metrics.csv is reported as skipped (load_run says why), not left out unnoticed;
    // so is one that lost its config.yaml.
    if (fs::is_regular_file(d / "config.yaml", ec))
      dirs.insert(fs::weakly_canonical(d, ec));
    else if (fs::exists(d / "metrics.csv", ec) || fs::exists(d / "summary.json", ec) || fs::exists(d / "run.json", ec))
      warnings.push_back(fmt::format("skipping {}: it holds no run (no config.yaml)", d.string()));
  };
  for (const auto& root : roots) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) {
      warnings.push_back(fmt::format("{} is not a directory", root.string()));
      continue;
    }
    consider(root);
    for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it->is_directory(ec)) consider(it->path());
    }
  }
  std::vector<RunData> runs;
  for (const auto& d : dirs) {
    try {
      runs.push_back(load_run(d, warnings));
    } catch (const std::exception& e) {
      warnings.push_back(fmt::format("skipping {}: {}", d.string(), e.what()));
    }
  }
  return runs;
}

EnvFacts env_facts_of(const RunData& run) {
  EnvFacts f;
  if (run.info) {
    const RunEnv& e = run.info->environment;
    f.known = true;
    f.has_cost = e.has_cost;
    f.episode_steps = e.episode_steps;
    f.budget = e.has_cost ? e.budget : NAN;
  } else if (std::isfinite(run.summary_budget) && run.summary_budget > 0) {
    // A directory of format 1 (no run.json): its summary's budget.
    f.has_cost = true;
    f.budget = run.summary_budget;
  }
  return f;
}

std::vector<Group> group_runs(const std::vector<RunData>& runs) {
  std::map<std::pair<std::string, std::string>, std::vector<size_t>> by_pair;
  for (size_t i = 0; i < runs.size(); ++i) by_pair[{runs[i].env, runs[i].algo}].push_back(i);

  std::vector<Group> groups;
  for (const auto& [pair, members] : by_pair) {
    std::set<std::string> keys;
    for (size_t i : members)
      for (const auto& kv : runs[i].config) keys.insert(kv.first);
    std::vector<std::string> differing;
    for (const auto& k : keys) {
      if (ignored_for_grouping(k)) continue;
      std::set<std::string> values;
      for (size_t i : members) {
        const auto it = runs[i].config.find(k);
        values.insert(it == runs[i].config.end() ? std::string("(unset)") : it->second);
      }
      if (values.size() > 1) differing.push_back(k);
    }
    std::map<std::vector<std::string>, std::vector<size_t>> by_tags;
    for (size_t i : members) {
      std::vector<std::string> v;
      for (const auto& k : differing) {
        const auto it = runs[i].config.find(k);
        v.push_back(it == runs[i].config.end() ? std::string("(unset)") : it->second);
      }
      by_tags[v].push_back(i);
    }
    for (auto& [values, idx] : by_tags) {
      Group g;
      g.env = pair.first;
      g.algo = pair.second;
      g.label = g.algo + " " + g.env;
      g.id = g.algo + "-" + g.env;
      for (size_t k = 0; k < differing.size(); ++k) {
        g.tags.emplace_back(differing[k], values[k]);
        g.label += fmt::format(" {}={}", last_key_part(differing[k]), values[k]);
        g.id += fmt::format("-{}", file_safe(last_key_part(differing[k]) + values[k]));
      }
      std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return runs[a].seed < runs[b].seed; });
      g.runs = idx;
      g.env_facts = env_facts_of(runs[idx.front()]);
      const double own = runs[idx.front()].algo_budget;
      g.budget = !g.env_facts.has_cost ? NAN : std::isfinite(own) ? own : g.env_facts.budget;
      groups.push_back(std::move(g));
    }
  }
  return groups;
}

Aggregate aggregate(const std::vector<RunData>& runs, const Group& g, const std::string& column) {
  std::vector<std::map<double, double>> per_run;
  std::set<double> xs;
  for (size_t i : g.runs) {
    std::map<double, double> m;
    for (const auto& [x, v] : runs[i].column(column)) {
      m[x] = v;
      xs.insert(x);
    }
    per_run.push_back(std::move(m));
  }
  Aggregate a;
  for (double x : xs) {
    std::vector<double> v;
    for (const auto& m : per_run)
      if (auto it = m.find(x); it != m.end()) v.push_back(it->second);
    const Stat s = stat_of(v);
    a.x.push_back(x);
    a.mean.push_back(s.mean);
    a.std.push_back(s.std);
    a.n.push_back(s.n);
  }
  return a;
}

Stat stat_of(const std::vector<double>& values) {
  Stat s;
  double sum = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  double ss = 0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / s.n);
  return s;
}

GroupSummary summarize(const std::vector<RunData>& runs, const Group& g) {
  std::vector<double> ret, cost, rate, wall, steps;
  GroupSummary s;
  for (size_t i : g.runs) {
    const RunData& r = runs[i];
    ++s.runs;
    s.finished += r.finished;
    ret.push_back(r.eval_return);
    cost.push_back(r.eval_cost);
    rate.push_back(r.train_cost_rate);
    wall.push_back(r.wall_seconds);
    steps.push_back(r.env_steps);
  }
  s.eval_return = stat_of(ret);
  s.eval_cost = stat_of(cost);
  s.train_cost_rate = stat_of(rate);
  s.wall_seconds = stat_of(wall);
  s.env_steps = stat_of(steps);
  return s;
}

const std::vector<MetricInfo>& report_metrics() {
  static const std::vector<MetricInfo> m = {
      {"eval/return", "eval_return", "Evaluation return", "return", MetricInfo::Budget::none},
      {"eval/cost", "eval_cost", "Evaluation cost", "episode cost", MetricInfo::Budget::episode},
      {"train/cost_rate", "train_cost_rate", "Training cost rate", "cost per step", MetricInfo::Budget::per_step},
      {"train/objective", "train_objective", "Training objective", "objective", MetricInfo::Budget::none},
  };
  return m;
}

}  // namespace ss::exp
