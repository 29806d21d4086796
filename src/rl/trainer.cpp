#include "rl/trainer.hpp"

#include <vector>

#include "base/rng.hpp"
#include "rl/replay_buffer.hpp"
#include "rl/seed_streams.hpp"
#include "rl/vec_env.hpp"

namespace ss {

void add_trainer_keys(Schema& s) {
  s.integer("train.mean_action_every", 0, 0, 1000000,
            "every Nth training episode of each environment acts with the policy's mean action instead of samples "
            "(its transitions are stored like the others; with several environments they take turns, 1/N of them "
            "at a time), so that a multiplier can learn from the cost of the policy every evaluation measures "
            "(algo.multiplier_episodes=mean_action); 0: none")
      .legacy("train.mean_action_every", int64_t{0});  // runs before session 7 sampled every episode
  s.integer("train.warmup_steps", 1000, 0, 1e12, "uniform random actions for this many env steps");
  s.integer("train.update_after", 1000, 1, 1e12, "gradient updates start after this many transitions");
  s.integer("train.updates_per_step", 1, 1, 1000, "gradient steps per environment step");
  // Why: at action repeat 4 cartpole_swingup_safe makes a quarter of the updates per second of world time
  // that action repeat 1 makes, and it does not freeze there (docs/results.md, session 14); this key gives
  // action repeat 1 the same update rate, to tell the update rate from the decision interval.
  s.integer("train.steps_per_update", 1, 1, 1000,
            "the updates of train.updates_per_step happen on every n-th environment step only (1: on every step)");
  s.legacy("train.steps_per_update", int64_t{1});  // runs before session 14
  s.integer("train.replay_size", 1000000, 1, 1e9, "replay buffer capacity (transitions)");
}

TrainerConfig trainer_config_from(const Config& cfg) {
  TrainerConfig t{};
  static_cast<LoopConfig&>(t) = loop_config_from(cfg);
  t.warmup_steps = cfg.get_int("train.warmup_steps");
  t.update_after = cfg.get_int("train.update_after");
  t.updates_per_step = static_cast<int>(cfg.get_int("train.updates_per_step"));
  t.steps_per_update = static_cast<int>(cfg.get_int("train.steps_per_update"));
  t.replay_size = cfg.get_int("train.replay_size");
  t.mean_action_every = static_cast<int>(cfg.get_int("train.mean_action_every"));
  return t;
}

namespace {
// Whether episode k of environment i acts with the mean action: every mean_action_every-th episode of each
// environment, the environments staggered by their index so that with several of them a fixed share acts
// with the mean at any time (with one environment: episodes k = N-1, 2N-1, ...).
bool mean_action_episode(const TrainerConfig& cfg, int env, int64_t episode) {
  if (cfg.mean_action_every <= 0) return false;
  return (episode + env) % cfg.mean_action_every == cfg.mean_action_every - 1;
}

// The agent's actions for every environment, each in the mode of its running episode; `mean_action` is
// scratch for the deterministic columns when the modes are mixed (several environments).
void act_per_episode_mode(const TrainerConfig& cfg, const VecEnv& vec, Agent& agent, nn::Matrix& action,
                          nn::Matrix& mean_action) {
  int mean_envs = 0;
  for (int i = 0; i < cfg.num_envs; ++i) mean_envs += mean_action_episode(cfg, i, vec.episode_index(i)) ? 1 : 0;
  if (mean_envs == 0 || mean_envs == cfg.num_envs) {
    agent.act(vec.obs(), action, /*deterministic=*/mean_envs > 0);
    return;
  }
  agent.act(vec.obs(), action, /*deterministic=*/false);
  agent.act(vec.obs(), mean_action, /*deterministic=*/true);
  for (int i = 0; i < cfg.num_envs; ++i)
    if (mean_action_episode(cfg, i, vec.episode_index(i))) action.col(i) = mean_action.col(i);
}
}  // namespace

TrainResult train(const TrainerConfig& cfg, const EnvFactory& make_env, Agent& agent, const MetricsSink& sink,
                  const TrainHooks& hooks) {
  TrainingSession session(cfg, make_env, hooks);
  VecEnv& vec = session.envs();
  const EnvSpec& spec = session.spec();
  ReplayBuffer replay(spec.obs_dim, spec.act_dim, cfg.replay_size);
  nn::Matrix action(spec.act_dim, cfg.num_envs), mean_action(spec.act_dim, cfg.num_envs);
  std::vector<EpisodeEnd> ended;
  TrainerState& st = session.state();
  st.warmup_rng = Rng(derive_seed(cfg.seed, kWarmupStream));
  session.begin(agent, replay);

  while (!session.done()) {
    if (st.steps < cfg.warmup_steps) {
      for (Eigen::Index k = 0; k < action.size(); ++k)
        action.data()[k] = static_cast<float>(st.warmup_rng.uniform(-1.0, 1.0));
    } else {
      act_per_episode_mode(cfg, vec, agent, action, mean_action);
    }
    ended.clear();
    const double step_cost = vec.step(action, &replay, ended);
    session.count_step(step_cost, ended, [&](const EpisodeEnd& e) {
      // Episodes begun under random warm-up actions say nothing about the policy's cost.
      const int64_t episode_start = st.steps - static_cast<int64_t>(e.length) * cfg.num_envs;
      // The environment has begun its next episode: the one that ended is the one before.
      const bool acted_with_mean = mean_action_episode(cfg, e.env, vec.episode_index(e.env) - 1);
      if (episode_start >= cfg.warmup_steps) agent.on_episode_end(e.episode_return, e.episode_cost, acted_with_mean);
    });

    const bool update_step = cfg.steps_per_update <= 1 || (st.steps / cfg.num_envs) % cfg.steps_per_update == 0;
    if (replay.size() >= cfg.update_after && update_step) {
      const int updates = cfg.updates_per_step * cfg.num_envs;
      for (int u = 0; u < updates; ++u) agent.update(replay);
    }

    if (session.evaluation_due()) {
      st.next_eval += cfg.eval_every;
      session.close_epoch(agent, [&](MetricsRow& row) { agent.write_metrics(row, replay); }, sink);
    }
    if (session.checkpoint_or_stop(agent, replay)) break;
  }
  return session.finish();
}

}  // namespace ss
