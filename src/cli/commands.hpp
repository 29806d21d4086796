#pragma once
// Each subcommand lives in its own file and registers itself on the top-level CLI::App.
#include <CLI/CLI.hpp>

namespace ss::cli {

void add_train_command(CLI::App& app);
void add_envs_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_classifier_study_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace ss::cli
