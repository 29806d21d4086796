// safesac bench [--json FILE] [--quick] [--only SECTION ...] [--filter TEXT]: GEMM rates, full-update
// times with their arithmetic and efficiency (SAC family: one update; on-policy: one PPO-Lag epoch and one
// CPO step), environment throughput and an end-to-end training run;
// prints tables and the targets, writes JSON. The measurement logic is in bench/bench.cpp;
// docs/performance.md explains the numbers.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "base/atomic_file.hpp"
#include "bench/bench.hpp"
#include "bench/onpolicy_bench.hpp"
#include "cli/commands.hpp"
#include "envs/registry.hpp"
#include "nn/precision.hpp"

namespace ss::cli {

namespace {

using nlohmann::json;

struct BenchArgs {
  std::string json_file;
  bool quick = false;
  std::vector<std::string> only;  // sections: gemm, updates, onpolicy, envs, e2e (default: all)
  std::string filter;             // update cases: substring of "algo/env/hidden/batch"
};

std::string read_field(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;
      std::string v = line.substr(colon + 1);
      v.erase(0, v.find_first_not_of(" \t"));
      return v;
    }
  return "";
}

json machine_info() {
  json m;
  m["cpu_model"] = read_field("/proc/cpuinfo", "model name");
  m["logical_cpus"] = std::thread::hardware_concurrency();
  m["memory"] = read_field("/proc/meminfo", "MemTotal");
  std::ifstream in("/proc/loadavg");
  std::string load;
  std::getline(in, load);
  m["load_average"] = load;
  return m;
}

json timing_json(const bench::Timing& t) {
  return {{"cpu_min_s", t.cpu_min}, {"cpu_median_s", t.cpu_median}, {"wall_min_s", t.wall_min},
          {"wall_median_s", t.wall_median}, {"iters_per_rep", t.iters}, {"reps", t.reps}};
}

// A table row's world column: the name (point_goal1 shortened to fit) and the observation / action sizes.
std::string world_label(const std::string& env, int obs_dim, int act_dim) {
  return fmt::format("{} ({},{})", env == "point_goal1" ? "pointgoal" : env, obs_dim, act_dim);
}

std::string width_label(int hidden) { return fmt::format("{}x{}", hidden, hidden); }

json gemm_terms_json(const bench::UpdateArithmetic& arithmetic) {
  json terms = json::array();
  for (const auto& term : arithmetic.terms)
    terms.push_back({{"gemm", term.shape.str()}, {"count", term.count}, {"what", term.what}});
  return terms;
}

// The share of the best measured GEMM rate that `macs` multiply-adds in `seconds` reach (0: no rate).
double efficiency_vs_best(double best_gflops, double macs, double seconds) {
  return best_gflops > 0 ? 2.0 * macs / (best_gflops * 1e9) / seconds : 0.0;
}

// The columns that name a measured case: algorithm, world with its sizes, network width.
template <class Result>
json case_json(const Result& r) {
  return {{"algo", r.c.algo}, {"env", r.c.env}, {"obs_dim", r.obs_dim}, {"act_dim", r.act_dim}, {"hidden", r.c.hidden}};
}

// The columns of a measured update that compare it with its GEMMs run alone, and with the best GEMM rate.
json gemm_comparison_json(const bench::GemmComparison& g, double efficiency_vs_best_gemm) {
  return {{"macs", g.macs},
          {"gemm_seconds_at_shapes", g.gemm_seconds},
          {"gemm_gflops_at_shapes", g.gemm_gflops_at_shapes},
          {"efficiency", g.efficiency},
          {"efficiency_vs_best_gemm", efficiency_vs_best_gemm},
          {"gemms", gemm_terms_json(g.arithmetic)}};
}

void print_rule() { std::printf("%s\n", std::string(122, '-').c_str()); }

std::string size_key(const bench::UpdateCase& c) { return fmt::format("{}/{}/{}", c.env, c.hidden, c.batch); }

// The algorithm as printed: SafeSAC's default (exp_cost) or, with its override, the classifier variant.
const std::string kClassifier = "algo.safety_model=classifier";
std::string variant_name(const bench::UpdateCase& c) {
  for (const std::string& o : c.extra_overrides)
    if (o == kClassifier) return c.algo + "+cls";
  return c.algo;
}

void run_bench(const BenchArgs& args) {
  const bool quick = args.quick;
  const int reps = quick ? 3 : 7;
  const double rep_s = quick ? 0.03 : 0.08;
  auto section = [&](const char* name) {
    return args.only.empty() || std::find(args.only.begin(), args.only.end(), name) != args.only.end();
  };
  json out;
  out["machine"] = machine_info();
  out["quick"] = quick;
  std::printf("machine: %s, %u logical CPUs, %s; load average %s\n",
              out["machine"]["cpu_model"].get<std::string>().c_str(), std::thread::hardware_concurrency(),
              out["machine"]["memory"].get<std::string>().c_str(),
              out["machine"]["load_average"].get<std::string>().c_str());
  std::printf("times: minimum over %d repetitions of the thread's CPU time (wall time for 2 threads; both in the JSON)\n",
              reps);
  bench::set_threads(1);
  json targets = json::array();
  auto target = [&](const std::string& name, double value, double limit, bool at_least) {
    const bool met = at_least ? value >= limit : value <= limit;
    targets.push_back({{"target", name}, {"value", value}, {"limit", limit}, {"at_least", at_least}, {"met", met}});
  };

  // ---- GEMM: best rate -------------------------------------------------------------------------
  std::vector<bench::GemmRate> rates;
  double best = 0.0;
  if (section("gemm")) {
    std::printf("\n");
    json square = json::array();
    for (int n : {256, 512, 1024}) {
      if (quick && n == 1024) continue;
      const bench::GemmRate r = bench::measure_gemm({false, false, n, n, n}, reps, rep_s);
      best = std::max(best, r.gflops());
      square.push_back({{"shape", r.shape.str()}, {"gflops", r.gflops()}, {"timing", timing_json(r.timing)}});
      std::printf("nn::gemm %-18s %7.1f GFLOP/s (1 thread)\n", r.shape.str().c_str(), r.gflops());
    }
    out["gemm"]["square"] = square;
    out["gemm"]["best_gflops"] = best;
    if (nn::bf16_available()) {
      // The hidden layer's three products at each network size (forward NN h x B x h, dW NT h x h x B,
      // dX TN h x B x h), fp32 and bf16 interleaved in this process.
      std::printf("\nnn::gemm fp32 vs bf16 (train.precision=bf16) at the hidden layers' shapes, GFLOP/s, 1 thread; "
                  "bf16 runs on %s\n", nn::bf16_kernel_name(nn::bf16_kernel()));
      json prec = json::array();
      double worst256 = 0.0;
      const bool amx = nn::bf16_kernel() == nn::Bf16Kernel::amx;
      for (int h : {64, 128, 256})
        for (int batch : {100, 256})
          for (const bench::GemmShape& g : {bench::GemmShape{false, false, h, batch, h},
                                            bench::GemmShape{false, true, h, h, batch},
                                            bench::GemmShape{true, false, h, batch, h}}) {
            const bench::GemmPrecisionRates r = bench::measure_gemm_precisions(g, reps, quick ? 0.01 : 0.02);
            std::printf("  %-18s fp32 %6.1f | AVX512-BF16 %6.1f x%.2f", g.str().c_str(), r.rate(r.fp32),
                        r.rate(r.avx512_bf16), r.speedup(r.avx512_bf16));
            if (nn::amx_available()) std::printf(" | AMX %7.1f x%.2f", r.rate(r.amx), r.speedup(r.amx));
            std::printf("\n");
            const double speedup = r.speedup(amx ? r.amx : r.avx512_bf16);  // the kernel bf16 runs on
            if (h == 256) worst256 = worst256 == 0.0 ? speedup : std::min(worst256, speedup);
            prec.push_back({{"shape", g.str()},
                            {"hidden", h},
                            {"batch", batch},
                            {"fp32_gflops", r.rate(r.fp32)},
                            {"avx512_bf16_gflops", r.rate(r.avx512_bf16)},
                            {"amx_gflops", r.rate(r.amx)},
                            {"bf16_kernel", nn::bf16_kernel_name(nn::bf16_kernel())},
                            {"speedup", speedup}});
            std::fflush(stdout);
          }
      out["gemm"]["precision"] = prec;
      target(fmt::format("bf16 ({}) / fp32 GEMM rate, 256-wide shapes (slowest of six)",
                         nn::bf16_kernel_name(nn::bf16_kernel())),
             worst256, 1.7, true);
    } else {
      std::printf("\nbf16 GEMM rows skipped: no AVX512-BF16 on this CPU (or build)\n");
    }
  }

  // ---- Updates ---------------------------------------------------------------------------------
  struct Size {
    int hidden, batch;
  };
  const std::vector<Size> sizes = {{64, 100}, {128, 256}, {256, 256}};
  const std::vector<std::string> envs = {"pendulum", "point_goal1"};
  const std::vector<std::string> algos = {"sac", "safesac", "saclag"};
  std::vector<bench::UpdateResult> results;
  std::map<std::string, double> sac_cpu;  // size key -> SAC cpu_min (1 thread)
  std::map<std::string, double> wall1;    // algo/size key -> wall_min on 1 thread
  std::map<std::string, double> cpu1;     // algo/size key -> cpu_min on 1 thread (fp32)
  std::map<std::string, double> sac_macs; // size key -> SAC MACs per update
  json updates = json::array();
  std::string group_name = "main";  // "main": the per-size groups the targets are read from
  auto report = [&](const bench::UpdateResult& r) {
    const std::string name = variant_name(r.c), key = size_key(r.c), akey = name + "/" + key;
    double ratio = 0.0, speedup = 0.0;
    if (r.c.bf16) {
      speedup = cpu1.count(akey) ? cpu1[akey] / r.timing.cpu_min : 0.0;
      std::printf("%-11s %-15s %-8s %5d | bf16: %.3f ms vs %.3f ms in fp32: x%.2f\n", name.c_str(),
                  world_label(r.c.env, r.obs_dim, r.act_dim).c_str(),
                  width_label(r.c.hidden).c_str(), r.c.batch, r.timing.cpu_min * 1e3,
                  cpu1.count(akey) ? cpu1[akey] * 1e3 : 0.0, speedup);
      json row = case_json(r);
      row.update(json{{"group", group_name},
                      {"variant", name},
                      {"batch", r.c.batch},
                      {"threads", r.threads},
                      {"precision", "bf16"},
                      {"update_s", r.timing.cpu_min},
                      {"timing", timing_json(r.timing)},
                      {"cpu_speedup_vs_fp32", speedup}});
      updates.push_back(row);
      std::fflush(stdout);
      return;
    }
    if (r.threads == 1) {
      if (r.c.algo == "sac") sac_cpu[key] = r.timing.cpu_min;
      if (r.c.algo == "sac") sac_macs[key] = r.macs;
      wall1[akey] = r.timing.wall_min;
      cpu1[akey] = r.timing.cpu_min;
      if (sac_cpu.count(key)) ratio = r.timing.cpu_min / sac_cpu[key];
    } else if (wall1.count(akey)) {
      speedup = wall1[akey] / r.timing.wall_min;
    }
    const double eff_best = efficiency_vs_best(best, r.macs, r.timing.cpu_min);
    if (r.threads == 1)
      std::printf("%-11s %-15s %-8s %5d | %9.3f %9.3f | %8.2f %7.1f %6.2f %6.2f | %6.2f\n", name.c_str(),
                  world_label(r.c.env, r.obs_dim, r.act_dim).c_str(),
                  width_label(r.c.hidden).c_str(), r.c.batch, r.timing.cpu_min * 1e3,
                  r.timing.cpu_median * 1e3, r.macs * 1e-6, r.gemm_gflops_at_shapes, r.efficiency, eff_best, ratio);
    else
      std::printf("%-11s %-15s %-8s %5d | wall: %.3f ms with %d threads vs %.3f ms with 1: x%.2f\n", name.c_str(),
                  world_label(r.c.env, r.obs_dim, r.act_dim).c_str(),
                  width_label(r.c.hidden).c_str(), r.c.batch, r.timing.wall_min * 1e3, r.threads,
                  wall1.count(akey) ? wall1[akey] * 1e3 : 0.0, speedup);
    json row = case_json(r);
    row.update(gemm_comparison_json(r, eff_best));
    row.update(json{{"group", group_name},
                    {"variant", name},
                    {"batch", r.c.batch},
                    {"threads", r.threads},
                    {"precision", "fp32"},
                    {"update_s", r.threads == 1 ? r.timing.cpu_min : r.timing.wall_min},
                    {"timing", timing_json(r.timing)},
                    {"ratio_to_sac", ratio},
                    {"mac_ratio_to_sac", sac_macs.count(key) ? r.macs / sac_macs[key] : 0.0},
                    {"wall_speedup_vs_1_thread", speedup},
                    {"safety_term_active", r.safety_term_active}});
    updates.push_back(row);
    std::fflush(stdout);
  };
  auto selected = [&](const bench::UpdateCase& c) {
    return args.filter.empty() ||
           fmt::format("{}/{}/{}/{}", c.algo, c.env, c.hidden, c.batch).find(args.filter) != std::string::npos;
  };
  auto run_group = [&](const std::vector<bench::UpdateCase>& group) {
    std::vector<bench::UpdateCase> g;
    for (const auto& c : group)
      if (selected(c)) g.push_back(c);
    if (g.empty()) return;
    for (auto& r : bench::measure_updates(g, rates, reps, rep_s)) {
      results.push_back(r);
      report(results.back());
    }
  };
  if (section("updates")) {
    std::printf("\nfull update() (all networks, Adam, Polyak) on one thread. MMAC: multiply-adds per update; GFLOP/s: "
                "nn::gemm alone at the\nupdate's shapes; eff = GEMM time at those rates / update time; eff@best: the "
                "same at the best square rate\n");
    print_rule();
    std::printf("%-11s %-15s %-8s %5s | %9s %9s | %8s %7s %6s %6s | %6s\n", "algo", "env (D,A)", "hidden", "batch",
                "update ms", "median", "MMAC", "GFLOP/s", "eff", "@best", "xSAC");
    print_rule();
    // One group per size: SAC, SafeSAC and SAC-Lag interleaved (their ratios are what matters).
    for (const std::string& env : envs)
      for (const Size& s : sizes) {
        std::vector<bench::UpdateCase> group;
        for (const std::string& algo : algos) group.push_back({algo, env, s.hidden, s.batch, 1, {}});
        group.push_back({"safesac", env, s.hidden, s.batch, 1, {kClassifier}});
        run_group(group);
      }
    print_rule();
    if (bench::threads_supported()) {
      group_name = "threads";
      std::printf("two threads (nn::set_num_threads(2), i.e. train.threads=2): the two critics of each twin at once, "
                  "large products outside them split by rows\n");
      for (const std::string& env : envs)
        for (const Size& s : {Size{64, 256}, Size{128, 256}, Size{256, 256}})
          run_group({{"sac", env, s.hidden, s.batch, 1, {}},
                     {"sac", env, s.hidden, s.batch, 2, {}},
                     {"safesac", env, s.hidden, s.batch, 1, {}},
                     {"safesac", env, s.hidden, s.batch, 2, {}}});
      print_rule();
    }
    if (nn::bf16_available()) {
      group_name = "bf16";
      std::printf("bf16 products (train.precision=bf16, on %s), 1 thread, CPU time\n",
                  nn::bf16_kernel_name(nn::bf16_kernel()));
      for (const std::string& env : envs)
        for (const Size& s : sizes) {
          bench::UpdateCase bf = {"sac", env, s.hidden, s.batch, 1, {}};
          bf.bf16 = true;
          run_group({{"sac", env, s.hidden, s.batch, 1, {}}, bf});
        }
      print_rule();
    }
    out["updates"] = updates;
    json shape_rates = json::array();
    std::sort(rates.begin(), rates.end(), [](const auto& a, const auto& b) { return a.shape < b.shape; });
    for (const auto& r : rates)
      shape_rates.push_back({{"shape", r.shape.str()}, {"gflops", r.gflops()}, {"timing", timing_json(r.timing)}});
    out["gemm"]["network_shapes"] = shape_rates;
    std::printf("\nnn::gemm alone at the network shapes (GFLOP/s, 1 thread; NN forward, NT dW, TN dX):\n");
    int col = 0;
    for (const auto& r : rates) {
      std::printf("  %-18s %6.1f", r.shape.str().c_str(), r.gflops());
      if (++col % 5 == 0) std::printf("\n");
    }
    if (col % 5) std::printf("\n");
    for (const auto& u : updates) {
      if (u["group"] != "main") continue;
      const std::string where = fmt::format("{} {}x{}/batch {}", u["env"].get<std::string>(), u["hidden"].get<int>(),
                                            u["hidden"].get<int>(), u["batch"].get<int>());
      const std::string algo = u["algo"];
      if (algo == "sac" && u["hidden"] == 256 && u["batch"] == 256)
        target("SAC update efficiency, " + where, u["efficiency"], 0.5, true);
      if (algo == "sac" && u["hidden"] == 64 && u["batch"] == 100)
        target("SAC update efficiency, " + where, u["efficiency"], 0.35, true);
      if (algo == "safesac")
        target(fmt::format("{} / SAC update time, {} (MACs: x{:.2f})",
                           u["variant"] == "safesac" ? "SafeSAC (default, exp_cost)" : "SafeSAC (classifier)", where,
                           u["mac_ratio_to_sac"].get<double>()),
               u["ratio_to_sac"], 1.8, false);
    }
  }

  // ---- On-policy updates ------------------------------------------------------------------------
  if (section("onpolicy")) {
    std::printf("\none learn() of the on-policy algorithms on a full rollout of random data (one thread): a PPO / PPO-Lag "
                "epoch\n(40 passes of minibatch 64, the KL early stop off so that every repetition makes all of them) "
                "and a CPO step\n(gradients, CG on Fisher-vector products, line search, 10 critic passes of 128). "
                "work: passes / CG products / line-search trials\n");
    print_rule();
    std::printf("%-7s %-15s %-6s %7s %5s | %10s %10s | %-12s | %9s %7s %6s %6s\n", "algo", "env (D,A)", "hidden",
                "rollout", "batch", "learn ms", "median", "work", "MMAC", "GFLOP/s", "eff", "@best");
    print_rule();
    std::vector<bench::OnPolicyCase> cases;
    for (const std::string& env : envs)
      for (const char* algo : {"ppolag", "cpo"}) {
        bench::OnPolicyCase c{algo, env, 64, 20000, {}};
        if (c.algo != "cpo") c.extra_overrides.push_back("algo.kl_early_stop=false");
        const std::string key = fmt::format("{}/{}/{}/{}", c.algo, c.env, c.hidden, c.rollout);
        if (args.filter.empty() || key.find(args.filter) != std::string::npos) cases.push_back(c);
      }
    json rows = json::array();
    for (const auto& r : bench::measure_onpolicy(cases, rates, quick ? 2 : 3, rep_s)) {
      const double eff_best = efficiency_vs_best(best, r.macs, r.timing.cpu_min);
      const std::string work = r.c.algo == "cpo" ? fmt::format("{:.0f}/{:.0f}/{:.0f}", r.work.passes,
                                                               r.work.cg_iterations, r.work.line_search_trials)
                                                 : fmt::format("{:.0f}", r.work.passes);
      std::printf("%-7s %-15s %-6s %7d %5d | %10.2f %10.2f | %-12s | %9.1f %7.1f %6.2f %6.2f\n", r.c.algo.c_str(),
                  world_label(r.c.env, r.obs_dim, r.act_dim).c_str(),
                  width_label(r.c.hidden).c_str(), r.c.rollout, r.batch, r.timing.cpu_min * 1e3,
                  r.timing.cpu_median * 1e3, work.c_str(), r.macs * 1e-6, r.gemm_gflops_at_shapes, r.efficiency,
                  eff_best);
      std::fflush(stdout);
      json row = case_json(r);
      row.update(gemm_comparison_json(r, eff_best));
      row.update(json{{"rollout", r.c.rollout},
                      {"batch", r.batch},
                      {"learn_s", r.timing.cpu_min},
                      {"timing", timing_json(r.timing)},
                      {"passes", r.work.passes},
                      {"cg_iterations", r.work.cg_iterations},
                      {"line_search_trials", r.work.line_search_trials}});
      rows.push_back(row);
    }
    print_rule();
    out["onpolicy"] = rows;
  }

  // ---- Environments ----------------------------------------------------------------------------
  if (section("envs")) {
    std::printf("\nenvironment steps per second (CPU time; uniform random actions, resets included)\n");
    print_rule();
    std::printf("%-24s %8s %14s %16s %14s %10s\n", "env", "(D,A)", "single env", "VecEnv x8 total", "physics floor",
                "env/floor");
    print_rule();
    json env_rates = json::array();
    for (const EnvInfo& e : env_catalogue()) {
      const bench::EnvRate r = bench::measure_env(e.name, 8, quick ? 0.15 : 0.6);
      const double over_floor = r.floor_steps_per_s > 0 ? r.floor_steps_per_s / r.single_steps_per_s : 0.0;
      std::printf("%-24s %8s %14.0f %16.0f", r.name.c_str(), fmt::format("({},{})", r.obs_dim, r.act_dim).c_str(),
                  r.single_steps_per_s, r.vec_steps_per_s);
      if (r.floor_steps_per_s > 0)
        std::printf(" %14.0f %9.2fx\n", r.floor_steps_per_s, over_floor);
      else
        std::printf("\n");
      if (r.floor_steps_per_s > 0)
        target("env step time / physics floor, " + r.name, over_floor, 1.5, false);
      env_rates.push_back({{"env", r.name},
                           {"obs_dim", r.obs_dim},
                           {"act_dim", r.act_dim},
                           {"single_steps_per_s", r.single_steps_per_s},
                           {"vec_envs", r.vec_envs},
                           {"vec_steps_per_s", r.vec_steps_per_s},
                           {"physics_floor_steps_per_s", r.floor_steps_per_s}});
      std::fflush(stdout);
    }
    print_rule();
    out["envs"] = env_rates;
  }

  // ---- End to end ------------------------------------------------------------------------------
  if (section("e2e")) {
    constexpr int kProjectionFrom = 4000, kProjectionTo = 10000;
    std::printf("\nend to end: experiment=pendulum_fast (SAC, 10,000 steps, 64x64, batch 100), in process, wall time\n");
    json e2e = json::array();
    std::vector<double> walls, returns;
    auto run_e2e = [&](uint64_t seed, int threads) {
      const bench::EndToEnd r = bench::run_end_to_end("pendulum_fast", seed, threads);
      std::printf("  seed %llu, %d thread%s: %.2f s, eval return %.2f\n", static_cast<unsigned long long>(seed),
                  threads, threads > 1 ? "s" : "", r.wall_seconds, r.eval_return);
      std::fflush(stdout);
      e2e.push_back({{"experiment", r.experiment},
                     {"seed", r.seed},
                     {"threads", r.threads},
                     {"wall_seconds", r.wall_seconds},
                     {"eval_return", r.eval_return},
                     {"env_steps", r.env_steps}});
      return r;
    };
    for (uint64_t s : quick ? std::vector<uint64_t>{0} : std::vector<uint64_t>{0, 1, 2}) {
      const auto r = run_e2e(s, 1);
      walls.push_back(r.wall_seconds);
      returns.push_back(r.eval_return);
    }
    if (bench::threads_supported()) run_e2e(0, 2);
    bench::set_threads(1);
    out["end_to_end"] = e2e;
    // What users wait for: SafeSAC's million steps on point_goal1. Two runs that differ only in length
    // (both past the warm-up, one final evaluation each) give the wall time per step of the training loop
    // without startup and evaluation.
    std::printf("\nprojection: SafeSAC, experiment=point_goal1_fast (64x64, batch 256), 1M steps, from the wall time "
                "of steps %d-%d\n", kProjectionFrom, kProjectionTo);
    json projection = json::array();
    const std::vector<int> thread_counts = bench::threads_supported() ? std::vector<int>{1, 2} : std::vector<int>{1};
    for (int threads : thread_counts) {
      auto run_to = [&](int steps) {
        return bench::run_end_to_end("point_goal1_fast", 0, threads,
                                     {"algo=safesac", fmt::format("train.total_steps={}", steps),
                                      "train.eval_every=1000000000", "train.eval_episodes=1", "train.checkpoint_every=0"})
            .wall_seconds;
      };
      const double per_step = (run_to(kProjectionTo) - run_to(kProjectionFrom)) / (kProjectionTo - kProjectionFrom);
      std::printf("  %d thread%s: %.3f ms per step -> %.1f minutes for 1M steps\n", threads, threads > 1 ? "s" : "",
                  per_step * 1e3, per_step * 1e6 / 60.0);
      std::fflush(stdout);
      projection.push_back({{"threads", threads}, {"ms_per_step", per_step * 1e3}, {"minutes_1m", per_step * 1e6 / 60.0}});
      if (threads == thread_counts.back())
        target("SafeSAC point_goal1 1M steps (projected), minutes", per_step * 1e6 / 60.0, 6.0, false);
    }
    bench::set_threads(1);
    out["point_goal1_1m_projection"] = projection;
    std::vector<double> sorted = walls;
    std::sort(sorted.begin(), sorted.end());
    target("pendulum_fast end to end, 1 thread, median wall s", sorted[sorted.size() / 2], 2.0, false);
    if (returns.size() >= 3) {
      double mean = 0.0;
      for (double v : returns) mean += v / static_cast<double>(returns.size());
      target("pendulum_fast mean eval return, seeds 0-2", mean, -220.0, true);
    }
  }

  // ---- Targets ---------------------------------------------------------------------------------
  if (!targets.empty()) {
    std::printf("\ntargets\n");
    for (const auto& t : targets)
      std::printf("  %-72s %8.3f %s %6.2f  %s\n", t["target"].get<std::string>().c_str(), t["value"].get<double>(),
                  t["at_least"].get<bool>() ? ">=" : "<=",
                  t["limit"].get<double>(), t["met"].get<bool>() ? "met" : "NOT MET");
  }
  out["targets"] = targets;

  if (!args.json_file.empty()) {
    write_file_atomic(args.json_file, out.dump(2) + "\n");
    std::printf("\nwrote %s\n", args.json_file.c_str());
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Measure GEMM rates, update times and efficiency, env steps/s and an end-to-end run");
  cmd->add_option("--json", args->json_file, "also write the results as JSON to this file");
  cmd->add_flag("--quick", args->quick, "fewer repetitions and seeds (about a minute)");
  cmd->add_option("--only", args->only, "sections to run: gemm, updates, onpolicy, envs, e2e (default: all)")
      ->check(CLI::IsMember({"gemm", "updates", "onpolicy", "envs", "e2e"}));
  cmd->add_option("--filter", args->filter, "update cases whose algo/env/hidden/batch contains this text");
  cmd->callback([args] { run_bench(*args); });
}

}  // namespace ss::cli
