#include "exp/sweep_status.hpp"

#include <ctime>
#include <fstream>

#include <fmt/format.h>

#include "base/atomic_file.hpp"
#include "base/sealed.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

namespace {
std::string now_iso() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&now));
  return buf;
}
std::string clock_hms() {
  const std::time_t now = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&now));
  return buf;
}
}  // namespace

SweepStatus::SweepStatus(fs::path out_dir, nlohmann::ordered_json meta, const std::vector<PlannedCell>& plan, std::FILE* log)
    : out_dir_(std::move(out_dir)), meta_(std::move(meta)), log_(log) {
  for (const auto& p : plan) {
    CellStatus c;
    c.planned = p;
    if (p.found == RunStatus::finished) {
      c.status = RunStatus::finished;
      c.note = "finished earlier";
    } else if (p.found == RunStatus::failed) {
      c.status = RunStatus::failed;
      const auto rec = read_exit_record(p.dir);
      c.note = p.run ? "failed earlier; retrying" : "failed earlier";
      if (!p.run && rec && !rec->reason.empty()) c.note += fmt::format(" ({})", rec->reason);
      if (p.run) c.status = RunStatus::pending;
    } else if (p.found == RunStatus::interrupted) {
      c.note = "interrupted earlier; continuing";
    }
    cells_.push_back(std::move(c));
  }
}

StatusCounts SweepStatus::counts() const {
  StatusCounts n;
  for (const auto& c : cells_) {
    switch (c.status) {
      case RunStatus::finished: ++n.finished; break;
      case RunStatus::failed: ++n.failed; break;
      case RunStatus::running: ++n.running; break;
      case RunStatus::pending: ++n.pending; break;
      case RunStatus::interrupted: ++n.interrupted; break;
    }
  }
  return n;
}

std::string SweepStatus::counts_text() const {
  const StatusCounts n = counts();
  return fmt::format("{}/{} finished, {} failed, {} running, {} pending, {} interrupted", n.finished, cells_.size(),
                     n.failed, n.running, n.pending, n.interrupted);
}

void SweepStatus::set(size_t i, RunStatus s, const std::string& note) {
  CellStatus& c = cells_.at(i);
  if (c.status == s && c.note == note) return;
  const auto now = std::chrono::steady_clock::now();
  if (s == RunStatus::running && c.status != RunStatus::running) c.started = now;
  if ((s == RunStatus::finished || s == RunStatus::failed || s == RunStatus::interrupted) &&
      c.status == RunStatus::running)
    c.seconds = std::chrono::duration<double>(now - c.started).count();
  c.status = s;
  c.note = note;
  std::string event = to_string(s);
  if (s != RunStatus::running && c.seconds > 0) event += fmt::format(" after {:.1f} s", c.seconds);
  if (!note.empty()) event += fmt::format(": {}", note);
  print(fmt::format("{} | {} {}", counts_text(), c.planned.cell.name, event));
  write();
}

void SweepStatus::set_meta(const std::string& key, nlohmann::ordered_json value) { meta_[key] = std::move(value); }

void SweepStatus::print(const std::string& line) const {
  if (!log_) return;
  std::fprintf(log_, "[%s] sweep: %s\n", clock_hms().c_str(), line.c_str());
  std::fflush(log_);
}

void SweepStatus::write() const {
  nlohmann::ordered_json j = meta_;
  j["updated"] = now_iso();
  j["out"] = out_dir_.string();
  const StatusCounts n = counts();
  j["counts"] = {{"total", cells_.size()}, {"finished", n.finished}, {"failed", n.failed},
                 {"running", n.running}, {"pending", n.pending}, {"interrupted", n.interrupted}};
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& c : cells_) {
    nlohmann::ordered_json e = {{"name", c.planned.cell.name},
                        {"dir", c.planned.dir.string()},
                        {"algo", c.planned.cell.algo},
                        {"env", c.planned.cell.env},
                        {"seed", c.planned.cell.seed},
                        {"status", to_string(c.status)},
                        {"overrides", c.planned.cell.train_overrides}};
    nlohmann::ordered_json grid = nlohmann::ordered_json::object();
    for (const auto& [k, v] : c.planned.cell.grid_values) grid[k] = v;
    e["grid"] = grid;
    if (!c.note.empty()) e["note"] = c.note;
    if (!c.command.empty()) e["command"] = c.command;
    if (c.status == RunStatus::running && c.pid > 0) e["pid"] = c.pid;
    if (!c.slurm_task.empty()) e["slurm_task"] = c.slurm_task;
    if (c.seconds > 0) e["seconds"] = c.seconds;
    list.push_back(std::move(e));
  }
  j["cells"] = std::move(list);
  write_file_atomic(out_dir_ / "sweep.json", seal_json_text(j.dump(2) + "\n"));
}

nlohmann::json read_sweep_json(const fs::path& out_dir) {
  const fs::path file = out_dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return nullptr;
  const std::string hint = "; it names the Slurm job a sweep may still be following: check `squeue`, then remove the file";
  try {
    // One without a checksum is of an earlier build (a cut that removed it would leave no valid JSON).
    const std::string text = read_file_bytes(file);
    check_json_text(text, file.string());
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not valid JSON (" + e.what() + ")" + hint);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(e.what() + hint);
  }
}

}  // namespace ss::exp
