#include "exp/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "base/data_dir.hpp"
#include "envs/registry.hpp"
#include "exp/report_tables.hpp"
#include "exp/svg_plot.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

namespace {

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}

std::string env_id(const std::string& env) {
  std::string s;
  for (char c : env) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

nlohmann::json page_data(const HtmlInput& in) {
  nlohmann::json envs = nlohmann::json::array();
  for (const auto& env : report_envs(*in.groups)) {
    nlohmann::json charts = nlohmann::json::array();
    for (const auto& c : *in.charts) {
      if (c.env != env) continue;
      // uPlot wants one x array per chart: the union of every curve's steps, null where missing.
      std::vector<double> xs;
      for (const auto& cv : c.curves) xs.insert(xs.end(), cv.data.x.begin(), cv.data.x.end());
      std::sort(xs.begin(), xs.end());
      xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
      nlohmann::json series = nlohmann::json::array();
      for (const auto& cv : c.curves) {
        std::vector<double> mean(xs.size(), NAN), lo(xs.size(), NAN), hi(xs.size(), NAN);
        for (size_t k = 0, j = 0; k < cv.data.x.size(); ++k) {
          while (xs[j] < cv.data.x[k]) ++j;
          const double sd = std::isfinite(cv.data.std[k]) ? cv.data.std[k] : 0.0;
          mean[j] = cv.data.mean[k];
          lo[j] = cv.data.mean[k] - sd;
          hi[j] = cv.data.mean[k] + sd;
        }
        const Group& g = (*in.groups)[cv.group];
        series.push_back({{"label", g.label},
                          {"seeds", g.runs.size()},
                          {"color", cv.color},
                          {"mean", numbers(mean)},
                          {"lo", numbers(lo)},
                          {"hi", numbers(hi)}});
      }
      nlohmann::json chart = {{"id", c.id},
                              {"title", c.metric.title},
                              {"y_label", c.metric.y_label},
                              {"x", numbers(xs)},
                              {"series", series}};
      chart["budget"] = c.budget ? nlohmann::json(*c.budget) : nlohmann::json(nullptr);
      chart["budget_label"] = c.budget_label;
      charts.push_back(std::move(chart));
    }
    envs.push_back({{"id", env_id(env)}, {"name", env}, {"charts", charts}});
  }
  return {{"envs", envs}};
}

std::string summary_table(const HtmlInput& in) {
  std::string s =
      "<table class=\"summary\"><thead><tr><th>group</th><th>seeds</th><th>env steps</th><th>eval return</th>"
      "<th>eval cost</th><th>budget</th><th>train cost rate</th><th>wall time (s)</th></tr></thead><tbody>\n";
  for (const auto& g : *in.groups) {
    const GroupSummary m = summarize(*in.runs, g);
    const std::string budget = budget_text(g);
    s += fmt::format(
        "<tr><td>{}</td><td>{}{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        xml_escape(g.label), m.runs, m.finished == m.runs ? "" : fmt::format(" ({} unfinished)", m.runs - m.finished),
        std::isfinite(m.env_steps.mean) ? fmt::format("{:.0f}", m.env_steps.mean) : "n/a",
        mean_pm_std(m.eval_return, 1), mean_pm_std(m.eval_cost, 2), budget.empty() ? "&ndash;" : budget,
        mean_pm_std(m.train_cost_rate, 4), mean_pm_std(m.wall_seconds, 1));
  }
  return s + "</tbody></table>\n";
}

std::string runs_table(const HtmlInput& in) {
  std::string s =
      "<table class=\"runs\"><thead><tr><th>group</th><th>seed</th><th>status</th><th>env steps</th>"
      "<th>eval return</th><th>eval cost</th><th>directory</th></tr></thead><tbody>\n";
  for (const auto& g : *in.groups)
    for (size_t i : g.runs) {
      const RunData& r = (*in.runs)[i];
      std::error_code ec;
      fs::path rel = fs::relative(r.dir, in.out_dir, ec);
      if (ec || rel.empty()) rel = r.dir;
      auto num = [](double v, int d) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, d) : std::string("n/a"); };
      s += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td><a href=\"{}\">{}</a></td></tr>\n",
                       xml_escape(g.label), r.seed, r.finished ? "finished" : "unfinished", num(r.env_steps, 0),
                       num(r.eval_return, 1), num(r.eval_cost, 2), xml_escape(rel.string()), xml_escape(rel.string()));
    }
  return s + "</tbody></table>\n";
}

std::string env_description(const std::string& env) {
  for (const auto& e : env_catalogue())
    if (e.name == env) return e.description;
  return "";
}

std::string result_section(const HtmlInput& in) {
  if (in.verdicts == nullptr) return "";
  std::string s = "<h2>Result</h2>\n";
  for (const auto& env : report_envs(*in.groups))
    s += "<p class=\"result\" data-env=\"" + xml_escape(env) + "\">" +
         xml_escape(result_paragraph(*in.verdicts, *in.groups, env)) + "</p>\n";
  return s;
}

// One figure per group, side by side, each captioned with what it shows and what the episode cost.
std::string videos_section(const HtmlInput& in) {
  if (in.videos == nullptr || in.videos->empty()) return "";
  std::string s = "<h2>Evaluation videos</h2>\n";
  for (const auto& env : report_envs(*in.groups)) {
    std::string figures;
    for (const auto& v : *in.videos) {
      const Group& g = (*in.groups)[v.group];
      if (g.env != env) continue;
      std::string numbers;
      if (v.video.episode) {
        const VideoEpisode& e = *v.video.episode;
        numbers = fmt::format("; this recording: {} steps, return {:.1f}, cost {:g}", e.steps, e.total_return, e.total_cost);
        if (g.has_budget() && e.episodes_ended == 1 && e.steps == g.env_facts.episode_steps)
          numbers += e.total_cost <= g.budget ? " (within the budget)" : " (over the budget)";
      }
      figures += fmt::format(
          "<figure class=\"video\"><video data-video=\"{}\" src=\"{}\" width=\"480\" controls muted loop autoplay "
          "playsinline preload=\"auto\"></video>\n<figcaption><b>{}</b> seed {}, {}{}</figcaption></figure>\n",
          xml_escape(g.id), xml_escape(v.src), xml_escape(g.label), v.seed, xml_escape(v.video.what), xml_escape(numbers));
    }
    if (figures.empty()) continue;
    std::string about = env_description(env);
    const auto first = std::find_if(in.groups->begin(), in.groups->end(), [&](const Group& g) { return g.env == env; });
    if (first != in.groups->end() && first->env_facts.has_cost && std::isfinite(first->env_facts.budget))
      about += fmt::format("{}budget {:.6g} per episode", about.empty() ? "" : "; ", first->env_facts.budget);
    s += fmt::format("<p class=\"meta\">{}: {}. One evaluation episode with the mean action.</p>\n<div class=\"videos\">\n{}</div>\n",
                     xml_escape(env), xml_escape(about), figures);
  }
  return s;
}

const char* kPageCss = R"CSS(
body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 24px; color: #222; }
h1 { font-size: 22px; margin-bottom: 4px; }
h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
p.meta { color: #666; font-size: 13px; margin-top: 0; }
table.summary, table.runs { border-collapse: collapse; font-size: 13px; margin: 8px 0; }
table.summary th, table.summary td, table.runs th, table.runs td { border: 1px solid #ddd; padding: 4px 8px; text-align: right; }
table.summary th:first-child, table.summary td:first-child, table.runs th:first-child, table.runs td:first-child { text-align: left; }
table.runs td:last-child { text-align: left; }
table.summary thead th, table.runs thead th { background: #f4f4f4; }
.chart .u-legend { font-size: 12px; text-align: left; }
.charts { display: flex; flex-wrap: wrap; gap: 16px; }
.chart { border: 1px solid #eee; padding: 6px; }
.videos { display: flex; flex-wrap: wrap; gap: 16px; }
figure.video { margin: 0; border: 1px solid #eee; padding: 6px; }
figure.video figcaption { font-size: 13px; max-width: 480px; margin-top: 4px; }
p.result { font-size: 15px; max-width: 1000px; line-height: 1.4; }
#status { display: none; }
)CSS";

// Written as plain ES2017 so any current browser runs it; every failure lands in __errors.
const char* kPageJs = R"JS(
(function () {
  var status = document.getElementById('status');
  var data = JSON.parse(document.getElementById('report-data').textContent);
  var expected = 0, charts = 0, drawnCharts = 0, drawnSeries = 0, chartsDone = false;
  var videos = document.querySelectorAll('video[data-video]'), videosSettled = 0, videosPlayable = 0;
  function fmtSteps(v) {
    if (v == null) return '';
    var a = Math.abs(v);
    if (a >= 1e6) return +(v / 1e6).toFixed(2) + 'M';
    if (a >= 1e4) return +(v / 1e3).toFixed(1) + 'k';
    return String(+v.toFixed(2));
  }
  function finish(state) {
    status.setAttribute('data-state', state);
    status.setAttribute('data-charts', String(drawnCharts));
    status.setAttribute('data-expected', String(expected));
    status.setAttribute('data-series', String(drawnSeries));
    status.setAttribute('data-videos', String(videos.length));
    status.setAttribute('data-videos-playable', String(videosPlayable));
    status.setAttribute('data-errors', String(window.__errors.length));
    status.textContent = window.__errors.join('\n');
  }
  function maybeFinish() {
    if (chartsDone && videosSettled === videos.length) finish('done');
  }
  // A video counts as playable once it has a decoded frame and a positive duration.
  Array.prototype.forEach.call(videos, function (v) {
    var settled = false;
    function settle(playable, why) {
      if (settled) return;
      settled = true;
      videosSettled++;
      v.setAttribute('data-ready-state', String(v.readyState));
      v.setAttribute('data-duration', String(v.duration));
      if (playable) videosPlayable++;
      else window.__errors.push('video ' + v.getAttribute('src') + ': ' + why);
      maybeFinish();
    }
    function check() { if (v.readyState >= 2 && v.duration > 0) settle(true, ''); }
    function failed() {
      settle(false, v.error ? 'media error ' + v.error.code + (v.error.message ? ' (' + v.error.message + ')' : '')
                            : 'cannot be played');
    }
    v.addEventListener('loadeddata', check);
    v.addEventListener('canplay', check);
    v.addEventListener('error', failed);
    if (v.error) failed(); else check();
  });
  function hasValue(arr) {
    for (var i = 0; i < arr.length; i++) if (arr[i] != null && isFinite(arr[i])) return true;
    return false;
  }
  data.envs.forEach(function (env) {
    var box = document.getElementById('charts-' + env.id);
    env.charts.forEach(function (ch) {
      charts++;
      expected += ch.series.length;
      var div = document.createElement('div');
      div.className = 'chart';
      div.setAttribute('data-chart', ch.id);
      box.appendChild(div);
      var cols = [ch.x], series = [{label: 'env steps', value: function (u, v) { return fmtSteps(v); }}], bands = [];
      var means = [], hidden = [];
      ch.series.forEach(function (s) {
        var m = cols.push(s.mean) - 1;
        series.push({label: s.label + ' (' + s.seeds + (s.seeds == 1 ? ' seed)' : ' seeds)'), stroke: s.color,
                     width: 2, spanGaps: true, points: {show: true, size: 5}});
        cols.push(s.hi);
        series.push({label: s.label + ' +1 std', stroke: 'transparent', spanGaps: true, points: {show: false}});
        cols.push(s.lo);
        series.push({label: s.label + ' -1 std', stroke: 'transparent', spanGaps: true, points: {show: false}});
        bands.push({series: [m + 1, m + 2], fill: s.color + '33'});
        means.push(m);
        hidden.push(m + 1, m + 2);
      });
      if (ch.budget != null) {
        cols.push(ch.x.map(function () { return ch.budget; }));
        series.push({label: ch.budget_label, stroke: '#b22222', width: 1.5, dash: [7, 4], points: {show: false}});
      }
      var counted = false;
      var opts = {
        title: ch.title, width: 540, height: 300, series: series, bands: bands,
        scales: {x: {time: false}, y: {range: function (u, min, max) {
          // A flat curve (no cost at all) still gets a readable axis around its value.
          if (min == null || max == null) return [0, 1];
          if (max - min < 1e-9) { var pad = Math.max(1, Math.abs(min) * 0.1); return [min - pad, max + pad]; }
          return uPlot.rangeNum(min, max, 0.1, true);
        }}},
        axes: [{label: 'environment steps', values: function (u, vals) { return vals.map(fmtSteps); }},
               {label: ch.y_label + ' (mean \u00b1 1 std)', size: 70}],
        hooks: {draw: [function (u) {
          if (counted) return;
          counted = true;
          drawnCharts++;
          means.forEach(function (m) { if (u.series[m].show && hasValue(u.data[m])) drawnSeries++; });
          if (drawnCharts === charts) { chartsDone = true; maybeFinish(); }
        }]}
      };
      var u = new uPlot(opts, cols, div);
      var rows = u.root.querySelectorAll('.u-legend tr.u-series');
      hidden.forEach(function (i) { if (rows[i]) rows[i].style.display = 'none'; });
    });
  });
  if (charts === 0) { chartsDone = true; maybeFinish(); }
  setTimeout(function () { if (status.getAttribute('data-state') !== 'done') finish('timeout'); }, 5000);
})();
)JS";

}  // namespace

std::string script_safe_json(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += json[i];
    }
  }
  return out;
}

fs::path find_uplot_dir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("SAFESAC_UPLOT_DIR")) tried.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back(exe.parent_path() / "third_party" / "uplot");
    tried.push_back(exe.parent_path().parent_path() / "third_party" / "uplot");
  }
  if (const fs::path data = installed_data_dir(); !data.empty()) tried.push_back(data / "third_party" / "uplot");
  tried.push_back(fs::path(SAFESAC_SOURCE_DIR) / "third_party" / "uplot");
  for (const auto& d : tried)
    if (fs::is_regular_file(d / "uPlot.iife.min.js", ec)) return d;
  std::string list;
  for (const auto& d : tried) {
    if (!list.empty()) list += ", ";
    list += d.string();
  }
  throw std::runtime_error("cannot find the vendored uPlot (uPlot.iife.min.js) in any of: " + list +
                           "; set SAFESAC_UPLOT_DIR");
}

std::string render_html(const HtmlInput& in) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M", std::localtime(&now));
  std::string sources;
  for (const auto& s : in.sources) {
    if (!sources.empty()) sources += ", ";
    sources += s;
  }

  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>safesac report</title>\n";
  // Installed before any other script so that errors in the library or the page are all counted.
  h += "<script>window.__errors = [];\n"
       "window.onerror = function (msg, src, line) { window.__errors.push(String(msg) + ' (line ' + line + ')'); };\n"
       "window.addEventListener('unhandledrejection', function (e) { window.__errors.push(String(e.reason)); });\n"
       "(function () { var ce = console.error; console.error = function () { window.__errors.push("
       "Array.prototype.join.call(arguments, ' ')); ce.apply(console, arguments); }; })();</script>\n";
  h += "<style>\n" + in.uplot_css + "\n" + kPageCss + "</style>\n";
  h += "<script>\n" + in.uplot_js + "\n</script>\n</head>\n<body>\n";
  h += fmt::format("<h1>safesac report</h1>\n<p class=\"meta\">{} runs in {} groups from {}; generated {}. "
                   "Curves: mean over seeds, band: &plusmn;1 std; dashed: the cost budget.</p>\n",
                   in.runs->size(), in.groups->size(), xml_escape(sources), stamp);
  h += result_section(in);
  h += "<h2>Summary</h2>\n" + summary_table(in);
  h += videos_section(in);
  for (const auto& env : report_envs(*in.groups))
    h += fmt::format("<h2>{}</h2>\n<div class=\"charts\" id=\"charts-{}\"></div>\n", xml_escape(env), env_id(env));
  h += "<h2>Runs</h2>\n" + runs_table(in);
  h += "<div id=\"status\" data-state=\"pending\"></div>\n";
  h += "<script type=\"application/json\" id=\"report-data\">" + script_safe_json(page_data(in).dump()) + "</script>\n";
  h += std::string("<script>") + kPageJs + "</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace ss::exp
