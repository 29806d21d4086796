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

// A fork/join pool. The caller publishes a job (fn, ctx), marks every worker `assigned` and bumps
// `generation`; a worker that wakes up claims its assignment (assigned -> claimed), runs fn and reports
// `done`. fn takes work from a shared queue until it is empty, so when the caller's own fn(ctx, 0)
// returns all work is finished or in progress: the caller then withdraws the assignment of every worker
// that has not started yet (assigned -> cancelled) and waits only for the ones that did. A worker that
// the OS has not scheduled (a busy shared machine) therefore costs nothing instead of stalling the
// product. Waiting spins briefly (products come back to back) and then sleeps on the atomic (futex).
constexpr int kSpins = 4000;

thread_local bool t_inside_region = false;

// Marks the current thread as running a part for as long as it lives.
struct RegionMark {
  RegionMark() { t_inside_region = true; }
  ~RegionMark() { t_inside_region = false; }
};
enum WorkerState : int { kIdle = 0, kAssigned = 1, kClaimed = 2, kDone = 3, kCancelled = 4 };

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
    for (auto& st : state_) st.store(kIdle, std::memory_order_relaxed);
    // A worker waits for the generation after the current one, read here and not when the thread first
    // runs: a run() issued before the new thread is scheduled must not be missed.
    const uint32_t current = generation_.load(std::memory_order_acquire);
    for (int w = 1; w < n; ++w) workers_.emplace_back([this, w, current] { work(w, current); });
  }

  void run(int parts, void (*fn)(void*, int), void* ctx) {
    parts = std::min(parts, size_);
    if (parts <= 1) {
      if (parts == 1) fn(ctx, 0);
      return;
    }
    fn_ = fn;
    ctx_ = ctx;
    parts_ = parts;
    const int workers = static_cast<int>(workers_.size());
    for (int w = 1; w <= workers; ++w) state_[w].store(kAssigned, std::memory_order_release);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    {
      RegionMark mark;
      fn(ctx, 0);
    }
    for (int w = 1; w <= workers; ++w) {
      int expected = kAssigned;
      if (state_[w].compare_exchange_strong(expected, kCancelled, std::memory_order_acq_rel)) continue;
      int spins = 0;
      for (int v; (v = state_[w].load(std::memory_order_acquire)) != kDone;) {
        if (++spins < kSpins)
          SS_PAUSE();
        else
          state_[w].wait(v, std::memory_order_acquire);
      }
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
      int expected = kAssigned;
      if (!state_[index].compare_exchange_strong(expected, kClaimed, std::memory_order_acq_rel)) continue;
      if (index < parts_) {
        RegionMark mark;
        fn_(ctx_, index);
      }
      state_[index].store(kDone, std::memory_order_release);
      state_[index].notify_one();
    }
  }

  int size_ = 1;
  std::vector<std::thread> workers_;
  std::atomic<uint32_t> generation_{0};
  std::atomic<int> state_[9] = {};  // per worker (index 1..8)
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
bool inside_parallel_region() { return t_inside_region; }
}  // namespace detail

}  // namespace ss::nn
