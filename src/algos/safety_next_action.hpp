#pragma once
// The next action a' that SafeSAC's safety critics and SAC-Lag's cost critics bootstrap from
// (algo.safety_next_action): the reward critics' sample of the policy at x', or the policy's mean action
// there. With samples the critics value the exploring policy: on cartpole_swingup_safe its noise on the
// force, integrated twice, walks the cart to the bound while the mean action stays inside it (session
// 11), so every motion looks costly. With the mean they value one action followed by the deterministic
// policy that evaluation runs; OmniSafe's cost critic bootstraps from the deterministic next action too.
// Measured in session 13 (docs/results.md), it made cartpole's policies more cautious, not less: the
// scale-free factor scales a uniformly smaller safety pull back up. Off by default.
#include "algos/gaussian_actor.hpp"
#include "base/config.hpp"
#include "nn/tensor.hpp"

namespace ss {

// Declares algo.safety_next_action (sampled | mean).
void add_safety_next_action_key(Schema& s);
// True for algo.safety_next_action=mean.
bool safety_next_action_is_mean(const Config& cfg);

// xa_mean = [x'; tanh(mu(x'))] from xa_next = [x'; a'] and the actor whose last sample() was at x' (the
// deterministic action at the same observations, without a second forward pass).
void stack_mean_next_actions(const GaussianActor& actor, const nn::Matrix& xa_next, nn::Matrix& xa_mean);

}  // namespace ss
