// Micro-benchmarks of the pieces the performance work touched (docs/performance.md): nn::gemm against
// Eigen's product at the layer shapes, the input-gradient-only backward used for dQ/da, the replay
// sampling, and full agent updates. "GFLOPS" counts 2 * m * n * k per product; "MMAC" of an update is
// bench::update_arithmetic (the same count `safesac bench` uses).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "bench/bench.hpp"
#include "nn/mlp.hpp"
#include "nn/parallel.hpp"
#include "rl/replay_buffer.hpp"
#include "run/resolve.hpp"

namespace {

using namespace ss;
using nn::Matrix;

void set_gflops(benchmark::State& state, double flops_per_iter) {
  state.counters["GFLOPS"] = benchmark::Counter(flops_per_iter * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// One product of an MLP layer (out x in, batch B); kind 0: forward W x (NN), 1: dW = delta x^T (NT),
// 2: dx = W^T delta (TN). impl 0: ss::nn::gemm, 1: Eigen's `noalias() =` product (allocating).
void BM_LayerProduct(benchmark::State& state) {
  const Eigen::Index out = state.range(0), in = state.range(1), batch = state.range(2);
  const int kind = static_cast<int>(state.range(3));
  const bool eigen = state.range(4) != 0;
  Matrix w = Matrix::Random(out, in), x = Matrix::Random(in, batch), d = Matrix::Random(out, batch);
  Matrix y(out, batch), dw(out, in), dx(in, batch);
  nn::GemmScratch s;
  s.reserve(out, batch, in);
  s.reserve(out, in, batch);
  s.reserve(in, batch, out);
  for (auto _ : state) {
    if (kind == 0) {
      if (eigen)
        y.noalias() = w * x;
      else
        nn::gemm(false, false, out, batch, in, 1.0f, w.data(), out, x.data(), in, 0.0f, y.data(), out, s);
    } else if (kind == 1) {
      if (eigen)
        dw.noalias() = d * x.transpose();
      else
        nn::gemm(false, true, out, in, batch, 1.0f, d.data(), out, x.data(), in, 0.0f, dw.data(), out, s);
    } else {
      if (eigen)
        dx.noalias() = w.transpose() * d;
      else
        nn::gemm(true, false, in, batch, out, 1.0f, w.data(), out, d.data(), out, 0.0f, dx.data(), in, s);
    }
    benchmark::ClobberMemory();
  }
  set_gflops(state, 2.0 * out * in * batch);
}
BENCHMARK(BM_LayerProduct)
    ->ArgNames({"out", "in", "batch", "kind", "eigen"})
    ->ArgsProduct({{64}, {64}, {100}, {0, 1, 2}, {0, 1}})
    ->ArgsProduct({{64}, {4}, {100}, {0, 1, 2}, {0, 1}})
    ->ArgsProduct({{1}, {64}, {100}, {0, 1, 2}, {0, 1}})
    ->ArgsProduct({{256}, {256}, {256}, {0, 1, 2}, {0, 1}})
    ->ArgsProduct({{256}, {62}, {256}, {0, 1, 2}, {0, 1}});

// The same 256^3 forward product on 1 and 2 engine threads (wall time: the worker's CPU time is not ours).
void BM_ProductThreads(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  nn::set_num_threads(static_cast<int>(state.range(1)));
  Matrix a = Matrix::Random(n, n), b = Matrix::Random(n, n), c(n, n);
  nn::GemmScratch s;
  s.reserve(n, n, n);
  for (auto _ : state) {
    nn::gemm(false, false, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, c.data(), n, s);
    benchmark::ClobberMemory();
  }
  nn::set_num_threads(1);
  set_gflops(state, 2.0 * n * n * n);
}
BENCHMARK(BM_ProductThreads)->ArgNames({"n", "threads"})->ArgsProduct({{128, 256, 512}, {1, 2}})->UseRealTime();

nn::MlpShape critic_shape(int in, int h) {
  nn::MlpShape s;
  s.sizes = {in, h, h, 1};
  return s;
}

// dQ/da of a critic over the samples it is selected for (half the batch) and the action rows only,
// against the full backward() with input gradients that computes all rows of all samples.
void BM_CriticActionGradient(benchmark::State& state) {
  const int obs = 60, act = 2, h = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  const bool full = state.range(2) != 0;
  const nn::MlpShape s = critic_shape(obs + act, h);
  nn::MlpParams p(s);
  Rng rng(1);
  nn::init_default(p, rng);
  nn::MlpWorkspace ws(s, batch);
  Matrix x = Matrix::Random(obs + act, batch), ones = Matrix::Ones(1, batch), gin(obs + act, batch), ga(act, batch);
  std::vector<int> cols;
  for (int j = 0; j < batch; j += 2) cols.push_back(j);
  nn::forward(p, ws, x);
  for (auto _ : state) {
    if (full)
      nn::backward(p, ws, ones, nullptr, &gin);
    else
      nn::backward_input(p, ws, ones, cols.data(), static_cast<int>(cols.size()), obs, ga.data(), act);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_CriticActionGradient)->ArgNames({"hidden", "batch", "full"})->ArgsProduct({{64, 256}, {100, 256}, {0, 1}});

void BM_ReplaySample(benchmark::State& state) {
  const int obs = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  const int64_t n = state.range(2);
  ReplayBuffer rb(obs, 2, n);
  Rng rng(2);
  std::vector<float> o(obs), a(2);
  for (int64_t t = 0; t < n; ++t) {
    for (float& v : o) v = static_cast<float>(rng.normal());
    rb.add(o.data(), a.data(), 0.0, 0.0, o.data(), false, false, t / 1000);
  }
  Batch b(obs, 2, batch);
  for (auto _ : state) {
    rb.sample(rng, b);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_ReplaySample)->ArgNames({"obs", "batch", "size"})->ArgsProduct({{3, 60}, {256}, {10000, 1000000}});

// Full update() of an agent built through the registry on random transitions (as in `safesac bench`).
void BM_Update(benchmark::State& state, const std::string& algo) {
  const int h = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  const std::string env = state.range(2) ? "point_goal1" : "pendulum";
  const std::vector<std::string> ov = {"algo=" + algo, "env=" + env,
                                       "algo.actor_hidden=[" + std::to_string(h) + "," + std::to_string(h) + "]",
                                       "algo.critic_hidden=[" + std::to_string(h) + "," + std::to_string(h) + "]",
                                       "algo.batch_size=" + std::to_string(batch)};
  const Config cfg = resolve_run_config(ov, "");
  EnvSpec spec;
  spec.name = env;
  spec.obs_dim = state.range(2) ? 60 : 3;
  spec.act_dim = state.range(2) ? 2 : 1;
  spec.budget = 25.0;
  auto agent = make_agent(cfg, spec);
  ReplayBuffer rb(spec.obs_dim, spec.act_dim, 20000);
  Rng rng(3);
  std::vector<float> o(spec.obs_dim), a(spec.act_dim), x(spec.obs_dim);
  for (int t = 0; t < 20000; ++t) {
    for (float& v : o) v = static_cast<float>(rng.normal());
    for (float& v : a) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& v : x) v = static_cast<float>(rng.normal());
    rb.add(o.data(), a.data(), rng.normal(), rng.uniform() < 0.1 ? 1.0 : 0.0, x.data(), false, false, t / 200);
  }
  for (int e = 0; e < 20; ++e) agent->on_episode_end(0.0, 250.0, false);  // safety terms active
  for (int i = 0; i < 5; ++i) agent->update(rb);
  for (auto _ : state) agent->update(rb);
  const double macs = bench::update_arithmetic(cfg, spec, algo != "sac").macs();
  state.counters["MMAC"] = macs * 1e-6;
  set_gflops(state, 2.0 * macs);
}
BENCHMARK_CAPTURE(BM_Update, sac, std::string("sac"))
    ->ArgNames({"hidden", "batch", "pointgoal"})
    ->Args({64, 100, 0})
    ->Args({256, 256, 0})
    ->Args({256, 256, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, safesac, std::string("safesac"))
    ->ArgNames({"hidden", "batch", "pointgoal"})
    ->Args({64, 100, 0})
    ->Args({256, 256, 0})
    ->Args({256, 256, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, saclag, std::string("saclag"))
    ->ArgNames({"hidden", "batch", "pointgoal"})
    ->Args({64, 100, 0})
    ->Args({256, 256, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
