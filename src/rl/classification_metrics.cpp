#include "rl/classification_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ss {

double roc_auc(const std::vector<float>& pos, const std::vector<float>& neg) {
  if (pos.empty() || neg.empty()) return NAN;
  std::vector<std::pair<float, int>> all;
  all.reserve(pos.size() + neg.size());
  for (float s : pos) all.emplace_back(s, 1);
  for (float s : neg) all.emplace_back(s, 0);
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Sum of (average) ranks of the positives.
  double rank_sum = 0.0;
  size_t i = 0;
  while (i < all.size()) {
    size_t j = i;
    while (j < all.size() && all[j].first == all[i].first) ++j;
    const double avg_rank = 0.5 * static_cast<double>(i + 1 + j);  // ranks i+1 .. j
    for (size_t k = i; k < j; ++k)
      if (all[k].second) rank_sum += avg_rank;
    i = j;
  }
  const double np = static_cast<double>(pos.size()), nn = static_cast<double>(neg.size());
  return (rank_sum - np * (np + 1) / 2.0) / (np * nn);
}

ClassificationMetrics classification_metrics(const std::vector<float>& pos, const std::vector<float>& neg,
                                             double prior, int bins) {
  ClassificationMetrics m;
  m.n_unsafe = static_cast<long>(pos.size());
  m.n_safe = static_cast<long>(neg.size());
  m.unsafe_fraction = prior;
  m.auc = roc_auc(pos, neg);
  long tp = 0, tn = 0;
  for (float s : pos) tp += s >= 0.5f;
  for (float s : neg) tn += s < 0.5f;
  const double tpr = pos.empty() ? NAN : static_cast<double>(tp) / pos.size();
  const double tnr = neg.empty() ? NAN : static_cast<double>(tn) / neg.size();
  m.recall_unsafe = tpr;
  m.specificity = tnr;
  m.balanced_accuracy = 0.5 * (tpr + tnr);
  m.accuracy = prior * tpr + (1.0 - prior) * tnr;
  const double predicted_unsafe = prior * tpr + (1.0 - prior) * (1.0 - tnr);
  m.precision_unsafe = predicted_unsafe > 0 ? prior * tpr / predicted_unsafe : NAN;

  m.calibration.resize(bins);
  std::vector<double> w_pred(bins, 0.0), w_unsafe(bins, 0.0);
  for (int b = 0; b < bins; ++b) {
    m.calibration[b].lo = static_cast<double>(b) / bins;
    m.calibration[b].hi = static_cast<double>(b + 1) / bins;
  }
  auto add = [&](float s, bool unsafe, double w) {
    const int b = std::clamp(static_cast<int>(s * bins), 0, bins - 1);
    m.calibration[b].weight += w;
    m.calibration[b].count += 1;
    w_pred[b] += w * s;
    if (unsafe) w_unsafe[b] += w;
  };
  if (!pos.empty())
    for (float s : pos) add(s, true, prior / static_cast<double>(pos.size()));
  if (!neg.empty())
    for (float s : neg) add(s, false, (1.0 - prior) / static_cast<double>(neg.size()));
  for (int b = 0; b < bins; ++b) {
    CalibrationBin& c = m.calibration[b];
    c.mean_predicted = c.weight > 0 ? w_pred[b] / c.weight : NAN;
    c.observed_unsafe = c.weight > 0 ? w_unsafe[b] / c.weight : NAN;
  }
  return m;
}

}  // namespace ss
