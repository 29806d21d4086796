#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include "bench/onpolicy_bench.hpp"

#include <algorithm>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "envs/registry.hpp"
#include "rl/onpolicy_agent.hpp"
#include "rl/rollout_buffer.hpp"
#include "rl/step_outcome.hpp"
#include "run/resolve.hpp"

namespace ss::bench {

namespace {

// Forward-mode pass (nn/mlp_jvp.cpp): dW h per layer, plus W dh from the second layer on.
void add_jvp(UpdateArithmetic& a, const std::vector<int>& sizes, int batch, double count, const std::string& what) {
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const GemmShape s{false, false, sizes[l + 1], batch, sizes[l]};
    a.terms.push_back({s, count, what + " dW h"});
    if (l > 0) a.terms.push_back({s, count, what + " W dh"});
  }
}

}  // namespace

UpdateArithmetic onpolicy_arithmetic(const Config& cfg, const EnvSpec& spec, const OnPolicyWork& work) {
  const std::string algo = cfg.get_string("algo");
  const int D = spec.obs_dim, A = spec.act_dim;
  const int n = static_cast<int>(cfg.get_int("train.rollout_steps"));
  const int envs = static_cast<int>(cfg.get_int("train.num_envs"));
  const int m = static_cast<int>(cfg.get_int("algo.batch_size"));
  const double minibatches = work.passes * static_cast<double>(n / m);
  const std::vector<int> actor = net_sizes(D, cfg.get_int_list("algo.actor_hidden"), A);
  const std::vector<int> critic = net_sizes(D, cfg.get_int_list("algo.critic_hidden"), 1);
  const double critics = algo == "ppo" ? 1.0 : 2.0;  // PPO fits no cost critic
  UpdateArithmetic a;
  add_forward(a, critic, envs, critics, "critics V(last obs)");
  add_forward(a, actor, n, 1, "policy pi_old(rollout)");
  add_forward(a, critic, m, critics * minibatches, "critic regression");
  add_backward(a, critic, m, critics * minibatches, true, 0, "critic regression");
  if (algo == "cpo") {
    const int stride = static_cast<int>(cfg.get_int("algo.fvp_stride"));
    const int fisher = (n + stride - 1) / stride;
    add_backward(a, actor, n, 2, true, 0, "surrogate gradients g, b");
    add_forward(a, actor, fisher, 1, "Fisher linearisation");
    add_jvp(a, actor, fisher, work.cg_iterations, "Fisher-vector product J v");
    add_backward(a, actor, fisher, work.cg_iterations, true, 0, "Fisher-vector product J^T M J v");
    add_forward(a, actor, n, work.line_search_trials, "line search");
  } else {
    add_forward(a, actor, m, minibatches, "clipped surrogate");
    add_backward(a, actor, m, minibatches, true, 0, "clipped surrogate");
    add_forward(a, actor, n, work.passes, "KL(pi_old || pi) after each pass");
  }
  return a;
}

namespace {

struct PreparedLearn {
  Config cfg;
  EnvSpec spec;
  std::unique_ptr<Agent> agent;
  OnPolicyAgent* learner = nullptr;
  std::unique_ptr<RolloutBuffer> rollout;
  nn::Matrix last_obs;
  std::string snapshot;  // the agent before learning
};

void fill_rollout(OnPolicyAgent& agent, RolloutBuffer& rollout, uint64_t seed) {
  const RolloutShape& shape = rollout.shape();
  Rng rng(seed);
  ExploreBatch batch(shape.obs_dim, shape.act_dim, shape.num_envs);
  nn::Matrix raw(shape.obs_dim, shape.num_envs);
  StepOutcome out(shape.num_envs);
  double episode_cost = 0.0;
  for (int t = 0; t < shape.steps; ++t) {
    for (Eigen::Index k = 0; k < raw.size(); ++k) raw.data()[k] = static_cast<float>(rng.normal());
    agent.explore(raw, batch);
    for (int i = 0; i < shape.num_envs; ++i) {
      out.reward[i] = static_cast<float>(rng.normal());
      out.cost[i] = rng.uniform() < 0.1 ? 1.0f : 0.0f;  // about 100 per 1000-step episode: over a budget of 25
      episode_cost += out.cost[i];
      out.truncated[i] = (t + 1) % 1000 == 0 ? 1 : 0;
    }
    if (out.truncated[0]) agent.values(raw, out.final_value, out.final_cost_value);
    rollout.add(rollout_step(batch, out));
    if (out.truncated[0]) {
      rollout.add_episode(0.0, episode_cost / shape.num_envs);
      episode_cost = 0.0;
    }
  }
}

void prepare(const OnPolicyCase& c, PreparedLearn& p) {
  std::vector<std::string> ov = case_overrides(c.algo, c.env, c.hidden);
  ov.push_back(fmt::format("train.rollout_steps={}", c.rollout));
  ov.push_back(fmt::format("train.total_steps={}", 50 * static_cast<int64_t>(c.rollout)));  // the lr schedule's length
  ov.insert(ov.end(), c.extra_overrides.begin(), c.extra_overrides.end());
  p.cfg = resolve_run_config(ov, "");
  p.spec = make_env(p.cfg)->spec();
  p.agent = make_agent(p.cfg, p.spec);
  p.learner = dynamic_cast<OnPolicyAgent*>(p.agent.get());
  if (!p.learner) throw std::invalid_argument("bench: " + c.algo + " is not an on-policy algorithm");
  const int envs = static_cast<int>(p.cfg.get_int("train.num_envs"));
  p.rollout = std::make_unique<RolloutBuffer>(RolloutShape{envs, c.rollout / envs, p.spec.obs_dim, p.spec.act_dim});
  fill_rollout(*p.learner, *p.rollout, 4242);
  p.last_obs = nn::Matrix::Random(p.spec.obs_dim, envs);
  std::ostringstream out;
  p.agent->save(out);
  p.snapshot = std::move(out).str();
}

}  // namespace

std::vector<OnPolicyResult> measure_onpolicy(const std::vector<OnPolicyCase>& cases, std::vector<GemmRate>& rates,
                                             int reps, double rep_seconds) {
  std::vector<OnPolicyResult> out;
  for (const OnPolicyCase& c : cases) {
    PreparedLearn p;
    prepare(c, p);
    auto learn_once = [&] {
      std::istringstream in(p.snapshot);
      p.agent->load(in);
      p.learner->learn(*p.rollout, p.last_obs);
    };
    OnPolicyResult r;
    r.c = c;
    r.obs_dim = p.spec.obs_dim;
    r.act_dim = p.spec.act_dim;
    r.batch = static_cast<int>(p.cfg.get_int("algo.batch_size"));
    r.timing = time_calls(learn_once, reps, rep_seconds, 1, 1);
    MetricsRow row;
    p.learner->write_learn_metrics(row);  // means over identical calls: the work of each
    r.work.passes = row.get("update_passes", 0.0);
    r.work.cg_iterations = row.get("cpo/cg_iterations", 0.0);
    r.work.line_search_trials = row.get("cpo/line_search_trials", 0.0);
    r.arithmetic = onpolicy_arithmetic(p.cfg, p.spec, r.work);
    r.compare(r.timing.cpu_min, rates, reps, rep_seconds);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace ss::bench
