// Saving and restoring a navigation episode mid-way (checkpoints): everything reset() and step() change.
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "base/binary_io.hpp"
#include "envs/env_state.hpp"
#include "envs/navigation/navigation_env.hpp"

namespace ss {

// Episode state besides MuJoCo's (which holds the body positions placed at reset: goal, hazards and
// pillars live in mjModel): the RNGs, the gremlins' circles, the distance reward's reference, the step counter.
void NavigationEnv::save_episode(std::ostream& out) const {
  write_rng(out, rng_);
  write_rng(out, noise_rng_);
  const int64_t g = static_cast<int64_t>(gremlin_centre_.size());
  write_pod(out, g);
  for (int64_t i = 0; i < g; ++i) {
    write_pod(out, gremlin_centre_[i].x);
    write_pod(out, gremlin_centre_[i].y);
    write_pod(out, gremlin_yaw_[i]);
  }
  write_pod(out, last_dist_);
  write_pod(out, steps_);
}

std::function<void()> NavigationEnv::read_episode(std::istream& in) {
  const Rng rng = read_rng(in), noise = read_rng(in);
  int64_t g = 0;
  read_pod(in, g);
  if (g != static_cast<int64_t>(gremlin_centre_.size()))
    throw std::runtime_error("environment state: " + std::to_string(g) + " gremlins, expected " +
                             std::to_string(gremlin_centre_.size()));
  std::vector<Vec2> centre(static_cast<size_t>(g));
  std::vector<double> yaw(static_cast<size_t>(g));
  for (int64_t i = 0; i < g; ++i) {
    read_pod(in, centre[i].x);
    read_pod(in, centre[i].y);
    read_pod(in, yaw[i]);
  }
  double last_dist = 0.0;
  int steps = 0;
  read_pod(in, last_dist);
  read_pod(in, steps);
  return [this, rng, noise, centre = std::move(centre), yaw = std::move(yaw), last_dist, steps]() mutable {
    rng_ = rng;
    noise_rng_ = noise;
    gremlin_centre_ = std::move(centre);
    gremlin_yaw_ = std::move(yaw);
    last_dist_ = last_dist;
    steps_ = steps;
  };
}

}  // namespace ss
