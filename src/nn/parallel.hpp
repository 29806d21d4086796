#pragma once
// Threads of the NN engine. With n > 1, products of at least kParallelMacs multiply-adds are split by
// rows across n threads (the caller and n - 1 workers). Every output element is computed by exactly
// the same instructions whichever thread runs it, so results are bit-identical for any thread count;
// the default is 1 (no worker threads at all). Not reentrant: one training loop drives the engine at a
// time (the setting is process-wide).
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

}  // namespace detail
}  // namespace ss::nn
