#include "algos/next_action.hpp"

namespace ss {

void add_safety_next_action_key(Schema& s, const std::string& default_value) {
  s.string("algo.safety_next_action", default_value, {"sampled", "mean"},
           "next action a' of the safety (cost) critics' target: the policy's sample (shared with the reward critics) "
           "or its mean action");
  s.legacy("algo.safety_next_action", std::string("sampled"));  // runs before session 13
}

void add_reward_next_action_key(Schema& s) {
  s.string("algo.reward_next_action", "sampled", {"sampled", "mean"},
           "next action a' of the reward critics' target: the policy's sample, or its mean action (the target then "
           "values one action followed by the deterministic policy that evaluation runs; the entropy term stays the "
           "sample's)");
  s.legacy("algo.reward_next_action", std::string("sampled"));  // runs before session 14
}

bool safety_next_action_is_mean(const Config& cfg) { return cfg.get_string("algo.safety_next_action") == "mean"; }
bool reward_next_action_is_mean(const Config& cfg) { return cfg.get_string("algo.reward_next_action") == "mean"; }

void stack_mean_next_actions(const GaussianActor& actor, const nn::Matrix& xa_next, nn::Matrix& xa_mean) {
  const Eigen::Index d = xa_next.rows() - actor.act_dim();
  xa_mean.topRows(d) = xa_next.topRows(d);
  actor.mean_of_last_sample(xa_mean.bottomRows(actor.act_dim()));
}

}  // namespace ss
