#pragma once
// Ctrl-C / SIGTERM during a sweep: stop launching, let the launcher wind down, and leave the cells
// that were cut short "interrupted" (restarted next time) rather than "failed".
namespace ss::exp {

class InterruptGuard {
 public:
  InterruptGuard();   // installs SIGINT/SIGTERM handlers that only set a flag
  ~InterruptGuard();  // restores the previous handlers
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  static bool requested();
  static int signal_number();  // the signal that asked to stop (0 if none)
};

}  // namespace ss::exp
