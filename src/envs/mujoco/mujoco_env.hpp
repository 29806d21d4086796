#pragma once
// What every MuJoCo world has alike: one compiled model, whose model and data it shows the renderer, and a
// saved state made of the world's name, its own episode state and MuJoCo's.
#include <functional>
#include <iosfwd>
#include <string>

#include "envs/env.hpp"
#include "envs/mujoco/mj_world.hpp"

namespace ss {

class MujocoEnv : public EnvWithSpec {
 public:
  const mjModel_* mj_model() const final { return world_.model(); }
  mjData_* mj_data() const final { return world_.data(); }

  void save_state(std::ostream& out) const final;
  // Everything is read before anything changes: a state of another world, or a short one, throws and
  // leaves the episode as it was.
  void load_state(std::istream& in) final;

 protected:
  explicit MujocoEnv(const std::string& mjcf) : world_(mjcf) {}

  // The episode state the world keeps besides MuJoCo's (step counter, random streams, ...).
  virtual void save_episode(std::ostream& out) const = 0;
  // Reads what save_episode wrote and returns what stores it; load_state runs that only once the MuJoCo
  // state has been read as well.
  virtual std::function<void()> read_episode(std::istream& in) = 0;

  MjWorld world_;
};

}  // namespace ss
