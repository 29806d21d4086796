#pragma once
// One row of metrics per epoch, kept in insertion order so CSV columns are stable.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace ss {

class MetricsRow {
 public:
  void set(const std::string& key, double value) {
    for (auto& kv : values_)
      if (kv.first == key) { kv.second = value; return; }
    values_.emplace_back(key, value);
  }
  double get(const std::string& key, double fallback = NAN) const {
    for (const auto& kv : values_)
      if (kv.first == key) return kv.second;
    return fallback;
  }
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }

 private:
  std::vector<std::pair<std::string, double>> values_;
};

// Running mean of a scalar over an epoch; reports NaN when nothing was added.
class MeanAccumulator {
 public:
  void add(double v) { sum_ += v; ++count_; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : NAN; }
  long count() const { return count_; }
  void reset() { sum_ = 0.0; count_ = 0; }

 private:
  double sum_ = 0.0;
  long count_ = 0;
};

}  // namespace ss
