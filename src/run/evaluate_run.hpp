#pragma once
// Evaluating a run's policy (mean action) over N episodes, optionally on a changed environment
// configuration, into DIR/eval.json: the one path behind `safesac eval` and safesac.evaluate().
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rl/evaluation.hpp"

namespace ss {

struct EvalRunRequest {
  std::filesystem::path run;
  int episodes = 10;
  std::filesystem::path video;          // also record one episode as an MP4 ("": none)
  int video_steps = 0;                  // at most this many of its steps (0: all)
  int video_episode = 0;                // which episode (0 .. episodes - 1): e.g. the costliest of a first eval
  std::filesystem::path checkpoint;     // "": the latest checkpoint, else agent.bin
  std::filesystem::path out;            // "": DIR/eval.json (DIR/eval_sampled.json for sampled actions)
  EvalActions actions = EvalActions::mean;
  std::vector<std::string> overrides;   // env.KEY=VALUE and seed=N only
  EnvFactory make_env;                  // empty: the registry's make_env of the run's config
};

// Writes the report and returns it (return_mean, cost_mean, episode_returns, ...; "out": where it
// went). Throws ConfigError for a bad override or episode count, std::runtime_error naming the file
// for a run that cannot be read or a video that cannot be written.
nlohmann::json evaluate_run(const EvalRunRequest& request);

}  // namespace ss
