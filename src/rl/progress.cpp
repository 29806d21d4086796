#include "rl/progress.hpp"

#include <cmath>
#include <unistd.h>

#include <fmt/format.h>

namespace ss {

Progress::Mode Progress::parse_mode(const std::string& s) {
  if (s == "live") return Mode::live;
  if (s == "plain") return Mode::plain;
  if (s == "off") return Mode::off;
  return Mode::automatic;
}

Progress::Progress(Mode mode, int64_t total_steps, std::FILE* out)
    : mode_(mode), total_(total_steps), out_(out), start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  if (mode_ == Mode::automatic) mode_ = isatty(fileno(out_)) ? Mode::live : Mode::plain;
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

namespace {
std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v) : std::string("-"); }
}  // namespace

std::string Progress::status(int64_t steps, double ret, double cost) const {
  const double t = elapsed();
  const double rate = t > 0 ? static_cast<double>(steps) / t : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - steps) / rate : NAN;
  const double pct = total_ > 0 ? 100.0 * static_cast<double>(steps) / static_cast<double>(total_) : 0.0;
  return fmt::format("[{:3.0f}%] {}/{} steps  {:.0f} steps/s  return {}  cost {}  elapsed {}  left {}", pct, steps,
                     total_, rate, num(ret), num(cost), clock_text(t), clock_text(left));
}

void Progress::tick(int64_t steps, double last_return, double last_cost) {
  if (mode_ != Mode::live) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(250)) return;
  last_draw_ = now;
  drawn_ = true;
  fmt::print(out_, "\r\033[K{}", status(steps, last_return, last_cost));
  std::fflush(out_);
}

void Progress::epoch(int64_t steps, double eval_return, double eval_cost) {
  if (mode_ != Mode::plain) return;
  fmt::print(out_, "{}  (eval)\n", status(steps, eval_return, eval_cost));
  std::fflush(out_);
}

void Progress::finish() {
  if (mode_ == Mode::live && drawn_) fmt::print(out_, "\n");
  std::fflush(out_);
}

}  // namespace ss
