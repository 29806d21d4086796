#pragma once
// The safety term in reward units (algo.scale_free). The actor follows dQ/da - w dQs/da; how hard each
// critic pulls on the actions depends on its task: on point_goal1 the reward critic's mean |dQ/da| is
// 0.012-0.02 while the safety critic's is 0.1-0.5 (docs/results.md, session 4), so any multiplier
// above ~0.05 lets safety set the direction everywhere and the agent stops moving, and the useful
// range of the multiplier differs by orders of magnitude between worlds. Multiplying the safety
// gradient by the ratio of the running mean pulls makes beta = 1 mean "as strong as the reward, on
// average", on every world, so one multiplier rule serves them all. algo.scale_max caps the factor;
// by default it does not: on pendulum_safe the reward critic pulls 37-70x harder than the safety
// critic, and capped at 1 the safety term missed the budget of 1 (cost 3-5); on cartpole_swingup_safe
// (2-3x) the cap only slowed the multiplier (docs/results.md, session 6).
#include <iosfwd>
#include <vector>

#include "base/config.hpp"
#include "nn/tensor.hpp"

namespace ss {

// Declares algo.scale_free, algo.scale_rate and algo.scale_max.
void add_scale_free_keys(Schema& s);

// The typed form of those keys (SAC-Lag and SafeSAC read them alike).
struct ScaleFreeConfig {
  bool enabled;  // algo.scale_free: the safety term is rescaled to the reward critic's pull
  double rate;
  double max_factor;
  double safety_quantile;  // 0: the safety pull is the batch mean |dQs/da|; q > 0: its q-quantile
};

// Inline so that pull_ratio.cpp holds only the schema (its defaults) and the running ratio.
inline ScaleFreeConfig scale_free_config_from(const Config& cfg) {
  return {cfg.get_bool("algo.scale_free"), cfg.get_real("algo.scale_rate"), cfg.get_real("algo.scale_max"),
          cfg.get_real("algo.scale_safety_quantile")};
}

// The q-quantile over the batch of the columns' norms of grad (one column per sample), with `norms` as
// scratch of at least grad.cols() entries (it is reordered, never resized).
double column_norm_quantile(const nn::Matrix& grad, double q, std::vector<double>& norms);

class PullRatio {
 public:
  PullRatio(double rate, double max_factor) : rate_(rate), max_factor_(max_factor) {}
  explicit PullRatio(const ScaleFreeConfig& cfg) : PullRatio(cfg.rate, cfg.max_factor) {}
  // One actor step's mean |dQ/da| and |dQs/da| (or |dQc/da|) over the batch. The first call sets the
  // running means, later ones move them by `rate`.
  void observe(double reward_pull, double safety_pull);
  // min(max_factor, reward / safety running pull) (1 before any observation, or while the safety pull is ~0).
  double factor() const;
  double safety_pull() const { return safety_; }

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  double rate_, max_factor_;
  double reward_ = 0.0, safety_ = 0.0;
  bool started_ = false;
};

}  // namespace ss
