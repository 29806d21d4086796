#pragma once
// A Lagrange multiplier driven by recent episodic cost against a budget: SAC-Lagrangian's lambda and
// SafeSAC's beta in budget mode. Plain form: lambda <- max(0, lambda + lr e); PID form
// (Stooke et al. 2020): lambda = max(0, kp e + I + kd max(0, Jc - Jc_prev) / d'), I <- max(0, I + ki e),
// with e = (Jc - d) / d', d' = max(d, 1), and a negative e (or log ratio) scaled by algo.multiplier_under_share and e >= -algo.multiplier_fall_clip (by default only while no episode of the window is over the budget); log form: log lambda <- log lambda + lr log((Jc + 1) / (d + 1)), multiplicative
// steps, so that one learning rate finds multipliers of 0.01 and of 10 alike (the right scale depends on
// how large the cost critic is next to the reward critic); and Jc the mean cost of the last `window` training episodes
// of the learning policy (warm-up episodes of random actions are not reported), or of its mean-action
// episodes only (algo.multiplier_episodes=mean_action with train.mean_action_every), or the larger of
// the mean-action and the sampled episodes' windows (algo.multiplier_episodes=larger); with
// algo.cost_confidence = k > 0, Jc is that mean plus k standard errors of it (an upper confidence bound).
// The budget is annealed (by default from 4 budgets over the first 20% of the run): it starts at
// `budget_start` and falls linearly to `budget` over the first `anneal_episodes` reported episodes, so
// that violations of a few budgets made while the task is being learned do not yet drive the
// multiplier, while violations of many budgets do from the first episode (multiplier.cpp says why).
#include <cstdint>
#include <deque>
#include <iosfwd>
#include <string>

#include "base/config.hpp"
#include "envs/env.hpp"
#include "rl/metrics.hpp"

namespace ss {

// The typed form of the keys of add_multiplier_keys (their defaults, ranges and help live there only).
struct MultiplierConfig {
  enum class Form { plain, pid, log } form;
  double initial;
  double lr;              // plain and log forms
  double kp, ki, kd;      // PID form
  bool anti_windup;       // PID form: no integration while the cost already moves toward the budget
  double max_value;
  double budget;
  double budget_start;    // = budget: no annealing
  int anneal_episodes;
  int window;
  double confidence;      // Jc is the window's mean plus this many standard errors of it
  double error_clip;      // plain and PID: |error| <= error_clip (0: unclipped)
  double under_share = 1.0;  // an error under the budget counts this much of its size (1: symmetric)
  double fall_clip = 0.0;    // plain and PID: an error under the budget is >= -fall_clip (0: error_clip only)
  bool fall_clip_clean_only = false;  // fall_clip only while no episode of the window is over the budget
  int64_t warmup_episodes;  // the multiplier keeps its initial value for this many reported episodes
  // Which training episodes make Jc: all of them; only those of the mean action (the others are ignored);
  // or the larger of the two windows' means, each over its own episodes.
  enum class Episodes { all, mean_action, larger } episodes;
};

// Declares `<prefix>_init`, `<prefix>_lr`, ... under algo.* (prefix "lambda" or "beta").
void add_multiplier_keys(Schema& s, const std::string& prefix, double initial, double lr);
// The keys other constrained algorithms share with it: algo.budget, and the PID gains algo.pid_kp/ki/kd
// (with the given defaults of kp and ki).
void add_budget_key(Schema& s);
void add_pid_keys(Schema& s, double kp, double ki);
// algo.budget, where < 0 means the environment's budget.
double budget_from(const Config& cfg, double env_budget);
// The budget a run's agent was held to: budget_from where the algorithm declares algo.budget, the
// environment's otherwise (SAC, PPO). Summaries, evaluations and reports judge a run by this one.
double held_budget(const Config& cfg, double env_budget);
// algo.budget < 0 means the environment's budget; the fractions of train.total_steps (warm-up, budget
// annealing, the run-relative integral gain) become episodes of spec.max_episode_steps.
MultiplierConfig multiplier_config_from(const Config& cfg, const std::string& prefix, const EnvSpec& spec);

class CostMultiplier {
 public:
  explicit CostMultiplier(const MultiplierConfig& cfg);
  double value() const { return value_; }
  double recent_cost() const;  // mean episodic cost over the window (NaN before any episode)
  // recent_cost() plus cfg.confidence standard errors of it: the Jc the multiplier acts on.
  double cost_bound() const;
  double current_budget() const;  // the budget in force now (annealed, then cfg.budget)
  // mean_action: the episode took the policy's mean action (cfg.episodes says how it counts).
  void on_episode_end(double episode_cost, bool mean_action = false);
  // recent_episode_cost and budget (the value itself its owner reports under its own name).
  void write_metrics(MetricsRow& row) const;

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  MultiplierConfig cfg_;
  double value_, integral_ = 0.0, previous_cost_ = 0.0;
  std::deque<double> recent_;
  std::deque<double> recent_mean_action_;  // Episodes::larger: the mean-action episodes' own window
  int64_t episodes_ = 0;  // reported so far
};

}  // namespace ss
