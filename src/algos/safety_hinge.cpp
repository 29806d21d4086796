#include "algos/safety_hinge.hpp"

#include <algorithm>
#include <cmath>

namespace ss {

void add_safety_hinge_key(Schema& s) {
  s.real("algo.safety_hinge", 0.0, 0.0, 1e6,
         "k > 0: the safety (cost) term acts only on actions whose critic predicts more than k times the budget's "
         "share in Q units (budget / T summed over the critic's discount: (1 - gamma^T) / (1 - gamma)); 0: on every action");
  s.legacy("algo.safety_hinge", 0.0);  // runs before session 12: every action
}

double budget_in_q_units(double budget, int episode_steps, double gamma) {
  const int steps = std::max(1, episode_steps);
  const double horizon = gamma < 1.0 ? (1.0 - std::pow(gamma, steps)) / (1.0 - gamma) : static_cast<double>(steps);
  return budget / steps * horizon;
}

double keep_columns_beyond(const nn::Matrix& value, double limit, bool higher_is_safer, nn::Matrix& grad) {
  const float lim = static_cast<float>(limit);
  Eigen::Index active = 0;
  for (Eigen::Index j = 0; j < value.cols(); ++j) {
    const bool beyond = higher_is_safer ? value(0, j) < lim : value(0, j) > lim;
    if (beyond) ++active;
    else grad.col(j).setZero();
  }
  return value.cols() > 0 ? static_cast<double>(active) / static_cast<double>(value.cols()) : 0.0;
}

void write_hinge_metrics(MetricsRow& row, double threshold, MeanAccumulator& active) {
  row.set("actor/hinge_threshold", threshold);
  row.set("actor/hinge_active", active.mean());
  active.reset();
}

}  // namespace ss
