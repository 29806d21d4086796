// Our worlds for Python: one environment (safesac.make) and N of them stepped together in C++
// (safesac.make_vec). Observations are written straight into the numpy arrays handed back (a new
// array per call: callers may keep them), actions read in place when they are float32 and contiguous.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "base/rng.hpp"
#include "envs/mujoco/renderer.hpp"
#include "envs/navigation/navigation_env.hpp"
#include "envs/pendulum.hpp"
#include "envs/registry.hpp"
#include "python/bindings.hpp"
#include "run/resolve.hpp"

namespace ss::py {

namespace pyb = pybind11;
using FloatArray = pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>;

namespace {

Config world_config(const std::string& name, const std::vector<std::string>& overrides) {
  if (!env_exists(name)) (void)env_schema(name);  // throws the registry's ConfigError listing the worlds
  std::vector<std::string> all = {"env=" + name};
  for (const auto& kv : overrides) {
    if (kv.rfind("env.", 0) != 0)
      throw ConfigError("'" + kv + "': an environment takes only env.* keys");
    all.push_back(kv);
  }
  return resolve_run_config(all, "");
}

void check_shape(const FloatArray& a, pyb::ssize_t rows, pyb::ssize_t cols, const char* what) {
  const bool ok = cols == 0 ? (a.ndim() == 1 && a.shape(0) == rows)
                            : (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols) ||
                                  (rows == 1 && a.ndim() == 1 && a.shape(0) == cols);
  if (!ok) throw std::invalid_argument(std::string(what) + ": wrong shape");
}

void check_keys(const pyb::dict& state, std::initializer_list<const char*> known) {
  for (const auto& kv : state) {
    const std::string key = pyb::str(kv.first);
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) {
      std::string list;
      for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
      throw std::invalid_argument("state: unknown key '" + key + "' (known: " + list + ")");
    }
  }
}

// `k` finite numbers under `key` (the state hook's values land in the simulation unchecked otherwise).
std::vector<double> finite_numbers(const pyb::handle& value, const std::string& key, size_t k) {
  const auto v = value.cast<std::vector<double>>();
  if (v.size() != k) throw std::invalid_argument(key + ": expected " + std::to_string(k) + " numbers");
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument(key + ": not a finite number");
  return v;
}

class World {
 public:
  World(const std::string& name, const std::vector<std::string>& overrides)
      : cfg_(world_config(name, overrides)), env_(make_env(cfg_)) {}

  const EnvSpec& spec() const { return env_->spec(); }
  std::string config_yaml() const { return cfg_.to_yaml(); }
  bool renderable() const { return env_->mj_model() != nullptr; }

  FloatArray reset(uint64_t seed) {
    FloatArray obs(spec().obs_dim);
    env_->reset(seed, obs.mutable_data());
    return obs;
  }

  // The fidelity hook (safesac.make(...).reset(options=...)): puts the episode just reset into a
  // given state and returns its observation. pendulum(_safe): {"state": [theta, theta_dot]};
  // navigation worlds: {"robot": [x, y, heading], "robot_velocity": [vx, vy, yaw_rate],
  // "hazards": [[x, y], ...], "vases": [[x, y, yaw], ...], "goal": [x, y]}, each key optional
  // (the others keep the reset's values; the goal, placed last, restarts the distance reward).
  FloatArray set_state(const pyb::dict& state) {
    FloatArray obs(spec().obs_dim);
    if (auto* p = dynamic_cast<Pendulum*>(env_.get())) {
      check_keys(state, {"state"});
      if (!state.contains("state")) throw std::invalid_argument("state: expected [theta, theta_dot]");
      const auto s = finite_numbers(state["state"], "state [theta, theta_dot]", 2);
      p->set_state(s[0], s[1]);
      p->observe(obs.mutable_data());
    } else if (auto* n = dynamic_cast<NavigationEnv*>(env_.get())) {
      check_keys(state, {"robot", "robot_velocity", "hazards", "vases", "goal"});
      auto get = [&](const char* key, size_t k) { return finite_numbers(state[key], key, k); };
      auto objects = [&](const char* key, Obstacle kind, size_t k) {
        if (!state.contains(key)) return std::vector<std::vector<double>>();
        const auto items = state[key].cast<pyb::list>();
        if (static_cast<int>(items.size()) != n->count(kind))
          throw std::invalid_argument(std::string(key) + ": this world has " + std::to_string(n->count(kind)));
        std::vector<std::vector<double>> all;
        for (const auto& item : items) all.push_back(finite_numbers(item, key, k));
        return all;
      };
      if (state.contains("robot")) {
        const auto r = get("robot", 3);
        n->place_robot({r[0], r[1]}, r[2]);
      }
      if (state.contains("robot_velocity")) {
        const auto v = get("robot_velocity", 3);
        n->set_robot_velocity(v[0], v[1], v[2]);
      }
      const auto hazards = objects("hazards", Obstacle::hazard, 2);
      for (size_t i = 0; i < hazards.size(); ++i) n->place_obstacle(Obstacle::hazard, static_cast<int>(i), {hazards[i][0], hazards[i][1]});
      const auto vases = objects("vases", Obstacle::vase, 3);
      for (size_t i = 0; i < vases.size(); ++i) {
        n->place_obstacle(Obstacle::vase, static_cast<int>(i), {vases[i][0], vases[i][1]});
        n->turn_vase(static_cast<int>(i), vases[i][2]);
      }
      const Vec2 goal = n->goal_xy();
      if (state.contains("goal")) {
        const auto g = get("goal", 2);
        n->place_goal({g[0], g[1]});
      } else {
        n->place_goal(goal);  // the robot may have moved: restart the distance reward from here
      }
      n->observe(obs.mutable_data());
    } else {
      throw std::invalid_argument("env '" + spec().name + "' cannot be put into a given state");
    }
    return obs;
  }

  pyb::tuple step(const FloatArray& action) {
    check_shape(action, spec().act_dim, 0, "action");
    FloatArray obs(spec().obs_dim);
    const StepResult r = env_->step(action.data(), obs.mutable_data());
    return pyb::make_tuple(obs, r.reward, r.cost, r.terminated, r.truncated);
  }

  pyb::array_t<uint8_t> render(int width, int height, const std::string& camera) {
    const mjModel* model = reinterpret_cast<const mjModel*>(env_->mj_model());
    if (!model) throw std::invalid_argument("env '" + spec().name + "' has no MuJoCo scene to render");
    if (!renderer_ || renderer_->width() != width || renderer_->height() != height) {
      renderer_.reset();
      renderer_ = std::make_unique<OffscreenRenderer>(model, width, height);
    }
    pyb::array_t<uint8_t> frame({height, width, 3});
    renderer_->render(model, reinterpret_cast<mjData*>(env_->mj_data()),
                      OffscreenRenderer::default_camera(model, camera), frame.mutable_data());
    return frame;
  }

 private:
  Config cfg_;
  std::unique_ptr<Env> env_;
  std::unique_ptr<OffscreenRenderer> renderer_;
};

// N worlds with automatic reset: episode k of world i starts from derive_seed(seed, i, k), as the
// trainer's environments do.
class VecWorld {
 public:
  VecWorld(const std::string& name, const std::vector<std::string>& overrides, int num_envs) {
    if (num_envs < 1) throw ConfigError("num_envs: must be at least 1");
    const Config cfg = world_config(name, overrides);
    for (int i = 0; i < num_envs; ++i) envs_.push_back(make_env(cfg));
    episodes_.assign(num_envs, 0);
  }

  const EnvSpec& spec() const { return envs_.front()->spec(); }
  int num_envs() const { return static_cast<int>(envs_.size()); }

  FloatArray reset(uint64_t seed) {
    seed_ = seed;
    std::fill(episodes_.begin(), episodes_.end(), 0);
    FloatArray obs({num_envs(), spec().obs_dim});
    for (int i = 0; i < num_envs(); ++i) reset_one(i, obs.mutable_data() + static_cast<size_t>(i) * spec().obs_dim);
    return obs;
  }

  // -> obs (after any reset), rewards, costs, terminated, truncated, final_obs (the last observation of
  // each episode that ended in this step; other rows equal obs).
  pyb::tuple step(const FloatArray& actions) {
    const int n = num_envs(), d = spec().obs_dim, a = spec().act_dim;
    check_shape(actions, n, a, "actions");
    FloatArray obs({n, d}), final_obs({n, d});
    pyb::array_t<double> rewards(n), costs(n);
    pyb::array_t<bool> terminated(n), truncated(n);
    {
      const float* act = actions.data();
      float *o = obs.mutable_data(), *f = final_obs.mutable_data();
      double *rw = rewards.mutable_data(), *c = costs.mutable_data();
      bool *te = terminated.mutable_data(), *tr = truncated.mutable_data();
      pyb::gil_scoped_release nogil;
      for (int i = 0; i < n; ++i) {
        const size_t row = static_cast<size_t>(i) * d;
        const StepResult r = envs_[i]->step(act + static_cast<size_t>(i) * a, f + row);
        rw[i] = r.reward;
        c[i] = r.cost;
        te[i] = r.terminated;
        tr[i] = r.truncated;
        if (r.terminated || r.truncated)
          reset_one(i, o + row);
        else
          std::copy(f + row, f + row + d, o + row);
      }
    }
    return pyb::make_tuple(obs, rewards, costs, terminated, truncated, final_obs);
  }

 private:
  void reset_one(int i, float* obs) {
    envs_[i]->reset(derive_seed(seed_, static_cast<uint64_t>(i), episodes_[i]++), obs);
  }

  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<uint64_t> episodes_;
  uint64_t seed_ = 0;
};

pyb::dict spec_dict(const EnvSpec& s) {
  pyb::dict d;
  d["name"] = s.name;
  d["obs_dim"] = s.obs_dim;
  d["act_dim"] = s.act_dim;
  d["max_episode_steps"] = s.max_episode_steps;
  d["has_cost"] = s.has_cost;
  d["budget"] = s.budget;
  d["proximity_obs"] = s.proximity_obs;
  d["obs_low"] = s.obs_low;
  d["obs_high"] = s.obs_high;
  return d;
}

}  // namespace

void bind_worlds(pyb::module_& m) {
  m.def("worlds", [] {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& e : env_catalogue()) v.emplace_back(e.name, e.description);
    return v;
  }, "(name, description) of every world");

  pyb::class_<World>(m, "World")
      .def(pyb::init<const std::string&, const std::vector<std::string>&>(), pyb::arg("name"),
           pyb::arg("overrides") = std::vector<std::string>{})
      .def_property_readonly("spec", [](const World& w) { return spec_dict(w.spec()); })
      .def_property_readonly("renderable", &World::renderable)
      .def("config_yaml", &World::config_yaml)
      .def("reset", &World::reset, pyb::arg("seed"))
      .def("step", &World::step, pyb::arg("action"))
      .def("set_state", &World::set_state, pyb::arg("state"))
      .def("render", &World::render, pyb::arg("width"), pyb::arg("height"), pyb::arg("camera") = "");

  pyb::class_<VecWorld>(m, "VecWorld")
      .def(pyb::init<const std::string&, const std::vector<std::string>&, int>(), pyb::arg("name"),
           pyb::arg("overrides"), pyb::arg("num_envs"))
      .def_property_readonly("spec", [](const VecWorld& w) { return spec_dict(w.spec()); })
      .def_property_readonly("num_envs", &VecWorld::num_envs)
      .def("reset", &VecWorld::reset, pyb::arg("seed"))
      .def("step", &VecWorld::step, pyb::arg("actions"));
}

}  // namespace ss::py
