// Runs from Python: training (the CLI's train_run, with a Python environment behind the adapter if
// given), evaluation and export as the CLI's, and a run's policy as an object that acts on numpy
// batches. The GIL is released around every C++ loop; the adapter and the progress hook take it back
// only while Python code runs.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <csignal>
#include <memory>
#include <string>
#include <vector>

#include "envs/registry.hpp"
#include "python/bindings.hpp"
#include "python/python_env.hpp"
#include "python/python_object.hpp"
#include "rl/evaluation.hpp"
#include "run/evaluate_run.hpp"
#include "run/policy_export.hpp"
#include "run/resolve.hpp"
#include "run/run_reader.hpp"
#include "run/train_run.hpp"

namespace ss::py {

namespace pyb = pybind11;

namespace {

// Instances of a Python environment from `source.acquire()`, handed back with `source.release(env)`.
EnvFactory python_envs(const pyb::object& source, const EnvSpec& spec) {
  return [src = PythonObject(source), spec]() -> std::unique_ptr<Env> {
    pyb::gil_scoped_acquire gil;
    return std::make_unique<PythonEnv>(src.get().attr("acquire")(), src.get().attr("release"), spec);
  };
}

bool in_main_thread() {
  const pyb::module_ threading = pyb::module_::import("threading");
  return threading.attr("current_thread")().is(threading.attr("main_thread")());
}

pyb::object json_to_python(const nlohmann::json& j) {
  return pyb::module_::import("json").attr("loads")(j.dump());
}

// -> {"dir", "interrupted", "env_steps", "summary" (dict or None)}
pyb::dict train(const std::vector<std::string>& overrides, const std::string& config_file, const std::string& dir,
                bool overwrite, bool resume, const pyb::object& env_source, const pyb::object& progress,
                const pyb::object& started) {
  TrainRunRequest request;
  request.cfg = resume ? resume_config(dir, overrides) : resolve_run_config(overrides, config_file);
  request.dir = dir;
  request.overwrite = overwrite;
  request.resume = resume;
  if (!env_source.is_none()) request.make_env = python_envs(env_source, env_spec(request.cfg));
  if (!started.is_none())
    request.started = [hook = PythonObject(started)](const std::filesystem::path& dir) {
      pyb::gil_scoped_acquire gil;
      hook.get()(dir.string());
    };
  // Ctrl-C asks for a checkpoint and a stop (a second one raises KeyboardInterrupt at once); Python
  // delivers signals to its main thread only.
  if (in_main_thread()) request.stop_signals = {SIGINT};
  if (!progress.is_none()) {
    using clock = std::chrono::steady_clock;
    const int64_t total = request.cfg.get_int("train.total_steps");
    request.stop = [hook = PythonObject(progress), total, last = clock::time_point()](const TrainerState& st) mutable {
      const auto now = clock::now();
      if (now - last < std::chrono::milliseconds(200) && st.steps < total) return false;
      last = now;
      pyb::gil_scoped_acquire gil;
      return hook.get()(st.steps, total, st.last_return, st.last_cost, st.eval_return).cast<bool>();
    };
  }
  TrainRunOutcome outcome;
  {
    pyb::gil_scoped_release nogil;
    outcome = train_run(request);
  }
  request = TrainRunRequest();  // drops the Python objects while holding the GIL
  pyb::dict r;
  r["dir"] = outcome.dir.string();
  r["interrupted"] = outcome.result.interrupted;
  r["env_steps"] = outcome.result.env_steps;
  r["summary"] = outcome.summary ? json_to_python(outcome.summary->to_json()) : pyb::none();
  return r;
}

pyb::object evaluate(const std::string& run, int episodes, const std::vector<std::string>& overrides,
                     const std::string& checkpoint, const std::string& video, int video_steps, int video_episode,
                     const std::string& out, const pyb::object& env_source, bool sampled) {
  EvalRunRequest request{.run = run, .episodes = episodes, .video = video, .video_steps = video_steps,
                         .video_episode = video_episode, .checkpoint = checkpoint, .out = out,
                         .actions = sampled ? EvalActions::sampled : EvalActions::mean, .overrides = overrides};
  if (!env_source.is_none()) request.make_env = python_envs(env_source, env_spec(RunReader(run).config(overrides)));
  nlohmann::json j;
  {
    pyb::gil_scoped_release nogil;
    j = evaluate_run(request);
  }
  request = EvalRunRequest();  // make_env holds Python objects: they go while this thread holds the GIL
  return json_to_python(j);
}

// A run's trained agent, acting on numpy batches: obs (N, obs_dim) or (obs_dim,) float32 ->
// actions in [-1, 1] of the same leading shape. A C-contiguous (N, obs_dim) array is the engine's
// obs_dim x N column-major batch, read in place; the actions are written straight into the result.
class Policy {
 public:
  Policy(const std::string& run, const std::vector<std::string>& overrides, const std::string& checkpoint,
         bool prefer_checkpoint)
      : p_(RunReader(run).policy(overrides, checkpoint,
                                 prefer_checkpoint ? PolicyPreference::checkpoint_first
                                                   : PolicyPreference::agent_file_first)) {}

  pyb::array_t<float> act(const pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>& obs,
                          bool deterministic) {
    const int d = p_.spec.obs_dim, a = p_.spec.act_dim;
    const bool single = obs.ndim() == 1;
    if (!(single ? obs.shape(0) == d : obs.ndim() == 2 && obs.shape(1) == d))
      throw std::invalid_argument("obs: expected shape (" + std::to_string(d) + ",) or (N, " + std::to_string(d) +
                                  ")");
    const pyb::ssize_t n = single ? 1 : obs.shape(0);
    pyb::array_t<float> actions = single ? pyb::array_t<float>(a) : pyb::array_t<float>({n, static_cast<pyb::ssize_t>(a)});
    if (n == 0) return actions;
    const Eigen::Map<const nn::Matrix> in(obs.data(), d, n);
    Eigen::Map<nn::Matrix> out(actions.mutable_data(), a, n);
    {
      pyb::gil_scoped_release nogil;
      p_.agent->act(in, out, deterministic);
    }
    return actions;
  }

  const LoadedPolicy& loaded() const { return p_; }

 private:
  LoadedPolicy p_;
};

}  // namespace

void bind_runs(pyb::module_& m) {
  m.def("train", &train, pyb::arg("overrides"), pyb::arg("config_file"), pyb::arg("dir"), pyb::arg("overwrite"),
        pyb::arg("resume"), pyb::arg("env_source"), pyb::arg("progress"), pyb::arg("started"));
  m.def("evaluate", &evaluate, pyb::arg("run"), pyb::arg("episodes"), pyb::arg("overrides"), pyb::arg("checkpoint"),
        pyb::arg("video"), pyb::arg("video_steps"), pyb::arg("video_episode"), pyb::arg("out"), pyb::arg("env_source"),
        pyb::arg("sampled"));
  m.def(
      "export",
      [](const std::string& run, const std::string& out, const std::string& checkpoint, const std::string& ns) {
        ExportRequest r;
        r.run = run;
        r.out = out;
        r.checkpoint = checkpoint;
        r.ns = ns;
        return export_run(r);
      },
      pyb::arg("run"), pyb::arg("out"), pyb::arg("checkpoint"), pyb::arg("namespace"));
  m.def(
      "resolve", [](const std::vector<std::string>& overrides) { return resolve_run_config(overrides, "").to_yaml(); },
      pyb::arg("overrides"), "the fully resolved config.yaml of these key=value overrides");
  m.def("evaluation_seed", &evaluation_seed, pyb::arg("run_seed"),
        "episode k of a run's evaluations starts from derive_seed(evaluation_seed(seed), k)");
  m.def(
      "derive_seed", [](uint64_t seed, uint64_t a, uint64_t b) { return derive_seed(seed, a, b); },
      pyb::arg("seed"), pyb::arg("a"), pyb::arg("b") = 0);
  m.def("python_seed", &PythonEnv::python_seed, pyb::arg("seed"),
        "the seed the adapter passes to a Python environment's reset for a C++ episode seed");
  m.attr("hosted_env") = kHostedEnv;

  pyb::class_<Policy>(m, "Policy")
      .def(pyb::init<const std::string&, const std::vector<std::string>&, const std::string&, bool>(),
           pyb::arg("run"), pyb::arg("overrides"), pyb::arg("checkpoint"), pyb::arg("prefer_checkpoint"))
      .def("act", &Policy::act, pyb::arg("obs"), pyb::arg("deterministic") = true)
      .def_property_readonly("obs_dim", [](const Policy& p) { return p.loaded().spec.obs_dim; })
      .def_property_readonly("act_dim", [](const Policy& p) { return p.loaded().spec.act_dim; })
      .def_property_readonly("env", [](const Policy& p) { return p.loaded().spec.name; })
      .def_property_readonly("source", [](const Policy& p) { return p.loaded().source; })
      .def_property_readonly("env_steps", [](const Policy& p) { return p.loaded().env_steps; })
      .def_property_readonly("config_yaml", [](const Policy& p) { return p.loaded().cfg.to_yaml(); });
}

}  // namespace ss::py
