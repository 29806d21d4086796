#include "rl/training_session.hpp"

#include <climits>
#include <cstdio>
#include <mutex>

#include "base/rng.hpp"
#include "nn/parallel.hpp"
#include "rl/seed_streams.hpp"

namespace ss {

void add_loop_keys(Schema& s) {
  s.integer("seed", 0, 0, 4294967295.0, "one seed decides everything");
  s.integer("train.total_steps", 100000, 1, 1e12, "environment steps in total (over all envs)");
  s.integer("train.schedule_steps", 0, 0, 1e12,
            "the run length that settings given as fractions of a run are planned for (the multiplier's warm-up, "
            "budget annealing and integral gain; 0: train.total_steps); a resume that changes train.total_steps "
            "sets it to the length the run started with, so the schedule carries on as planned");
  s.legacy("train.schedule_steps", int64_t{0});
  s.integer("train.num_envs", 1, 1, 1024, "environments stepped in lockstep");
  s.integer("train.eval_every", 5000, 1, 1e12, "env steps between evaluations (one metrics row each)");
  s.integer("train.eval_episodes", 5, 1, 10000, "episodes per evaluation, mean action");
  s.string("train.progress", "auto", {"auto", "live", "plain", "off"}, "progress display");
  s.integer("train.checkpoint_every", 50000, 0, 1e12,
            "env steps between checkpoints (0: only at the end); one is always written at the end");
  s.integer("train.video_every", 0, 0, 1e12,
            "env steps between evaluation videos, written to DIR/videos/step_N.mp4 (0: none)");
  s.integer("train.threads", 1, 1, 8,
            "threads of the NN engine: the two critics of each twin run at once and large products are split "
            "by rows (results are bit-identical for any value; x1.1-1.9 per update with an idle second core, "
            "see docs/performance.md)");
  s.string("train.precision", "fp32", {"fp32", "bf16"},
           "arithmetic of every network's matrix products: bf16 rounds their operands to bfloat16 and "
           "accumulates in fp32 (AVX512-BF16; parameters and Adam stay fp32); without it, fp32 with a notice");
}

LoopConfig loop_config_from(const Config& cfg) {
  LoopConfig t{};
  t.total_steps = cfg.get_int("train.total_steps");
  t.num_envs = static_cast<int>(cfg.get_int("train.num_envs"));
  t.eval_every = cfg.get_int("train.eval_every");
  t.eval_episodes = static_cast<int>(cfg.get_int("train.eval_episodes"));
  t.seed = static_cast<uint64_t>(cfg.get_int("seed"));
  t.progress = cfg.get_string("train.progress");
  t.checkpoint_every = cfg.get_int("train.checkpoint_every");
  t.video_every = cfg.get_int("train.video_every");
  t.threads = static_cast<int>(cfg.get_int("train.threads"));
  t.precision = nn::parse_precision(cfg.get_string("train.precision"));
  return t;
}

namespace {

std::vector<std::unique_ptr<Env>> make_envs(const EnvFactory& make_env, int n) {
  std::vector<std::unique_ptr<Env>> envs;
  for (int i = 0; i < n; ++i) envs.push_back(make_env());
  return envs;
}

}  // namespace

TrainingSession::EngineSettings::EngineSettings(int threads, nn::Precision precision)
    : previous_threads(nn::num_threads()), previous_precision(nn::precision()) {
  nn::set_num_threads(threads);
  if (nn::set_precision(precision) == precision) return;
  static std::once_flag notice;
  std::call_once(notice, [] {
    std::fprintf(stderr, "note: train.precision=bf16 needs AVX512-BF16, which this CPU (or build) lacks: fp32\n");
  });
}

TrainingSession::EngineSettings::~EngineSettings() {
  nn::set_precision(previous_precision);
  nn::set_num_threads(previous_threads);
}

TrainingSession::TrainingSession(const LoopConfig& cfg, const EnvFactory& make_env, const TrainHooks& hooks)
    : engine_(cfg.threads, cfg.precision),
      cfg_(cfg),
      make_env_(make_env),
      hooks_(hooks),
      t0_(std::chrono::steady_clock::now()),
      vec_(make_envs(make_env, cfg.num_envs), derive_seed(cfg.seed, kTrainEnvsStream)),
      spec_(vec_.spec()),
      checkpoint_every_(cfg.checkpoint_every > 0 ? cfg.checkpoint_every : INT64_MAX) {
  vec_.reset_all();
  st_.next_eval = cfg.eval_every;
  st_.next_checkpoint = checkpoint_every_;
}

double TrainingSession::seconds_since(std::chrono::steady_clock::time_point t) const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void TrainingSession::begin(Agent& agent, ExperienceStore& experience) {
  if (hooks_.restore) {
    hooks_.restore(st_, agent, experience, vec_);
    t0_ -= std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(st_.wall_seconds));
    while (st_.next_checkpoint <= st_.steps) st_.next_checkpoint += checkpoint_every_;
  }
  progress_ = std::make_unique<Progress>(Progress::parse_mode(cfg_.progress), cfg_.total_steps);
  // Videos change nothing in training, so their schedule is not checkpointed: after a resume the next
  // one is due at the next multiple of video_every.
  next_video_ = cfg_.video_every > 0 ? (st_.steps / cfg_.video_every + 1) * cfg_.video_every : INT64_MAX;
  epoch_start_ = std::chrono::steady_clock::now();
}

void TrainingSession::count_step(double step_cost, const std::vector<EpisodeEnd>& ended,
                                 const std::function<void(const EpisodeEnd&)>& on_episode) {
  st_.steps += cfg_.num_envs;
  st_.epoch_steps += cfg_.num_envs;
  st_.total_cost += step_cost;
  st_.epoch_step_cost += step_cost;
  for (const EpisodeEnd& e : ended) {
    if (e.invalid) continue;
    ++st_.total_episodes;
    st_.epoch_return.add(e.episode_return);
    st_.epoch_cost.add(e.episode_cost);
    st_.epoch_feasible.add(e.episode_cost <= spec_.budget ? 1.0 : 0.0);
    st_.last_return = e.episode_return;
    st_.last_cost = e.episode_cost;
    on_episode(e);
  }
  progress_->tick(st_.steps, st_.last_return, st_.last_cost);
}

void TrainingSession::close_epoch(Agent& agent, const std::function<void(MetricsRow&)>& agent_metrics,
                                  const MetricsSink& sink) {
  const int64_t steps = st_.steps;
  std::unique_ptr<EpisodeWatcher> video;
  if (hooks_.video && steps >= next_video_) {
    while (next_video_ <= steps) next_video_ += cfg_.video_every;
    video = hooks_.video(steps);
  }
  const EvalResult ev = evaluate(agent, make_env_, cfg_.eval_episodes, evaluation_seed(cfg_.seed), video.get());
  const double epoch_seconds = seconds_since(epoch_start_);
  MetricsRow row;
  row.set("env_steps", static_cast<double>(steps));
  row.set("wall_seconds", seconds_since(t0_));
  row.set("train/objective", st_.epoch_return.mean());
  row.set("train/episode_cost", st_.epoch_cost.mean());
  row.set("train/cost_rate", steps > 0 ? st_.total_cost / static_cast<double>(steps) : 0.0);
  row.set("train/epoch_cost_rate",
          st_.epoch_steps > 0 ? st_.epoch_step_cost / static_cast<double>(st_.epoch_steps) : 0.0);
  row.set("train/feasibility", st_.epoch_feasible.mean());
  row.set("train/episodes", static_cast<double>(st_.total_episodes));
  row.set("train/fps", epoch_seconds > 0 ? static_cast<double>(st_.epoch_steps) / epoch_seconds : 0.0);
  row.set("eval/return", ev.mean_return);
  row.set("eval/return_std", ev.std_return);
  row.set("eval/cost", ev.mean_cost);
  row.set("eval/cost_std", ev.std_cost);
  row.set("train/nonfinite_env_events", static_cast<double>(vec_.nonfinite_events()));
  agent_metrics(row);
  sink(row);
  ++st_.metrics_rows;
  progress_->epoch(steps, ev.mean_return, ev.mean_cost);
  st_.eval_return = ev.mean_return;
  st_.eval_cost = ev.mean_cost;
  st_.epoch_return.reset();
  st_.epoch_cost.reset();
  st_.epoch_feasible.reset();
  st_.epoch_step_cost = 0.0;
  st_.epoch_steps = 0;
  epoch_start_ = std::chrono::steady_clock::now();
}

bool TrainingSession::checkpoint_or_stop(const Agent& agent, const ExperienceStore& experience) {
  const bool stop = hooks_.stop && hooks_.stop(st_);
  if (hooks_.checkpoint && (st_.steps >= st_.next_checkpoint || done() || stop)) {
    while (st_.next_checkpoint <= st_.steps) st_.next_checkpoint += checkpoint_every_;
    st_.wall_seconds = seconds_since(t0_);
    hooks_.checkpoint(TrainSnapshot{st_, agent, experience, vec_});
  }
  if (stop) interrupted_ = true;
  return stop;
}

TrainResult TrainingSession::finish() {
  progress_->finish();
  TrainResult result;
  result.interrupted = interrupted_;
  result.eval_return = st_.eval_return;
  result.eval_cost = st_.eval_cost;
  result.env_steps = st_.steps;
  result.wall_seconds = seconds_since(t0_);
  result.train_cost_rate = st_.steps > 0 ? st_.total_cost / static_cast<double>(st_.steps) : 0.0;
  result.train_episodes = st_.total_episodes;
  result.metrics_rows = st_.metrics_rows;
  return result;
}

}  // namespace ss
