// safesac envs: the environment catalogue with observation/action sizes, episode length and cost.
#include <cstdio>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "envs/registry.hpp"
#include "run/resolve.hpp"

namespace ss::cli {

void add_envs_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("envs", "List every environment");
  cmd->callback([] {
    fmt::print("{:<24} {:>4} {:>4} {:>8} {:>5} {:>7}  {}\n", "name", "obs", "act", "episode",
               "cost", "budget", "description");
    for (const auto& info : env_catalogue()) {
      const Config cfg = resolve_run_config({"env=" + info.name}, "");
      const auto env = make_env(cfg);
      const EnvSpec& s = env->spec();
      fmt::print("{:<24} {:>4} {:>4} {:>8} {:>5} {:>7}  {}\n", s.name, s.obs_dim, s.act_dim,
                 s.max_episode_steps, s.has_cost ? "yes" : "no",
                 s.has_cost ? fmt::format("{:g}", s.budget) : std::string("-"),
                 info.description);
    }
  });
}

}  // namespace ss::cli
