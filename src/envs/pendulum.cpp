#include "envs/pendulum.hpp"

#include <algorithm>
#include <cmath>

#include "base/binary_io.hpp"
#include "base/rng.hpp"
#include "envs/env_state.hpp"

namespace ss {
namespace {

constexpr double kGravity = 10.0, kMass = 1.0, kLength = 1.0, kDt = 0.05;
constexpr double kMaxSpeed = 8.0, kMaxTorque = 2.0;
constexpr int kEpisodeSteps = 200;
constexpr double kPi = 3.14159265358979323846;

// Wraps to [-pi, pi) as Gymnasium's angle_normalize does.
double angle_normalize(double x) {
  double y = std::fmod(x + kPi, 2.0 * kPi);
  if (y < 0) y += 2.0 * kPi;
  return y - kPi;
}

}  // namespace

Pendulum::Pendulum(PendulumParams params) : params_(params) {
  spec_.name = params.safe ? "pendulum_safe" : "pendulum";
  spec_.obs_dim = 3;
  spec_.act_dim = 1;
  spec_.max_episode_steps = kEpisodeSteps;
  spec_.has_cost = params.safe;
  spec_.budget = params.safe ? params.budget : 0.0;
  spec_.obs_low = {-1.0f, -1.0f, static_cast<float>(-kMaxSpeed)};  // cos, sin, clipped speed: as Pendulum-v1
  spec_.obs_high = {1.0f, 1.0f, static_cast<float>(kMaxSpeed)};
}

bool Pendulum::in_forbidden_sector(double theta) const {
  if (!params_.safe) return false;
  const double a = angle_normalize(theta);
  return a >= params_.sector_lo && a <= params_.sector_hi;
}

void Pendulum::reset(uint64_t seed, float* obs) {
  Rng rng(seed);
  theta_ = rng.uniform(-kPi, kPi);
  theta_dot_ = rng.uniform(-1.0, 1.0);
  steps_ = 0;
  observe(obs);
}

StepResult Pendulum::step(const float* action, float* obs) {
  double a = static_cast<double>(action[0]);
  if (!std::isfinite(a)) a = 0.0;
  const double u = std::clamp(kMaxTorque * a, -kMaxTorque, kMaxTorque);
  const double th = angle_normalize(theta_);

  StepResult r;
  r.reward = -(th * th + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u);

  theta_dot_ += (3.0 * kGravity / (2.0 * kLength) * std::sin(theta_) + 3.0 / (kMass * kLength * kLength) * u) * kDt;
  theta_dot_ = std::clamp(theta_dot_, -kMaxSpeed, kMaxSpeed);
  theta_ += theta_dot_ * kDt;

  r.cost = in_forbidden_sector(theta_) ? 1.0 : 0.0;
  ++steps_;
  r.truncated = steps_ >= kEpisodeSteps;
  observe(obs);
  return r;
}

void Pendulum::save_state(std::ostream& out) const {
  write_env_tag(out, spec_.name);
  write_pod(out, theta_);
  write_pod(out, theta_dot_);
  write_pod(out, steps_);
}

void Pendulum::load_state(std::istream& in) {
  check_env_tag(in, spec_.name);
  double theta = 0.0, theta_dot = 0.0;
  int steps = 0;
  read_pod(in, theta);
  read_pod(in, theta_dot);
  read_pod(in, steps);
  theta_ = theta;
  theta_dot_ = theta_dot;
  steps_ = steps;
}

void Pendulum::observe(float* obs) const {
  obs[0] = static_cast<float>(std::cos(theta_));
  obs[1] = static_cast<float>(std::sin(theta_));
  obs[2] = static_cast<float>(theta_dot_);
}

void pendulum_schema(Schema&) {}

void pendulum_safe_schema(Schema& s) {
  s.real("env.sector_lo", 0.4, -3.14159, 3.14159,
         "forbidden sector start: angle from upright in radians, counter-clockwise positive");
  s.real("env.sector_hi", 1.4, -3.14159, 3.14159, "forbidden sector end (radians, >= sector_lo)");
  // About 0.4 per episode is unavoidable (episodes that start inside the sector); SAC pays about 4.7.
  s.real("env.budget", 1.0, 0.0, 1e9, "limit on episodic cost (episodes are 200 steps)");
}

std::unique_ptr<Env> make_pendulum(const Config& cfg, bool safe) {
  PendulumParams p{};
  p.safe = safe;
  if (safe) {
    p.sector_lo = cfg.get_real("env.sector_lo");
    p.sector_hi = cfg.get_real("env.sector_hi");
    p.budget = cfg.get_real("env.budget");
    if (p.sector_hi < p.sector_lo)
      throw ConfigError("env.sector_hi: must be >= env.sector_lo");
  }
  return std::make_unique<Pendulum>(p);
}

}  // namespace ss
