#include "exp/cell_state.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include "base/atomic_file.hpp"
#include "run/json_fields.hpp"
#include "run/run_reader.hpp"

namespace ss::exp {

namespace fs = std::filesystem;

const char* to_string(RunStatus s) {
  static constexpr const char* kNames[] = {"pending", "running", "finished", "failed", "interrupted"};
  return kNames[static_cast<int>(s)];
}

RunStatus cell_state(const fs::path& dir) {
  const RunState run = RunReader(dir).state();
  std::error_code ec;
  if (run == RunState::finished) return RunStatus::finished;
  if (fs::exists(dir / kExitFile, ec)) {
    const auto rec = read_exit_record(dir);
    if (!(rec && rec->signal != 0)) return RunStatus::failed;
  }
  if (run == RunState::started) return RunStatus::interrupted;
  return RunStatus::pending;
}

std::optional<ExitRecord> read_exit_record(const fs::path& dir) {
  std::ifstream in(dir / kExitFile);
  if (!in) return std::nullopt;
  ExitRecord rec;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const JsonFields f(j, (dir / kExitFile).string());
    rec.exit_code = static_cast<int>(f.integer("exit_code"));
    rec.signal = static_cast<int>(f.integer("signal"));
    rec.reason = f.string("reason");
    if (f.has("slurm_job")) rec.slurm_job = f.string("slurm_job");
  } catch (const std::exception& e) {
    // A damaged record still says the attempt ended badly, and says how it is damaged.
    rec = ExitRecord{-1, 0, std::string("damaged ") + kExitFile + " (" + e.what() + ")", ""};
  }
  return rec;
}

void write_exit_record(const fs::path& dir, const ExitRecord& rec) {
  nlohmann::json j = {{"exit_code", rec.exit_code}, {"signal", rec.signal}, {"reason", rec.reason}};
  if (!rec.slurm_job.empty()) j["slurm_job"] = rec.slurm_job;
  write_file_atomic(dir / kExitFile, j.dump() + "\n");
}

}  // namespace ss::exp
