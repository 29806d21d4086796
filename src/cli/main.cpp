// safesac: command-line entry point. Only parses arguments and dispatches to the subcommands.
#include <cstdio>
#include <exception>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"safesac: Safe Soft Actor-Critic and baselines, in C++"};
  app.require_subcommand(1);
  ss::cli::add_train_command(app);
  ss::cli::add_envs_command(app);
  ss::cli::add_render_command(app);
  ss::cli::add_classifier_study_command(app);
  ss::cli::add_sweep_command(app);
  ss::cli::add_report_command(app);
  ss::cli::add_bench_command(app);
  ss::cli::add_eval_command(app);
  ss::cli::add_export_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
