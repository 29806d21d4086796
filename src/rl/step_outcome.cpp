#include "rl/step_outcome.hpp"

#include "rl/vec_env.hpp"

namespace ss {

StepOutcome::StepOutcome(int n)
    : reward(n, 0.0f), cost(n, 0.0f), final_value(1, n), final_cost_value(1, n), terminated(n, 0), truncated(n, 0) {
  final_value.setZero();
  final_cost_value.setZero();
}

bool StepOutcome::read(const VecEnv& vec) {
  bool any_truncated = false;
  for (int i = 0; i < vec.num_envs(); ++i) {
    const StepResult& r = vec.last_result(i);
    reward[i] = static_cast<float>(r.reward);
    cost[i] = static_cast<float>(r.cost);
    terminated[i] = r.terminated ? 1 : 0;
    truncated[i] = r.truncated ? 1 : 0;
    any_truncated = any_truncated || (r.truncated && !r.terminated);
  }
  return any_truncated;
}

RolloutStep rollout_step(const ExploreBatch& batch, const StepOutcome& outcome) {
  RolloutStep s;
  s.obs = batch.obs.data();
  s.action = batch.action.data();
  s.log_prob = batch.log_prob.data();
  s.value = batch.value.data();
  s.cost_value = batch.cost_value.data();
  s.reward = outcome.reward.data();
  s.cost = outcome.cost.data();
  s.terminated = outcome.terminated.data();
  s.truncated = outcome.truncated.data();
  s.final_value = outcome.final_value.data();
  s.final_cost_value = outcome.final_cost_value.data();
  return s;
}

}  // namespace ss
