#include "envs/mujoco/mujoco_env.hpp"

#include "envs/env_state.hpp"

namespace ss {

void MujocoEnv::save_state(std::ostream& out) const {
  write_env_tag(out, spec_.name);
  save_episode(out);
  save_mj_state(out, world_.model(), world_.data());
}

void MujocoEnv::load_state(std::istream& in) {
  check_env_tag(in, spec_.name);
  const std::function<void()> store = read_episode(in);
  load_mj_state(in, world_.model(), world_.data());  // reads everything before assigning
  store();
}

}  // namespace ss
