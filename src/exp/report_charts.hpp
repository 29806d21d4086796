#pragma once
// The charts of a report, shared by the SVG/PNG files and the HTML page so both show the same
// curves: per environment, one chart per metric with one curve per group.
#include <optional>
#include <string>
#include <vector>

#include "exp/report_data.hpp"
#include "exp/svg_plot.hpp"

namespace ss::exp {

struct ChartCurve {
  size_t group = 0;  // index into the group list
  std::string color;
  Aggregate data;
};

struct ChartData {
  std::string env, id;  // id: "<env>-<metric id>", also the plot's file name
  MetricInfo metric;
  std::vector<ChartCurve> curves;  // only groups with at least one value
  std::optional<double> budget;
  std::string budget_label;
};

std::vector<ChartData> build_charts(const std::vector<RunData>& runs, const std::vector<Group>& groups);

// Environments in report order (as they first appear in the sorted groups).
std::vector<std::string> report_envs(const std::vector<Group>& groups);

PlotSpec plot_spec_of(const ChartData& chart, const std::vector<Group>& groups);

}  // namespace ss::exp
