// Proves that the on-policy machinery's per-step and per-update paths never touch the heap once its storage
// exists: rollout add / finish / gather, advantage normalisation, the Gaussian's log-prob and backward, PPO's
// loss, the Fisher linearisation and products, conjugate gradient through them, CPO's direction and step, and
// the line search; and whole agents (PPO, PPO-Lag, CPO): a rollout of explore() / values() steps and learn()
// on it. Allocations are counted by tests/alloc_counter.hpp (operator new and the C allocator).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "algos/cpo_direction.hpp"
#include "algos/cpo_line_search.hpp"
#include "algos/policy_surrogate.hpp"
#include "algos/registry.hpp"
#include "base/rng.hpp"
#include "nn/conjugate_gradient.hpp"
#include "nn/diag_gaussian.hpp"
#include "nn/gaussian_fisher.hpp"
#include "nn/standardizer.hpp"
#include "rl/advantages.hpp"
#include "rl/onpolicy_agent.hpp"
#include "rl/rollout_buffer.hpp"
#include "rl/step_outcome.hpp"
#include "test_learning_util.hpp"

#include "alloc_counter.hpp"

namespace {

using namespace ss;
using namespace ss::nn;
using namespace ss::test;
using Eigen::Index;

TEST(OnPolicyAlloc, RolloutStepsAdvantagesAndMinibatchesDoNotAllocate) {
  const int N = 4, T = 16, D = 6, A = 2, M = 8;
  RolloutBuffer buf(RolloutShape{N, T, D, A});
  RolloutMinibatch mb(buf.shape(), M);
  Standardizer norm(D, StandardizerConfig{0.01, 5.0f});
  Matrix obs = Matrix::Random(D, N), obs_n(D, N), act = Matrix::Random(A, N);
  std::vector<float> ones(N, 1.0f), zeros(N, 0.0f);
  std::vector<uint8_t> flags_off(N, 0), flags_trunc(N, 0);
  flags_trunc[1] = 1;
  std::vector<int> perm(N * T);
  std::iota(perm.begin(), perm.end(), 0);
  Rng rng(1);
  const AllocCounts c = count_allocations([&] {
    for (int t = 0; t < T; ++t) {
      norm.observe(obs);
      norm.apply(obs, obs_n);
      RolloutStep s;
      s.obs = obs_n.data();
      s.action = act.data();
      s.log_prob = s.reward = s.cost = s.value = s.cost_value = ones.data();
      s.terminated = flags_off.data();
      s.truncated = t % 5 == 4 ? flags_trunc.data() : flags_off.data();
      s.final_value = s.final_cost_value = zeros.data();
      buf.add(s);
    }
    buf.finish(ones.data(), ones.data(), GaeConfig{}, GaeConfig{});
    standardize(buf.adv_reward().data(), N * T);
    center(buf.adv_cost().data(), N * T);
    shuffle(perm, rng);
    for (int m = 0; m < N * T / M; ++m) gather(buf, perm.data() + m * M, mb);
  });
  EXPECT_EQ(c.total(), 0) << c.news << " new, " << c.mallocs << " malloc";
}

TEST(OnPolicyAlloc, PolicyLossFisherProductsCgAndCpoStepDoNotAllocate) {
  MlpShape shape;
  shape.sizes = {6, 64, 64, 2};
  shape.hidden = Activation::tanh;
  const int B = 128;
  Rng rng(2);
  MlpParams params(shape);
  init_default(params, rng);
  Vector log_std = Vector::Constant(2, -0.5f);
  Matrix obs = Matrix::Random(6, B), action = Matrix::Random(2, B), lp(1, B), grad_lp(1, B), grad_mean(2, B);
  Vector grad_log_std(2);
  std::vector<float> logp_old(B, -1.0f), adv(B, 0.5f);
  MlpWorkspace ws(shape, B);
  GaussianFisher fisher(shape, B);
  const Index n = fisher.size();
  Vector g = Vector::Random(n), b = Vector::Random(n), x(n), p(n), step(n);
  CgWorkspace<float> cg(n);
  const CgConfig cfg;  // 15 iterations
  const AllocCounts c = count_allocations([&] {
    const Matrix& mean = forward(params, ws, obs);
    diag_gaussian_log_prob(mean, log_std, action, lp);
    ppo_clipped_loss(lp.data(), logp_old.data(), adv.data(), B, 0.2, grad_lp.data());
    diag_gaussian_log_prob_backward(mean, log_std, action, grad_lp, grad_mean, grad_log_std);
    diag_gaussian_mean_kl(mean, log_std, mean, log_std);
    ratio_surrogate(lp.data(), logp_old.data(), adv.data(), B, nullptr);

    fisher.linearize(params, log_std, obs);
    auto fvp = [&](const Vector& v, Vector& out) { fisher.apply(v, out, 0.1f); };
    conjugate_gradient(fvp, g, x, cg, cfg);
    conjugate_gradient(fvp, b, p, cg, cfg);
    const CpoDirection d = cpo_direction(cpo_quadratic(g, b, x, p), -0.5, 0.01);
    cpo_step(d, x, p, step);
    cpo_line_search(LineSearchConfig{15, 0.8, 0.01}, SurrogateValues{}, -0.5, is_recovery(d.kase), [](double f) {
      return SurrogateValues{f, 0.0, f * f};
    });
  });
  EXPECT_EQ(c.total(), 0) << c.news << " new, " << c.mallocs << " malloc";
}

// The arrays of one step of the environments, made once.
struct StepStorage {
  StepStorage(const RolloutShape& s) : batch(s.obs_dim, s.act_dim, s.num_envs), raw(s.obs_dim, s.num_envs), out(s.num_envs) {
    std::fill(out.reward.begin(), out.reward.end(), 0.5f);
  }
  ExploreBatch batch;
  Matrix raw;
  StepOutcome out;
};

// One rollout of random observations into `rollout`, a truncation every 50 steps, then learn() on it.
void rollout_and_learn(OnPolicyAgent& agent, RolloutBuffer& rollout, StepStorage& st, Rng& rng) {
  const int n = rollout.shape().num_envs;
  StepOutcome& out = st.out;
  rollout.clear();
  for (int t = 0; t < rollout.shape().steps; ++t) {
    for (Index k = 0; k < st.raw.size(); ++k) st.raw.data()[k] = static_cast<float>(rng.normal());
    agent.explore(st.raw, st.batch);
    for (int i = 0; i < n; ++i) {
      out.cost[i] = rng.uniform() < 0.1 ? 1.0f : 0.0f;
      out.truncated[i] = (t + 1) % 50 == 0 ? 1 : 0;
    }
    if (out.truncated[0]) agent.values(st.raw, out.final_value, out.final_cost_value);
    rollout.add(rollout_step(st.batch, out));
    if (out.truncated[0]) rollout.add_episode(25.0, 40.0);
  }
  agent.learn(rollout, st.raw);
}

TEST(OnPolicyAlloc, AgentsRolloutsAndLearnDoNotAllocate) {
  for (const std::string algo : {"ppo", "ppolag", "cpo"}) {
    const Config cfg = test::learning_config({"algo=" + algo, "env=pendulum_safe", "train.num_envs=2",
                                              "train.rollout_steps=400", "algo.batch_size=64",
                                              "algo.update_iters=3", "algo.actor_hidden=[32,32]"});
    EnvSpec spec;
    spec.name = "synthetic";
    spec.obs_dim = 5;
    spec.act_dim = 2;
    spec.max_episode_steps = 50;
    spec.has_cost = true;
    auto agent = make_agent(cfg, spec);
    auto* learner = dynamic_cast<OnPolicyAgent*>(agent.get());
    ASSERT_NE(learner, nullptr) << algo;
    RolloutBuffer rollout(RolloutShape{2, 200, spec.obs_dim, spec.act_dim});
    StepStorage st(rollout.shape());
    Matrix action(spec.act_dim, 2);
    Rng rng(5);
    rollout_and_learn(*learner, rollout, st, rng);  // the first: act() makes its workspace for 2 observations
    agent->act(st.raw, action, true);
    const AllocCounts c = count_allocations([&] {
      rollout_and_learn(*learner, rollout, st, rng);
      agent->act(st.raw, action, true);
    });
    EXPECT_EQ(c.total(), 0) << algo << ": " << c.news << " new, " << c.mallocs << " malloc";
  }
}

}  // namespace
