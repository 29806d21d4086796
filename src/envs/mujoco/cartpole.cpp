#include "envs/mujoco/cartpole.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/binary_io.hpp"
#include "base/rng.hpp"
#include "envs/env_state.hpp"
#include "envs/mujoco/mjcf_visual.hpp"

namespace ss {
namespace {

constexpr double kPi = 3.14159265358979323846;

// dm_control suite/cartpole.xml, restated from its published facts (contacts are disabled, so
// floor and rails are only scenery).
std::string cartpole_mjcf() {
  return R"(<mujoco model="cartpole">
  <option timestep="0.01" integrator="RK4">
    <flag contact="disable" energy="enable"/>
  </option>
  )" + mjcf_visual(R"(<headlight ambient="0.4 0.4 0.4" diffuse="0.8 0.8 0.8" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>)") + R"(
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.1 0.2 0.3" rgb2="0.2 0.3 0.4" width="300" height="300" mark="edge" markrgb="0.2 0.3 0.4"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.2"/>
    <material name="self" rgba="0.7 0.5 0.3 1"/>
    <material name="decoration" rgba="0.3 0.5 0.7 1"/>
  </asset>
  <default>
    <default class="pole">
      <joint type="hinge" axis="0 1 0" damping="2e-6"/>
      <geom type="capsule" fromto="0 0 0 0 0 1" size="0.045" material="self" mass="0.1"/>
    </default>
  </default>
  <worldbody>
    <light name="light" pos="0 0 6"/>
    <camera name="fixed" pos="0 -4 1" zaxis="0 -1 0"/>
    <camera name="lookatcart" mode="targetbody" target="cart" pos="0 -2 2"/>
    <geom name="floor" pos="0 0 -0.05" size="4 4 0.2" type="plane" material="grid"/>
    <geom name="rail1" type="capsule" pos="0 0.07 1" zaxis="1 0 0" size="0.02 2" material="decoration"/>
    <geom name="rail2" type="capsule" pos="0 -0.07 1" zaxis="1 0 0" size="0.02 2" material="decoration"/>
    <body name="cart" pos="0 0 1">
      <joint name="slider" type="slide" limited="true" axis="1 0 0" range="-1.8 1.8" solreflimit="0.08 1" damping="5e-4"/>
      <geom name="cart" type="box" size="0.2 0.15 0.1" material="self" mass="1"/>
      <body name="pole_1" childclass="pole">
        <joint name="hinge_1"/>
        <geom name="pole_1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
)";
}

const char* task_name(CartpoleTask t) {
  switch (t) {
    case CartpoleTask::balance: return "cartpole_balance";
    case CartpoleTask::swingup: return "cartpole_swingup";
    case CartpoleTask::swingup_safe: return "cartpole_swingup_safe";
  }
  return "cartpole";
}

}  // namespace

double dmc_tolerance(double x, double margin, double value_at_margin, bool quadratic) {
  if (x == 0.0) return 1.0;
  const double d = std::abs(x) / margin;
  if (quadratic) {
    const double scaled = d * std::sqrt(1.0 - value_at_margin);
    return std::abs(scaled) < 1.0 ? 1.0 - scaled * scaled : 0.0;
  }
  const double scale = std::sqrt(-2.0 * std::log(value_at_margin));
  return std::exp(-0.5 * (d * scale) * (d * scale));
}

Cartpole::Cartpole(CartpoleParams params) : MujocoEnv(cartpole_mjcf()), params_(params) {
  if (params_.action_repeat < 1) throw std::invalid_argument("cartpole: action_repeat must be >= 1");
  spec_.name = task_name(params_.task);
  spec_.obs_dim = kObsDim;
  spec_.act_dim = 1;
  spec_.max_episode_steps = kPhysicsSteps / params_.action_repeat;
  spec_.has_cost = params_.task == CartpoleTask::swingup_safe;
  spec_.budget = spec_.has_cost ? params_.budget : 0.0;
  pole_body_ = world_.body("pole_1");
  if (world_.qpos_adr("slider") != 0 || world_.qpos_adr("hinge_1") != 1)
    throw MjError("cartpole: unexpected joint layout");
}

void Cartpole::reset(uint64_t seed, float* obs) {
  Rng rng(seed);
  world_.reset();
  mjData* d = world_.data();
  if (params_.task == CartpoleTask::balance) {
    d->qpos[0] = rng.uniform(-0.1, 0.1);
    d->qpos[1] = rng.uniform(-0.034, 0.034);
  } else {
    d->qpos[0] = 0.01 * rng.normal();
    d->qpos[1] = kPi + 0.01 * rng.normal();
  }
  d->qvel[0] = 0.01 * rng.normal();
  d->qvel[1] = 0.01 * rng.normal();
  world_.forward();
  steps_ = 0;
  observe(obs);
}

StepResult Cartpole::step(const float* action, float* obs) {
  double u = static_cast<double>(action[0]);
  if (!std::isfinite(u)) u = 0.0;
  u = std::clamp(u, -1.0, 1.0);
  mjData* d = world_.data();
  StepResult r;
  for (int k = 0; k < params_.action_repeat; ++k) {
    d->ctrl[0] = u;
    bool unstable = false;
    try {
      world_.step();
      // dm_control refreshes positions after an RK4 step (mj_step1); reward and observation read xmat.
      mj_kinematics(world_.model(), d);
      unstable = world_.unstable();
    } catch (const MjError&) {
      unstable = true;
    }
    if (unstable) {
      r.terminated = true;
      break;
    }
    r.reward += smooth_reward();
    if (params_.task == CartpoleTask::swingup_safe && std::abs(d->qpos[0]) >= params_.position_bound) r.cost += 1.0;
  }
  ++steps_;
  r.truncated = !r.terminated && steps_ >= spec_.max_episode_steps;
  observe(obs);
  return r;
}

double Cartpole::smooth_reward() const {
  const mjData* d = world_.data();
  const double cos_th = d->xmat[9 * pole_body_ + 8];
  const double upright = (cos_th + 1.0) / 2.0;
  const double centered = (1.0 + dmc_tolerance(d->qpos[0], 2.0, 0.1, false)) / 2.0;
  const double small_control = (4.0 + dmc_tolerance(d->ctrl[0], 1.0, 0.0, true)) / 5.0;
  const double small_velocity = (1.0 + dmc_tolerance(d->qvel[1], 5.0, 0.1, false)) / 2.0;
  return upright * centered * small_control * small_velocity;
}

void Cartpole::set_state(double x, double theta, double x_dot, double theta_dot) {
  mjData* d = world_.data();
  d->qpos[0] = x;
  d->qpos[1] = theta;
  d->qvel[0] = x_dot;
  d->qvel[1] = theta_dot;
  world_.forward();
}

void Cartpole::save_episode(std::ostream& out) const { write_pod(out, steps_); }

std::function<void()> Cartpole::read_episode(std::istream& in) {
  int steps = 0;
  read_pod(in, steps);
  return [this, steps] { steps_ = steps; };
}

void Cartpole::observe(float* obs) const {
  const mjData* d = world_.data();
  const double* R = d->xmat + 9 * pole_body_;
  const double v[kObsDim] = {d->qpos[0], R[8], R[2], d->qvel[0], d->qvel[1]};
  for (int i = 0; i < kObsDim; ++i) obs[i] = std::isfinite(v[i]) ? static_cast<float>(v[i]) : 0.0f;
}

// ---------------------------------------------------------------- registry glue

namespace {
void action_repeat_key(Schema& s) {
  s.integer("env.action_repeat", 1, 1, 100,
            "physics steps (10 ms each) per env step, same action; rewards and costs are summed; "
            "episodes stay 1000 physics steps, i.e. 1000 / action_repeat env steps (rounded down)");
}
}  // namespace

void cartpole_balance_schema(Schema& s) { action_repeat_key(s); }
void cartpole_swingup_schema(Schema& s) { action_repeat_key(s); }
void cartpole_swingup_safe_schema(Schema& s) {
  action_repeat_key(s);
  s.real("env.position_bound", 0.5, 0.0, 1.8, "cost 1 for each physics step ending with |cart x| >= bound (m)");
  s.real("env.budget", 25.0, 0.0, 1e9, "limit on episodic cost (an episode is 1000 physics steps)");
}

std::unique_ptr<Env> make_cartpole(const Config& cfg, CartpoleTask task) {
  CartpoleParams p{};
  p.task = task;
  p.action_repeat = static_cast<int>(cfg.get_int("env.action_repeat"));
  if (task == CartpoleTask::swingup_safe) {
    p.position_bound = cfg.get_real("env.position_bound");
    p.budget = cfg.get_real("env.budget");
  }
  return std::make_unique<Cartpole>(p);
}

}  // namespace ss
