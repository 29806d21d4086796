#pragma once
// `safesac bench` rows of the on-policy algorithms: the time of one learn() on a full rollout of the default
// length (one PPO / PPO-Lag epoch: advantages, the minibatch passes of policy and critics with the KL checks;
// one CPO step: advantages, the two surrogate gradients, conjugate gradient on Fisher-vector products, the line
// search, the critic passes), its multiply-adds and its efficiency, counted by bench.hpp's rule:
//   forward pass:            one NN product per layer;
//   backward pass (params):  dW for every layer, dX for every layer but the first;
//   forward-mode JVP:        dW h for every layer and W dh for every layer but the first (nn/mlp_jvp.cpp),
//                            each an NN product of the forward's shape; a Fisher-vector product is a JVP and a
//                            backward pass with parameter gradients over the Fisher's observations.
// Data-dependent counts (passes before the KL early stop, CG iterations, line-search trials) are read from the
// agent's metrics after the timed call. Each timed call first restores the agent's saved state, so that every
// repetition does the same work (the restore costs a few microseconds against milliseconds).
#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace ss::bench {

struct OnPolicyCase {
  std::string algo;  // ppo | ppolag | cpo
  std::string env;
  int hidden = 64;       // policy and critic hidden width (two layers)
  int rollout = 20000;   // train.rollout_steps (one environment)
  std::vector<std::string> extra_overrides;
};

// What one learn() did besides its fixed work.
struct OnPolicyWork {
  double passes = 0;              // minibatch passes over the rollout
  double cg_iterations = 0;       // Fisher-vector products, both solves together (CPO)
  double line_search_trials = 0;  // (CPO)
};

struct OnPolicyResult : GemmComparison {
  OnPolicyCase c;
  int obs_dim = 0, act_dim = 0, batch = 0;
  Timing timing;  // per learn()
  OnPolicyWork work;
};

// The products of one learn() of the agent described by cfg on `spec`.
UpdateArithmetic onpolicy_arithmetic(const Config& cfg, const EnvSpec& spec, const OnPolicyWork& work);

// Builds each agent through the registry, fills a rollout from random observations (the agent's own samples,
// random rewards, about 10% unsafe steps, a time limit every 1000 steps) and times learn() on it.
std::vector<OnPolicyResult> measure_onpolicy(const std::vector<OnPolicyCase>& cases, std::vector<GemmRate>& rates,
                                             int reps, double rep_seconds);

}  // namespace ss::bench
