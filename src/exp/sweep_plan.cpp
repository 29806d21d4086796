#include "exp/sweep_plan.hpp"

#include <ctime>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "exp/subprocess.hpp"
#include "run/resolve.hpp"
#include "run/run_reader.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

std::vector<PlannedCell> plan_sweep(const std::vector<Cell>& cells, const fs::path& out_dir, bool retry_failed) {
  std::vector<PlannedCell> plan;
  for (const auto& c : cells) {
    PlannedCell pc;
    pc.cell = c;
    pc.dir = fs::absolute(out_dir / c.name).lexically_normal();
    pc.found = cell_state(pc.dir);
    pc.run = pc.found == RunStatus::pending || pc.found == RunStatus::interrupted ||
             (pc.found == RunStatus::failed && retry_failed);
    plan.push_back(std::move(pc));
  }
  return plan;
}

namespace {

std::vector<std::string> resumable_overrides(const Cell& cell) {
  std::vector<std::string> out;
  for (const auto& kv : cell.train_overrides)
    if (resumable_key(kv.substr(0, kv.find('=')))) out.push_back(kv);
  return out;
}

}  // namespace

bool resumes(const PlannedCell& pc, const SweepSpec& spec, std::string* why) {
  if (!holds_run(pc.dir)) return false;
  try {
    const Config want = resolve_run_config(pc.cell.train_overrides, spec.config ? spec.config->string() : "");
    const Config have = RunReader(pc.dir).config(resumable_overrides(pc.cell));
    for (const auto& [key, value] : want.values()) {
      const auto it = have.values().find(key);
      const std::string had = it == have.values().end() ? "(unset)" : format_value(it->second, ValueStyle::plain);
      if (key != "train.progress" && had != format_value(value, ValueStyle::plain)) {
        if (why) *why = fmt::format("its run has {}: {}, the cell {}", key, had, format_value(value, ValueStyle::plain));
        return false;
      }
    }
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

std::vector<std::string> train_command(const std::string& exe, const PlannedCell& pc, const SweepSpec& spec) {
  if (resumes(pc, spec)) {
    std::vector<std::string> cmd = {exe, "train", "--resume", pc.dir.string()};
    for (const auto& o : resumable_overrides(pc.cell)) cmd.push_back(o);
    return cmd;
  }
  std::vector<std::string> cmd = {exe, "train", "--out", pc.dir.string()};
  if (holds_run(pc.dir)) cmd.push_back("--overwrite");
  if (spec.config) {
    cmd.push_back("--config");
    cmd.push_back(spec.config->string());
  }
  // The log is a file, never a terminal: plain progress lines, one per epoch.
  for (const auto& o : pc.cell.train_overrides) cmd.push_back(o);
  return cmd;
}

void prepare_attempt(const PlannedCell& pc, const std::vector<std::string>& command, const std::string& how) {
  std::error_code ec;
  fs::create_directories(pc.dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", pc.dir.string(), ec.message()));
  fs::remove(pc.dir / kExitFile, ec);
  std::ofstream log(pc.dir / kLogFile, std::ios::app);
  if (!log) throw std::runtime_error(fmt::format("cannot write {}", (pc.dir / kLogFile).string()));
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  log << fmt::format("### safesac sweep: {} at {}\n### {}\n", how, stamp, shell_join(command));
}

}  // namespace ss::exp
