#include "run/summary.hpp"

#include "algos/multiplier.hpp"
#include "run/json_fields.hpp"

namespace ss {

RunSummary RunSummary::of(const Config& cfg, const EnvSpec& spec, const TrainResult& result) {
  RunSummary s;
  s.id = RunId::of(cfg);
  s.env_steps = result.env_steps;
  s.wall_seconds = result.wall_seconds;
  s.eval_return = result.eval_return;
  s.eval_cost = result.eval_cost;
  s.train_cost_rate = result.train_cost_rate;
  s.train_episodes = result.train_episodes;
  s.budget = held_budget(cfg, spec.budget);
  s.metrics_rows = result.metrics_rows;
  return s;
}

nlohmann::json RunSummary::to_json() const {
  nlohmann::json j = {{"env_steps", env_steps},
                      {"wall_seconds", wall_seconds},
                      {"eval_return", eval_return},
                      {"eval_cost", eval_cost},
                      {"train_cost_rate", train_cost_rate},
                      {"train_episodes", train_episodes},
                      {"budget", budget}};
  if (metrics_rows >= 0) j["metrics_rows"] = metrics_rows;
  id.write(j);
  return j;
}

RunSummary RunSummary::from_json(const nlohmann::json& j) {
  const JsonFields f(j, "summary.json");
  RunSummary s;
  s.id = RunId::read(f);
  s.env_steps = static_cast<int64_t>(f.number("env_steps"));
  s.wall_seconds = f.number_or_nan("wall_seconds");
  s.eval_return = f.number_or_nan("eval_return");
  s.eval_cost = f.number_or_nan("eval_cost");
  s.train_cost_rate = f.number_or_nan("train_cost_rate");
  if (f.has("train_episodes")) s.train_episodes = f.integer("train_episodes");
  s.budget = f.number_or_nan("budget");
  if (f.has("metrics_rows")) s.metrics_rows = f.integer("metrics_rows");
  return s;
}

}  // namespace ss
