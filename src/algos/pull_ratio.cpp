#include "algos/pull_ratio.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

#include "base/binary_io.hpp"

namespace ss {

void add_scale_free_keys(Schema& s) {
  s.boolean("algo.scale_free", true,
            "multiply the safety (cost) critic's action gradient by the ratio of the reward critic's running mean "
            "|dQ/da| to its own, so the multiplier is in reward units (1: as strong as the reward on average)");
  s.real("algo.scale_rate", 0.01, 1e-6, 1.0, "rate of the running mean gradient magnitudes of algo.scale_free");
  s.real("algo.scale_max", 1e12, 1e-3, 1e12,
         "largest factor algo.scale_free applies (1: scale a dominating safety pull down to the reward's, never "
         "amplify a weaker one)");
  // Why a quantile: the mean over a batch counts every safe state's near-zero pull, so the safer the
  // policy's typical state, the smaller the mean and the larger the factor (7-10 on cartpole_swingup_safe,
  // docs/results.md, session 13); a high quantile measures the pull where the term acts. Measured there:
  // the factor stays at 0.3-5, beta rises instead and the policy still flips into braking, so it is off.
  s.real("algo.scale_safety_quantile", 0.0, 0.0, 1.0,
         "algo.scale_free: the safety (cost) critic's pull is this quantile over the batch of |dQs/da| "
         "(0: its mean, as the reward critic's)");
  s.legacy("algo.scale_safety_quantile", 0.0);  // runs before session 13: the mean
  s.legacy("algo.scale_free", false).legacy("algo.scale_rate", 0.01);  // the rate is unused when off
  s.legacy("algo.scale_max", 1e12);  // runs made before the key amplified without bound
}

namespace {
constexpr double kNoPull = 1e-12;  // a safety critic this flat has nothing to say yet
}

double column_norm_quantile(const nn::Matrix& grad, double q, std::vector<double>& norms) {
  const auto n = static_cast<std::ptrdiff_t>(grad.cols());
  if (n == 0) return 0.0;
  for (std::ptrdiff_t j = 0; j < n; ++j) norms[static_cast<size_t>(j)] = static_cast<double>(grad.col(j).norm());
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(n - 1));
  std::nth_element(norms.begin(), norms.begin() + k, norms.begin() + n);
  return norms[static_cast<size_t>(k)];
}

void PullRatio::observe(double reward_pull, double safety_pull) {
  if (!std::isfinite(reward_pull) || !std::isfinite(safety_pull)) return;
  if (!started_) {
    reward_ = reward_pull;
    safety_ = safety_pull;
    started_ = true;
    return;
  }
  reward_ += rate_ * (reward_pull - reward_);
  safety_ += rate_ * (safety_pull - safety_);
}

double PullRatio::factor() const {
  return started_ && safety_ > kNoPull ? std::min(max_factor_, reward_ / safety_) : std::min(max_factor_, 1.0);
}

void PullRatio::save(std::ostream& out) const { write_pods(out, reward_, safety_, started_); }

void PullRatio::load(std::istream& in) {
  double reward = 0.0, safety = 0.0;
  bool started = false;
  read_pods(in, reward, safety, started);
  if (!std::isfinite(reward) || !std::isfinite(safety) || reward < 0 || safety < 0)
    throw std::runtime_error("checkpoint: corrupt gradient-pull ratio");
  reward_ = reward;
  safety_ = safety;
  started_ = started;
}

}  // namespace ss
