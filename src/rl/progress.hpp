#pragma once
// A live progress line (steps, steps/s, return, cost, time left) on a terminal; plain lines otherwise.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ss {

class Progress {
 public:
  enum class Mode { automatic, live, plain, off };
  static Mode parse_mode(const std::string& s);

  Progress(Mode mode, int64_t total_steps, std::FILE* out = stderr);
  // Called often; redraws at most a few times per second in live mode.
  void tick(int64_t steps, double last_return, double last_cost);
  // Called at each epoch end; prints a line in plain mode.
  void epoch(int64_t steps, double eval_return, double eval_cost);
  void finish();

 private:
  double elapsed() const;
  std::string status(int64_t steps, double ret, double cost) const;

  Mode mode_;
  int64_t total_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
};

}  // namespace ss
