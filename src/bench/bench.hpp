#pragma once
// Measurement logic of `safesac bench` (cli/cmd_bench.cpp formats and writes the results):
//  * GEMM rates through ss::nn::gemm at the shapes the networks use, and the best rate (512^3);
//  * the time of one full agent update() (all networks, optimiser steps, Polyak) on a replay buffer of
//    random transitions, its multiply-add count (update_arithmetic) and its efficiency
//        efficiency = (sum over the update's GEMMs of MACs / measured rate at that GEMM's shape) / update time
//                   = (2 * MACs / GEMM rate at those shapes) / update time;
//  * environment steps per second (single and vectorised);
//  * end-to-end wall time of a training run (experiment=pendulum_fast).
// Timings are taken as the minimum over repetitions of the thread's CPU time (robust on a shared machine)
// and, alongside, wall time; ratios are formed from numbers measured in the same process.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ss {
class Config;
struct EnvSpec;
}  // namespace ss

namespace ss::bench {

struct Timing {
  double cpu_min = 0.0, cpu_median = 0.0;    // seconds per iteration, thread CPU time
  double wall_min = 0.0, wall_median = 0.0;  // seconds per iteration, wall clock
  int64_t iters = 0;                         // iterations per repetition
  int reps = 0;
};

// Runs f() in repetitions of `iters` calls (iters is chosen so that a repetition lasts about
// `rep_seconds` if iters <= 0) after `warmup` untimed calls.
Timing time_calls(const std::function<void()>& f, int reps, double rep_seconds, int64_t iters = 0, int warmup = 1);

// ---------------------------------------------------------------------------------------------------
// GEMM
// ---------------------------------------------------------------------------------------------------
// C (m x n) = op(A) op(B), op(A) m x k; the three products of an MLP layer (out x in, batch B) are
//   forward  pre = W x        : NN, m = out, n = B,  k = in
//   dW       dW = delta x^T   : NT, m = out, n = in, k = B
//   dX       dx = W^T delta   : TN, m = in (or the rows needed), n = B, k = out
struct GemmShape {
  bool trans_a = false, trans_b = false;
  int m = 0, n = 0, k = 0;
  double macs() const { return static_cast<double>(m) * n * k; }
  std::string str() const;  // e.g. "NN 64x100x64"
  bool operator<(const GemmShape& o) const;
  bool operator==(const GemmShape& o) const;
};

struct GemmRate {
  GemmShape shape;
  Timing timing;
  double gflops() const { return 2.0 * shape.macs() / timing.cpu_min * 1e-9; }
};

// Times nn::gemm at one shape (operands random, scratch reserved, beta = 0), in fp32.
GemmRate measure_gemm(const GemmShape& shape, int reps, double rep_seconds);

// The same product in fp32 and in bf16 (nn::set_precision) on each bf16 kernel the machine has
// (AVX512-BF16; AMX where present), repetitions interleaved so that their ratios are not skewed by load
// that comes and goes. A kernel that cannot run keeps a zero timing.
struct GemmPrecisionRates {
  GemmRate fp32, avx512_bf16, amx;
  static double rate(const GemmRate& r) { return r.timing.cpu_min > 0 ? r.gflops() : 0.0; }
  double speedup(const GemmRate& r) const { return rate(r) / rate(fp32); }
};
GemmPrecisionRates measure_gemm_precisions(const GemmShape& shape, int reps, double rep_seconds);

// ---------------------------------------------------------------------------------------------------
// Arithmetic of one update
// ---------------------------------------------------------------------------------------------------
struct GemmTerm {
  GemmShape shape;
  double count = 1.0;  // how many such products one update performs
  std::string what;    // which step of the update
};

struct UpdateArithmetic {
  std::vector<GemmTerm> terms;
  double macs() const;
  // Distinct shapes with their total multiplicity.
  std::vector<GemmTerm> by_shape() const;
};

// Layer sizes {in, h1, ..., out}: MACs per sample of a forward pass.
double forward_macs_per_sample(const std::vector<int>& sizes);

// The counting rule's building blocks (below), for every update that bench/ counts.
std::vector<int> net_sizes(int in, const std::vector<int64_t>& hidden, int out);
// One NN product per layer, `count` times.
void add_forward(UpdateArithmetic& a, const std::vector<int>& sizes, int batch, double count, const std::string& what);
// param_grads: dW of every layer and dX of every layer but the first. input_rows > 0: dX of the first
// layer restricted to that many input rows.
void add_backward(UpdateArithmetic& a, const std::vector<int>& sizes, int batch, double count, bool param_grads,
                  int input_rows, const std::string& what);

// The overrides of a measured case: algorithm, world, two hidden layers of `hidden` in every network, seed 1.
std::vector<std::string> case_overrides(const std::string& algo, const std::string& env, int hidden);

// The measured rate at one shape, measured now (one thread) unless `rates` has it.
const GemmRate& rate_for(const GemmShape& s, std::vector<GemmRate>& rates, int reps, double rep_seconds);
// sum over the products of count x (time of that product alone at the measured rate).
double gemm_seconds_of(const UpdateArithmetic& a, std::vector<GemmRate>& rates, int reps, double rep_seconds);
double median(std::vector<double> v);

// A measured update's products set beside the same GEMMs run alone: how near the update comes to the kernel.
struct GemmComparison {
  UpdateArithmetic arithmetic;
  double macs = 0.0;
  double gemm_seconds = 0.0;           // sum over terms of count * (measured time of that GEMM alone)
  double gemm_gflops_at_shapes = 0.0;  // 2 * macs / gemm_seconds
  double efficiency = 0.0;             // gemm_seconds / the update's CPU time

  // Fills the rest from `arithmetic` and the update's measured CPU seconds (GEMM rates through `rates`).
  void compare(double update_cpu_seconds, std::vector<GemmRate>& rates, int reps, double rep_seconds);
};

// The GEMMs of one update() of the agent described by cfg (algo sac | safesac | saclag) on `spec`.
// Counting rule (see docs/performance.md): every forward pass is one NN product per layer; a backward
// pass that needs parameter gradients adds dW for every layer and dX for every layer but the first; a
// backward pass that needs input gradients adds dX of the first layer for the input rows that are needed
// (the action rows for dQ/da). The critic term of the actor loss differentiates min(Q1, Q2), whose
// gradient reaches exactly one of the two critics per sample: its dQ/da backward counts one network over
// the batch. `safety_term_active`: SafeSAC's beta (SAC-Lag's lambda) is > 0, so the safety (cost) critics
// enter the actor loss.
UpdateArithmetic update_arithmetic(const Config& cfg, const EnvSpec& spec, bool safety_term_active);

// ---------------------------------------------------------------------------------------------------
// Full updates
// ---------------------------------------------------------------------------------------------------
struct UpdateCase {
  std::string algo;   // sac | safesac | saclag
  std::string env;    // for the observation/action sizes
  int hidden = 64;    // actor and critic hidden width (two layers)
  int batch = 100;
  int threads = 1;    // nn::set_num_threads for this case's repetitions
  std::vector<std::string> extra_overrides;
  bool bf16 = false;  // nn::set_precision(bf16) for this case's repetitions (train.precision=bf16)
};

struct UpdateResult : GemmComparison {
  UpdateCase c;
  int obs_dim = 0, act_dim = 0;
  Timing timing;             // per update
  bool safety_term_active = false;
  int threads = 1;
};

// Builds each agent through the registry (resolve_run_config + make_agent), fills a replay buffer with
// random transitions (about 10% unsafe), makes the safety multiplier positive where there is one, and
// times update(). The cases' repetitions are interleaved (case 1, case 2, ..., case 1, ...) so that ratios
// between them are not skewed by load that comes and goes. GEMM rates are looked up in / added to `rates`
// (keyed by shape; always measured on one thread).
std::vector<UpdateResult> measure_updates(const std::vector<UpdateCase>& cases, std::vector<GemmRate>& rates, int reps,
                                          double rep_seconds);

// ---------------------------------------------------------------------------------------------------
// Environments and end to end
// ---------------------------------------------------------------------------------------------------
struct EnvRate {
  std::string name;
  int obs_dim = 0, act_dim = 0;
  double single_steps_per_s = 0.0;
  double vec_steps_per_s = 0.0;
  int vec_envs = 8;
  // Navigation worlds: the physics floor, env.substeps x mj_step of the same model per environment step
  // (random controls, the same episodes); 0 for other environments.
  double floor_steps_per_s = 0.0;
};

// Uniform random actions, episodes reset as they end (resets included).
EnvRate measure_env(const std::string& name, int vec_envs, double seconds);

struct EndToEnd {
  std::string experiment;
  uint64_t seed = 0;
  int threads = 1;
  double wall_seconds = 0.0;  // construction of envs and agent, training and its evaluations
  double eval_return = 0.0;
  int64_t env_steps = 0;
};

// Trains `experiment` (e.g. pendulum_fast) through the library like `safesac train` does (no run
// directory), with `overrides` after the experiment's keys. threads > 1 sets train.threads when the
// build has that key.
EndToEnd run_end_to_end(const std::string& experiment, uint64_t seed, int threads,
                        const std::vector<std::string>& overrides = {});

// Whether this build supports train.threads / nn threading.
bool threads_supported();
void set_threads(int threads);

}  // namespace ss::bench
