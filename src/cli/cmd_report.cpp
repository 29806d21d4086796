// safesac report DIR... [--out REPORT_DIR]: plots, tables and an HTML page from run directories.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "exp/report.hpp"

namespace ss::cli {

namespace {

struct ReportArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool no_png = false;
};

void run_report(const ReportArgs& args) {
  exp::ReportOptions opt;
  for (const auto& d : args.dirs) opt.roots.emplace_back(d);
  opt.out = args.out.empty() ? std::filesystem::path(args.dirs.front()) / "report" : std::filesystem::path(args.out);
  opt.png = !args.no_png;
  const exp::ReportResult r = exp::write_report(opt);
  for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  fmt::print("report: {} runs in {} groups, {} charts, {} videos -> {}\n", r.runs, r.groups, r.charts,
             r.videos, (opt.out / "index.html").string());
  for (const auto& line : r.headlines) std::printf("  %s\n", line.c_str());
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Plots, summary tables and an HTML page from run directories");
  cmd->add_option("dirs", args->dirs, "run directories or folders holding them (searched recursively)")->required();
  cmd->add_option("--out", args->out, "report directory (default: <first DIR>/report)");
  cmd->add_flag("--no-png", args->no_png, "write SVG plots only");
  cmd->callback([args] { run_report(*args); });
}

}  // namespace ss::cli
