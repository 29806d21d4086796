// safesac eval DIR [--episodes N] [--sampled] [--video FILE.mp4] [--checkpoint FILE] [--out FILE] [env.KEY=V ... seed=S]
// Evaluates a run's policy (mean action, or sampled actions as in training) over N episodes, optionally on
// a changed environment configuration (generalisation), and writes DIR/eval.json (eval_sampled.json).
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "run/evaluate_run.hpp"

namespace ss::cli {

namespace {

void run_eval(const EvalRunRequest& args) {
  const nlohmann::json j = evaluate_run(args);
  fmt::print("{} on {} ({}), {} episodes{}: return {:.2f} +- {:.2f}, cost {:.2f} +- {:.2f}, "
             "cost rate {:.4f}; -> {}\n",
             j["algo"].get<std::string>(), j["env"].get<std::string>(),
             j["policy"].get<std::string>(), args.episodes,
             j["actions"] == "sampled" ? " of sampled actions" : "",
             j["return_mean"].get<double>(),
             j["return_std"].get<double>(), j["cost_mean"].get<double>(),
             j["cost_std"].get<double>(), j["cost_rate"].get<double>(),
             j["out"].get<std::string>());
}

}  // namespace

void add_eval_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a run's policy (mean action, or --sampled); writes DIR/eval.json");
  auto args = std::make_shared<EvalRunRequest>();  // the request the options fill, shared with the callback
  cmd->add_option("run", args->run, "the run directory")->required();
  cmd->add_option("--episodes", args->episodes, "episodes to evaluate (default 10)");
  cmd->add_flag_function(
      "--sampled", [args](int64_t) { args->actions = EvalActions::sampled; },
      "sample the actions from the policy as training does, instead of its mean (the policy whose cost the "
      "multipliers hold at the budget); writes DIR/eval_sampled.json");
  cmd->add_option("--checkpoint", args->checkpoint, "a checkpoint file (default: the latest, else agent.bin)");
  cmd->add_option("--video", args->video, "also record one episode (the first, or --video-episode) as an MP4");
  cmd->add_option("--video-episode", args->video_episode,
                  "which episode --video records, 0 to episodes - 1 (eval.json lists every episode's cost: film the "
                  "costliest)");
  cmd->add_option("--video-steps", args->video_steps, "at most this many steps of it (default: all)");
  cmd->add_option("--out", args->out, "where to write the JSON (default DIR/eval.json, with --sampled DIR/eval_sampled.json)");
  cmd->add_option("overrides", args->overrides, "env.KEY=VALUE or seed=N: evaluate on another configuration");
  cmd->callback([args] { run_eval(*args); });
}

}  // namespace ss::cli
