#pragma once
// CPO's backtracking line search along the step of algos/cpo_direction.hpp, as a pure function over a callback.
// Trial k (k = 0 .. max_steps - 1) takes the fraction decay^k of the step; evaluate(fraction) sets the policy to
// theta_old + fraction * step and returns the surrogates there. A trial is accepted when (judge_step):
//   - reward, cost and KL are finite and KL(pi_old || pi) <= max_kl;
//   - outside recovery (the origin satisfies the linearised constraint): the reward surrogate rose;
//   - the cost surrogate rose by at most max(0, -c), the slack the linearised constraint allows, and in
//     recovery (c > 0 or no feasible point) it fell.
// If no trial is accepted the fraction is 0: the caller must then put theta_old back. Either way the caller sets
// the parameters to theta_old + result.fraction * step afterwards (evaluate() leaves them at the last trial).
#include <stdexcept>

namespace ss {

// Filled from algo.line_search_steps, algo.line_search_decay and algo.max_kl (src/algos/cpo.cpp declares them).
struct LineSearchConfig {
  int max_steps;  // trials
  double decay;   // fraction decay per trial
  double max_kl;  // the trust-region radius delta (target_kl)
};

// Surrogates of the policy at one point: mean ratio * reward advantage, mean ratio * cost advantage and the mean
// KL(pi_old || pi) over the rollout.
struct SurrogateValues {
  double reward = 0.0;
  double cost = 0.0;
  double kl = 0.0;
};

enum class StepVerdict {
  accepted,
  not_finite,
  kl_too_large,
  reward_not_improved,
  cost_above_bound,
  cost_not_decreased,
};
const char* step_verdict_name(StepVerdict v);

// The acceptance rule above for one trial against the surrogates at theta_old (`before`). c = J_c - d.
StepVerdict judge_step(const SurrogateValues& before, const SurrogateValues& trial, double c, bool recovery,
                       double max_kl);

struct LineSearchResult {
  bool accepted = false;
  double fraction = 0.0;  // of the full step; 0 when nothing was accepted
  int trials = 0;         // evaluate() calls
  SurrogateValues at;     // surrogates of the accepted trial (of the last one tried otherwise)
  StepVerdict last_verdict = StepVerdict::not_finite;
};

template <class Evaluate>
LineSearchResult cpo_line_search(const LineSearchConfig& cfg, const SurrogateValues& before, double c, bool recovery,
                                 Evaluate&& evaluate) {
  if (cfg.max_steps < 1 || !(cfg.decay > 0.0 && cfg.decay < 1.0) || !(cfg.max_kl > 0.0))
    throw std::invalid_argument("cpo_line_search: need max_steps >= 1, 0 < decay < 1 and max_kl > 0");
  LineSearchResult res;
  double fraction = 1.0;
  for (int k = 0; k < cfg.max_steps; ++k, fraction *= cfg.decay) {
    res.at = evaluate(fraction);
    ++res.trials;
    res.last_verdict = judge_step(before, res.at, c, recovery, cfg.max_kl);
    if (res.last_verdict == StepVerdict::accepted) {
      res.accepted = true;
      res.fraction = fraction;
      return res;
    }
  }
  return res;
}

}  // namespace ss
