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

// Products below this many MACs stay on the calling thread (measured: a fork/join costs a few
// microseconds, a 64x64x100 product about as much).
constexpr double kParallelMacs = 1.5e6;

// Runs fn(ctx, part) for part in [0, parts) with parts <= num_threads(); part 0 on the calling thread.
// Returns when all parts are done.
void parallel_run(int parts, void (*fn)(void* ctx, int part), void* ctx);

}  // namespace detail
}  // namespace ss::nn
