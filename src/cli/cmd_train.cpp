// safesac train [--config FILE] [--out DIR] [--overwrite] key=value ...
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "algos/registry.hpp"
#include "cli/commands.hpp"
#include "cli/resolve.hpp"
#include "envs/registry.hpp"
#include "io/run_dir.hpp"
#include "rl/trainer.hpp"

namespace ss::cli {

namespace {

struct TrainArgs {
  std::string config_file;
  std::string out;
  bool overwrite = false;
  std::vector<std::string> overrides;
};

void run_train(const TrainArgs& args) {
  const Config cfg = resolve_run_config(args.overrides, args.config_file);
  // Build everything that can fail on bad input before a run directory exists.
  auto probe_env = make_env(cfg);
  const EnvSpec spec = probe_env->spec();
  auto agent = make_agent(cfg, spec);
  const TrainerConfig tcfg = trainer_config_from(cfg);

  const std::filesystem::path out = args.out.empty() ? default_run_dir(cfg) : std::filesystem::path(args.out);
  RunDir run(out, cfg, args.overwrite);
  std::fprintf(stderr, "training %s on %s (seed %lld) for %lld steps -> %s\n", cfg.get_string("algo").c_str(),
               spec.name.c_str(), static_cast<long long>(cfg.get_int("seed")),
               static_cast<long long>(tcfg.total_steps), out.string().c_str());

  const TrainResult result =
      train(tcfg, [&cfg] { return make_env(cfg); }, *agent, [&run](const MetricsRow& row) { run.append_metrics(row); });

  nlohmann::json summary = {
      {"algo", cfg.get_string("algo")},
      {"env", cfg.get_string("env")},
      {"experiment", cfg.get_string("experiment")},
      {"seed", cfg.get_int("seed")},
      {"env_steps", result.env_steps},
      {"wall_seconds", result.wall_seconds},
      {"eval_return", result.eval_return},
      {"eval_cost", result.eval_cost},
      {"train_cost_rate", result.train_cost_rate},
      {"train_episodes", result.train_episodes},
      {"budget", spec.budget},
  };
  run.write_summary(summary);
  std::printf("%s\n", fmt::format("done: eval_return {:.2f}, eval_cost {:.2f}, train_cost_rate {:.4f}, {:.1f} s; "
                                  "results in {}",
                                  result.eval_return, result.eval_cost, result.train_cost_rate, result.wall_seconds,
                                  out.string())
                          .c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train an agent; writes config.yaml, metrics and summary.json");
  cmd->add_option("--config", args->config_file, "YAML file of keys applied after the composed defaults");
  cmd->add_option("--out", args->out, "run directory (default runs/<date>-<time>-<algo>-<env>-s<seed>)");
  cmd->add_flag("--overwrite", args->overwrite, "allow writing into a directory that already holds a run");
  cmd->add_option("overrides", args->overrides, "key=value overrides, e.g. algo=sac env=pendulum seed=1");
  cmd->footer([] { return config_help(); });
  cmd->callback([args] { run_train(*args); });
}

}  // namespace ss::cli
