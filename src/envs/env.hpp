#pragma once
// The one environment interface. An environment's immutable description (EnvSpec) is separate from
// its mutable episode state (whatever the implementation keeps between reset and step).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace ss {

struct EnvSpec {
  std::string name;
  int obs_dim = 0;
  int act_dim = 0;
  int max_episode_steps = 0;  // steps of this environment (after any action repeat)
  bool has_cost = false;
  double budget = 25.0;  // default limit on episodic cost for this task
  // Observation indices holding pseudo-lidar proximities s = max(0, D - d) / D in [0, 1] (1: touching).
  std::vector<int> proximity_obs;
  // Bounds the world guarantees for each observation (Gymnasium's observation_space): empty, or obs_dim
  // entries each, -inf / +inf where there is none. The proximities' [0, 1] needs no entry here.
  std::vector<float> obs_low, obs_high;
};

// A lidar proximity s as the feature -log(1 - s), s capped at kNearestProximity (feature <= 6.9):
// it spreads "touching" and "a body length away", 0.02 apart in s at a 5 m range, several units
// apart. Used by the classifier's inputs and by the navigation worlds' env.lidar_log option.
inline constexpr float kNearestProximity = 1.0f - 1e-3f;
inline float log_proximity(float s) { return -std::log(1.0f - std::clamp(s, 0.0f, kNearestProximity)); }

struct StepResult {
  double reward = 0.0;
  double cost = 0.0;
  bool terminated = false;  // a true end: do not bootstrap
  bool truncated = false;   // time limit (or similar): bootstrap through it
};

// A world of one's own implements spec, reset, step and (to be trained by train_run, which checkpoints
// it) save_state / load_state. The trainer owns every instance it asks a factory for, uses each from
// one thread, and keeps the obs and action buffers it passes; the environment keeps no pointer to them.
class Env {
 public:
  virtual ~Env() = default;
  // The same description for the instance's whole life.
  virtual const EnvSpec& spec() const = 0;
  // Starts a new episode whose randomness is decided entirely by `seed` (the same seed, the same
  // episode); writes obs_dim floats.
  virtual void reset(uint64_t seed, float* obs) = 0;
  // Applies an action in [-1, 1]^act_dim (values outside are clipped), writes the next observation.
  // Observation, reward and cost should be finite (a step that is not is dropped, ends its episode
  // and counts in the train/nonfinite_env_events metric). The environment ends its own episodes, and
  // must end every one (evaluation waits for them): terminated for a true end, truncated at its time
  // limit (max_episode_steps); the next call after either is a reset.
  virtual StepResult step(const float* action, float* obs) = 0;
  // MuJoCo worlds expose their model and data for rendering; others return null.
  virtual const mjModel_* mj_model() const { return nullptr; }
  virtual mjData_* mj_data() const { return nullptr; }
  // The complete mid-episode state (everything a later step depends on), for checkpoints: after
  // load_state the environment continues bit for bit as the saved one would have. load_state
  // throws std::runtime_error on a short or mismatched stream. The defaults refuse.
  virtual void save_state(std::ostream& out) const;
  virtual void load_state(std::istream& in);
};

// The usual way to implement spec(): a description the constructor fills once and never changes
// (spec_ is default-constructed before the world's own members, and filled in its constructor body).
class EnvWithSpec : public Env {
 public:
  const EnvSpec& spec() const final { return spec_; }

 protected:
  EnvSpec spec_;
};

}  // namespace ss
