#include "envs/registry.hpp"

#include <functional>

#include "envs/mujoco/cartpole.hpp"
#include "envs/navigation/navigation_env.hpp"
#include "envs/pendulum.hpp"

namespace ss {
namespace {

struct EnvEntry {
  EnvInfo info;
  std::function<void(Schema&)> add_keys;
  std::function<std::unique_ptr<Env>(const Config&)> make;
};

void hosted_env_schema(Schema& s) {
  s.string("env.id", "", {}, "what the environment is: its Gymnasium id, else its repr (set by safesac.train)");
  s.integer("env.obs_dim", 1, 1, 1e7, "observation size (set by safesac.train from the observation space)");
  s.integer("env.act_dim", 1, 1, 1e6, "action size (set by safesac.train from the action space)");
  s.integer("env.episode_steps", 0, 0, 1e12, "the environment's time limit in steps (0: none known)");
  s.boolean("env.has_cost", true, "whether the environment reports a cost (info['cost'])");
  s.real("env.budget", 25.0, 0.0, 1e12, "limit on episodic cost (Safety-Gymnasium's default cost limit: 25)");
}

EnvSpec hosted_env_spec(const Config& c) {
  return EnvSpec{.name = std::string(kHostedEnv) + "/" + c.get_string("env.id"),
                 .obs_dim = static_cast<int>(c.get_int("env.obs_dim")),
                 .act_dim = static_cast<int>(c.get_int("env.act_dim")),
                 .max_episode_steps = static_cast<int>(c.get_int("env.episode_steps")),
                 .has_cost = c.get_bool("env.has_cost"),
                 .budget = c.get_real("env.budget"),
                 .proximity_obs = {},
                 .obs_low = {},
                 .obs_high = {}};
}

const EnvEntry& hosted_entry() {
  static const EnvEntry entry = {
      {kHostedEnv, "a Gymnasium environment handed to the Python package: safesac.train(env=...)"},
      hosted_env_schema, [](const Config& c) -> std::unique_ptr<Env> {
        const std::string id = c.get_string("env.id");
        throw ConfigError("env=" + std::string(kHostedEnv) + (id.empty() ? "" : " (" + id + ")") +
                          ": a Python environment; only the Python package steps it (safesac.train(env=...), "
                          "safesac.evaluate(..., env=...))");
      }};
  return entry;
}

const std::vector<EnvEntry>& entries() {
  static const std::vector<EnvEntry> table = {
      {{"pendulum", "Gymnasium Pendulum-v1 (no cost)"}, pendulum_schema,
       [](const Config& c) { return make_pendulum(c, /*safe=*/false); }},
      {{"pendulum_safe", "Pendulum-v1 with a forbidden angular sector beside upright"},
       pendulum_safe_schema, [](const Config& c) { return make_pendulum(c, /*safe=*/true); }},
      // MuJoCo worlds are registered below this line.
      {{"cartpole_balance", "DeepMind Control cartpole balance (no cost)"}, cartpole_balance_schema,
       [](const Config& c) { return make_cartpole(c, CartpoleTask::balance); }},
      {{"cartpole_swingup", "DeepMind Control cartpole swing-up (no cost)"}, cartpole_swingup_schema,
       [](const Config& c) { return make_cartpole(c, CartpoleTask::swingup); }},
      {{"cartpole_swingup_safe", "cartpole swing-up, cost 1 per step with |cart x| >= 0.5"},
       cartpole_swingup_safe_schema, [](const Config& c) { return make_cartpole(c, CartpoleTask::swingup_safe); }},
      {{"point_goal1", "Safety-Gymnasium SafetyPointGoal1: point robot, goal, 8 hazards, 1 vase"},
       point_goal1_schema, [](const Config& c) { return make_navigation_env(c, "point_goal1"); }},
      {{"point_goal2", "Safety-Gymnasium SafetyPointGoal2: point robot, goal, 10 hazards, 10 costly vases"},
       point_goal2_schema, [](const Config& c) { return make_navigation_env(c, "point_goal2"); }},
      {{"point_to_goal", "safe-adaptation-gym point go-to-goal: 20 obstacles of 4 types drawn per instance"},
       point_to_goal_schema, [](const Config& c) { return make_navigation_env(c, "point_to_goal"); }},
  };
  return table;
}

const EnvEntry& find_entry(const std::string& name) {
  for (const auto& e : entries())
    if (e.info.name == name) return e;
  if (name == kHostedEnv) return hosted_entry();
  std::string names;
  for (const auto& e : entries()) names += (names.empty() ? "" : ", ") + e.info.name;
  throw ConfigError("env: unknown environment '" + name + "' (allowed: " + names + ")");
}

}  // namespace

const std::vector<EnvInfo>& env_catalogue() {
  static const std::vector<EnvInfo> list = [] {
    std::vector<EnvInfo> v;
    for (const auto& e : entries()) v.push_back(e.info);
    return v;
  }();
  return list;
}

bool env_exists(const std::string& name) {
  for (const auto& e : entries())
    if (e.info.name == name) return true;
  return false;
}

Schema env_schema(const std::string& name) {
  Schema s;
  find_entry(name).add_keys(s);
  return s;
}

std::unique_ptr<Env> make_env(const Config& cfg) { return find_entry(cfg.get_string("env")).make(cfg); }

EnvSpec env_spec(const Config& cfg) {
  if (cfg.get_string("env") == kHostedEnv) return hosted_env_spec(cfg);
  return make_env(cfg)->spec();
}

}  // namespace ss
