#include "exp/report_charts.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ss::exp {

std::vector<std::string> report_envs(const std::vector<Group>& groups) {
  std::vector<std::string> envs;
  for (const auto& g : groups)
    if (std::find(envs.begin(), envs.end(), g.env) == envs.end()) envs.push_back(g.env);
  return envs;
}

namespace {
std::string short_number(double v) { return fmt::format("{:.6g}", v); }
}  // namespace

std::vector<ChartData> build_charts(const std::vector<RunData>& runs, const std::vector<Group>& groups) {
  std::vector<ChartData> charts;
  for (const auto& env : report_envs(groups)) {
    for (const auto& metric : report_metrics()) {
      ChartData c;
      c.env = env;
      c.id = env + "-" + metric.id;
      c.metric = metric;
      size_t color = 0;
      for (size_t gi = 0; gi < groups.size(); ++gi) {
        if (groups[gi].env != env) continue;
        // Colours follow the group's place in its environment, so they match across its charts.
        const std::string col = series_color(color++);
        Aggregate a = aggregate(runs, groups[gi], metric.column);
        if (std::none_of(a.mean.begin(), a.mean.end(), [](double v) { return std::isfinite(v); })) continue;
        c.curves.push_back({gi, col, std::move(a)});
      }
      // The line is the budget the chart's groups were held to (algo.budget where a run sets it, else the
      // world's): a run at algo.budget=15 on a world of 25 is judged against 15. Groups held to different
      // budgets get the tightest, labelled as such.
      double tightest = NAN;
      bool differ = false;
      int episode_steps = 0;
      for (const auto& curve : c.curves) {
        const Group& g = groups[curve.group];
        if (!g.has_budget()) continue;
        if (std::isfinite(tightest) && g.budget != tightest) differ = true;
        if (!std::isfinite(tightest) || g.budget < tightest) tightest = g.budget;
        if (episode_steps == 0) episode_steps = g.env_facts.episode_steps;
      }
      if (std::isfinite(tightest)) {
        const std::string which = differ ? " (the tightest of the groups')" : "";
        if (metric.budget == MetricInfo::Budget::episode) {
          c.budget = tightest;
          c.budget_label = "budget " + short_number(tightest) + which;
        } else if (metric.budget == MetricInfo::Budget::per_step && episode_steps > 0) {
          c.budget = tightest / episode_steps;
          c.budget_label = fmt::format("budget {}/{} steps{}", short_number(tightest), episode_steps, which);
        }
      }
      if (!c.curves.empty()) charts.push_back(std::move(c));
    }
  }
  return charts;
}

PlotSpec plot_spec_of(const ChartData& chart, const std::vector<Group>& groups) {
  PlotSpec p;
  p.title = fmt::format("{}: {}", chart.env, chart.metric.title);
  p.x_label = "environment steps";
  p.y_label = chart.metric.y_label + " (mean \u00b1 1 std over seeds)";
  for (const auto& c : chart.curves) {
    const Group& g = groups[c.group];
    int seeds = static_cast<int>(g.runs.size());
    p.series.push_back({fmt::format("{} ({} seed{})", g.label, seeds, seeds == 1 ? "" : "s"), c.color, c.data.x,
                        c.data.mean, c.data.std});
  }
  p.hline = chart.budget;
  p.hline_label = chart.budget_label;
  return p;
}

}  // namespace ss::exp
