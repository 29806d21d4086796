#include "nn/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SS_PAUSE() _mm_pause()
#else
#define SS_PAUSE() ((void)0)
#endif

namespace ss::nn {

namespace {

// A fork/join pool: the caller bumps `generation`; every worker runs its part and decrements `pending`.
// Waiting spins briefly (a training loop issues products back to back) and then sleeps on the atomic
// (futex), so idle workers cost nothing on a shared machine.
constexpr int kSpins = 4000;

class Pool {
 public:
  ~Pool() { resize(1); }

  int size() const { return size_; }

  void resize(int n) {
    n = std::clamp(n, 1, 8);
    if (n == size_) return;
    // Stop the current workers (if any), then start n - 1 new ones.
    if (!workers_.empty()) {
      stop_.store(true, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      generation_.notify_all();
      for (auto& t : workers_) t.join();
      workers_.clear();
      stop_.store(false, std::memory_order_relaxed);
    }
    size_ = n;
    // A worker waits for the generation after the current one, read here and not when the thread first
    // runs: a run() issued before the new thread is scheduled must not be missed.
    const uint32_t current = generation_.load(std::memory_order_acquire);
    for (int w = 1; w < n; ++w) workers_.emplace_back([this, w, current] { work(w, current); });
  }

  void run(int parts, void (*fn)(void*, int), void* ctx) {
    parts = std::min(parts, size_);
    if (parts <= 1) {
      for (int p = 0; p < parts; ++p) fn(ctx, p);
      return;
    }
    fn_ = fn;
    ctx_ = ctx;
    parts_ = parts;
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    fn(ctx, 0);
    int spins = 0;
    for (int p; (p = pending_.load(std::memory_order_acquire)) != 0;) {
      if (++spins < kSpins)
        SS_PAUSE();
      else
        pending_.wait(p, std::memory_order_acquire);
    }
  }

 private:
  void work(int index, uint32_t seen) {
    for (;;) {
      uint32_t g;
      int spins = 0;
      while ((g = generation_.load(std::memory_order_acquire)) == seen) {
        if (++spins < kSpins)
          SS_PAUSE();
        else
          generation_.wait(seen, std::memory_order_acquire);
      }
      seen = g;
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < parts_) fn_(ctx_, index);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
    }
  }

  int size_ = 1;
  std::vector<std::thread> workers_;
  std::atomic<uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  int parts_ = 0;
};

Pool& pool() {
  static Pool p;
  return p;
}

std::mutex& config_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void set_num_threads(int n) {
  std::lock_guard<std::mutex> lock(config_mutex());
  pool().resize(n);
}

int num_threads() { return pool().size(); }

namespace detail {
void parallel_run(int parts, void (*fn)(void*, int), void* ctx) { pool().run(parts, fn, ctx); }
}  // namespace detail

}  // namespace ss::nn
