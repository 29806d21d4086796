// safesac render env=NAME [policy=random|zero] [--steps N] --out FILE.mp4, or --run DIR for a
// trained run's policy (its mean action). Beside FILE.mp4 it writes FILE.json: the recording's steps,
// ended episodes, return and cost, which `safesac report` states under the video.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "base/atomic_file.hpp"
#include "base/rng.hpp"
#include "cli/commands.hpp"
#include "envs/registry.hpp"
#include "exp/report_videos.hpp"
#include "run/episode_video.hpp"
#include "run/resolve.hpp"
#include "run/run_reader.hpp"

namespace ss::cli {

namespace {

struct RenderArgs {
  std::vector<std::string> overrides;
  std::string out;
  std::string run;
  int steps = 200;
  uint64_t seed = 0;
  VideoSettings video;
};

void run_render(RenderArgs args) {
  // `policy=` is this command's own key; everything else is a run configuration override.
  std::string policy = "random";
  std::vector<std::string> overrides;
  for (const auto& o : args.overrides) {
    if (o.rfind("policy=", 0) == 0)
      policy = o.substr(7);
    else
      overrides.push_back(o);
  }
  if (args.out.empty()) throw ConfigError("--out: an output file (e.g. video.mp4) is required");
  if (policy != "random" && policy != "zero")
    throw ConfigError("policy: '" + policy + "' is not allowed (allowed: random, zero; or --run DIR)");

  std::unique_ptr<Agent> agent;
  Config cfg;
  if (!args.run.empty()) {
    // agent.bin of a finished run, else the run's latest checkpoint.
    LoadedPolicy loaded = RunReader(args.run).policy(overrides, "", PolicyPreference::agent_file_first);
    print_warnings(loaded.warnings);
    cfg = std::move(loaded.cfg);
    agent = std::move(loaded.agent);
  } else {
    cfg = resolve_run_config(overrides, "");
  }
  auto env = make_env(cfg);
  const int act_dim = env->spec().act_dim;
  const int obs_dim = env->spec().obs_dim;
  Rng rng(derive_seed(args.seed, 17));
  const PolicyFn fn = agent ? mean_action_policy(*agent, obs_dim, act_dim) : PolicyFn([&](const float*, float* action) {
    for (int k = 0; k < act_dim; ++k) action[k] = policy == "zero" ? 0.0f : static_cast<float>(rng.uniform(-1, 1));
  });
  const RolloutStats s = record_video(*env, fn, args.steps, args.seed, args.out, args.video);
  const exp::VideoEpisode episode{s.steps, s.episodes, s.total_return, s.total_cost};
  write_file_atomic(exp::video_episode_file(args.out), exp::video_episode_json(episode));
  fmt::print("wrote {} ({} frames, {} episodes ended, return {:.2f}, cost {:g})\n", args.out,
             s.steps, s.episodes, s.total_return, s.total_cost);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Record a rollout of a MuJoCo environment to an H.264 MP4");
  cmd->add_option("--out", args->out, "output .mp4 file")->required();
  cmd->add_option("--steps", args->steps, "environment steps (one frame each)")->check(CLI::Range(1, 10000000));
  cmd->add_option("--run", args->run, "a training run directory: use its config and trained policy");
  cmd->add_option("--seed", args->seed, "episode seed");
  cmd->add_option("--width", args->video.width, "frame width (even)");
  cmd->add_option("--height", args->video.height, "frame height (even)");
  cmd->add_option("--fps", args->video.fps, "frames per second of the video");
  cmd->add_option("--camera", args->video.camera, "camera name (default: overhead, else fixed, else free)");
  cmd->add_option("overrides", args->overrides, "env=NAME, policy=random|zero, and key=value overrides");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace ss::cli
