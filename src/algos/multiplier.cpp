#include "algos/multiplier.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <vector>

#include "base/binary_io.hpp"

namespace ss {

void add_budget_key(Schema& s) {
  s.real("algo.budget", -1.0, -1.0, 1e9, "limit on episodic cost; -1 uses the environment's env.budget");
}

void add_pid_keys(Schema& s, double kp, double ki) {
  s.real("algo.pid_kp", kp, 0.0, 1e6, "PID form: proportional gain");
  s.real("algo.pid_ki", ki, 0.0, 1e6, "PID form: integral gain (per update of the multiplier)");
  s.real("algo.pid_kd", 0.0, 0.0, 1e6, "PID form: derivative gain (on cost increase, relative to the budget)");
  // The hypothesis (docs/results.md, session 12): while the task is being learned the cost starts many
  // budgets over and falls for tens of episodes, and an integral that rises on every one of them holds the
  // multiplier near 1 for the rest of the run. Off by default: on cartpole it did not stop the freeze.
  s.boolean("algo.pid_anti_windup", false,
            "PID form: conditional integration, the integral does not rise while the recent cost is over the budget "
            "but falling, nor fall while it is under the budget but rising (the policy is already answering the "
            "multiplier it has)");
  s.legacy("algo.pid_anti_windup", false);  // runs before session 12: integrate every episode
}

double budget_from(const Config& cfg, double env_budget) {
  const double budget = cfg.get_real("algo.budget");
  return budget < 0 ? env_budget : budget;
}

double held_budget(const Config& cfg, double env_budget) {
  return cfg.has("algo.budget") ? budget_from(cfg, env_budget) : env_budget;
}

// The defaults come from the runs of docs/results.md (sessions 4-6). PID (kp 0.25) with the error
// clipped to +-1: a plain integrator either rises too slowly to matter or overshoots past the point
// where standing still is the actor's best reply and then falls too slowly to unfreeze it; the P term
// lets the multiplier fall as soon as the cost does; unclipped, the first episodes of
// cartpole_swingup_safe (30 budgets over) put the P term at 7. Both the integral gain and the budget's
// schedule are set relative to the run, not to a world:
// - the integral can rise by algo.pid_ki_per_run over the whole run (5: ki 0.005 per episode in 1M
//   steps of point_goal1, 0.025 in 200k of cartpole); at 0.005, 200 cartpole episodes let it reach 1,
//   too little to keep the cart inside the bound;
// - the budget starts at algo.budget_start_ratio (4) budgets and falls to the budget over the first
//   algo.budget_anneal (20%) of the run. It replaces a hold of the multiplier (algo.multiplier_warmup):
//   early violations of a few budgets, made while learning the task (point_goal1: 2-5), are tolerated
//   at first, so the robot learns to reach the goal before it learns to avoid (constrained from the
//   first step it turned timid); violations of many budgets (cartpole: 30, from a swing that leaves
//   the bound) are constrained from the first episode, because after a hold SAC's large swing is
//   learned and every multiplier strong enough to matter stopped the cart (frozen on 3 of 3 seeds
//   with a 10% hold; without it, a swing inside the bound on all three).
void add_multiplier_keys(Schema& s, const std::string& p, double initial, double lr) {
  add_budget_key(s);
  s.string("algo.multiplier", "pid", {"plain", "pid", "log"},
           "update rule of the " + p + " multiplier (log: multiplicative steps from max(init, 1e-3))");
  s.real("algo." + p + "_init", initial, 0.0, 1e6, "initial value of " + p);
  s.real("algo." + p + "_lr", lr, 0.0, 1e6, "plain form: step per episode on (Jc - budget) / max(budget, 1)");
  s.real("algo." + p + "_max", 1e3, 0.0, 1e9, "upper bound of " + p);
  add_pid_keys(s, 0.25, 0.005);
  s.real("algo.pid_ki_per_run", 5.0, 0.0, 1e6,
         "PID form: the integral gain as the most the integral can rise over the whole run (per episode: this "
         "divided by the episodes in train.total_steps); 0 uses algo.pid_ki");
  s.real("algo.multiplier_warmup", 0.0, 0.0, 1.0,
         "the multiplier keeps its initial value for this fraction of train.total_steps");
  s.real("algo.cost_error_clip", 1.0, 0.0, 1e9,
         "plain and PID forms: clip the error (Jc - budget) / max(budget, 1) to [-clip, clip] (0: no clip)");
  // Why (docs/results.md, session 14): the costs either side of the budget are a jump (a swing through
  // the bound costs hundreds, one inside it 0), not a slope, so a symmetric rule falls at its top rate on
  // every safe episode, as fast as it rose, and cannot rest just above the weight that keeps the policy
  // inside. On cartpole at action repeat 4 the symmetric default ended two seeds of six over the budget
  // (88, 95); at 0.25 none (the highest 19.9), pendulum_safe unchanged. Off until measured on navigation.
  s.real("algo.multiplier_under_share", 1.0, 0.0, 1.0,
         "a recent cost under the budget moves the multiplier down by this share of what the same error over the "
         "budget moves it up (1: symmetric; 0.25: it falls four times slower than it rises; 0: it never falls)");
  s.legacy("algo.multiplier_under_share", 1.0);  // runs before session 14: symmetric
  // The same slow fall as a rate limit (session 15): an under-budget share also moves where the
  // multiplier settles once the cost is noisy (navigation, where single episodes cost 0 to 100: the
  // window's mean then sits well under the budget), while a limit on the error leaves every window mean
  // within (1 - clip) budgets of the budget as it was and slows only the fall after a clean stretch.
  // At 0.25 (sessions 15-16, docs/results.md): cartpole at action repeat 4 every seed of six and every
  // untuned bound / budget at cost 0 (symmetric: three of eleven over); at 1M point_goal1 seeds 0-1
  // 21.0 / 9.2 (the share lost this return) and point_to_goal 16.5 / 15.7 inside the budget, where the
  // symmetric rule ended over it; pendulum_safe unchanged. It costs return at tight budgets.
  s.real("algo.multiplier_fall_clip", 0.25, 0.0, 1e9,
         "plain and PID forms: an error under the budget is clipped to -this instead of -algo.cost_error_clip, "
         "so the multiplier falls at most this fast per episode (0: the same clip either side)");
  s.legacy("algo.multiplier_fall_clip", 0.0);  // runs before session 15: one clip
  // Why (session 17): the limit is for a jump-like cost, where every episode of a safe policy costs 0 and
  // a symmetric rule would fall at full rate through the weight that keeps it safe. Navigation's episodes
  // cost 0 to 100 by layout around any mean, so its windows under the budget mostly still hold an episode
  // over it; limited there too, the multiplier rests too high and the policy stops in front of hazards on
  // a quarter to half of the layouts (point_goal1 1M: returns 13.8 and 11.4 at costs 4.4 and 1.9 limited
  // always, seeds 0-1; limited on clean windows only, seeds 0-2, 27.5, 26.5 and 27.6 at 23.4, 24.8 and 38.5,
  // i.e. held at the budget rather than under it; cartpole: every variant run within its budget on the mean
  // with either, docs/results.md).
  s.boolean("algo.multiplier_fall_clip_clean", true,
            "apply algo.multiplier_fall_clip only while every episode of the cost window is within the budget (a "
            "window holding an episode over it moves the multiplier down as fast as up; false: always)");
  s.legacy("algo.multiplier_fall_clip_clean", false);  // runs before session 17
  s.integer("algo.cost_window", 10, 1, 100000, "episodes averaged for the recent episodic cost Jc");
  // A multiplier that holds the window's mean at the budget leaves any fresh measurement of the policy
  // (other episodes, other layouts, the mean action) over the budget about half of the time.
  s.real("algo.cost_confidence", 0.0, 0.0, 100.0,
         "Jc is the window's mean cost plus this many standard errors of it (sample std / sqrt(episodes)): the "
         "multiplier holds an upper confidence bound of the policy's cost at the budget (0: the mean)");
  s.legacy("algo.cost_confidence", 0.0);  // runs before session 10: the mean
  // Runs made before session 4 used a plain integrator from the first episode, unclipped.
  s.legacy("algo.multiplier", std::string("plain")).legacy("algo.pid_kp", 0.0).legacy("algo.pid_ki", 0.01);
  s.legacy("algo.cost_error_clip", 0.0).legacy("algo.multiplier_warmup", 0.0);
  s.real("algo.budget_start_ratio", 4.0, 1.0, 1e6,
         "the budget at the first episode, in budgets; it falls linearly to the budget over algo.budget_anneal (1: no annealing)");
  s.real("algo.budget_anneal", 0.2, 0.0, 1.0, "fraction of train.total_steps over which the budget falls from its start");
  s.real("algo.budget_start", -1.0, -1.0, 1e9,
         "the budget at the first episode in cost units, instead of algo.budget_start_ratio (-1: use the ratio)");
  s.integer("algo.budget_anneal_episodes", 0, 0, 1e9,
            "episodes over which the budget falls from its start, instead of algo.budget_anneal (0: use the fraction)");
  s.string("algo.multiplier_episodes", "all", {"all", "mean_action", "larger"},
           "the training episodes whose cost drives the multiplier: all of them (sampled actions); only the "
           "mean-action ones that train.mean_action_every interleaves (the policy the evaluations measure; the "
           "schedules above then count those episodes only); or larger: the larger of the mean-action episodes' "
           "and the sampled episodes' recent means, each over its own window (the schedules count every episode)");
  s.legacy("algo.multiplier_episodes", std::string("all"));  // runs before session 7: every episode
  // Runs made before session 6 had neither the run-relative gain nor the relative budget schedule.
  s.legacy("algo.pid_ki_per_run", 0.0).legacy("algo.budget_start_ratio", 1.0).legacy("algo.budget_anneal", 0.0);
}

MultiplierConfig multiplier_config_from(const Config& cfg, const std::string& p, const EnvSpec& spec) {
  MultiplierConfig m{};
  const std::string form = cfg.get_string("algo.multiplier");
  m.form = form == "pid"   ? MultiplierConfig::Form::pid
           : form == "log" ? MultiplierConfig::Form::log
                           : MultiplierConfig::Form::plain;
  m.initial = cfg.get_real("algo." + p + "_init");
  m.lr = cfg.get_real("algo." + p + "_lr");
  m.max_value = cfg.get_real("algo." + p + "_max");
  m.kp = cfg.get_real("algo.pid_kp");
  m.ki = cfg.get_real("algo.pid_ki");
  m.kd = cfg.get_real("algo.pid_kd");
  m.anti_windup = cfg.get_bool("algo.pid_anti_windup");
  m.budget = budget_from(cfg, spec.budget);
  // The fractions of the run below become episodes of spec.max_episode_steps.
  const int64_t planned = cfg.get_int("train.schedule_steps");
  double run_episodes = static_cast<double>(planned > 0 ? planned : cfg.get_int("train.total_steps")) /
                        std::max(1, spec.max_episode_steps);
  const std::string episodes = cfg.get_string("algo.multiplier_episodes");
  m.episodes = episodes == "mean_action" ? MultiplierConfig::Episodes::mean_action
               : episodes == "larger"    ? MultiplierConfig::Episodes::larger
                                         : MultiplierConfig::Episodes::all;
  if (m.episodes != MultiplierConfig::Episodes::all) {
    const int64_t every = cfg.get_int("train.mean_action_every");
    if (every <= 0)
      throw ConfigError("algo.multiplier_episodes=" + episodes + ": needs train.mean_action_every > 0 (no episode "
                        "of the mean action would ever reach the multiplier; algo.multiplier_episodes=all reads the "
                        "sampled episodes)");
    // mean_action: the multiplier sees one episode in `every`.
    if (m.episodes == MultiplierConfig::Episodes::mean_action) run_episodes /= static_cast<double>(every);
  }
  // 1e-9: a fraction such as 0.1 of 250 episodes is 25, not 26 after rounding.
  const auto episodes_of = [&](const char* fraction_key) {
    return static_cast<int64_t>(std::ceil(cfg.get_real(fraction_key) * run_episodes - 1e-9));
  };
  const double ki_per_run = cfg.get_real("algo.pid_ki_per_run");
  if (ki_per_run > 0) m.ki = ki_per_run / std::max(1.0, run_episodes);
  m.warmup_episodes = episodes_of("algo.multiplier_warmup");
  m.window = static_cast<int>(cfg.get_int("algo.cost_window"));
  m.confidence = cfg.get_real("algo.cost_confidence");
  m.error_clip = cfg.get_real("algo.cost_error_clip");
  m.under_share = cfg.get_real("algo.multiplier_under_share");
  m.fall_clip = cfg.get_real("algo.multiplier_fall_clip");
  m.fall_clip_clean_only = cfg.get_bool("algo.multiplier_fall_clip_clean");
  const double start = cfg.get_real("algo.budget_start");
  m.budget_start = start >= 0 ? start : m.budget * cfg.get_real("algo.budget_start_ratio");
  const int64_t anneal_episodes = cfg.get_int("algo.budget_anneal_episodes");
  m.anneal_episodes = static_cast<int>(anneal_episodes > 0 ? anneal_episodes : episodes_of("algo.budget_anneal"));
  return m;
}

namespace {
constexpr double kLogFormStart = 1e-3;  // log form: the smallest starting value
constexpr double kLogFormFloor = 1e-6;  // log form: never exactly 0, or it could not grow again
}  // namespace

CostMultiplier::CostMultiplier(const MultiplierConfig& cfg) : cfg_(cfg), value_(cfg.initial) {
  integral_ = cfg.form == MultiplierConfig::Form::pid ? cfg.initial : 0.0;
  if (cfg.form == MultiplierConfig::Form::log) {
    value_ = std::clamp(std::max(cfg.initial, kLogFormStart), kLogFormFloor, std::max(cfg.max_value, kLogFormFloor));
    integral_ = std::log(value_);  // the log form keeps log lambda in integral_
  }
}

namespace {
void push_windowed(std::deque<double>& window, double cost, int size) {
  window.push_back(cost);
  while (static_cast<int>(window.size()) > size) window.pop_front();
}
bool all_within(const std::deque<double>& window, double budget) {
  return std::all_of(window.begin(), window.end(), [budget](double c) { return c <= budget; });
}
double mean_of(const std::deque<double>& window) {
  double s = 0.0;
  for (double c : window) s += c;
  return s / static_cast<double>(window.size());
}
}  // namespace

double CostMultiplier::recent_cost() const { return recent_.empty() ? NAN : mean_of(recent_); }

double CostMultiplier::cost_bound() const {
  const double mean = recent_cost();
  const size_t n = recent_.size();
  if (cfg_.confidence <= 0 || n < 2) return mean;
  double ss = 0.0;
  for (double c : recent_) ss += (c - mean) * (c - mean);
  const double sample_var = ss / static_cast<double>(n - 1);
  return mean + cfg_.confidence * std::sqrt(sample_var / static_cast<double>(n));
}

double CostMultiplier::current_budget() const {
  if (cfg_.anneal_episodes <= 0 || episodes_ >= cfg_.anneal_episodes) return cfg_.budget;
  const double progress = static_cast<double>(episodes_) / cfg_.anneal_episodes;
  return cfg_.budget_start + (cfg_.budget - cfg_.budget_start) * progress;
}

void CostMultiplier::on_episode_end(double episode_cost, bool mean_action) {
  if (cfg_.episodes == MultiplierConfig::Episodes::mean_action && !mean_action) return;
  const bool larger = cfg_.episodes == MultiplierConfig::Episodes::larger;
  push_windowed(larger && mean_action ? recent_mean_action_ : recent_, episode_cost, cfg_.window);
  double jc = recent_.empty() ? mean_of(recent_mean_action_) : cost_bound();
  // The policy the evaluations measure costs more than the sampled one: hold that one to the budget.
  if (larger && !recent_mean_action_.empty() && !recent_.empty()) jc = std::max(jc, mean_of(recent_mean_action_));
  const double budget = current_budget();
  ++episodes_;
  if (episodes_ <= cfg_.warmup_episodes) return;
  // Relative to the budget, so one learning rate serves budgets of 1 and of 25 alike.
  double error = (jc - budget) / std::max(budget, 1.0);
  // Early episodes can be 10-20 budgets over; unclipped, they drive the multiplier so high that the
  // agent learns to avoid the task before it has learned it, and unlearning that is slow.
  if (cfg_.error_clip > 0) error = std::clamp(error, -cfg_.error_clip, cfg_.error_clip);
  const bool limit_fall = cfg_.fall_clip > 0 && (!cfg_.fall_clip_clean_only || (all_within(recent_, budget) &&
                                                                               all_within(recent_mean_action_, budget)));
  if (limit_fall) error = std::max(error, -cfg_.fall_clip);
  if (error < 0) error *= cfg_.under_share;
  if (cfg_.form == MultiplierConfig::Form::plain) {
    value_ = value_ + cfg_.lr * error;
  } else if (cfg_.form == MultiplierConfig::Form::log) {
    const double hi = std::log(std::max(cfg_.max_value, kLogFormFloor));
    // A ratio error, symmetric on the log scale: 10x over the budget pushes as hard as 10x under pulls.
    double log_ratio = std::log((jc + 1.0) / (budget + 1.0));
    if (log_ratio < 0) log_ratio *= cfg_.under_share;
    integral_ = std::clamp(integral_ + cfg_.lr * log_ratio, std::log(kLogFormFloor), hi);
    value_ = std::exp(integral_);  // in [1e-6, max]: the clamp below leaves it alone
  } else {
    // The first reported episode has no earlier cost to compare with (previous_cost_ is 0 then).
    const bool moving_toward_budget = episodes_ > 1 && (error > 0 ? jc < previous_cost_ : jc > previous_cost_);
    if (!(cfg_.anti_windup && moving_toward_budget)) integral_ = std::max(0.0, integral_ + cfg_.ki * error);
    const double derivative = std::max(0.0, jc - previous_cost_) / std::max(budget, 1.0);
    value_ = cfg_.kp * error + integral_ + cfg_.kd * derivative;
  }
  value_ = std::clamp(value_, 0.0, cfg_.max_value);
  previous_cost_ = jc;
}

void CostMultiplier::write_metrics(MetricsRow& row) const {
  row.set("recent_episode_cost", recent_cost());
  row.set("budget", current_budget());
}

void CostMultiplier::save(std::ostream& out) const {
  write_pod(out, value_);
  write_pod(out, integral_);
  write_pod(out, previous_cost_);
  const int64_t n = static_cast<int64_t>(recent_.size());
  write_pod(out, n);
  for (double c : recent_) write_pod(out, c);
  write_pod(out, episodes_);
  // Only runs that use it carry the second window, so every checkpoint written before it still loads.
  if (cfg_.episodes == MultiplierConfig::Episodes::larger) {
    write_pod(out, static_cast<int64_t>(recent_mean_action_.size()));
    for (double c : recent_mean_action_) write_pod(out, c);
  }
}

namespace {
std::deque<double> read_window(std::istream& in) {
  int64_t n;
  read_pod(in, n);
  if (n < 0 || n > 10000000) throw std::runtime_error("checkpoint: corrupt multiplier window");
  std::deque<double> window;
  for (int64_t i = 0; i < n; ++i) {
    double c;
    read_pod(in, c);
    window.push_back(c);
  }
  return window;
}
}  // namespace

void CostMultiplier::load(std::istream& in) {
  double value, integral, previous;
  read_pod(in, value);
  read_pod(in, integral);
  read_pod(in, previous);
  std::deque<double> recent = read_window(in);
  int64_t episodes;
  read_pod(in, episodes);
  if (episodes < 0) throw std::runtime_error("checkpoint: corrupt multiplier episode count");
  std::deque<double> recent_mean_action;
  if (cfg_.episodes == MultiplierConfig::Episodes::larger) recent_mean_action = read_window(in);
  recent_mean_action_ = std::move(recent_mean_action);
  episodes_ = episodes;
  value_ = value;
  integral_ = integral;
  previous_cost_ = previous;
  recent_ = std::move(recent);
}

}  // namespace ss
