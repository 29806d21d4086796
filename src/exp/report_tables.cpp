#include "exp/report_tables.hpp"

#include <cmath>

#include <fmt/format.h>

namespace ss::exp {

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csv_num(double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : std::string(); }

std::string tags_text(const Group& g) {
  std::string t;
  for (const auto& [k, v] : g.tags) {
    if (!t.empty()) t += ";";
    t += k + "=" + v;
  }
  return t;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// The header, then one line per group, made by `row` from the group and its summary over seeds.
template <class Row>
std::string group_table(const std::vector<RunData>& runs, const std::vector<Group>& groups, std::string header,
                        Row row) {
  for (const auto& g : groups) header += row(g, summarize(runs, g));
  return header;
}

}  // namespace

std::string mean_pm_std(const Stat& s, int decimals) {
  if (s.n == 0) return "n/a";
  return fmt::format("{:.{}f} \u00b1 {:.{}f}", s.mean, decimals, s.std, decimals);
}

std::string budget_text(const Group& g) {
  if (!g.has_budget()) return "";
  return fmt::format("{:.6g}", g.budget);
}

std::string summary_csv(const std::vector<RunData>& runs, const std::vector<Group>& groups) {
  const char* header =
      "group,algo,env,tags,seeds,finished,env_steps,eval_return_mean,eval_return_std,eval_cost_mean,eval_cost_std,"
      "train_cost_rate_mean,train_cost_rate_std,wall_seconds_mean,wall_seconds_std,budget\n";
  return group_table(runs, groups, header, [](const Group& g, const GroupSummary& m) {
    return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(g.label), csv_field(g.algo),
                       csv_field(g.env), csv_field(tags_text(g)), m.runs, m.finished, csv_num(m.env_steps.mean),
                       csv_num(m.eval_return.mean), csv_num(m.eval_return.std), csv_num(m.eval_cost.mean),
                       csv_num(m.eval_cost.std), csv_num(m.train_cost_rate.mean), csv_num(m.train_cost_rate.std),
                       csv_num(m.wall_seconds.mean), csv_num(m.wall_seconds.std), budget_text(g));
  });
}

std::string summary_markdown(const std::vector<RunData>& runs, const std::vector<Group>& groups) {
  const char* header =
      "| group | seeds | env steps | eval return | eval cost | budget | train cost rate | wall time (s) |\n"
      "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  std::string s = group_table(runs, groups, header, [](const Group& g, const GroupSummary& m) {
    const std::string seeds = m.finished == m.runs ? fmt::format("{}", m.runs)
                                                   : fmt::format("{} ({} unfinished)", m.runs, m.runs - m.finished);
    const std::string budget = budget_text(g);
    return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", md_cell(g.label), seeds,
                       std::isfinite(m.env_steps.mean) ? fmt::format("{:.0f}", m.env_steps.mean) : "n/a",
                       mean_pm_std(m.eval_return, 1), mean_pm_std(m.eval_cost, 2), budget.empty() ? "-" : budget,
                       mean_pm_std(m.train_cost_rate, 4), mean_pm_std(m.wall_seconds, 1));
  });
  s += "\nMean \u00b1 std over seeds (population std). Final values come from each run's summary.json, or its last "
       "metrics row when it has not finished.\n";
  return s;
}

}  // namespace ss::exp
