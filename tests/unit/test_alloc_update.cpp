// Proves that a full agent update() (SAC, SafeSAC, SAC-Lagrangian: every network's forward and backward,
// the classifier step, Adam, Polyak, the replay sampling) never touches the heap once the agent exists,
// on one thread and with the engine's worker threads; and that the worker threads do not change a
// single bit of the result.
//
// Counting works as in test_nn_alloc.cpp: every global operator new/delete variant and the C allocator
// (malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign, forwarded to glibc's __libc_*
// entry points, which is what Eigen's internal aligned_malloc would hit) are replaced in this executable.
// Under AddressSanitizer only operator new is counted.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "core/rng.hpp"
#include "envs/env.hpp"
#include "nn/mlp.hpp"
#include "nn/parallel.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"
#include "test_learning_util.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define SS_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SS_COUNT_MALLOC 0
#endif
#endif
#ifndef SS_COUNT_MALLOC
#define SS_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_count{0};
std::atomic<long> g_malloc_count{0};

inline void count_new() {
  if (g_counting.load(std::memory_order_relaxed)) g_new_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if SS_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

static inline void count_malloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_count.fetch_add(1, std::memory_order_relaxed);
}
void* malloc(size_t n) noexcept {
  count_malloc();
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(size_t a, size_t b) noexcept {
  count_malloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) noexcept {
  count_malloc();
  return __libc_realloc(p, n);
}
void* memalign(size_t al, size_t n) noexcept {
  count_malloc();
  return __libc_memalign(al, n);
}
void* aligned_alloc(size_t al, size_t n) noexcept {
  count_malloc();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, size_t al, size_t n) noexcept {
  count_malloc();
  void* p = __libc_memalign(al, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

// ---- operator new / delete replacements ----
namespace {
void* counted_alloc(size_t n) {
  count_new();
  if (n == 0) n = 1;
  void* p = std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_alloc_aligned(size_t n, std::align_val_t al) {
  count_new();
  size_t a = static_cast<size_t>(al);
  if (a < sizeof(void*)) a = sizeof(void*);
  void* p = nullptr;
  if (posix_memalign(&p, a, n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(size_t n) { return counted_alloc(n); }
void* operator new[](size_t n) { return counted_alloc(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void* operator new[](size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void* operator new(size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc_aligned(n, al);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc_aligned(n, al);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

using namespace ss;

struct AllocCounts {
  long news = 0, mallocs = 0;
};

// Runs f with counting on. f must not use gtest assertions (they allocate).
template <class F>
AllocCounts count_allocations(F&& f) {
  g_new_count = 0;
  g_malloc_count = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_new_count.load(), g_malloc_count.load()};
}

struct Case {
  std::string algo;
  int obs_dim, act_dim, hidden, batch;
};

EnvSpec spec_for(const Case& c) {
  EnvSpec s;
  s.name = "synthetic";
  s.obs_dim = c.obs_dim;
  s.act_dim = c.act_dim;
  s.max_episode_steps = 1000;
  s.has_cost = true;
  s.budget = 25.0;
  return s;
}

Config config_for(const Case& c) {
  const std::string h = std::to_string(c.hidden);
  return test::learning_config({"algo=" + c.algo, "env=pendulum", "seed=3", "algo.actor_hidden=[" + h + "," + h + "]",
                                "algo.critic_hidden=[" + h + "," + h + "]",
                                "algo.batch_size=" + std::to_string(c.batch)});
}

// Random transitions, about 10% of them unsafe, in episodes of 100 steps (so that SafeSAC's classifier
// has held-out and training episodes of both classes).
void fill(ReplayBuffer& rb, int64_t n) {
  Rng rng(11);
  std::vector<float> o(rb.obs_dim()), a(rb.act_dim()), x(rb.obs_dim());
  for (int64_t t = 0; t < n; ++t) {
    for (float& v : o) v = static_cast<float>(rng.normal());
    for (float& v : a) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& v : x) v = static_cast<float>(rng.normal());
    rb.add(o.data(), a.data(), rng.normal(), rng.uniform() < 0.1 ? 1.0 : 0.0, x.data(), rng.uniform() < 0.01, false,
           t / 100);
  }
}

struct AgentSetup {
  std::unique_ptr<Agent> agent;
  std::unique_ptr<ReplayBuffer> replay;
  explicit AgentSetup(const Case& c) {
    const EnvSpec spec = spec_for(c);
    agent = make_agent(config_for(c), spec);
    replay = std::make_unique<ReplayBuffer>(c.obs_dim, c.act_dim, 5000);
    fill(*replay, 5000);
    // Episodes over budget: SAC-Lag's lambda and SafeSAC's beta become positive, so the cost/safety critics
    // take part in the actor update too.
    for (int e = 0; e < 20; ++e) agent->on_episode_end(0.0, 250.0);
  }
};

std::string state_of(const Agent& a) {
  std::ostringstream out;
  a.save(out);
  return out.str();
}

const Case kCases[] = {
    {"sac", 3, 1, 64, 100},     {"safesac", 3, 1, 64, 100},   {"saclag", 3, 1, 64, 100},
    {"sac", 60, 2, 256, 256},   {"safesac", 60, 2, 256, 256}, {"saclag", 60, 2, 128, 64},
};

void expect_no_allocations(int threads) {
  nn::set_num_threads(threads);
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.algo + " obs " + std::to_string(c.obs_dim) + " hidden " + std::to_string(c.hidden) + " batch " +
                 std::to_string(c.batch) + " threads " + std::to_string(threads));
    AgentSetup s(c);
    for (int i = 0; i < 3; ++i) s.agent->update(*s.replay);  // warm-up (lazily initialised statics)
    const int n = c.hidden >= 256 ? 4 : 20;
    const AllocCounts counts = count_allocations([&] {
      for (int i = 0; i < n; ++i) s.agent->update(*s.replay);
    });
    std::printf("    %-8s obs=%d act=%d hidden=%d batch=%d threads=%d: %ld operator-new, %ld malloc calls in %d updates\n",
                c.algo.c_str(), c.obs_dim, c.act_dim, c.hidden, c.batch, threads, counts.news, counts.mallocs, n);
    EXPECT_EQ(counts.news, 0);
    EXPECT_EQ(counts.mallocs, 0);
    // Metrics (outside update) may allocate; they must still work after counted updates.
    MetricsRow row;
    s.agent->write_metrics(row, *s.replay);
    EXPECT_FALSE(row.values().empty());
  }
  nn::set_num_threads(1);
}

TEST(AllocUpdate, CounterSeesAllocations) {
  const AllocCounts c1 = count_allocations([] {
    auto* v = new std::vector<float>(1000);
    delete v;
  });
  EXPECT_GE(c1.news, 2);
#if SS_COUNT_MALLOC
  void* volatile sink = nullptr;
  const AllocCounts c2 = count_allocations([&] {
    void* p = std::malloc(64);
    sink = p;
    std::free(p);
  });
  EXPECT_EQ(c2.mallocs, 1);
#endif
}

TEST(AllocUpdate, FullUpdatesDoNotAllocateOnOneThread) { expect_no_allocations(1); }

TEST(AllocUpdate, FullUpdatesDoNotAllocateWithWorkerThreads) { expect_no_allocations(2); }

// The engine splits large products by rows and computes each element identically on any thread: the
// complete learner state after a few updates is bit-identical with 1 and 2 threads.
TEST(AllocUpdate, WorkerThreadsDoNotChangeResults) {
  for (const Case& c : {Case{"safesac", 60, 2, 256, 256}, Case{"sac", 3, 1, 256, 128}}) {
    std::string states[2];
    for (int t = 0; t < 2; ++t) {
      nn::set_num_threads(t + 1);
      AgentSetup s(c);
      for (int i = 0; i < 3; ++i) s.agent->update(*s.replay);
      states[t] = state_of(*s.agent);
    }
    nn::set_num_threads(1);
    EXPECT_FALSE(states[0].empty());
    EXPECT_TRUE(states[0] == states[1]) << c.algo << ": the state differs between 1 and 2 threads";
  }
}

}  // namespace
