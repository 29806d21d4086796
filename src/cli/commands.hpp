#pragma once
// Each subcommand lives in its own file and registers itself on the top-level CLI::App.
#include <CLI/CLI.hpp>

namespace ss::cli {

void add_train_command(CLI::App& app);
void add_envs_command(CLI::App& app);

}  // namespace ss::cli
