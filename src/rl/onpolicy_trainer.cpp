#include "rl/onpolicy_trainer.hpp"

#include <vector>

#include "rl/rollout_buffer.hpp"
#include "rl/step_outcome.hpp"
#include "rl/vec_env.hpp"

namespace ss {

void add_onpolicy_train_keys(Schema& s) {
  s.integer("train.rollout_steps", 20000, 1, 1e9,
            "env steps per epoch over all environments (a multiple of train.num_envs); the agent learns once "
            "from each rollout. OmniSafe's steps_per_epoch on Safety-Gymnasium: 20000");
}

OnPolicyConfig onpolicy_config_from(const Config& cfg) {
  OnPolicyConfig t{};
  static_cast<LoopConfig&>(t) = loop_config_from(cfg);
  t.rollout_steps = cfg.get_int("train.rollout_steps");
  if (t.rollout_steps % t.num_envs != 0)
    throw ConfigError("train.rollout_steps: " + std::to_string(t.rollout_steps) + " is not a multiple of "
                      "train.num_envs (" + std::to_string(t.num_envs) + ")");
  return t;
}

TrainResult train_onpolicy(const OnPolicyConfig& cfg, const EnvFactory& make_env, OnPolicyAgent& agent,
                           const MetricsSink& sink, const TrainHooks& hooks) {
  TrainingSession session(cfg, make_env, hooks);
  VecEnv& vec = session.envs();
  const EnvSpec& spec = session.spec();
  const int n = cfg.num_envs;
  RolloutBuffer rollout(RolloutShape{n, cfg.steps_per_env(), spec.obs_dim, spec.act_dim});
  ExploreBatch batch(spec.obs_dim, spec.act_dim, n);
  StepOutcome outcome(n);
  std::vector<EpisodeEnd> ended;
  TrainerState& st = session.state();
  session.begin(agent, rollout);

  while (!session.done()) {
    agent.explore(vec.obs(), batch);
    ended.clear();
    const double step_cost = vec.step(batch.action, nullptr, ended);
    // A truncated episode is not a terminal state: its last step bootstraps from the value of the observation
    // it reached, which the auto-reset has already replaced in vec.obs().
    if (outcome.read(vec)) agent.values(vec.reached_obs(), outcome.final_value, outcome.final_cost_value);
    rollout.add(rollout_step(batch, outcome));
    session.count_step(step_cost, ended,
                       [&](const EpisodeEnd& e) { rollout.add_episode(e.episode_return, e.episode_cost); });

    const bool learned = rollout.full();
    if (learned) {
      agent.learn(rollout, vec.obs());
      rollout.clear();
    }
    if ((learned && session.evaluation_due()) || session.done()) {
      while (st.next_eval <= st.steps) st.next_eval += cfg.eval_every;
      session.close_epoch(agent, [&](MetricsRow& row) { agent.write_learn_metrics(row); }, sink);
    }
    if (session.checkpoint_or_stop(agent, rollout)) break;
  }
  return session.finish();
}

}  // namespace ss
