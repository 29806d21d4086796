#pragma once
// Safe navigation with the point robot: reach goals (reward = progress in 2D distance, +1 per goal
// reached, then a new goal), paying cost for hazards and for touching costly obstacles.
// One class serves every layout; a NavParams decides which (see nav_params.hpp).
//
// The MJCF is compiled once per instance (the obstacle counts are fixed per instance); each reset
// samples a new layout and moves the bodies there.
//
// Choices where the references leave room:
// * After the physics substeps one mj_forward makes positions, contacts and sensors describe the
//   state the agent observes (the references read sensors computed one substep earlier).
// * All distances (reward, goal test, hazards) are 2D, robot body to object body.
// * MuJoCo instability (bad numbers, full contact buffers, engine error) terminates the episode
//   with reward params.exception_reward and cost 0, as both references do on an exception.
// * Vases and gremlins get a random yaw at reset, as Safety Gym turns every object.
// * If no goal fits at reset, the layout is redrawn (up to 100 times).
#include <functional>
#include <memory>
#include <vector>

#include "base/config.hpp"
#include "base/rng.hpp"
#include "envs/mujoco/mujoco_env.hpp"
#include "envs/navigation/layout.hpp"
#include "envs/navigation/nav_params.hpp"

namespace ss {

enum class Obstacle { hazard, vase, pillar, gremlin };

class NavigationEnv final : public MujocoEnv {
 public:
  static constexpr int kObsDim = 60;
  static constexpr double kActionNoiseStd = 0.01;

  explicit NavigationEnv(NavParams params);
  void reset(uint64_t seed, float* obs) override;
  StepResult step(const float* action, float* obs) override;

  const NavParams& params() const { return params_; }
  const ObstacleCounts& counts() const { return counts_; }
  int count(Obstacle kind) const;

  // Tooling and test access; positions are world-frame metres. Each placement zeroes the moved
  // body's velocity and recomputes the derived quantities (mj_forward).
  Vec2 robot_xy() const;
  Vec2 goal_xy() const;
  Vec2 obstacle_xy(Obstacle kind, int index) const;  // gremlins: where the gremlin is now
  double distance_to_goal() const { return distance(robot_xy(), goal_xy()); }
  // place_goal also restarts the distance reward from the new distance: place the robot first.
  void place_robot(Vec2 p, double heading);
  void place_goal(Vec2 p);
  void place_obstacle(Obstacle kind, int index, Vec2 p);  // gremlins: the centre of their circle
  // After place_robot: the robot's world-frame planar velocity (m/s) and yaw rate (rad/s), and a
  // vase's yaw (vases are placed upright). The fidelity tests set a reference world's state here.
  void set_robot_velocity(double vx, double vy, double yaw_rate);
  void turn_vase(int index, double yaw);
  void observe(float* obs) const;

 private:
  void save_episode(std::ostream& out) const override;
  std::function<void()> read_episode(std::istream& in) override;
  // The obstacle counts are drawn before the model is compiled from them.
  NavigationEnv(NavParams params, ObstacleCounts counts);
  void move_gremlin(int i, double yaw);
  void set_mocaps();
  bool replace_goal();
  double step_cost() const;

  NavParams params_;
  ObstacleCounts counts_;

  // Model lookups, fixed per instance.
  int robot_body_ = 0, goal_body_ = 0;
  int robot_qpos_ = 0, robot_dof_ = 0;  // x, y, z joints are consecutive
  std::vector<int> hazard_body_, pillar_body_, vase_body_, vase_qpos_, vase_dof_;
  std::vector<int> gremlin_body_, gremlin_qpos_, gremlin_dof_, gremlin_mocap_;
  SensorSlot accelerometer_, velocimeter_, gyro_, magnetometer_;
  enum Role : unsigned char { kNone, kRobot, kCostly };
  std::vector<unsigned char> geom_role_;
  std::vector<double> keepouts_;  // layout order: robot, goal, hazards, vases, pillars, gremlins

  // Episode state.
  Rng rng_, noise_rng_;
  std::vector<Vec2> gremlin_centre_;
  std::vector<double> gremlin_yaw_;
  double last_dist_ = 0.0;
  int steps_ = 0;
};

void point_goal1_schema(Schema& s);
void point_goal2_schema(Schema& s);
void point_to_goal_schema(Schema& s);
// Builds the navigation layout `name` ("point_goal1", "point_goal2", "point_to_goal") from env.* keys.
std::unique_ptr<Env> make_navigation_env(const Config& cfg, const std::string& name);

}  // namespace ss
