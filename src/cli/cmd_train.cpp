// safesac train [--config FILE] [--out DIR] [--overwrite] key=value ...
// safesac train --resume DIR [train.total_steps=N ...]
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "run/resolve.hpp"
#include "run/train_run.hpp"

namespace ss::cli {

namespace {

struct TrainArgs {
  std::string config_file;
  std::string out;
  bool overwrite = false;
  std::string resume;
  std::vector<std::string> overrides;
};

void run_train(const TrainArgs& args) {
  const bool resuming = !args.resume.empty();
  if (resuming && (!args.config_file.empty() || !args.out.empty() || args.overwrite))
    throw ConfigError("--resume DIR continues DIR with its own config.yaml: --config, --out and --overwrite do not apply");
  TrainRunRequest request;
  request.cfg = resuming ? resume_config(args.resume, args.overrides) : resolve_run_config(args.overrides, args.config_file);
  request.dir = resuming ? args.resume : args.out;
  request.overwrite = args.overwrite;
  request.resume = resuming;
  request.stop_signals = {SIGINT, SIGTERM};
  const TrainRunOutcome outcome = train_run(request);
  const TrainResult& result = outcome.result;
  if (result.interrupted) {
    std::fprintf(stderr,
                 "interrupted by signal %d at step %lld; checkpoint written. Continue with: safesac train --resume %s\n",
                 outcome.stop_signal, static_cast<long long>(result.env_steps), outcome.dir.string().c_str());
    throw CLI::RuntimeError(128 + outcome.stop_signal);
  }
  fmt::print("done: eval_return {:.2f}, eval_cost {:.2f}, train_cost_rate {:.4f}, {:.1f} s; "
             "results in {}\n",
             result.eval_return, result.eval_cost, result.train_cost_rate, result.wall_seconds,
             outcome.dir.string());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train an agent; writes config.yaml, metrics and summary.json");
  cmd->add_option("--config", args->config_file, "YAML file of keys applied after the composed defaults");
  cmd->add_option("--out", args->out, "run directory (default runs/<date>-<time>-<algo>-<env>-s<seed>)");
  cmd->add_flag("--overwrite", args->overwrite, "allow writing into a directory that already holds a run");
  cmd->add_option("--resume", args->resume,
                  "continue the run in DIR from its latest checkpoint (only train.total_steps, "
                  "train.checkpoint_every, train.progress may be overridden). SIGINT/SIGTERM write a "
                  "checkpoint and exit with status 128+signal (130, 143)");
  cmd->add_option("overrides", args->overrides, "key=value overrides, e.g. algo=sac env=pendulum seed=1");
  cmd->footer([] { return config_help(); });
  cmd->callback([args] { run_train(*args); });
}

}  // namespace ss::cli
