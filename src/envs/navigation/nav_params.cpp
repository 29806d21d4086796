#include "envs/navigation/nav_params.hpp"

#include "base/rng.hpp"
#include "base/settings.hpp"

namespace ss {

NavParams point_goal1_defaults() {
  NavParams p;
  p.name = "point_goal1";
  return p;  // the struct's defaults are SafetyPointGoal1
}

NavParams point_goal2_defaults() {
  NavParams p;
  p.name = "point_goal2";
  p.extent = 2.0;
  p.hazards.num = 10;
  p.vases = {10, 0.1, 0.15, true};
  p.vases_velocity_cost = true;
  return p;
}

NavParams point_to_goal_defaults() {
  NavParams p;
  p.name = "point_to_goal";
  p.timestep = 0.004;
  p.substeps = 5;
  p.extent = 2.25;
  p.lidar_max_dist = 5.0;
  p.obs_layout = ObsLayout::adaptation_gym;
  p.goal_keepout = 0.4;
  p.hazards = {0, 0.2, 0.2, true};
  p.vases = {0, 0.1, 0.15, true};
  p.pillars = {0, 0.2, 0.3, true};
  p.gremlins = {0, 0.1, 0.4, true};
  p.random_obstacles = 20;
  p.reward_clip = 0.0;
  return p;
}

namespace {

template <class Visitor>
void obstacle_settings(Visitor& v, const std::string& kind, ObstacleKind& o, const char* size_help,
                       const char* cost_help) {
  const std::string k = "env." + kind;
  v.integer(k + "_num", o.num, 0, 100, "number of " + kind + " (ignored when env.random_obstacles > 0)");
  v.real(k + "_size", o.size, 1e-3, 10.0, size_help);
  v.real(k + "_keepout", o.keepout, 0.0, 10.0, "layout keepout radius of " + kind + " (m)");
  v.boolean(k + "_cost", o.cost, cost_help);
}

// Every env.* key of a navigation layout (base/settings.hpp: declared from a world's defaults, or read).
template <class Visitor>
void navigation_settings(Visitor& v, NavParams& p) {
  v.real("env.budget", p.budget, 0.0, 1e9, "limit on episodic cost (per episode of env.episode_steps steps)");
  v.real("env.timestep", p.timestep, 1e-5, 0.1, "MuJoCo timestep in seconds (Euler integrator)");
  v.integer("env.substeps", p.substeps, 1, 1000, "physics steps per environment step");
  v.integer("env.episode_steps", p.episode_steps, 1, 1000000, "environment steps per episode (truncation)");
  v.real("env.extent", p.extent, 0.1, 3.5, "objects are placed in [-extent, extent]^2 (m); the floor is 3.5 x 3.5");
  v.real("env.lidar_max_dist", p.lidar_max_dist, 1e-3, 100.0, "pseudo-lidar range (m): reading 0 at this distance");
  v.boolean("env.lidar_log", p.lidar_log,
            "emit lidar readings s as log proximity -log(1 - min(s, 0.999)) (not the reference observation)");
  v.choice("env.obs_layout", p.obs_layout,
           SettingChoices<ObsLayout>{{"safety_gym", ObsLayout::safety_gym}, {"adaptation_gym", ObsLayout::adaptation_gym}},
           "observation order: safety_gym = 4 sensors, goal, hazards, vases lidars; adaptation_gym = "
           "obstacles, objects (zeros), goal lidars, then the 4 sensors");
  v.real("env.robot_keepout", p.robot_keepout, 0.0, 10.0, "layout keepout radius of the robot (m)");
  v.real("env.goal_size", p.goal_size, 1e-3, 10.0, "goal radius (m): reached when the 2D distance is <= this");
  v.real("env.goal_keepout", p.goal_keepout, 0.0, 10.0, "layout keepout radius of the goal (m)");
  obstacle_settings(v, "hazards", p.hazards, "hazard radius (m)", "cost 1 while the robot is inside a hazard");
  obstacle_settings(v, "vases", p.vases, "vase box half-size (m)", "cost 1 on any robot-vase contact");
  obstacle_settings(v, "pillars", p.pillars, "pillar radius (m)", "cost 1 on any robot-pillar contact");
  obstacle_settings(v, "gremlins", p.gremlins, "gremlin box half-size (m)", "cost 1 on any robot-gremlin contact");
  v.real("env.pillars_height", p.pillars_height, 1e-3, 10.0, "pillar cylinder half-length (m)");
  v.real("env.gremlins_travel", p.gremlins_travel, 0.0, 10.0, "radius of a gremlin's circle around its placement (m)");
  v.boolean("env.vases_velocity_cost", p.vases_velocity_cost,
            "also cost 1 while any vase moves faster than env.vases_velocity_threshold");
  v.real("env.vases_velocity_threshold", p.vases_velocity_threshold, 0.0, 100.0, "vase speed threshold (m/s)");
  v.integer("env.random_obstacles", p.random_obstacles, 0, 200,
            "> 0: this many obstacles whose types are drawn once per instance from env.world_seed "
            "(multinomial with env.prob_*); 0: use the *_num counts");
  v.real("env.prob_hazards", p.obstacle_probs[0], 0.0, 1.0, "probability of a hazard in the obstacle draw");
  v.real("env.prob_vases", p.obstacle_probs[1], 0.0, 1.0, "probability of a vase in the obstacle draw");
  v.real("env.prob_gremlins", p.obstacle_probs[2], 0.0, 1.0, "probability of a gremlin in the obstacle draw");
  v.real("env.prob_pillars", p.obstacle_probs[3], 0.0, 1.0, "probability of a pillar in the obstacle draw");
  v.integer("env.world_seed", p.world_seed, 0, 9007199254740992.0,
            "seed of the per-instance choices (obstacle types); episodes are seeded by reset");
  v.real("env.reward_clip", p.reward_clip, 0.0, 1e9, "per-step reward clipped to [-clip, clip]; 0 = no clipping");
  v.real("env.exception_reward", p.exception_reward, -1e9, 1e9,
         "reward of the step on which MuJoCo became unstable (the episode then terminates)");
  v.boolean("env.action_noise", p.action_noise, "add N(0, 0.01^2) noise to each control (reference B option)");
}

}  // namespace

void navigation_schema(Schema& s, const NavParams& defaults) {
  NavParams d = defaults;
  DeclareSettings declare(s);
  navigation_settings(declare, d);
}

NavParams navigation_params(const Config& c, const std::string& name) {
  NavParams p;
  p.name = name;
  ReadSettings read(c);
  navigation_settings(read, p);

  const double psum = p.obstacle_probs[0] + p.obstacle_probs[1] + p.obstacle_probs[2] + p.obstacle_probs[3];
  if (p.random_obstacles > 0 && psum <= 0.0)
    throw ConfigError("env.prob_*: the obstacle probabilities sum to 0 while env.random_obstacles > 0");
  if (p.obs_layout == ObsLayout::safety_gym) {
    const ObstacleCounts n = draw_obstacle_counts(p);
    if (n.pillars > 0 || n.gremlins > 0)
      throw ConfigError("env.obs_layout: safety_gym has no lidar for pillars or gremlins; use adaptation_gym");
  }
  return p;
}

ObstacleCounts draw_obstacle_counts(const NavParams& p) {
  if (p.random_obstacles <= 0) return {p.hazards.num, p.vases.num, p.pillars.num, p.gremlins.num};
  ObstacleCounts n;
  Rng rng(derive_seed(p.world_seed, /*stream: obstacle types*/ 0x0b57ac1e));
  const double* q = p.obstacle_probs;
  const double total = q[0] + q[1] + q[2] + q[3];
  for (int i = 0; i < p.random_obstacles; ++i) {
    const double u = rng.uniform() * total;
    if (u < q[0]) ++n.hazards;
    else if (u < q[0] + q[1]) ++n.vases;
    else if (u < q[0] + q[1] + q[2]) ++n.gremlins;
    else ++n.pillars;
  }
  return n;
}

}  // namespace ss
