// safesac classifier-study env=NAME [--steps N] [--train-steps K] [--out DIR] [key=value ...]
// The report's offline experiment done right: transitions of a random policy, a train/test split
// by whole episodes (never shuffled transitions), the safety classifier trained alone with SafeSAC's
// loss (logits, class-balanced batches), and its held-out quality written to DIR/summary.json.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "algos/safesac.hpp"
#include "base/atomic_file.hpp"
#include "base/rng.hpp"
#include "cli/commands.hpp"
#include "envs/registry.hpp"
#include "rl/vec_env.hpp"
#include "run/resolve.hpp"

namespace ss::cli {

namespace {

struct StudyArgs {
  std::vector<std::string> overrides;
  int64_t steps = 200000;
  int train_steps = 20000;
  int eval_every = 2000;
  std::string out = "runs/classifier-study";
  // Exploration of the data-collecting random policy. "uniform": a fresh uniform action every step
  // (the report's data). "smooth": an AR(1) process u <- rho u + sqrt(1 - rho^2) n, n ~ N(0, 1),
  // action = clip(u, -1, 1): still random and state-independent, but it drives a robot around instead
  // of making it jitter in place, so far more episodes reach obstacles.
  std::string policy = "smooth";
  double rho = 0.95;
  bool overwrite = false;
};

nlohmann::json to_json(const ClassificationMetrics& m) {
  nlohmann::json calibration = nlohmann::json::array();
  for (const auto& b : m.calibration)
    calibration.push_back({{"lo", b.lo}, {"hi", b.hi}, {"count", b.count}, {"weight", b.weight},
                           {"mean_predicted_unsafe", b.weight > 0 ? b.mean_predicted : 0.0},
                           {"observed_unsafe", b.weight > 0 ? b.observed_unsafe : 0.0}});
  return {{"auc", m.auc},
          {"recall_unsafe", m.recall_unsafe},
          {"precision_unsafe", m.precision_unsafe},
          {"specificity", m.specificity},
          {"accuracy", m.accuracy},
          {"balanced_accuracy", m.balanced_accuracy},
          {"unsafe_fraction", m.unsafe_fraction},
          {"test_unsafe", m.n_unsafe},
          {"test_safe", m.n_safe},
          {"calibration", calibration}};
}

void run_study(StudyArgs args) {
  std::vector<std::string> overrides = {"algo=safesac"};
  overrides.insert(overrides.end(), args.overrides.begin(), args.overrides.end());
  const Config cfg = resolve_run_config(overrides, "");
  auto probe = make_env(cfg);
  const EnvSpec spec = probe->spec();
  if (!spec.has_cost) throw ConfigError("env: '" + spec.name + "' has no cost to classify");
  const SafeSacConfig scfg = safesac_config_from(cfg, spec);
  if (scfg.classifier.holdout_every <= 0)
    throw ConfigError("algo.holdout_every: must be > 0 for a study (it defines the test episodes)");

  const std::filesystem::path out(args.out);
  if (std::filesystem::exists(out / "summary.json") && !args.overwrite)
    throw std::runtime_error(out.string() + " already holds a study; choose another --out or pass --overwrite");
  std::filesystem::create_directories(out);
  write_file_atomic(out / "config.yaml", cfg.to_yaml());

  const uint64_t seed = static_cast<uint64_t>(cfg.get_int("seed"));
  const int n_envs = static_cast<int>(cfg.get_int("train.num_envs"));
  std::vector<std::unique_ptr<Env>> envs;
  for (int i = 0; i < n_envs; ++i) envs.push_back(make_env(cfg));
  VecEnv vec(std::move(envs), derive_seed(seed, 1));
  ReplayBuffer data(spec.obs_dim, spec.act_dim, args.steps);
  Rng policy_rng(derive_seed(seed, 2)), learn_rng(derive_seed(seed, 3));
  nn::Matrix action(spec.act_dim, n_envs);
  std::vector<EpisodeEnd> ended;
  const auto t0 = std::chrono::steady_clock::now();
  vec.reset_all();
  const bool smooth = args.policy == "smooth";
  const double innovation = std::sqrt(1.0 - args.rho * args.rho);
  std::vector<double> u(static_cast<size_t>(action.size()), 0.0);
  if (smooth)
    for (double& v : u) v = policy_rng.normal();
  while (data.size() < args.steps) {
    for (Eigen::Index k = 0; k < action.size(); ++k) {
      if (smooth) {
        u[k] = args.rho * u[k] + innovation * policy_rng.normal();
        action.data()[k] = static_cast<float>(std::clamp(u[k], -1.0, 1.0));
      } else {
        action.data()[k] = static_cast<float>(policy_rng.uniform(-1, 1));
      }
    }
    vec.step(action, &data, ended);
  }
  // How many whole episodes carry the unsafe class on each side of the split: with a handful the
  // classifier can only memorise them.
  std::set<int64_t> unsafe_train_episodes, unsafe_test_episodes;
  SafetyClassifier split_rule(spec.obs_dim, spec.act_dim, scfg.classifier, 1, learn_rng);
  for (int64_t i = 0; i < data.size(); ++i)
    if (data.cost_at(i) > 0.0)
      (split_rule.is_holdout(data.episode_at(i)) ? unsafe_test_episodes : unsafe_train_episodes).insert(data.episode_at(i));
  const double collect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "%s\n",
               fmt::format("collected {} transitions ({} episodes, {:.2f}% unsafe; episodes with unsafe steps: {} "
                           "train, {} test) in {:.1f} s",
                           data.size(), vec.episodes_started(), 100.0 * data.num_unsafe() / data.size(),
                           unsafe_train_episodes.size(), unsafe_test_episodes.size(), collect_s)
                   .c_str());

  SafetyClassifier classifier(spec.obs_dim, spec.act_dim, scfg.classifier, scfg.classifier.batch_size, learn_rng);
  nlohmann::json curve = nlohmann::json::array();
  for (int step = 1; step <= args.train_steps; ++step) {
    classifier.train_step(data, learn_rng);
    if (step % args.eval_every == 0 || step == args.train_steps) {
      const ClassificationMetrics m = classifier.evaluate_all_holdout(data);
      curve.push_back({{"step", step}, {"loss", classifier.last_loss()}, {"auc", m.auc},
                       {"recall_unsafe", m.recall_unsafe}, {"balanced_accuracy", m.balanced_accuracy}});
      std::fprintf(stderr, "%s\n", fmt::format("step {:6d}  loss {:.4f}  test auc {:.4f}  recall_unsafe {:.3f}",
                                               step, classifier.last_loss(), m.auc, m.recall_unsafe)
                                       .c_str());
    }
  }
  const ClassificationMetrics final_metrics = classifier.evaluate_all_holdout(data);
  nlohmann::json summary = to_json(final_metrics);
  summary["env"] = spec.name;
  summary["seed"] = cfg.get_int("seed");
  summary["transitions"] = data.size();
  summary["episodes"] = vec.episodes_started();
  summary["buffer_unsafe_fraction"] = static_cast<double>(data.num_unsafe()) / static_cast<double>(data.size());
  summary["holdout_every"] = scfg.classifier.holdout_every;
  summary["policy"] = args.policy;
  if (smooth) summary["policy_rho"] = args.rho;
  summary["train_episodes_with_unsafe"] = unsafe_train_episodes.size();
  summary["test_episodes_with_unsafe"] = unsafe_test_episodes.size();
  summary["train_steps"] = args.train_steps;
  summary["split"] = "by episode: every holdout_every-th episode is the test set";
  summary["curve"] = curve;
  write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
  fmt::print("auc {:.4f}  recall_unsafe {:.3f}  precision_unsafe {:.3f}  balanced_accuracy "
             "{:.3f}  unsafe_fraction {:.4f}; written to {}\n",
             final_metrics.auc, final_metrics.recall_unsafe, final_metrics.precision_unsafe,
             final_metrics.balanced_accuracy, final_metrics.unsafe_fraction,
             (out / "summary.json").string());
}

}  // namespace

void add_classifier_study_command(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand("classifier-study", "Train the safety classifier alone on random-policy data");
  cmd->add_option("--steps", args->steps, "transitions to collect with a uniform random policy")
      ->check(CLI::Range(int64_t{1000}, int64_t{100000000}));
  cmd->add_option("--train-steps", args->train_steps, "classifier gradient steps")->check(CLI::Range(1, 100000000));
  cmd->add_option("--eval-every", args->eval_every, "gradient steps between test evaluations")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--policy", args->policy, "data-collecting random policy: smooth (AR(1) actions) or uniform (i.i.d.)")
      ->check(CLI::IsMember({"smooth", "uniform"}));
  cmd->add_option("--rho", args->rho, "smooth policy: AR(1) coefficient (0: i.i.d. Gaussian)")->check(CLI::Range(0.0, 0.999));
  cmd->add_option("--out", args->out, "output directory");
  cmd->add_flag("--overwrite", args->overwrite, "replace an earlier study in --out");
  cmd->add_option("overrides", args->overrides, "env=NAME and algo.* classifier keys (classifier_hidden, ...)");
  cmd->callback([args] { run_study(*args); });
}

}  // namespace ss::cli
