#include "run/train_run.hpp"

#include <csignal>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "algos/registry.hpp"
#include "envs/registry.hpp"
#include "rl/train_agent.hpp"
#include "run/agent_file.hpp"
#include "run/checkpoint.hpp"
#include "run/episode_video.hpp"
#include "run/resolve.hpp"
#include "run/run_dir.hpp"
#include "run/run_lock.hpp"
#include "run/run_reader.hpp"

namespace ss {

namespace fs = std::filesystem;

namespace {

// The signals of a run: each only sets a flag (the loop checkpoints and returns) and gives the
// previous handler back, so that a second one acts at once.
constexpr int kMaxSignal = 65;
volatile std::sig_atomic_t g_stop_signal = 0;
struct sigaction g_previous[kMaxSignal];

extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  if (sig > 0 && sig < kMaxSignal) sigaction(sig, &g_previous[sig], nullptr);
}

class StopSignals {
 public:
  explicit StopSignals(std::vector<int> signals) : signals_(std::move(signals)) {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (int sig : signals_)
      if (sig > 0 && sig < kMaxSignal) sigaction(sig, &sa, &g_previous[sig]);
  }
  ~StopSignals() {
    for (int sig : signals_)
      if (sig > 0 && sig < kMaxSignal && g_stop_signal != sig) sigaction(sig, &g_previous[sig], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  std::vector<int> signals_;
};

bool resumable_override(const std::string& kv) { return resumable_key(kv.substr(0, kv.find('='))); }

// The first episode of the evaluation at `steps` (one of its fixed start states) as
// DIR/videos/step_N.mp4. A video is a by-product: if it cannot be made (no OSMesa, no ffmpeg, a full
// disk) the run warns and goes on.
class TrainingVideo final : public EpisodeWatcher {
 public:
  TrainingVideo(const fs::path& run_path, int64_t steps)
      : steps_(steps), recorder_(run_path / "videos" / fmt::format("step_{}.mp4", steps), VideoSettings{}) {}
  void after_step(int episode, const Env& env) override { recorder_.after_step(episode, env); }
  void finish() override {
    recorder_.finish();
    if (!recorder_.error().empty())
      std::fprintf(stderr, "warning: no video at step %lld (%s): %s\n", static_cast<long long>(steps_),
                   recorder_.path().string().c_str(), recorder_.error().c_str());
  }

 private:
  int64_t steps_;
  EpisodeRecorder recorder_;
};

}  // namespace

Config resume_config(const fs::path& dir, const std::vector<std::string>& overrides, const HostEnv* host) {
  for (const auto& kv : overrides)
    if (!resumable_override(kv))
      throw ConfigError("'" + kv + "': only train.total_steps, train.checkpoint_every and train.progress may be "
                        "changed when resuming (anything else would make the run something it was not)");
  if (!fs::exists(dir / "config.yaml"))
    throw std::runtime_error(dir.string() + " holds no run (no config.yaml) to resume");
  const RunReader reader = host ? RunReader(dir, *host) : RunReader(dir);
  Config cfg = reader.config(overrides);  // checked before it is used
  // A longer (or shorter) run keeps the schedules it was planned with (multiplier_config_from).
  const int64_t started_with = reader.config().get_int("train.total_steps");
  if (cfg.get_int("train.schedule_steps") == 0 && cfg.get_int("train.total_steps") != started_with)
    cfg.set("train.schedule_steps", started_with);
  return cfg;
}

TrainRunOutcome train_run(const TrainRunRequest& request) {
  const Config& cfg = request.cfg;
  if (request.resume && request.overwrite) throw ConfigError("a resumed run continues its directory: overwrite does not apply");
  const EnvFactory make = request.make_env ? request.make_env : EnvFactory([&cfg] { return make_env(cfg); });
  // Build everything that can fail on bad input before a run directory exists.
  const EnvSpec spec = make()->spec();
  auto agent = make_agent(cfg, spec);
  check_loop_config(cfg, *agent);
  const LoopConfig tcfg = loop_config_from(cfg);

  TrainRunOutcome outcome;
  outcome.dir = request.dir.empty() ? default_run_dir(cfg) : request.dir;
  const fs::path& run_path = outcome.dir;
  std::optional<Checkpoint> checkpoint;
  std::optional<RunDir> run_opt;
  // Held until training ends: no second `safesac train` writes into this directory meanwhile.
  const RunLock lock(run_path);
  if (request.resume) {
    // Everything is checked before anything is changed: a refused resume leaves the directory as it was.
    if (has_checkpoint(run_path)) {
      std::vector<std::string> warnings;
      checkpoint.emplace(latest_checkpoint(run_path, cfg, spec, &warnings));
      print_warnings(warnings);
    } else if (fs::exists(run_path / "summary.json") || fs::exists(agent_file(run_path))) {
      throw std::runtime_error(run_path.string() + " holds a finished run whose checkpoints are gone: it cannot be "
                               "continued (train it again with --out DIR --overwrite)");
    }
    const int64_t rows = checkpoint ? checkpoint->meta().metrics_rows : 0;
    run_opt.emplace(run_path, rows);
    run_opt->record(cfg, spec);  // a new train.total_steps is part of the run now
    fs::remove(run_path / "summary.json");
    if (checkpoint)
      std::fprintf(stderr, "resuming %s on %s from step %lld (%lld metrics rows) to %lld steps -> %s\n",
                   cfg.get_string("algo").c_str(), spec.name.c_str(),
                   static_cast<long long>(checkpoint->meta().env_steps), static_cast<long long>(rows),
                   static_cast<long long>(tcfg.total_steps), run_path.string().c_str());
    else
      std::fprintf(stderr, "resuming %s on %s: no checkpoint was written yet, so it starts over from step 0 to %lld "
                   "steps -> %s\n",
                   cfg.get_string("algo").c_str(), spec.name.c_str(), static_cast<long long>(tcfg.total_steps),
                   run_path.string().c_str());
  } else {
    run_opt.emplace(run_path, cfg, spec, request.overwrite);
    std::fprintf(stderr, "training %s on %s (seed %lld) for %lld steps -> %s\n", cfg.get_string("algo").c_str(),
                 spec.name.c_str(), static_cast<long long>(cfg.get_int("seed")),
                 static_cast<long long>(tcfg.total_steps), run_path.string().c_str());
  }
  RunDir& run = *run_opt;
  if (request.started) request.started(run_path);

  // A failed write (a full disk, say) ends the run; every file written before is intact.
  auto or_stop = [&](const std::function<void()>& write, int64_t steps) {
    try {
      write();
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("{}\ntraining stopped at step {}; the last complete checkpoint (if any) "
                                           "is kept in {}; fix the cause and continue with: safesac train --resume {}",
                                           e.what(), steps, run_path.string(), run_path.string()));
    }
  };
  TrainHooks hooks;
  hooks.checkpoint = [&](const TrainSnapshot& s) { or_stop([&] { write_checkpoint(run_path, cfg, s); }, s.state.steps); };
  if (checkpoint)
    hooks.restore = [&](TrainerState& st, Agent& a, ExperienceStore& x, VecEnv& v) { checkpoint->restore(st, a, x, v); };
  hooks.stop = [&request](const TrainerState& st) { return g_stop_signal != 0 || (request.stop && request.stop(st)); };
  if (tcfg.video_every > 0)
    hooks.video = [&](int64_t steps) -> std::unique_ptr<EpisodeWatcher> {
      return std::make_unique<TrainingVideo>(run_path, steps);
    };

  {
    const StopSignals signals(request.stop_signals);
    const MetricsSink sink = [&](const MetricsRow& row) {
      or_stop([&] { run.append_metrics(row); }, static_cast<int64_t>(row.get("env_steps", 0.0)));
    };
    outcome.result = train_agent(cfg, make, *agent, sink, hooks);
    outcome.stop_signal = g_stop_signal;
  }
  if (outcome.result.interrupted) return outcome;
  or_stop([&] { save_agent_file(*agent, cfg, run_path); }, outcome.result.env_steps);
  outcome.summary = RunSummary::of(cfg, spec, outcome.result);
  or_stop([&] { run.write_summary(*outcome.summary); }, outcome.result.env_steps);
  return outcome;
}

}  // namespace ss
