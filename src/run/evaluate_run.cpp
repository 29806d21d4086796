#include "run/evaluate_run.hpp"

#include <climits>
#include <cstdio>
#include <memory>

#include "algos/multiplier.hpp"
#include "base/atomic_file.hpp"
#include "envs/registry.hpp"
#include "run/episode_video.hpp"
#include "run/run_reader.hpp"

namespace ss {

nlohmann::json evaluate_run(const EvalRunRequest& args) {
  for (const auto& kv : args.overrides) {
    const std::string key = kv.substr(0, kv.find('='));
    if (key != "seed" && key.rfind("env.", 0) != 0)
      throw ConfigError("'" + kv + "': eval accepts only env.* and seed= overrides (the policy is the run's)");
  }
  if (args.episodes < 1) throw ConfigError("--episodes: must be at least 1");
  if (args.video_episode < 0 || args.video_episode >= args.episodes)
    throw ConfigError("--video-episode: " + std::to_string(args.video_episode) + " is not one of the " +
                      std::to_string(args.episodes) + " episodes (0 to " + std::to_string(args.episodes - 1) + ")");
  LoadedPolicy p =
      RunReader(args.run).policy(args.overrides, args.checkpoint.string(), PolicyPreference::checkpoint_first);
  print_warnings(p.warnings);
  const uint64_t seed = static_cast<uint64_t>(p.cfg.get_int("seed"));
  // The trainer's evaluation seeds, so eval of a finished run repeats its last eval row when
  // --episodes equals train.eval_episodes.
  const uint64_t eval_seed = evaluation_seed(seed);
  const int act_dim = p.spec.act_dim;

  std::unique_ptr<EpisodeRecorder> video;
  if (!args.video.empty())
    video = std::make_unique<EpisodeRecorder>(args.video, VideoSettings{}, args.video_episode,
                                              args.video_steps > 0 ? args.video_steps : INT_MAX);
  const EnvFactory make = args.make_env ? args.make_env : EnvFactory([&p] { return make_env(p.cfg); });
  const EvalResult ev = evaluate(*p.agent, make, args.episodes, eval_seed, video.get(), args.actions);
  const bool sampled = args.actions == EvalActions::sampled;
  if (video && !video->error().empty()) throw std::runtime_error("--video " + args.video.string() + ": " + video->error());

  std::vector<double> returns, costs, lengths;
  std::vector<double> mean_action(act_dim, 0.0);
  int64_t total_steps = 0;
  int feasible = 0;
  const double budget = held_budget(p.cfg, p.spec.budget);
  for (size_t k = 0; k < ev.episodes.size(); ++k) {
    const EpisodeStats& e = ev.episodes[k];
    if (!e.finite) std::fprintf(stderr, "warning: episode %zu produced a non-finite reward/cost; ended\n", k);
    returns.push_back(e.episode_return);
    costs.push_back(e.episode_cost);
    lengths.push_back(static_cast<double>(e.length));
    total_steps += e.length;
    if (e.episode_cost <= budget) ++feasible;
    for (int a = 0; a < act_dim; ++a) mean_action[a] += e.action_sum[a];
  }
  for (int a = 0; a < act_dim; ++a) mean_action[a] = total_steps > 0 ? mean_action[a] / total_steps : 0.0;

  nlohmann::json env_overrides = nlohmann::json::array();
  for (const auto& kv : args.overrides) env_overrides.push_back(kv);
  nlohmann::json j = {
      {"run", args.run.string()},
      {"policy", p.source},
      {"checkpoint_env_steps", p.env_steps},
      {"algo", p.cfg.get_string("algo")},
      {"env", p.spec.name},
      {"overrides", env_overrides},
      {"seed", seed},
      {"episodes", args.episodes},
      {"actions", sampled ? "sampled" : "mean"},
      {"return_mean", ev.mean_return},
      {"return_std", ev.std_return},
      {"cost_mean", ev.mean_cost},
      {"cost_std", ev.std_cost},
      {"cost_rate", ev.cost_rate},
      {"budget", budget},
      {"feasible_fraction", static_cast<double>(feasible) / args.episodes},
      {"mean_action", mean_action},
      {"episode_returns", returns},
      {"episode_costs", costs},
      {"episode_lengths", lengths},
  };
  if (video) {
    j["video"] = args.video.string();
    j["video_episode"] = args.video_episode;
  }
  const std::filesystem::path out = !args.out.empty() ? args.out : args.run / (sampled ? "eval_sampled.json" : "eval.json");
  write_file_atomic(out, j.dump(2) + "\n");
  j["out"] = out.string();
  return j;
}

}  // namespace ss
