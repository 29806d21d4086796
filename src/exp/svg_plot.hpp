#pragma once
// Line charts as hand-written SVG (no plotting library in C++ to depend on): a mean curve per
// series, a translucent +-1 std band, an optional dashed horizontal limit, axes, grid and legend.
#include <optional>
#include <string>
#include <vector>

namespace ss::exp {

struct PlotSeries {
  std::string label, color;
  std::vector<double> x, mean, std;  // NaN entries are gaps
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::optional<double> hline;  // e.g. the cost budget
  std::string hline_label;
  int width = 760, height = 440;
};

std::string render_svg(const PlotSpec& spec);

// Round tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// "20k", "1.5M", "0.25", "-1200": short labels that keep the precision the tick step needs.
std::string tick_label(double v, double step);

// A colour per series (Tableau 10), the same order in the SVG and the HTML page.
const std::string& series_color(size_t i);

std::string xml_escape(const std::string& s);

}  // namespace ss::exp
