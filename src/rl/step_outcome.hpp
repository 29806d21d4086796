// What one vectorised environment step gave back, in the arrays a RolloutStep points to.
#pragma once

#include <cstdint>
#include <vector>

#include "nn/tensor.hpp"
#include "rl/onpolicy_agent.hpp"
#include "rl/rollout_buffer.hpp"

namespace ss {

class VecEnv;

struct StepOutcome {
  explicit StepOutcome(int num_envs);
  std::vector<float> reward, cost;
  nn::Matrix final_value, final_cost_value;  // 1 x N: filled by the agent only where an episode was truncated
  std::vector<uint8_t> terminated, truncated;

  // Returns whether an episode was cut by its time limit (then its final observation needs values).
  bool read(const VecEnv& vec);
};

// The rollout step made of what the policy chose (batch) and what the environments answered (outcome);
// it points into both, so both must outlive RolloutBuffer::add.
RolloutStep rollout_step(const ExploreBatch& batch, const StepOutcome& outcome);

}  // namespace ss
