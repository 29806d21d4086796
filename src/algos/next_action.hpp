#pragma once
// The next action a' that the critics' targets bootstrap from: a sample of the policy at x' (what SAC
// does), or the policy's mean action there (the deterministic policy that evaluation runs).
// - algo.safety_next_action: SafeSAC's safety critics and SAC-Lag's cost critics. With samples they value
//   the exploring policy: on cartpole_swingup_safe its noise on the force, integrated twice, walks the
//   cart to the bound while the mean action stays inside it (session 11), so every motion looks costly.
//   OmniSafe's cost critic bootstraps from the deterministic next action. Measured in session 13
//   (docs/results.md): cartpole's policies became more cautious, not less (the scale-free factor scales a
//   uniformly smaller safety pull back up). Measured again in sessions 18-19 on the navigation worlds, where
//   the mean action comes to rest on a hazard's rim and pays every step while the samples drift on: valued
//   with the mean next action the rim is priced, and point_goal1 met its budget (docs/results.md). SafeSAC's
//   default since session 19; SAC-Lag keeps the sample (its cost critics were not measured with the mean).
// - algo.reward_next_action: the reward critics of SAC and of everything built on it. The hypothesis of
//   session 14: the frozen cartpole policies freeze by their mean action first, while the samples (which
//   the critics value) still swing, because the noise kicks the cart out of rest; the critics never see the
//   deterministic policy's rest. Measured there: seed 1 still freezes.
// algo.reward_next_action is sampled by default.
#include "algos/gaussian_actor.hpp"
#include "base/config.hpp"
#include "nn/tensor.hpp"

namespace ss {

// Declare algo.safety_next_action and algo.reward_next_action (sampled | mean); each algorithm that
// uses the safety key names its default.
void add_safety_next_action_key(Schema& s, const std::string& default_value);
void add_reward_next_action_key(Schema& s);
// True for algo.safety_next_action=mean, algo.reward_next_action=mean.
bool safety_next_action_is_mean(const Config& cfg);
bool reward_next_action_is_mean(const Config& cfg);

// xa_mean = [x'; tanh(mu(x'))] from xa_next = [x'; a'] and the actor whose last sample() was at x' (the
// deterministic action at the same observations, without a second forward pass).
void stack_mean_next_actions(const GaussianActor& actor, const nn::Matrix& xa_next, nn::Matrix& xa_mean);

}  // namespace ss
