// Proves that a full agent update() (SAC, SafeSAC, SAC-Lagrangian: every network's forward and backward,
// the classifier step, Adam, Polyak, the replay sampling) never touches the heap once the agent exists,
// on one thread and with the engine's worker threads; and that the worker threads do not change a
// single bit of the result.
// Allocations are counted by tests/alloc_counter.hpp (operator new and the C allocator).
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
#include "base/rng.hpp"
#include "envs/env.hpp"
#include "nn/mlp.hpp"
#include "nn/parallel.hpp"
#include "nn/precision.hpp"
#include "rl/metrics.hpp"
#include "rl/replay_buffer.hpp"
#include "test_learning_util.hpp"

#include "alloc_counter.hpp"

namespace {

using namespace ss;
using namespace ss::nn;
using namespace ss::test;
using Eigen::Index;

struct Case {
  std::string algo;
  int obs_dim, act_dim, hidden, batch;
  std::string safety_model = "classifier";  // SafeSAC only
  std::string options = "";                 // further overrides, space-separated
};

EnvSpec spec_for(const Case& c) {
  EnvSpec s;
  s.name = "synthetic";
  s.obs_dim = c.obs_dim;
  s.act_dim = c.act_dim;
  s.max_episode_steps = 1000;
  s.has_cost = true;
  s.budget = 25.0;
  // Lidar-like inputs, so that the classifier's log-proximity features are computed too.
  for (int i = 0; i < c.obs_dim / 2; ++i) s.proximity_obs.push_back(i);
  return s;
}

Config config_for(const Case& c) {
  const std::string h = std::to_string(c.hidden);
  std::vector<std::string> o = {"algo=" + c.algo, "env=pendulum", "seed=3", "algo.actor_hidden=[" + h + "," + h + "]",
                                "algo.critic_hidden=[" + h + "," + h + "]", "algo.batch_size=" + std::to_string(c.batch)};
  if (c.algo == "safesac") o.push_back("algo.safety_model=" + c.safety_model);
  std::istringstream options(c.options);
  for (std::string kv; options >> kv;) o.push_back(kv);
  return test::learning_config(o);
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
    for (int e = 0; e < 20; ++e) agent->on_episode_end(0.0, 250.0, false);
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
    {"safesac", 60, 2, 64, 100, "exp_cost"},
    {"safesac", 60, 2, 64, 100, "exp_cost", "algo.actor_recent=1000 algo.safety_next_action=mean"},
    {"saclag", 60, 2, 64, 100, "", "algo.actor_recent=1000 algo.safety_next_action=mean algo.scale_safety_quantile=0.9"},
    {"safesac", 60, 2, 64, 100, "exp_cost", "algo.scale_safety_quantile=0.9"},
    {"sac", 60, 2, 64, 100, "", "algo.reward_next_action=mean"},
    {"safesac", 60, 2, 64, 100, "exp_cost", "algo.reward_next_action=mean algo.safety_next_action=mean"},
};

void expect_no_allocations(int threads) {
  nn::set_num_threads(threads);
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.algo + (c.algo == "safesac" ? " " + c.safety_model : "") + " " + c.options + " obs " + std::to_string(c.obs_dim) + " hidden " + std::to_string(c.hidden) + " batch " +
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

// bf16 products pack their operands into scratch reserved with the workspaces: no allocation either.
TEST(AllocUpdate, FullUpdatesDoNotAllocateInBf16) {
  if (nn::set_precision(nn::Precision::bf16) != nn::Precision::bf16) GTEST_SKIP() << "no AVX512-BF16";
  expect_no_allocations(1);
  expect_no_allocations(2);
  nn::set_precision(nn::Precision::fp32);
}

// The engine runs the two critics of each twin at once and splits large products by rows, and computes
// each element identically on any thread: the complete learner state after a few updates is
// bit-identical with 1 and 2 threads, at small and large widths.
TEST(AllocUpdate, WorkerThreadsDoNotChangeResults) {
  for (const Case& c : {Case{"safesac", 60, 2, 256, 256}, Case{"sac", 3, 1, 256, 128}, Case{"sac", 3, 1, 64, 100},
                        Case{"safesac", 60, 2, 64, 256, "exp_cost"}, Case{"saclag", 60, 2, 64, 256},
                        Case{"safesac", 60, 2, 64, 256, "exp_cost", "algo.actor_recent=1000 algo.safety_next_action=mean"}}) {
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
