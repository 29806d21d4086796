#pragma once
// Threads of the NN engine. With n > 1, products of at least kParallelMacs multiply-adds are split by
// rows across n threads (the caller and n - 1 workers), and parallel_items() runs independent pieces of
// an update (the two critics of a twin) at the same time. Every output element is computed by exactly
// the same instructions whichever thread runs it, so results are bit-identical for any thread count;
// the default is 1 (no worker threads at all). One training loop drives the engine at a time (the
// setting is process-wide); inside a parallel region nothing splits again (products stay on the thread
// that runs the item).
#include <atomic>
#include <cstdint>

namespace ss::nn {

void set_num_threads(int n);  // clamped to [1, 8]; 1 stops the workers
int num_threads();

namespace detail {

// Products below this many MACs stay on the calling thread. Measured in full updates: splitting the
// 128x256x128 products (4.2 M MACs, ~20 us) of 128-wide networks made updates slower (x0.7-0.8, the
// fork/join and the shared L2 traffic cost more than the halved arithmetic), the 256^3 ones pay.
constexpr double kParallelMacs = 8e6;

// Work sharing: fn(ctx, part) must take work from a queue shared through ctx until it is empty. Part 0
// runs on the calling thread, parts 1..parts-1 (parts <= num_threads()) on workers that are awake in
// time: when part 0 returns, workers that have not started are skipped and those that have are awaited.
// Returns when all work is done.
void parallel_run(int parts, void (*fn)(void* ctx, int part), void* ctx);

// True on a thread while it runs a part of parallel_run (caller included): a product there must not
// start another parallel_run (the pool is busy with the enclosing one).
bool inside_parallel_region();

template <class F>
struct ItemJob {
  const F* f;
  int items;
  std::atomic<int> next{0};
  static void run(void* self, int) {
    auto* j = static_cast<ItemJob*>(self);
    for (int i; (i = j->next.fetch_add(1, std::memory_order_relaxed)) < j->items;) (*j->f)(i);
  }
};

}  // namespace detail

// f(0), ..., f(items - 1), each once, spread over the engine's threads (all on the caller with one
// thread, or when called inside another parallel region). The items must be independent: each one's
// result may not depend on which thread computes it or on the order of the others.
template <class F>
void parallel_items(int items, const F& f) {
  if (items <= 1 || num_threads() <= 1 || detail::inside_parallel_region()) {
    for (int i = 0; i < items; ++i) f(i);
    return;
  }
  detail::ItemJob<F> job{&f, items};
  detail::parallel_run(items < num_threads() ? items : num_threads(), &detail::ItemJob<F>::run, &job);
}
}  // namespace ss::nn
