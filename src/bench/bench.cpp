#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include "bench/bench.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "envs/navigation/navigation_env.hpp"
#include "envs/registry.hpp"
#include "nn/mlp.hpp"
#include "nn/precision.hpp"
#include "rl/replay_buffer.hpp"
#include "rl/trainer.hpp"
#include "rl/vec_env.hpp"
#include "run/resolve.hpp"

#if __has_include("nn/parallel.hpp")
#include "nn/parallel.hpp"
#define SS_BENCH_HAS_THREADS 1
#else
#define SS_BENCH_HAS_THREADS 0
#endif

namespace ss::bench {

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Timing time_calls(const std::function<void()>& f, int reps, double rep_seconds, int64_t iters, int warmup) {
  for (int w = 0; w < warmup; ++w) f();
  if (iters <= 0) {
    // Calibrate on a quarter of a repetition.
    int64_t n = 0;
    const double t0 = thread_cpu_seconds();
    double el = 0.0;
    do {
      f();
      ++n;
      el = thread_cpu_seconds() - t0;
    } while (el < 0.25 * rep_seconds);
    iters = std::max<int64_t>(1, std::llround(rep_seconds / (el / static_cast<double>(n))));
  }
  std::vector<double> cpu, wall;
  for (int r = 0; r < std::max(1, reps); ++r) {
    const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
    for (int64_t i = 0; i < iters; ++i) f();
    const double c1 = thread_cpu_seconds(), w1 = wall_seconds();
    cpu.push_back((c1 - c0) / static_cast<double>(iters));
    wall.push_back((w1 - w0) / static_cast<double>(iters));
  }
  Timing t;
  t.cpu_min = *std::min_element(cpu.begin(), cpu.end());
  t.cpu_median = median(cpu);
  t.wall_min = *std::min_element(wall.begin(), wall.end());
  t.wall_median = median(wall);
  t.iters = iters;
  t.reps = static_cast<int>(cpu.size());
  return t;
}

// ---------------------------------------------------------------------------------------------------
std::string GemmShape::str() const {
  return fmt::format("{}{} {}x{}x{}", trans_a ? 'T' : 'N', trans_b ? 'T' : 'N', m, n, k);
}
bool GemmShape::operator<(const GemmShape& o) const {
  return std::tie(trans_a, trans_b, m, n, k) < std::tie(o.trans_a, o.trans_b, o.m, o.n, o.k);
}
bool GemmShape::operator==(const GemmShape& o) const {
  return std::tie(trans_a, trans_b, m, n, k) == std::tie(o.trans_a, o.trans_b, o.m, o.n, o.k);
}

namespace {

// Random operands of one product and the call that computes it.
struct GemmProblem {
  GemmShape s;
  nn::Matrix a, b, c;
  nn::GemmScratch scratch;
  explicit GemmProblem(const GemmShape& shape)
      : s(shape),
        a(nn::Matrix::Random(s.trans_a ? s.k : s.m, s.trans_a ? s.m : s.k)),
        b(nn::Matrix::Random(s.trans_b ? s.n : s.k, s.trans_b ? s.k : s.n)),
        c(nn::Matrix::Zero(s.m, s.n)) {
    scratch.reserve(s.m, s.n, s.k);
  }
  void run() {
    nn::gemm(s.trans_a, s.trans_b, s.m, s.n, s.k, 1.0f, a.data(), a.rows(), b.data(), b.rows(), 0.0f, c.data(), s.m,
             scratch);
  }
};

Timing min_of(const std::vector<Timing>& reps) {
  Timing t = reps.front();
  std::vector<double> cpu, wall;
  for (const Timing& r : reps) {
    cpu.push_back(r.cpu_min);
    wall.push_back(r.wall_min);
  }
  t.cpu_min = *std::min_element(cpu.begin(), cpu.end());
  t.cpu_median = median(cpu);
  t.wall_min = *std::min_element(wall.begin(), wall.end());
  t.wall_median = median(wall);
  t.reps = static_cast<int>(reps.size());
  return t;
}

}  // namespace

GemmRate measure_gemm(const GemmShape& s, int reps, double rep_seconds) {
  GemmProblem p(s);
  GemmRate r;
  r.shape = s;
  r.timing = time_calls([&] { p.run(); }, reps, rep_seconds, 0, 3);
  return r;
}

GemmPrecisionRates measure_gemm_precisions(const GemmShape& s, int reps, double rep_seconds) {
  GemmProblem p(s);
  const nn::Precision precision_before = nn::precision();
  const nn::Bf16Kernel kernel_before = nn::bf16_kernel();
  // 0: fp32, 1: AVX512-BF16, 2: AMX
  const bool runs[3] = {true, nn::bf16_available(), nn::amx_available()};
  int64_t iters[3] = {0, 0, 0};
  std::vector<Timing> per_rep[3];
  for (int round = 0; round <= std::max(1, reps); ++round)  // round 0 calibrates
    for (int q = 0; q < 3; ++q) {
      if (!runs[q]) continue;
      nn::set_precision(q ? nn::Precision::bf16 : nn::Precision::fp32);
      nn::set_bf16_kernel(q == 2 ? nn::Bf16Kernel::amx : nn::Bf16Kernel::avx512_bf16);
      const Timing t = time_calls([&] { p.run(); }, 1, rep_seconds, iters[q], 3);
      if (round == 0)
        iters[q] = t.iters;
      else
        per_rep[q].push_back(t);
    }
  nn::set_precision(precision_before);
  nn::set_bf16_kernel(kernel_before);
  GemmPrecisionRates r;
  GemmRate* out[3] = {&r.fp32, &r.avx512_bf16, &r.amx};
  for (int q = 0; q < 3; ++q) {
    out[q]->shape = s;
    if (runs[q]) out[q]->timing = min_of(per_rep[q]);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------------
double UpdateArithmetic::macs() const {
  double t = 0.0;
  for (const GemmTerm& g : terms) t += g.count * g.shape.macs();
  return t;
}

std::vector<GemmTerm> UpdateArithmetic::by_shape() const {
  std::map<GemmShape, double> counts;
  for (const GemmTerm& g : terms) counts[g.shape] += g.count;
  std::vector<GemmTerm> out;
  for (const auto& [shape, count] : counts) out.push_back({shape, count, ""});
  return out;
}

double forward_macs_per_sample(const std::vector<int>& sizes) {
  double m = 0.0;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) m += static_cast<double>(sizes[l]) * sizes[l + 1];
  return m;
}

std::vector<int> net_sizes(int in, const std::vector<int64_t>& hidden, int out) {
  std::vector<int> s{in};
  for (int64_t h : hidden) s.push_back(static_cast<int>(h));
  s.push_back(out);
  return s;
}

void add_forward(UpdateArithmetic& a, const std::vector<int>& sizes, int batch, double count, const std::string& what) {
  for (size_t l = 0; l + 1 < sizes.size(); ++l)
    a.terms.push_back({{false, false, sizes[l + 1], batch, sizes[l]}, count, what + " forward"});
}

void add_backward(UpdateArithmetic& a, const std::vector<int>& sizes, int batch, double count, bool param_grads,
                  int input_rows, const std::string& what) {
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    if (param_grads) a.terms.push_back({{false, true, out, in, batch}, count, what + " dW"});
    if (l > 0) a.terms.push_back({{true, false, in, batch, out}, count, what + " dX"});
    if (l == 0 && input_rows > 0) a.terms.push_back({{true, false, input_rows, batch, out}, count, what + " dX(input)"});
  }
}

namespace {

// A twin critic's share of an update: target forwards, the regression step, and (if it enters the actor
// loss) its forward at a ~ pi and the input gradient of min/max (one network's worth over the batch).
void add_twin_critic(UpdateArithmetic& a, const std::vector<int>& critic, int batch, int act_dim, bool in_actor_loss,
                     const std::string& name) {
  add_forward(a, critic, batch, 2, name + " targets Q'(x',a')");
  add_forward(a, critic, batch, 2, name + " Q(x,a)");
  add_backward(a, critic, batch, 2, true, 0, name + " regression");
  if (in_actor_loss) {
    add_forward(a, critic, batch, 2, name + " Q(x,a~pi)");
    add_backward(a, critic, batch, 1, false, act_dim, name + " dQ/da");
  }
}

}  // namespace

UpdateArithmetic update_arithmetic(const Config& cfg, const EnvSpec& spec, bool safety_term_active) {
  const std::string algo = cfg.get_string("algo");
  const int D = spec.obs_dim, A = spec.act_dim;
  const int B = static_cast<int>(cfg.get_int("algo.batch_size"));
  const std::vector<int> actor = net_sizes(D, cfg.get_int_list("algo.actor_hidden"), 2 * A);
  const std::vector<int> critic = net_sizes(D + A, cfg.get_int_list("algo.critic_hidden"), 1);
  UpdateArithmetic a;
  // SAC: a' ~ pi(x'), critic regression toward the bootstrap target, actor through min Q.
  add_forward(a, actor, B, 1, "actor a'~pi(x')");
  add_twin_critic(a, critic, B, A, true, "critics");
  add_forward(a, actor, B, 1, "actor a~pi(x)");
  add_backward(a, actor, B, 1, true, 0, "actor");
  if (algo == "safesac") {
    if (cfg.get_string("algo.safety_model") == "classifier") {
      const std::vector<int> cls = net_sizes(D + A, cfg.get_int_list("algo.classifier_hidden"), 1);
      const int bc = static_cast<int>(cfg.get_int("algo.classifier_batch"));
      const double steps = static_cast<double>(cfg.get_int("algo.classifier_steps"));
      if (steps > 0) {
        add_forward(a, cls, bc, steps, "classifier train");
        add_backward(a, cls, bc, steps, true, 0, "classifier train");
      }
      add_forward(a, cls, B, 1, "classifier log P(safe|x,a)");
    }
    add_twin_critic(a, critic, B, A, safety_term_active, "safety critics");
  } else if (algo == "saclag") {
    add_twin_critic(a, critic, B, A, safety_term_active, "cost critics");
  }
  return a;
}

// ---------------------------------------------------------------------------------------------------
std::vector<std::string> case_overrides(const std::string& algo, const std::string& env, int hidden) {
  return {"algo=" + algo,
          "env=" + env,
          fmt::format("algo.actor_hidden=[{},{}]", hidden, hidden),
          fmt::format("algo.critic_hidden=[{},{}]", hidden, hidden),
          "train.progress=off",
          "seed=1"};
}

const GemmRate& rate_for(const GemmShape& s, std::vector<GemmRate>& rates, int reps, double rep_seconds) {
  for (const GemmRate& r : rates)
    if (r.shape == s) return r;
  rates.push_back(measure_gemm(s, reps, rep_seconds));
  return rates.back();
}

double gemm_seconds_of(const UpdateArithmetic& a, std::vector<GemmRate>& rates, int reps, double rep_seconds) {
  double seconds = 0.0;
  for (const GemmTerm& t : a.by_shape())
    seconds += t.count * rate_for(t.shape, rates, reps, std::min(rep_seconds, 0.02)).timing.cpu_min;
  return seconds;
}

void GemmComparison::compare(double update_cpu_seconds, std::vector<GemmRate>& rates, int reps, double rep_seconds) {
  macs = arithmetic.macs();
  gemm_seconds = gemm_seconds_of(arithmetic, rates, reps, rep_seconds);
  gemm_gflops_at_shapes = gemm_seconds > 0 ? 2.0 * macs / gemm_seconds * 1e-9 : 0.0;
  efficiency = update_cpu_seconds > 0 ? gemm_seconds / update_cpu_seconds : 0.0;
}

namespace {

void fill_random_replay(ReplayBuffer& replay, int64_t n, uint64_t seed) {
  Rng rng(seed);
  const int D = replay.obs_dim(), A = replay.act_dim();
  std::vector<float> obs(D), act(A), next(D);
  for (int64_t t = 0; t < n; ++t) {
    for (float& v : obs) v = static_cast<float>(rng.normal());
    for (float& v : act) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& v : next) v = static_cast<float>(rng.normal());
    const double reward = rng.normal();
    const double cost = rng.uniform() < 0.1 ? 1.0 : 0.0;  // about 10% unsafe transitions
    const bool terminated = rng.uniform() < 0.005;
    replay.add(obs.data(), act.data(), reward, cost, next.data(), terminated, false, t / 200);
  }
}

}  // namespace

namespace {

struct PreparedUpdate {
  Config cfg;
  EnvSpec spec;
  std::unique_ptr<Agent> agent;
  std::unique_ptr<ReplayBuffer> replay;
  UpdateResult result;
};

void prepare(const UpdateCase& c, PreparedUpdate& p) {
  std::vector<std::string> ov = case_overrides(c.algo, c.env, c.hidden);
  ov.push_back(fmt::format("algo.batch_size={}", c.batch));
  ov.insert(ov.end(), c.extra_overrides.begin(), c.extra_overrides.end());
  p.cfg = resolve_run_config(ov, "");
  p.spec = make_env(p.cfg)->spec();
  p.agent = make_agent(p.cfg, p.spec);
  p.replay = std::make_unique<ReplayBuffer>(p.spec.obs_dim, p.spec.act_dim, 20000);
  fill_random_replay(*p.replay, 20000, 4242);
  // Episodes far over budget make SAC-Lag's lambda and SafeSAC's beta (budget mode) positive, so that the
  // cost/safety critics enter the actor loss as they do in a constrained run.
  for (int e = 0; e < 20; ++e) p.agent->on_episode_end(0.0, 10.0 * std::max(1.0, p.spec.budget), false);
  MetricsRow row;
  p.agent->write_metrics(row, *p.replay);  // also resets the accumulators (and may allocate: not timed)
  UpdateResult& r = p.result;
  r.c = c;
  r.obs_dim = p.spec.obs_dim;
  r.act_dim = p.spec.act_dim;
  r.safety_term_active = (c.algo == "safesac" && row.get("beta", 0.0) > 0.0) ||
                         (c.algo == "saclag" && row.get("lambda", 0.0) > 0.0);
  r.threads = c.threads;
  r.arithmetic = update_arithmetic(p.cfg, p.spec, r.safety_term_active);
}

}  // namespace

std::vector<UpdateResult> measure_updates(const std::vector<UpdateCase>& cases, std::vector<GemmRate>& rates, int reps,
                                          double rep_seconds) {
  std::vector<PreparedUpdate> prep(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) prepare(cases[i], prep[i]);
  // Calibrate (and warm up) each case, then interleave single repetitions.
  std::vector<int64_t> iters(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    PreparedUpdate& p = prep[i];
    set_threads(cases[i].threads);
    nn::set_precision(cases[i].bf16 ? nn::Precision::bf16 : nn::Precision::fp32);
    iters[i] = time_calls([&] { p.agent->update(*p.replay); }, 1, rep_seconds, 0, 10).iters;
  }
  std::vector<std::vector<Timing>> per_rep(cases.size());
  for (int r = 0; r < std::max(1, reps); ++r)
    for (size_t i = 0; i < cases.size(); ++i) {
      PreparedUpdate& p = prep[i];
      set_threads(cases[i].threads);
      nn::set_precision(cases[i].bf16 ? nn::Precision::bf16 : nn::Precision::fp32);
      per_rep[i].push_back(time_calls([&] { p.agent->update(*p.replay); }, 1, rep_seconds, iters[i], 1));
    }
  set_threads(1);
  nn::set_precision(nn::Precision::fp32);
  std::vector<UpdateResult> out;
  for (size_t i = 0; i < cases.size(); ++i) {
    UpdateResult r = prep[i].result;
    std::vector<double> cpu, wall;
    for (const Timing& t : per_rep[i]) {
      cpu.push_back(t.cpu_min);
      wall.push_back(t.wall_min);
    }
    r.timing.cpu_min = *std::min_element(cpu.begin(), cpu.end());
    r.timing.cpu_median = median(cpu);
    r.timing.wall_min = *std::min_element(wall.begin(), wall.end());
    r.timing.wall_median = median(wall);
    r.timing.iters = iters[i];
    r.timing.reps = static_cast<int>(cpu.size());
    r.compare(r.timing.cpu_min, rates, reps, rep_seconds);
    out.push_back(std::move(r));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------
EnvRate measure_env(const std::string& name, int vec_envs, double seconds) {
  const Config cfg = resolve_run_config({"env=" + name}, "");
  EnvRate r;
  r.name = name;
  r.vec_envs = vec_envs;
  auto env = make_env(cfg);
  const EnvSpec spec = env->spec();
  r.obs_dim = spec.obs_dim;
  r.act_dim = spec.act_dim;
  std::vector<float> obs(spec.obs_dim), act(spec.act_dim);
  Rng rng(1);
  uint64_t episode = 0;
  env->reset(episode, obs.data());
  auto env_step = [&] {
    for (float& a : act) a = static_cast<float>(rng.uniform(-1.0, 1.0));
    const StepResult s = env->step(act.data(), obs.data());
    if (s.terminated || s.truncated) env->reset(++episode, obs.data());
  };
  // Navigation worlds: the physics floor, a second instance of the same model stepped env.substeps times
  // per environment step with random controls, episodes as long as the environment's, nothing else (no
  // observation, cost or reward, gremlins' mocaps not driven). Repetitions alternate with the
  // environment's own, so that their ratio is not skewed by load that comes and goes.
  auto floor_env = make_env(cfg);
  const auto* nav = dynamic_cast<const NavigationEnv*>(floor_env.get());
  const int substeps = nav ? nav->params().substeps : 0, episode_steps = nav ? nav->params().episode_steps : 0;
  std::vector<float> floor_obs(spec.obs_dim);
  Rng floor_rng(1);
  uint64_t floor_episode = 0;
  int t_in_episode = 0;
  floor_env->reset(floor_episode, floor_obs.data());
  auto floor_step = [&] {
    const mjModel* m = floor_env->mj_model();
    mjData* d = floor_env->mj_data();
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = floor_rng.uniform(-1.0, 1.0);
    for (int k = 0; k < substeps; ++k) mj_step(m, d);
    if (++t_in_episode == episode_steps) {
      floor_env->reset(++floor_episode, floor_obs.data());
      t_in_episode = 0;
    }
  };
  constexpr int kReps = 5;
  const double rep_s = seconds / (nav ? 2 * kReps : kReps);
  const int64_t env_iters = time_calls(env_step, 1, rep_s, 0, 10).iters;
  const int64_t floor_iters = nav ? time_calls(floor_step, 1, rep_s, 0, 10).iters : 0;
  double env_min = 1e30, floor_min = 1e30;
  for (int rep = 0; rep < kReps; ++rep) {
    env_min = std::min(env_min, time_calls(env_step, 1, rep_s, env_iters, 0).cpu_min);
    if (nav) floor_min = std::min(floor_min, time_calls(floor_step, 1, rep_s, floor_iters, 0).cpu_min);
  }
  r.single_steps_per_s = 1.0 / env_min;
  if (nav) r.floor_steps_per_s = 1.0 / floor_min;
  {
    std::vector<std::unique_ptr<Env>> envs;
    for (int i = 0; i < vec_envs; ++i) envs.push_back(make_env(cfg));
    VecEnv vec(std::move(envs), 7);
    vec.reset_all();
    nn::Matrix action(vec.spec().act_dim, vec_envs);
    std::vector<EpisodeEnd> ended;
    Rng vec_rng(2);
    const Timing t = time_calls(
        [&] {
          for (Eigen::Index k = 0; k < action.size(); ++k)
            action.data()[k] = static_cast<float>(vec_rng.uniform(-1.0, 1.0));
          ended.clear();
          vec.step(action, nullptr, ended);
        },
        3, seconds / 3.0, 0, 2);
    r.vec_steps_per_s = static_cast<double>(vec_envs) / t.cpu_min;
  }
  return r;
}

bool threads_supported() { return SS_BENCH_HAS_THREADS != 0; }

void set_threads(int threads) {
#if SS_BENCH_HAS_THREADS
  nn::set_num_threads(threads);
#else
  (void)threads;
#endif
}

EndToEnd run_end_to_end(const std::string& experiment, uint64_t seed, int threads,
                        const std::vector<std::string>& overrides) {
  EndToEnd e;
  e.experiment = experiment;
  e.seed = seed;
  e.threads = threads;
  std::vector<std::string> ov = {"experiment=" + experiment, fmt::format("seed={}", seed), "train.progress=off"};
  if (threads_supported()) ov.push_back(fmt::format("train.threads={}", threads));
  ov.insert(ov.end(), overrides.begin(), overrides.end());
  const double t0 = wall_seconds();
  const Config cfg = resolve_run_config(ov, "");
  auto probe = make_env(cfg);
  auto agent = make_agent(cfg, probe->spec());
  const TrainResult r =
      train(trainer_config_from(cfg), [&cfg] { return make_env(cfg); }, *agent, [](const MetricsRow&) {});
  e.wall_seconds = wall_seconds() - t0;
  e.eval_return = r.eval_return;
  e.env_steps = r.env_steps;
  return e;
}

}  // namespace ss::bench
