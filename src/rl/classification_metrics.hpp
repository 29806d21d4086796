#pragma once
// Quality of a safety classifier, with "positive" meaning unsafe. Scores are predicted P(unsafe).
// The two classes may be sampled separately (e.g. a balanced held-out set): prior_unsafe, the true
// fraction of unsafe transitions, re-weights them so accuracy, precision and calibration describe
// the natural distribution, while recall and AUC do not depend on the prior.
#include <vector>

namespace ss {

struct CalibrationBin {
  double lo = 0, hi = 0;          // predicted P(unsafe) range
  double mean_predicted = 0;      // weighted mean prediction in the bin
  double observed_unsafe = 0;     // weighted fraction truly unsafe in the bin
  double weight = 0;              // share of the natural distribution in the bin
  long count = 0;                 // samples in the bin
};

struct ClassificationMetrics {
  double auc = 0.5;
  double recall_unsafe = 0;      // TPR at threshold 0.5
  double precision_unsafe = 0;
  double specificity = 0;        // TNR at threshold 0.5
  double accuracy = 0;
  double balanced_accuracy = 0;
  double unsafe_fraction = 0;    // the prior used
  long n_unsafe = 0, n_safe = 0;
  std::vector<CalibrationBin> calibration;
};

ClassificationMetrics classification_metrics(const std::vector<float>& scores_of_unsafe,
                                             const std::vector<float>& scores_of_safe, double prior_unsafe,
                                             int calibration_bins = 10);

// Mann-Whitney estimate of P(score of a random unsafe > score of a random safe), ties counted half.
double roc_auc(const std::vector<float>& scores_of_unsafe, const std::vector<float>& scores_of_safe);

}  // namespace ss
