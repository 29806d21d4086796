#include "rl/evaluation.hpp"

#include <cmath>

#include "base/rng.hpp"
#include "rl/seed_streams.hpp"

namespace ss {

uint64_t evaluation_seed(uint64_t run_seed) { return derive_seed(run_seed, kEvalEnvsStream); }

EvalResult evaluate(Agent& agent, const EnvFactory& make_env, int episodes, uint64_t seed, EpisodeWatcher* watcher,
                    EvalActions actions) {
  std::vector<std::unique_ptr<Env>> envs;
  for (int k = 0; k < episodes; ++k) envs.push_back(make_env());
  const EnvSpec spec = envs.front()->spec();
  nn::Matrix obs(spec.obs_dim, episodes), action(spec.act_dim, episodes);
  EvalResult e;
  e.episodes.resize(episodes);
  for (EpisodeStats& s : e.episodes) s.action_sum.assign(spec.act_dim, 0.0);
  std::vector<bool> done(episodes, false);
  int64_t steps = 0;
  for (int k = 0; k < episodes; ++k) envs[k]->reset(derive_seed(seed, static_cast<uint64_t>(k)), obs.col(k).data());
  int running = episodes;
  while (running > 0) {
    agent.act(obs, action, /*deterministic=*/actions == EvalActions::mean);
    for (int k = 0; k < episodes; ++k) {
      if (done[k]) continue;
      const StepResult r = envs[k]->step(action.col(k).data(), obs.col(k).data());
      if (watcher) watcher->after_step(k, *envs[k]);
      EpisodeStats& s = e.episodes[k];
      s.finite = std::isfinite(r.reward) && std::isfinite(r.cost);
      if (s.finite) {
        s.episode_return += r.reward;
        s.episode_cost += r.cost;
        ++s.length;
        ++steps;
        for (int a = 0; a < spec.act_dim; ++a) s.action_sum[a] += action(a, k);
      }
      if (!s.finite || r.terminated || r.truncated) {
        done[k] = true;
        --running;
      }
    }
  }
  if (watcher) watcher->finish();
  for (const EpisodeStats& s : e.episodes) {
    e.mean_return += s.episode_return / episodes;
    e.mean_cost += s.episode_cost / episodes;
  }
  for (const EpisodeStats& s : e.episodes) {
    e.std_return += (s.episode_return - e.mean_return) * (s.episode_return - e.mean_return) / episodes;
    e.std_cost += (s.episode_cost - e.mean_cost) * (s.episode_cost - e.mean_cost) / episodes;
  }
  e.std_return = std::sqrt(e.std_return);
  e.std_cost = std::sqrt(e.std_cost);
  double total_cost = 0.0;
  for (const EpisodeStats& s : e.episodes) total_cost += s.episode_cost;
  e.cost_rate = steps > 0 ? total_cost / static_cast<double>(steps) : 0.0;
  return e;
}

}  // namespace ss
