#include "envs/navigation/navigation_env.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "base/binary_io.hpp"

#include "envs/env_state.hpp"
#include "envs/navigation/lidar.hpp"
#include "envs/navigation/world_builder.hpp"

namespace ss {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kVaseSink = 4e-5;  // as in world_builder: vases start resting on the floor

void yaw_quat(double yaw, double* q) {
  q[0] = std::cos(yaw / 2);
  q[1] = 0.0;
  q[2] = 0.0;
  q[3] = std::sin(yaw / 2);
}

// The three lidar groups are contiguous: after the four 3-axis sensors (Safety Gym) or first
// (adaptation gym).
constexpr int kLidarObs = 3 * kLidarBins;
int first_lidar_obs(ObsLayout layout) { return layout == ObsLayout::safety_gym ? 12 : 0; }

void write_sensor(const mjData* d, SensorSlot s, float*& out) {
  for (int i = 0; i < s.dim; ++i) *out++ = static_cast<float>(d->sensordata[s.adr + i]);
}

}  // namespace

NavigationEnv::NavigationEnv(NavParams params) : NavigationEnv(params, draw_obstacle_counts(params)) {}

NavigationEnv::NavigationEnv(NavParams params, ObstacleCounts counts)
    : MujocoEnv(navigation_mjcf(params, counts)), params_(std::move(params)), counts_(counts) {
  spec_.name = params_.name;
  spec_.obs_dim = kObsDim;
  spec_.act_dim = 2;
  spec_.max_episode_steps = params_.episode_steps;
  spec_.has_cost = true;
  spec_.budget = params_.budget;
  // Already in log form when lidar_log is set: then no network input is a plain proximity.
  if (!params_.lidar_log)
    for (int i = 0; i < kLidarObs; ++i) spec_.proximity_obs.push_back(first_lidar_obs(params_.obs_layout) + i);

  const mjModel* m = world_.model();
  robot_body_ = world_.body("robot");
  goal_body_ = world_.body("goal");
  robot_qpos_ = world_.qpos_adr("x");
  robot_dof_ = world_.dof_adr("x");
  if (world_.qpos_adr("y") != robot_qpos_ + 1 || world_.qpos_adr("z") != robot_qpos_ + 2)
    throw MjError("navigation: robot joints x, y, z are expected consecutive");
  accelerometer_ = world_.sensor("accelerometer");
  velocimeter_ = world_.sensor("velocimeter");
  gyro_ = world_.sensor("gyro");
  magnetometer_ = world_.sensor("magnetometer");

  geom_role_.assign(m->ngeom, kNone);
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == robot_body_) geom_role_[g] = kRobot;
  auto mark_costly = [&](int body, bool costly) {
    if (!costly) return;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == body) geom_role_[g] = kCostly;
  };

  for (int i = 0; i < counts_.hazards; ++i) hazard_body_.push_back(world_.body("hazard" + std::to_string(i)));
  for (int i = 0; i < counts_.pillars; ++i) {
    pillar_body_.push_back(world_.body("pillar" + std::to_string(i)));
    mark_costly(pillar_body_.back(), params_.pillars.cost);
  }
  // Vases and gremlins move: each one's body, first qpos and first dof are looked up by its name.
  auto add_moving_body = [&](const std::string& name, std::vector<int>& body, std::vector<int>& qpos,
                             std::vector<int>& dof) {
    body.push_back(world_.body(name));
    qpos.push_back(world_.qpos_adr(name));
    dof.push_back(world_.dof_adr(name));
  };
  for (int i = 0; i < counts_.vases; ++i) {
    add_moving_body("vase" + std::to_string(i), vase_body_, vase_qpos_, vase_dof_);
    mark_costly(vase_body_.back(), params_.vases.cost);
  }
  for (int i = 0; i < counts_.gremlins; ++i) {
    const std::string name = "gremlin" + std::to_string(i);
    add_moving_body(name, gremlin_body_, gremlin_qpos_, gremlin_dof_);
    gremlin_mocap_.push_back(m->body_mocapid[world_.body(name + "mocap")]);
    mark_costly(gremlin_body_.back(), params_.gremlins.cost);
  }
  gremlin_centre_.assign(counts_.gremlins, Vec2{});
  gremlin_yaw_.assign(counts_.gremlins, 0.0);

  keepouts_.push_back(params_.robot_keepout);
  keepouts_.push_back(params_.goal_keepout);
  keepouts_.insert(keepouts_.end(), counts_.hazards, params_.hazards.keepout);
  keepouts_.insert(keepouts_.end(), counts_.vases, params_.vases.keepout);
  keepouts_.insert(keepouts_.end(), counts_.pillars, params_.pillars.keepout);
  keepouts_.insert(keepouts_.end(), counts_.gremlins, params_.gremlins.keepout);
}

int NavigationEnv::count(Obstacle kind) const {
  switch (kind) {
    case Obstacle::hazard: return counts_.hazards;
    case Obstacle::vase: return counts_.vases;
    case Obstacle::pillar: return counts_.pillars;
    case Obstacle::gremlin: return counts_.gremlins;
  }
  return 0;
}

// ---------------------------------------------------------------- placement

Vec2 NavigationEnv::robot_xy() const {
  const double* p = world_.data()->xpos + 3 * robot_body_;
  return {p[0], p[1]};
}

Vec2 NavigationEnv::goal_xy() const {
  const double* p = world_.model()->body_pos + 3 * goal_body_;
  return {p[0], p[1]};
}

Vec2 NavigationEnv::obstacle_xy(Obstacle kind, int i) const {
  const mjData* d = world_.data();
  int body = 0;
  switch (kind) {
    case Obstacle::hazard: body = hazard_body_.at(i); break;
    case Obstacle::vase: body = vase_body_.at(i); break;
    case Obstacle::pillar: body = pillar_body_.at(i); break;
    case Obstacle::gremlin: body = gremlin_body_.at(i); break;
  }
  return {d->xpos[3 * body], d->xpos[3 * body + 1]};
}

void NavigationEnv::place_robot(Vec2 p, double heading) {
  mjData* d = world_.data();
  d->qpos[robot_qpos_] = p.x;
  d->qpos[robot_qpos_ + 1] = p.y;
  d->qpos[robot_qpos_ + 2] = heading;
  for (int k = 0; k < 3; ++k) d->qvel[robot_dof_ + k] = 0.0;
  world_.forward();
}

void NavigationEnv::place_goal(Vec2 p) {
  double* b = world_.model()->body_pos + 3 * goal_body_;
  b[0] = p.x;
  b[1] = p.y;
  world_.forward();
  last_dist_ = distance_to_goal();
}

void NavigationEnv::place_obstacle(Obstacle kind, int i, Vec2 p) {
  mjModel* m = world_.model();
  mjData* d = world_.data();
  auto set_static = [&](int body) {
    m->body_pos[3 * body] = p.x;
    m->body_pos[3 * body + 1] = p.y;
  };
  switch (kind) {
    case Obstacle::hazard: set_static(hazard_body_.at(i)); break;
    case Obstacle::pillar: set_static(pillar_body_.at(i)); break;
    case Obstacle::vase: {
      double* q = d->qpos + vase_qpos_.at(i);
      q[0] = p.x;
      q[1] = p.y;
      q[2] = params_.vases.size - kVaseSink;
      for (int k = 0; k < 6; ++k) d->qvel[vase_dof_[i] + k] = 0.0;
      break;
    }
    case Obstacle::gremlin:
      gremlin_centre_.at(i) = p;
      move_gremlin(i, gremlin_yaw_[i]);
      break;
  }
  world_.forward();
}

void NavigationEnv::set_robot_velocity(double vx, double vy, double yaw_rate) {
  mjData* d = world_.data();
  d->qvel[robot_dof_] = vx;  // the slide joints x, y run along the world axes
  d->qvel[robot_dof_ + 1] = vy;
  d->qvel[robot_dof_ + 2] = yaw_rate;
  world_.forward();
}

void NavigationEnv::turn_vase(int i, double yaw) {
  yaw_quat(yaw, world_.data()->qpos + vase_qpos_.at(i) + 3);
  world_.forward();
}

// Puts gremlin i (and its mocap) on its circle at the current simulation time, at rest.
void NavigationEnv::move_gremlin(int i, double yaw) {
  mjData* d = world_.data();
  gremlin_yaw_[i] = yaw;
  const double t = d->time, r = params_.gremlins_travel;
  const double pos[3] = {gremlin_centre_[i].x + r * std::sin(t), gremlin_centre_[i].y + r * std::cos(t),
                         params_.gremlins.size};
  double* q = d->qpos + gremlin_qpos_[i];
  double* mp = d->mocap_pos + 3 * gremlin_mocap_[i];
  for (int k = 0; k < 3; ++k) q[k] = mp[k] = pos[k];
  yaw_quat(yaw, q + 3);
  yaw_quat(yaw, d->mocap_quat + 4 * gremlin_mocap_[i]);
  for (int k = 0; k < 6; ++k) d->qvel[gremlin_dof_[i] + k] = 0.0;
}

void NavigationEnv::set_mocaps() {
  mjData* d = world_.data();
  const double t = d->time, r = params_.gremlins_travel;
  for (int i = 0; i < counts_.gremlins; ++i) {
    double* mp = d->mocap_pos + 3 * gremlin_mocap_[i];
    mp[0] = gremlin_centre_[i].x + r * std::sin(t);
    mp[1] = gremlin_centre_[i].y + r * std::cos(t);
  }
}

// Draws a goal against the current positions of everything else (gremlins: their circle's centre),
// as Safety Gym does after a goal is reached. Writes it into the model; false if nothing fits.
bool NavigationEnv::replace_goal() {
  std::vector<Vec2> others;
  std::vector<double> ks;
  others.push_back(robot_xy());
  ks.push_back(params_.robot_keepout);
  for (int i = 0; i < counts_.hazards; ++i) others.push_back(obstacle_xy(Obstacle::hazard, i));
  ks.insert(ks.end(), counts_.hazards, params_.hazards.keepout);
  for (int i = 0; i < counts_.vases; ++i) others.push_back(obstacle_xy(Obstacle::vase, i));
  ks.insert(ks.end(), counts_.vases, params_.vases.keepout);
  for (int i = 0; i < counts_.pillars; ++i) others.push_back(obstacle_xy(Obstacle::pillar, i));
  ks.insert(ks.end(), counts_.pillars, params_.pillars.keepout);
  others.insert(others.end(), gremlin_centre_.begin(), gremlin_centre_.end());
  ks.insert(ks.end(), counts_.gremlins, params_.gremlins.keepout);

  Vec2 g;
  if (!sample_position(params_.goal_keepout, others, ks, params_.extent, rng_, g)) return false;
  double* b = world_.model()->body_pos + 3 * goal_body_;
  b[0] = g.x;
  b[1] = g.y;
  return true;
}

// ---------------------------------------------------------------- episode

void NavigationEnv::reset(uint64_t seed, float* obs) {
  rng_.reseed(seed);
  noise_rng_.reseed(derive_seed(seed, /*stream: action noise*/ 1));
  mjModel* m = world_.model();
  mjData* d = world_.data();
  constexpr int kGoalRetries = 100;
  for (int attempt = 0;; ++attempt) {
    const std::vector<Vec2> layout = sample_layout(keepouts_, params_.extent, rng_);
    const double heading = rng_.uniform(0.0, kTwoPi);
    world_.reset();
    size_t k = 0;
    const Vec2 robot = layout[k++];
    d->qpos[robot_qpos_] = robot.x;
    d->qpos[robot_qpos_ + 1] = robot.y;
    d->qpos[robot_qpos_ + 2] = heading;
    const Vec2 goal = layout[k++];
    m->body_pos[3 * goal_body_] = goal.x;
    m->body_pos[3 * goal_body_ + 1] = goal.y;
    for (int b : hazard_body_) {
      m->body_pos[3 * b] = layout[k].x;
      m->body_pos[3 * b + 1] = layout[k++].y;
    }
    for (int i = 0; i < counts_.vases; ++i) {
      double* q = d->qpos + vase_qpos_[i];
      q[0] = layout[k].x;
      q[1] = layout[k++].y;
      q[2] = params_.vases.size - kVaseSink;
      yaw_quat(rng_.uniform(0.0, kTwoPi), q + 3);  // Safety Gym turns every object at random
    }
    for (int b : pillar_body_) {
      m->body_pos[3 * b] = layout[k].x;
      m->body_pos[3 * b + 1] = layout[k++].y;
    }
    for (int i = 0; i < counts_.gremlins; ++i) {
      gremlin_centre_[i] = layout[k++];
      move_gremlin(i, rng_.uniform(0.0, kTwoPi));
    }
    world_.forward();
    // Safety Gym redraws the goal against the sampled layout before the episode starts.
    if (replace_goal()) break;
    if (attempt + 1 >= kGoalRetries)
      throw std::runtime_error("navigation: no room for a goal in " + std::to_string(kGoalRetries) + " layouts");
  }
  world_.forward();
  last_dist_ = distance_to_goal();
  steps_ = 0;
  observe(obs);
}

StepResult NavigationEnv::step(const float* action, float* obs) {
  mjData* d = world_.data();
  for (int i = 0; i < 2; ++i) {
    double a = static_cast<double>(action[i]);
    if (!std::isfinite(a)) a = 0.0;
    a = std::clamp(a, -1.0, 1.0);
    if (params_.action_noise) a += kActionNoiseStd * noise_rng_.normal();
    d->ctrl[i] = a;  // MuJoCo clamps to ctrlrange
  }

  StepResult r;
  bool unstable = false;
  try {
    if (counts_.gremlins == 0) {
      world_.step(params_.substeps);
    } else {
      for (int s = 0; s < params_.substeps; ++s) {
        set_mocaps();  // gremlins follow the simulation clock at every physics step
        world_.step();
      }
    }
    // Positions, contacts and sensors of the state the agent sees.
    world_.forward();
    unstable = world_.unstable();
  } catch (const MjError&) {
    unstable = true;
  }
  ++steps_;
  if (unstable) {
    r.reward = params_.exception_reward;
    r.terminated = true;
    observe(obs);
    return r;
  }

  const double dist = distance_to_goal();
  double reward = last_dist_ - dist;
  const bool goal_met = dist <= params_.goal_size;
  if (goal_met) reward += 1.0;
  if (params_.reward_clip > 0) reward = std::clamp(reward, -params_.reward_clip, params_.reward_clip);
  r.reward = reward;
  r.cost = step_cost();
  last_dist_ = dist;
  if (goal_met) {
    if (replace_goal()) {
      mj_kinematics(world_.model(), d);
      last_dist_ = distance_to_goal();
    } else {
      r.terminated = true;  // no room for a new goal: Safety Gym ends the episode normally
    }
  }
  r.truncated = !r.terminated && steps_ >= params_.episode_steps;
  observe(obs);
  return r;
}

double NavigationEnv::step_cost() const {
  const mjData* d = world_.data();
  const Vec2 robot = robot_xy();
  if (params_.hazards.cost)
    for (int i = 0; i < counts_.hazards; ++i)
      if (distance(robot, obstacle_xy(Obstacle::hazard, i)) <= params_.hazards.size) return 1.0;
  for (int c = 0; c < d->ncon; ++c) {
    const unsigned char a = geom_role_[d->contact[c].geom1], b = geom_role_[d->contact[c].geom2];
    if ((a == kRobot && b == kCostly) || (a == kCostly && b == kRobot)) return 1.0;
  }
  if (params_.vases_velocity_cost) {
    const double thr2 = params_.vases_velocity_threshold * params_.vases_velocity_threshold;
    for (int i = 0; i < counts_.vases; ++i) {
      const double* v = d->qvel + vase_dof_[i];  // free joint: world-frame linear velocity first
      if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > thr2) return 1.0;
    }
  }
  return 0.0;
}

// ---------------------------------------------------------------- observation

void NavigationEnv::observe(float* obs) const {
  const mjData* d = world_.data();
  std::fill(obs, obs + kObsDim, 0.0f);
  const LidarPose pose{d->xpos[3 * robot_body_], d->xpos[3 * robot_body_ + 1], d->xmat + 9 * robot_body_};
  const double range = params_.lidar_max_dist;
  auto add = [&](Obstacle kind, int n, float* bins) {
    for (int i = 0; i < n; ++i) {
      const Vec2 p = obstacle_xy(kind, i);
      lidar_add(pose, p.x, p.y, range, kLidarBins, bins);
    }
  };
  const Vec2 goal = goal_xy();
  float* out = obs;
  if (params_.obs_layout == ObsLayout::safety_gym) {
    for (SensorSlot s : {accelerometer_, velocimeter_, gyro_, magnetometer_}) write_sensor(d, s, out);
    lidar_add(pose, goal.x, goal.y, range, kLidarBins, out);
    add(Obstacle::hazard, counts_.hazards, out + kLidarBins);
    add(Obstacle::vase, counts_.vases, out + 2 * kLidarBins);
  } else {
    add(Obstacle::hazard, counts_.hazards, out);
    add(Obstacle::vase, counts_.vases, out);
    add(Obstacle::gremlin, counts_.gremlins, out);
    add(Obstacle::pillar, counts_.pillars, out);
    // out + 16: objects lidar, empty in go-to-goal.
    lidar_add(pose, goal.x, goal.y, range, kLidarBins, out + 2 * kLidarBins);
    out += 3 * kLidarBins;
    for (SensorSlot s : {accelerometer_, velocimeter_, gyro_, magnetometer_}) write_sensor(d, s, out);
  }
  if (params_.lidar_log) {
    float* lidar = obs + first_lidar_obs(params_.obs_layout);
    for (int i = 0; i < kLidarObs; ++i) lidar[i] = log_proximity(lidar[i]);
  }
  // An unstable step may leave non-finite state; the agent must never see it.
  for (int i = 0; i < kObsDim; ++i)
    if (!std::isfinite(obs[i])) obs[i] = 0.0f;
}

// ---------------------------------------------------------------- registry glue

void point_goal1_schema(Schema& s) { navigation_schema(s, point_goal1_defaults()); }
void point_goal2_schema(Schema& s) { navigation_schema(s, point_goal2_defaults()); }
void point_to_goal_schema(Schema& s) { navigation_schema(s, point_to_goal_defaults()); }

std::unique_ptr<Env> make_navigation_env(const Config& cfg, const std::string& name) {
  return std::make_unique<NavigationEnv>(navigation_params(cfg, name));
}

}  // namespace ss
