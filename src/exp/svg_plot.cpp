#include "exp/svg_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ss::exp {

namespace {

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

std::string num(double v) { return fmt::format("{:.2f}", v); }

}  // namespace

const std::string& series_color(size_t i) {
  static const std::vector<std::string> c = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2",
                                             "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  return c[i % c.size()];
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  const double step = nice_step(hi - lo, target);
  // k * step rounded to 12 digits, not a running sum, so ticks land on the round numbers.
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1) {
    const double v = std::stod(fmt::format("{:.12g}", k * step));
    t.push_back(v == 0.0 ? 0.0 : v);
  }
  return t;
}

std::string tick_label(double v, double step) {
  const double a = std::fabs(v);
  auto trim = [](std::string s) {
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
    return s;
  };
  auto scaled = [&](double div, const char* suffix) {
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step / div) - 1e-9)));
    return trim(fmt::format("{:.{}f}", v / div, std::min(decimals, 6))) + suffix;
  };
  if (a >= 1e6 && step >= 1e5) return scaled(1e6, "M");
  if (a >= 1e4 && step >= 1e3) return scaled(1e3, "k");
  return scaled(1.0, "");
}

std::string render_svg(const PlotSpec& spec) {
  const double W = spec.width;
  // Two legend columns unless a label would run into the next (about 7 px per character at 13 px).
  size_t longest = 0;
  for (const auto& ser : spec.series) longest = std::max(longest, ser.label.size());
  const int legend_cols = 7.2 * static_cast<double>(longest) + 40 < (W - 102) / 2 ? 2 : 1;
  const int legend_rows = static_cast<int>((spec.series.size() + legend_cols - 1) / legend_cols);
  const double legend_h = 22.0 * std::max(1, legend_rows) + 8;
  const double H = spec.height + legend_h;
  const double left = 78, right = 24, top = 44, bottom = 56 + legend_h;
  const double pw = W - left - right, ph = H - top - bottom;

  Range xr, yr;
  for (const auto& s : spec.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.mean[i])) continue;
      xr.add(s.x[i]);
      const double sd = i < s.std.size() && std::isfinite(s.std[i]) ? s.std[i] : 0.0;
      yr.add(s.mean[i] - sd);
      yr.add(s.mean[i] + sd);
    }
  if (spec.hline) yr.add(*spec.hline);
  if (xr.empty()) xr = {0, 1};
  if (yr.empty()) yr = {0, 1};
  if (xr.hi == xr.lo) { xr.lo -= 0.5; xr.hi += 0.5; }
  if (yr.hi == yr.lo) {
    const double pad = std::max(1.0, std::fabs(yr.lo) * 0.1);
    yr.lo -= pad;
    yr.hi += pad;
  }
  if (xr.lo > 0 && xr.lo < 0.2 * xr.hi) xr.lo = 0;  // training curves start at step 0
  const double ypad = (yr.hi - yr.lo) * 0.05;
  yr.lo -= ypad;
  yr.hi += ypad;
  const auto xt = nice_ticks(xr.lo, xr.hi, 6), yt = nice_ticks(yr.lo, yr.hi, 6);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  auto X = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto Y = [&](double y) { return top + (yr.hi - y) / (yr.hi - yr.lo) * ph; };

  std::string s;
  s += fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" )"
                   R"(font-family="DejaVu Sans, Arial, Helvetica, sans-serif" font-size="13">)"
                   "\n",
                   W, H);
  s += fmt::format(R"(<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>)"
                   "\n",
                   W, H);
  s += fmt::format(R"(<text x="{}" y="26" text-anchor="middle" font-size="16" font-weight="bold">{}</text>)"
                   "\n",
                   num(W / 2), xml_escape(spec.title));
  s += fmt::format(R"(<defs><clipPath id="plot"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>)"
                   "\n",
                   num(left), num(top), num(pw), num(ph));

  // Grid and tick labels.
  s += R"(<g stroke="#e3e3e3" stroke-width="1">)";
  for (double v : xt) s += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{0}" y2="{2}"/>)", num(X(v)), num(top), num(top + ph));
  for (double v : yt) s += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{2}" y2="{1}"/>)", num(left), num(Y(v)), num(left + pw));
  s += "</g>\n<g fill=\"#333333\">";
  for (double v : xt)
    s += fmt::format(R"(<text x="{}" y="{}" text-anchor="middle">{}</text>)", num(X(v)), num(top + ph + 18),
                     xml_escape(tick_label(v, xstep)));
  for (double v : yt)
    s += fmt::format(R"(<text x="{}" y="{}" text-anchor="end">{}</text>)", num(left - 8), num(Y(v) + 4),
                     xml_escape(tick_label(v, ystep)));
  s += "</g>\n";
  s += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888888"/>)"
                   "\n",
                   num(left), num(top), num(pw), num(ph));
  s += fmt::format(R"(<text x="{}" y="{}" text-anchor="middle">{}</text>)"
                   "\n",
                   num(left + pw / 2), num(top + ph + 40), xml_escape(spec.x_label));
  s += fmt::format("<text transform=\"translate({} {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                   num(20), num(top + ph / 2), xml_escape(spec.y_label));

  // Bands first, so every mean line stays visible above all bands.
  s += "<g clip-path=\"url(#plot)\">\n";
  for (const auto& ser : spec.series) {
    // One polygon per run of consecutive finite points.
    size_t i = 0;
    while (i < ser.x.size()) {
      while (i < ser.x.size() && !std::isfinite(ser.mean[i])) ++i;
      size_t j = i;
      while (j < ser.x.size() && std::isfinite(ser.mean[j])) ++j;
      if (j - i >= 2) {
        std::string pts;
        auto sd = [&](size_t k) { return k < ser.std.size() && std::isfinite(ser.std[k]) ? ser.std[k] : 0.0; };
        for (size_t k = i; k < j; ++k) pts += fmt::format("{},{} ", num(X(ser.x[k])), num(Y(ser.mean[k] + sd(k))));
        for (size_t k = j; k-- > i;) pts += fmt::format("{},{} ", num(X(ser.x[k])), num(Y(ser.mean[k] - sd(k))));
        s += fmt::format(R"(<polygon points="{}" fill="{}" fill-opacity="0.18" stroke="none"/>)"
                         "\n",
                         pts, ser.color);
      }
      i = j;
    }
  }
  if (spec.hline) {
    s += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#b22222" stroke-width="1.5" stroke-dasharray="7 4"/>)"
                     "\n",
                     num(left), num(Y(*spec.hline)), num(left + pw));
  }
  for (const auto& ser : spec.series) {
    std::string pts;
    size_t count = 0;
    auto flush = [&] {
      if (count >= 2)
        s += fmt::format(R"(<polyline class="series" points="{}" fill="none" stroke="{}" stroke-width="2.2" stroke-linejoin="round"/>)"
                         "\n",
                         pts, ser.color);
      pts.clear();
      count = 0;
    };
    for (size_t k = 0; k < ser.x.size(); ++k) {
      if (!std::isfinite(ser.mean[k])) {
        flush();
        continue;
      }
      pts += fmt::format("{},{} ", num(X(ser.x[k])), num(Y(ser.mean[k])));
      ++count;
    }
    flush();
    // Points too, so a single evaluation still shows.
    for (size_t k = 0; k < ser.x.size(); ++k)
      if (std::isfinite(ser.mean[k]))
        s += fmt::format(R"(<circle cx="{}" cy="{}" r="2.6" fill="{}"/>)", num(X(ser.x[k])), num(Y(ser.mean[k])), ser.color);
    s += "\n";
  }
  s += "</g>\n";
  if (spec.hline)
    s += fmt::format(R"(<text x="{}" y="{}" text-anchor="end" fill="#b22222" font-size="12">{}</text>)"
                     "\n",
                     num(left + pw - 4), num(Y(*spec.hline) - 5), xml_escape(spec.hline_label));

  // Legend under the x-axis label.
  const double ly0 = top + ph + 58;
  for (size_t i = 0; i < spec.series.size(); ++i) {
    const double lx = left + static_cast<double>(i % legend_cols) * (pw / 2),
                 ly = ly0 + 22.0 * static_cast<double>(i / legend_cols);
    s += fmt::format(R"(<rect x="{}" y="{}" width="22" height="10" fill="{}" fill-opacity="0.25"/>)", num(lx), num(ly - 9),
                     spec.series[i].color);
    s += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2.2"/>)", num(lx), num(ly - 4),
                     num(lx + 22), num(ly - 4), spec.series[i].color);
    s += fmt::format(R"(<text x="{}" y="{}">{}</text>)"
                     "\n",
                     num(lx + 30), num(ly), xml_escape(spec.series[i].label));
  }
  s += "</svg>\n";
  return s;
}

}  // namespace ss::exp
