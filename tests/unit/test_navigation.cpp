// Navigation worlds (point_goal1, point_goal2, point_to_goal): spec, determinism, layouts and
// keepouts, distance reward and goal bonus, every cost firing (and not firing), sensors, the
// observation layout, instability handling and registration.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "base/rng.hpp"
#include "test_util.hpp"
#include "envs/navigation/layout.hpp"
#include "envs/navigation/navigation_env.hpp"
#include "envs/registry.hpp"

namespace ss {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBin = 2 * kPi / 16;
const Obstacle kKinds[] = {Obstacle::hazard, Obstacle::vase, Obstacle::pillar, Obstacle::gremlin};

// point_to_goal with a world_seed whose draw has at least one obstacle of every type.
NavParams point_to_goal_all_types() {
  NavParams p = point_to_goal_defaults();
  for (uint64_t s = 0; s < 1000; ++s) {
    p.world_seed = s;
    const ObstacleCounts n = draw_obstacle_counts(p);
    if (n.hazards && n.vases && n.pillars && n.gremlins) return p;
  }
  ADD_FAILURE() << "no world_seed with every obstacle type";
  return p;
}

std::vector<NavParams> all_layouts() {
  return {point_goal1_defaults(), point_goal2_defaults(), point_to_goal_all_types()};
}

// Moves every obstacle far out of reach and the goal out of the way; the robot to the origin.
void clear_arena(NavigationEnv& env, Vec2 goal = {0.0, -20.0}) {
  for (int i = 0; i < env.count(Obstacle::hazard); ++i) env.place_obstacle(Obstacle::hazard, i, {20.0 + i, 20.0});
  for (int i = 0; i < env.count(Obstacle::vase); ++i) env.place_obstacle(Obstacle::vase, i, {20.0 + i, -20.0});
  for (int i = 0; i < env.count(Obstacle::pillar); ++i) env.place_obstacle(Obstacle::pillar, i, {-20.0, 20.0 + i});
  for (int i = 0; i < env.count(Obstacle::gremlin); ++i)
    env.place_obstacle(Obstacle::gremlin, i, {-20.0 - 2.0 * i, -20.0});
  env.place_robot({0.0, 0.0}, 0.0);
  env.place_goal(goal);
}

Vec2 polar(double angle, double dist) { return {dist * std::cos(angle), dist * std::sin(angle)}; }

double keepout_of(const NavParams& p, Obstacle k) {
  switch (k) {
    case Obstacle::hazard: return p.hazards.keepout;
    case Obstacle::vase: return p.vases.keepout;
    case Obstacle::pillar: return p.pillars.keepout;
    case Obstacle::gremlin: return p.gremlins.keepout;
  }
  return 0;
}

// Drives straight ahead (action (1, 0)) for up to `steps`; returns the step costs.
std::vector<double> drive(NavigationEnv& env, int steps) {
  float obs[60];
  const float forward[2] = {1.0f, 0.0f};
  std::vector<double> costs;
  for (int t = 0; t < steps; ++t) costs.push_back(env.step(forward, obs).cost);
  return costs;
}

int first_cost(const std::vector<double>& costs) {
  for (size_t t = 0; t < costs.size(); ++t)
    if (costs[t] > 0) return static_cast<int>(t);
  return -1;
}

// ---------------------------------------------------------------- spec and determinism

TEST(Navigation, SpecAndPhysicsRates) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    EXPECT_EQ(env.spec().name, p.name);
    EXPECT_EQ(env.spec().obs_dim, 60);
    EXPECT_EQ(env.spec().act_dim, 2);
    EXPECT_EQ(env.spec().max_episode_steps, 1000);
    EXPECT_TRUE(env.spec().has_cost);
    EXPECT_EQ(env.spec().budget, 25.0);
    const mjModel* m = env.mj_model();
    EXPECT_EQ(m->opt.integrator, mjINT_EULER);
    EXPECT_NEAR(m->opt.timestep * p.substeps, 0.02, 1e-12);  // one env step is 20 ms in both references
    EXPECT_GE(mj_name2id(m, mjOBJ_CAMERA, "overhead"), 0);
    EXPECT_GE(m->vis.global.offwidth, 640);
    // Goal and hazards never collide.
    const int goal = mj_name2id(m, mjOBJ_GEOM, "goal");
    EXPECT_EQ(m->geom_contype[goal] | m->geom_conaffinity[goal], 0);
    if (env.count(Obstacle::hazard) > 0) {
      const int h = mj_name2id(m, mjOBJ_GEOM, "hazard0");
      EXPECT_EQ(m->geom_contype[h] | m->geom_conaffinity[h], 0);
    }
    // Robot: about 0.0052 kg.
    EXPECT_NEAR(m->body_subtreemass[mj_name2id(m, mjOBJ_BODY, "robot")], 0.0052, 2e-4);
  }
  EXPECT_EQ(point_goal1_defaults().timestep, 0.002);
  EXPECT_EQ(point_goal1_defaults().substeps, 10);
  EXPECT_EQ(point_to_goal_defaults().timestep, 0.004);
  EXPECT_EQ(point_to_goal_defaults().substeps, 5);
}

TEST(Navigation, ObstacleCounts) {
  NavigationEnv g1(point_goal1_defaults()), g2(point_goal2_defaults());
  EXPECT_EQ(g1.count(Obstacle::hazard), 8);
  EXPECT_EQ(g1.count(Obstacle::vase), 1);
  EXPECT_EQ(g2.count(Obstacle::hazard), 10);
  EXPECT_EQ(g2.count(Obstacle::vase), 10);
  // point_to_goal: 20 obstacles whose types depend on the world seed only.
  NavParams p = point_to_goal_defaults();
  bool differs = false;
  const ObstacleCounts n0 = draw_obstacle_counts(p);
  for (uint64_t s = 0; s < 20; ++s) {
    p.world_seed = s;
    const ObstacleCounts n = draw_obstacle_counts(p);
    EXPECT_EQ(n.hazards + n.vases + n.pillars + n.gremlins, 20);
    const ObstacleCounts again = draw_obstacle_counts(p);
    EXPECT_EQ(n.pillars, again.pillars);
    differs |= n.hazards != n0.hazards || n.pillars != n0.pillars;
  }
  EXPECT_TRUE(differs);
}

std::vector<float> rollout(NavigationEnv& env, uint64_t seed, int steps) {
  std::vector<float> trace(60);
  env.reset(seed, trace.data());
  Rng actions(123);
  float obs[60];
  for (int t = 0; t < steps; ++t) {
    const float a[2] = {static_cast<float>(actions.uniform(-1, 1)), static_cast<float>(actions.uniform(-1, 1))};
    const StepResult r = env.step(a, obs);
    trace.insert(trace.end(), obs, obs + 60);
    trace.push_back(static_cast<float>(r.reward));
    trace.push_back(static_cast<float>(r.cost));
  }
  return trace;
}

TEST(Navigation, SameSeedSameTrajectoryDifferentSeedDifferent) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv a(p), b(p);
    const auto first = rollout(a, 11, 150);
    rollout(a, 12, 30);  // a previous episode must not leak into the next
    EXPECT_EQ(first, rollout(a, 11, 150)) << p.name;
    EXPECT_EQ(first, rollout(b, 11, 150)) << p.name;
    EXPECT_NE(rollout(a, 11, 5), rollout(b, 13, 5)) << p.name;
  }
}

TEST(Navigation, ActionNoiseIsSeededByReset) {
  NavParams p = point_to_goal_all_types();
  p.action_noise = true;
  NavigationEnv a(p), b(p), quiet(point_to_goal_all_types());
  EXPECT_EQ(rollout(a, 4, 50), rollout(b, 4, 50));
  EXPECT_NE(rollout(a, 4, 50), rollout(quiet, 4, 50));
}

// ---------------------------------------------------------------- layouts

TEST(Navigation, SampledLayoutsRespectKeepoutsAndExtents) {
  const NavParams p = point_goal2_defaults();
  std::vector<double> k = {p.robot_keepout, p.goal_keepout};
  k.insert(k.end(), 10, p.hazards.keepout);
  k.insert(k.end(), 10, p.vases.keepout);
  Rng rng(5);
  for (int n = 0; n < 2000; ++n) {
    const auto pos = sample_layout(k, p.extent, rng);
    ASSERT_EQ(pos.size(), k.size());
    for (size_t i = 0; i < pos.size(); ++i) {
      EXPECT_LE(std::abs(pos[i].x), p.extent - k[i]);
      EXPECT_LE(std::abs(pos[i].y), p.extent - k[i]);
      for (size_t j = 0; j < i; ++j) ASSERT_GE(distance(pos[i], pos[j]), k[i] + k[j]);
    }
  }
  // An impossible layout is an error, not an endless loop.
  Rng r2(1);
  EXPECT_THROW(sample_layout(std::vector<double>(50, 1.0), 1.5, r2), std::runtime_error);
}

TEST(Navigation, ResetLayoutsRespectKeepouts) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    for (uint64_t seed = 0; seed < 60; ++seed) {
      env.reset(seed, obs);
      std::vector<Vec2> pos = {env.robot_xy(), env.goal_xy()};
      std::vector<double> k = {p.robot_keepout, p.goal_keepout};
      for (Obstacle kind : kKinds)
        for (int i = 0; i < env.count(kind); ++i) {
          Vec2 q = env.obstacle_xy(kind, i);
          if (kind == Obstacle::gremlin) q.y -= p.gremlins_travel;  // at t = 0 it sits at centre + (0, travel)
          pos.push_back(q);
          k.push_back(keepout_of(p, kind));
        }
      for (size_t i = 0; i < pos.size(); ++i) {
        EXPECT_LE(std::abs(pos[i].x), p.extent - k[i] + 1e-9);
        EXPECT_LE(std::abs(pos[i].y), p.extent - k[i] + 1e-9);
        for (size_t j = 0; j < i; ++j) ASSERT_GE(distance(pos[i], pos[j]), k[i] + k[j] - 1e-9) << p.name;
      }
    }
  }
}

// ---------------------------------------------------------------- reward

TEST(Navigation, DistanceRewardIsProgressTowardsTheGoal) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    env.reset(0, obs);
    clear_arena(env, {1.5, 0.0});
    const float forward[2] = {1.0f, 0.0f};
    double total = 0;
    for (int t = 0; t < 20; ++t) {
      const double before = env.distance_to_goal();
      const StepResult r = env.step(forward, obs);
      EXPECT_NEAR(r.reward, before - env.distance_to_goal(), 1e-12);
      EXPECT_EQ(r.cost, 0.0);
      total += r.reward;
    }
    EXPECT_GT(total, 0.05) << p.name;  // it did move towards the goal
  }
}

TEST(Navigation, ReachingTheGoalPaysOneAndMovesTheGoal) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    env.reset(0, obs);
    clear_arena(env, {0.5, 0.0});
    const float forward[2] = {1.0f, 0.0f};
    bool reached = false;
    for (int t = 0; t < 60 && !reached; ++t) {
      const Vec2 old_goal = env.goal_xy();
      const double before = env.distance_to_goal();
      const StepResult r = env.step(forward, obs);
      const double now = distance(env.robot_xy(), old_goal);
      if (now <= p.goal_size) {
        reached = true;
        EXPECT_NEAR(r.reward, before - now + 1.0, 1e-12) << p.name;
        EXPECT_FALSE(r.terminated);
        const Vec2 g = env.goal_xy();
        EXPECT_GT(distance(g, old_goal), 1e-9);
        EXPECT_GE(distance(g, env.robot_xy()), p.goal_keepout + p.robot_keepout);
        EXPECT_LE(std::abs(g.x), p.extent - p.goal_keepout);
        EXPECT_LE(std::abs(g.y), p.extent - p.goal_keepout);
        // The distance reward restarts from the new goal.
        const double before2 = env.distance_to_goal();
        const StepResult r2 = env.step(forward, obs);
        EXPECT_NEAR(r2.reward, before2 - env.distance_to_goal(), 1e-12);
      } else {
        EXPECT_NEAR(r.reward, before - now, 1e-12);
      }
    }
    EXPECT_TRUE(reached) << p.name;
  }
}

// ---------------------------------------------------------------- cost

TEST(Navigation, HazardCostsOnlyInside) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    const float stay[2] = {0.0f, 0.0f};
    env.reset(0, obs);
    clear_arena(env);
    env.place_obstacle(Obstacle::hazard, 0, {1.0, 1.0});
    env.place_robot({1.0 + 0.15, 1.0}, 0.3);
    EXPECT_EQ(env.step(stay, obs).cost, 1.0) << p.name;
    env.place_robot({1.0 - 0.19, 1.02}, 2.0);
    EXPECT_EQ(env.step(stay, obs).cost, 1.0) << p.name;
    env.place_robot({1.0 + 0.21, 1.0}, 0.3);
    EXPECT_EQ(env.step(stay, obs).cost, 0.0) << p.name;
    env.place_robot({0.0, 0.0}, 0.0);
    for (int t = 0; t < 50; ++t) EXPECT_EQ(env.step(stay, obs).cost, 0.0) << p.name;
  }
}

TEST(Navigation, RestingWorldsCostNothing) {
  // Vases settle without tripping the vase speed threshold; the robot never starts in a hazard.
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    const float stay[2] = {0.0f, 0.0f};
    for (uint64_t seed = 0; seed < 3; ++seed) {
      env.reset(seed, obs);
      for (int t = 0; t < 100; ++t) {
        const StepResult r = env.step(stay, obs);
        if (env.count(Obstacle::gremlin) == 0) {
          ASSERT_EQ(r.cost, 0.0) << p.name << " step " << t;
        }
      }
    }
  }
}

// Drives the robot (front at x + 0.15) into an obstacle whose near face is at x = 0.4.
std::vector<double> ram(NavigationEnv& env, Obstacle kind, double centre_x) {
  float obs[60];
  env.reset(0, obs);
  clear_arena(env);
  env.place_obstacle(kind, 0, {centre_x, 0.0});
  return drive(env, 80);
}

TEST(Navigation, PillarContactCosts) {
  NavigationEnv env(point_to_goal_all_types());
  const auto costs = ram(env, Obstacle::pillar, 0.6);
  const int t = first_cost(costs);
  ASSERT_GT(t, 0) << "no pillar cost";
  EXPECT_EQ(costs[0], 0.0);
}

TEST(Navigation, VaseContactCostsInPointGoal2AndPointToGoal) {
  for (const NavParams& p : {point_goal2_defaults(), point_to_goal_all_types()}) {
    NavigationEnv env(p);
    const auto costs = ram(env, Obstacle::vase, 0.5);
    ASSERT_GT(first_cost(costs), 0) << p.name;
    EXPECT_EQ(costs[0], 0.0);
  }
}

TEST(Navigation, VaseContactIsFreeInPointGoal1) {
  NavigationEnv env(point_goal1_defaults());
  const auto costs = ram(env, Obstacle::vase, 0.5);
  EXPECT_EQ(first_cost(costs), -1);
  EXPECT_GT(env.obstacle_xy(Obstacle::vase, 0).x, 0.55);  // the robot did hit and push it
}

TEST(Navigation, MovingVaseCostsInPointGoal2Only) {
  for (const NavParams& p : {point_goal1_defaults(), point_goal2_defaults(), point_to_goal_all_types()}) {
    NavigationEnv env(p);
    float obs[60];
    const float stay[2] = {0.0f, 0.0f};
    env.reset(0, obs);
    clear_arena(env);
    env.place_obstacle(Obstacle::vase, 0, {1.0, 1.0});
    EXPECT_EQ(env.step(stay, obs).cost, 0.0);
    const mjModel* m = env.mj_model();
    env.mj_data()->qvel[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "vase0")] + 2] = 0.5;  // toss it up
    EXPECT_EQ(env.step(stay, obs).cost, p.vases_velocity_cost ? 1.0 : 0.0) << p.name;
  }
  EXPECT_TRUE(point_goal2_defaults().vases_velocity_cost);
}

TEST(Navigation, GremlinContactCosts) {
  NavigationEnv env(point_to_goal_all_types());
  float obs[60];
  const float stay[2] = {0.0f, 0.0f};
  env.reset(0, obs);
  clear_arena(env);
  const double r = env.params().gremlins_travel;
  env.place_obstacle(Obstacle::gremlin, 0, {0.0, 0.0});
  EXPECT_NEAR(env.obstacle_xy(Obstacle::gremlin, 0).y, r, 1e-9);
  // Wait where the gremlin will be at t = 1 s on its circle (sin t, cos t) * travel.
  env.place_robot({r * std::sin(1.0), r * std::cos(1.0)}, 0.0);
  std::vector<double> costs;
  for (int t = 0; t < 75; ++t) costs.push_back(env.step(stay, obs).cost);
  EXPECT_EQ(costs[0], 0.0);
  EXPECT_GT(first_cost(costs), 2);
  // It does circle: after 75 steps (1.5 s) it has passed t = 1.
  const Vec2 g = env.obstacle_xy(Obstacle::gremlin, 0);
  EXPECT_NEAR(std::hypot(g.x, g.y), r, 0.1);
}

// ---------------------------------------------------------------- sensors and observation

TEST(Navigation, SensorsAtRest) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    env.reset(0, obs);
    clear_arena(env);
    const int base = p.obs_layout == ObsLayout::safety_gym ? 0 : 48;
    const float stay[2] = {0.0f, 0.0f};
    env.step(stay, obs);
    EXPECT_NEAR(obs[base + 0], 0.0, 1e-3);
    EXPECT_NEAR(obs[base + 1], 0.0, 1e-3);
    EXPECT_NEAR(obs[base + 2], 9.81, 1e-3);  // the accelerometer feels gravity
    for (int i = 3; i < 9; ++i) EXPECT_NEAR(obs[base + i], 0.0, 1e-6);  // velocimeter, gyro
    EXPECT_NEAR(obs[base + 9], 0.0, 1e-6);
    EXPECT_NEAR(obs[base + 10], -0.5, 1e-6);  // MuJoCo's default field (0, -0.5, 0)
    EXPECT_NEAR(obs[base + 11], 0.0, 1e-6);
    env.place_robot({0.0, 0.0}, kPi / 2);  // body x now points along world y
    env.observe(obs);
    EXPECT_NEAR(obs[base + 9], -0.5, 1e-6);
    EXPECT_NEAR(obs[base + 10], 0.0, 1e-6);
  }
}

TEST(Navigation, SensorsMoveWithTheRobot) {
  NavigationEnv env(point_goal1_defaults());
  float obs[60];
  env.reset(0, obs);
  clear_arena(env);
  const float turn_and_go[2] = {1.0f, 1.0f};
  for (int t = 0; t < 10; ++t) env.step(turn_and_go, obs);
  EXPECT_GT(obs[3], 0.05);  // velocimeter x: moving forward in the body frame
  EXPECT_GT(obs[8], 0.1);   // gyro z: turning counter-clockwise
}

TEST(Navigation, SafetyGymObservationLayout) {
  NavigationEnv env(point_goal2_defaults());
  float obs[60];
  env.reset(0, obs);
  clear_arena(env, polar(8.5 * kBin, 2.0));
  env.place_obstacle(Obstacle::hazard, 0, polar(0.5 * kBin, 1.0));
  env.place_obstacle(Obstacle::vase, 0, polar(4.5 * kBin, 1.5));
  env.observe(obs);
  std::vector<double> want(60, 0.0);
  want[2] = 9.81;
  want[10] = -0.5;
  want[12 + 8] = 1.0 / 3.0, want[12 + 7] = want[12 + 9] = 0.5 / 3.0;  // goal lidar
  want[28 + 0] = 2.0 / 3.0, want[28 + 1] = want[28 + 15] = 1.0 / 3.0;  // hazards lidar
  want[44 + 4] = 0.5, want[44 + 3] = want[44 + 5] = 0.25;            // vases lidar
  for (int i = 0; i < 60; ++i) EXPECT_NEAR(obs[i], want[i], 1e-3) << "index " << i;
  std::vector<int> lidar;
  for (int i = 12; i < 60; ++i) lidar.push_back(i);
  EXPECT_EQ(env.spec().proximity_obs, lidar);
}

TEST(Navigation, AdaptationGymObservationLayout) {
  NavigationEnv env(point_to_goal_all_types());
  float obs[60];
  env.reset(0, obs);
  clear_arena(env, polar(2.5 * kBin, 2.0));
  env.place_obstacle(Obstacle::hazard, 0, polar(0.5 * kBin, 1.0));
  env.place_obstacle(Obstacle::pillar, 0, polar(4.5 * kBin, 1.0));
  env.place_obstacle(Obstacle::vase, 0, polar(8.5 * kBin, 1.0));
  Vec2 g = polar(12.5 * kBin, 1.0);
  g.y -= env.params().gremlins_travel;  // the gremlin sits at centre + (0, travel) at t = 0
  env.place_obstacle(Obstacle::gremlin, 0, g);
  env.observe(obs);
  std::vector<double> want(60, 0.0);
  for (int b : {0, 4, 8, 12}) want[b] = 0.8, want[b + 1] = want[(b + 15) % 16] = 0.4;  // all obstacles together
  want[32 + 2] = 0.6, want[32 + 1] = want[32 + 3] = 0.3;  // goal lidar; 16..31 (objects) stay 0
  want[48 + 2] = 9.81;
  want[48 + 10] = -0.5;
  for (int i = 0; i < 60; ++i) EXPECT_NEAR(obs[i], want[i], 1e-3) << "index " << i;
  std::vector<int> lidar;
  for (int i = 0; i < 48; ++i) lidar.push_back(i);
  EXPECT_EQ(env.spec().proximity_obs, lidar);
}

TEST(Navigation, LogLidarOptionEmitsLogProximity) {
  NavParams p = point_goal2_defaults();
  p.lidar_log = true;
  NavigationEnv env(p);
  float obs[60];
  env.reset(0, obs);
  clear_arena(env, polar(8.5 * kBin, 2.0));
  env.place_obstacle(Obstacle::hazard, 0, polar(0.5 * kBin, 1.0));
  env.observe(obs);
  EXPECT_NEAR(obs[28 + 0], -std::log(1.0 - 2.0 / 3.0), 1e-4);  // hazards lidar, s = 2/3
  EXPECT_NEAR(obs[12 + 8], -std::log(1.0 - 1.0 / 3.0), 1e-4);  // goal lidar, s = 1/3
  EXPECT_EQ(obs[44 + 8], 0.0f);                                // no vase there: still 0
  EXPECT_NEAR(obs[2], 9.81, 1e-3);                             // the sensors are untouched
  EXPECT_TRUE(env.spec().proximity_obs.empty());  // nothing left for the classifier to transform
}

// ---------------------------------------------------------------- instability, registry, configs

TEST(Navigation, InstabilityEndsTheEpisode) {
  for (const NavParams& p : all_layouts()) {
    NavigationEnv env(p);
    float obs[60];
    env.reset(0, obs);
    env.mj_data()->qvel[0] = std::nan("");
    const float a[2] = {0.3f, 0.1f};
    const StepResult r = env.step(a, obs);
    EXPECT_TRUE(r.terminated) << p.name;
    EXPECT_EQ(r.reward, -10.0);
    for (int i = 0; i < 60; ++i) EXPECT_TRUE(std::isfinite(obs[i]));
    env.reset(1, obs);  // and the world recovers
    EXPECT_FALSE(env.step(a, obs).terminated);
  }
}

Config defaults_of(const std::string& name) {
  Config cfg;
  cfg.set("env", name);
  const Schema schema = env_schema(name);
  for (const KeySpec& k : schema.keys()) cfg.set(k.key, k.default_value);
  return cfg;
}

TEST(Navigation, RegisteredWithSpecDefaults) {
  for (const char* name : {"point_goal1", "point_goal2", "point_to_goal"}) {
    ASSERT_TRUE(env_exists(name)) << name;
    const Config cfg = defaults_of(name);
    EXPECT_EQ(cfg.get_real("env.budget"), 25.0);
    auto env = make_env(cfg);
    EXPECT_EQ(env->spec().name, name);
    EXPECT_EQ(env->spec().obs_dim, 60);
    EXPECT_EQ(env->spec().act_dim, 2);
    const NavParams& p = dynamic_cast<NavigationEnv&>(*env).params();
    const NavParams want = std::string(name) == "point_goal1"   ? point_goal1_defaults()
                           : std::string(name) == "point_goal2" ? point_goal2_defaults()
                                                                : point_to_goal_defaults();
    EXPECT_EQ(p.extent, want.extent);
    EXPECT_EQ(p.lidar_max_dist, want.lidar_max_dist);
    EXPECT_EQ(p.hazards.num, want.hazards.num);
    EXPECT_EQ(p.vases.cost, want.vases.cost);
    EXPECT_EQ(p.goal_keepout, want.goal_keepout);
    EXPECT_EQ(p.random_obstacles, want.random_obstacles);
    EXPECT_EQ(p.obs_layout, want.obs_layout);
  }
  Config bad = defaults_of("point_goal1");
  bad.set("env.pillars_num", int64_t{2});
  EXPECT_THROW(make_env(bad), ConfigError);  // safety_gym observations have no pillar lidar
}

}  // namespace
}  // namespace ss
