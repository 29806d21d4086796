#pragma once
// DeepMind Control Suite cartpole (balance, swingup) and cartpole_swingup_safe: swing-up with a
// cost for leaving the middle of the rail. Physics at 100 Hz; with env.action_repeat = R one env
// step holds the action for R physics steps and sums their rewards and costs, so an episode is
// always 10 s (1000 / R env steps, rounded down). A MuJoCo instability (never seen here) ends the
// episode as terminated, keeping the reward of the physics steps completed before it.
#include <functional>
#include <memory>

#include "base/config.hpp"
#include "envs/mujoco/mujoco_env.hpp"

namespace ss {

enum class CartpoleTask { balance, swingup, swingup_safe };

// The env.* keys of the cartpole tasks (the *_schema functions hold their defaults).
struct CartpoleParams {
  CartpoleTask task;
  int action_repeat;
  double position_bound;  // swingup_safe: cost 1 when |x| >= bound after a physics step
  double budget;          // swingup_safe only
};

// dm_control's rewards.tolerance with bounds (0, 0): 1 at x = 0, falling with |x| / margin
// through `value_at_margin` at the margin; gaussian or quadratic (0 beyond the margin) shape.
double dmc_tolerance(double x, double margin, double value_at_margin, bool quadratic);

class Cartpole final : public MujocoEnv {
 public:
  static constexpr int kPhysicsSteps = 1000;  // per episode
  static constexpr int kObsDim = 5;

  explicit Cartpole(CartpoleParams params);
  void reset(uint64_t seed, float* obs) override;
  StepResult step(const float* action, float* obs) override;

  // Test access: the state (x, pole angle from upright, their velocities), the control u.
  void set_state(double x, double theta, double x_dot, double theta_dot);
  void set_control(double u) { world_.data()->ctrl[0] = u; }
  double cart_position() const { return world_.data()->qpos[0]; }
  // dm_control's smooth reward of the current state and control.
  double smooth_reward() const;
  void observe(float* obs) const;

 private:
  void save_episode(std::ostream& out) const override;
  std::function<void()> read_episode(std::istream& in) override;
  CartpoleParams params_;
  int pole_body_ = 0;
  int steps_ = 0;
};

void cartpole_balance_schema(Schema& s);
void cartpole_swingup_schema(Schema& s);
void cartpole_swingup_safe_schema(Schema& s);
std::unique_ptr<Env> make_cartpole(const Config& cfg, CartpoleTask task);

}  // namespace ss
