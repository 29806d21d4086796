// Configuration composition, parsing, validation and round trip (src/io/config.*).
#include "base/config.hpp"

#include <gtest/gtest.h>
#include "test_util.hpp"
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
#include <string>

namespace fs = std::filesystem;
using ss::Config;
using ss::ConfigError;
using ss::ConfigRequest;
using ss::ConfigValue;
using ss::Schema;

namespace {

// A test schema: common keys, per-algorithm keys, per-environment keys.
Schema test_schema(const std::string& algo, const std::string& env) {
  Schema s;
  s.integer("seed", 0, 0, 1e9, "random seed");
  s.integer("train.total_steps", 1000, 1, 1e9, "environment steps");
  s.real("train.eval_every", 0.5, 0, 1e6, "evaluation period");
  s.boolean("train.deterministic", false, "deterministic evaluation");
  s.string("train.device", "cpu", {}, "where to run");
  s.integer("train.offset", 0, -1000, 1000, "a signed integer");
  if (algo == "sac" || algo == "safesac") {
    s.integer("algo.batch_size", 256, 1, 65536, "minibatch size");
    s.real("algo.lr", 3e-4, 1e-8, 1.0, "learning rate");
    s.real("algo.tau", 0.005, 0, 1, "target smoothing");
    s.int_list("algo.actor_hidden", {256, 256}, 1, 4096, "actor hidden layer widths");
    s.real("algo.bias", 0.0, -10, 10, "a signed real");
  } else {
    throw ConfigError("algo: unknown algorithm '" + algo + "' (allowed: sac, safesac)");
  }
  if (algo == "safesac") {
    s.string("algo.beta_mode", "fixed", {"fixed", "tied", "budget"}, "how beta is chosen");
    s.real("algo.cost_limit", 25.0, 0, 1e6, "cost budget");
  }
  if (env == "pendulum" || env == "pendulum_safe") {
    s.real("env.max_torque", 2.0, 0, 100, "torque limit");
    s.integer("env.max_steps", 200, 1, 100000, "episode length");
  } else {
    throw ConfigError("env: unknown environment '" + env + "' (allowed: pendulum, pendulum_safe)");
  }
  if (env == "pendulum_safe") s.real("env.sector_lo", 0.1, -4, 4, "forbidden sector start");
  return s;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_.emplace(std::string("config-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    root_ = tmp_->path();
    dir_ = root_ / "configs";
    write(dir_ / "algo" / "sac.yaml", "batch_size: 128\nlr: 0.001\n");
    write(dir_ / "algo" / "safesac.yaml", "algo:\n  batch_size: 64\n  beta_mode: tied\n");
    write(dir_ / "env" / "pendulum.yaml", "max_torque: 2.5\n");
    write(dir_ / "env" / "pendulum_safe.yaml", "env:\n  max_steps: 300\n");
    write(dir_ / "experiment" / "quick.yaml",
          "algo: safesac\n"
          "env: pendulum_safe\n"
          "algo.actor_hidden: [64, 64]\n"
          "algo.batch_size: 32\n"
          "train:\n"
          "  total_steps: 10000\n");
  }

  ConfigRequest request(std::vector<std::string> overrides = {}) const {
    ConfigRequest r;
    r.config_dir = dir_;
    r.overrides = std::move(overrides);
    r.default_algo = "sac";
    r.default_env = "pendulum";
    return r;
  }
  Config resolve(std::vector<std::string> overrides = {}) const {
    return ss::resolve_config(request(std::move(overrides)), test_schema);
  }
  std::string resolve_error(std::vector<std::string> overrides) const {
    return error_of([&] { resolve(std::move(overrides)); });
  }
  std::string request_error(const ConfigRequest& r) const {
    return error_of([&] { ss::resolve_config(r, test_schema); });
  }

  std::optional<ss::test::TempDir> tmp_;
  fs::path root_, dir_;
};

// ---- composition ---------------------------------------------------------------------------

TEST_F(ConfigTest, AnEmptyMapSetsNothing) {
  // `{}` in a group file and in an experiment (it used to crash the group-file reader).
  write(dir_ / "algo" / "sac.yaml", "{}\n");
  write(dir_ / "experiment" / "nothing.yaml", "{}\n");
  Config c = resolve({"experiment=nothing"});
  EXPECT_EQ(c.get_int("algo.batch_size"), 256);
  EXPECT_EQ(c.get_int("train.total_steps"), 1000);
}

TEST_F(ConfigTest, DefaultsAndSelectors) {
  write(dir_ / "algo" / "sac.yaml", "");  // an empty file is fine
  Config c = resolve();
  EXPECT_EQ(c.get_string("algo"), "sac");
  EXPECT_EQ(c.get_string("env"), "pendulum");
  EXPECT_EQ(c.get_string("experiment"), "");
  EXPECT_EQ(c.get_int("algo.batch_size"), 256);
  EXPECT_EQ(c.get_int("seed"), 0);
  EXPECT_DOUBLE_EQ(c.get_real("algo.lr"), 3e-4);
  EXPECT_EQ(c.get_int_list("algo.actor_hidden"), (std::vector<int64_t>{256, 256}));
  EXPECT_FALSE(c.has("algo.beta_mode"));  // safesac-only key
  EXPECT_EQ(c.values().size(), test_schema("sac", "pendulum").keys().size() + 3);
}

TEST_F(ConfigTest, CompositionOrderEachLayerOverridesThePrevious) {
  // algo.batch_size and env.max_torque are set by each layer in turn; train.eval_every only by
  // the defaults; algo.lr by the algo file only.
  write(dir_ / "algo" / "sac.yaml", "batch_size: 128\nlr: 0.001\n");
  write(dir_ / "env" / "pendulum.yaml", "max_torque: 3\nmax_steps: 150\n");
  write(dir_ / "experiment" / "exp.yaml", "algo.batch_size: 64\nenv.max_torque: 4\nseed: 7\n");
  fs::path cfg_file = root_ / "run.yaml";
  write(cfg_file, "experiment: exp\nalgo.batch_size: 32\nenv:\n  max_torque: 5\n");

  // Defaults + algo file + env file.
  Config c = resolve();
  EXPECT_EQ(c.get_int("algo.batch_size"), 128);
  EXPECT_DOUBLE_EQ(c.get_real("algo.lr"), 0.001);
  EXPECT_DOUBLE_EQ(c.get_real("env.max_torque"), 3.0);
  EXPECT_EQ(c.get_int("env.max_steps"), 150);
  EXPECT_DOUBLE_EQ(c.get_real("train.eval_every"), 0.5);

  // + experiment.
  c = resolve({"experiment=exp"});
  EXPECT_EQ(c.get_string("experiment"), "exp");
  EXPECT_EQ(c.get_int("algo.batch_size"), 64);
  EXPECT_DOUBLE_EQ(c.get_real("env.max_torque"), 4.0);
  EXPECT_EQ(c.get_int("seed"), 7);
  EXPECT_DOUBLE_EQ(c.get_real("algo.lr"), 0.001);
  EXPECT_EQ(c.get_int("env.max_steps"), 150);

  // + config file (which itself chooses the experiment).
  ConfigRequest r = request();
  r.config_file = cfg_file;
  c = ss::resolve_config(r, test_schema);
  EXPECT_EQ(c.get_string("experiment"), "exp");
  EXPECT_EQ(c.get_int("algo.batch_size"), 32);
  EXPECT_DOUBLE_EQ(c.get_real("env.max_torque"), 5.0);
  EXPECT_EQ(c.get_int("seed"), 7);

  // + command line.
  r.overrides = {"algo.batch_size=16", "env.max_torque=6"};
  c = ss::resolve_config(r, test_schema);
  EXPECT_EQ(c.get_int("algo.batch_size"), 16);
  EXPECT_DOUBLE_EQ(c.get_real("env.max_torque"), 6.0);
  EXPECT_EQ(c.get_int("seed"), 7);
  EXPECT_DOUBLE_EQ(c.get_real("algo.lr"), 0.001);
  EXPECT_DOUBLE_EQ(c.get_real("train.eval_every"), 0.5);

  // The command line can also drop the experiment again.
  r.overrides = {"experiment="};
  c = ss::resolve_config(r, test_schema);
  EXPECT_EQ(c.get_string("experiment"), "");
  EXPECT_EQ(c.get_int("seed"), 0);
  EXPECT_EQ(c.get_int("algo.batch_size"), 32);
}

TEST_F(ConfigTest, NestedAlgoAndEnvFilesAccepted) {
  Config c = resolve({"algo=safesac", "env=pendulum_safe"});
  EXPECT_EQ(c.get_int("algo.batch_size"), 64);
  EXPECT_EQ(c.get_string("algo.beta_mode"), "tied");
  EXPECT_EQ(c.get_int("env.max_steps"), 300);
  EXPECT_DOUBLE_EQ(c.get_real("env.sector_lo"), 0.1);
}

TEST_F(ConfigTest, ExperimentSelectsAlgoAndEnv) {
  std::string seen_algo, seen_env;
  auto provider = [&](const std::string& a, const std::string& e) {
    seen_algo = a;
    seen_env = e;
    return test_schema(a, e);
  };
  ConfigRequest r = request({"experiment=quick"});
  Config c = ss::resolve_config(r, provider);
  EXPECT_EQ(seen_algo, "safesac");
  EXPECT_EQ(seen_env, "pendulum_safe");
  EXPECT_EQ(c.get_string("algo"), "safesac");
  EXPECT_EQ(c.get_string("env"), "pendulum_safe");
  EXPECT_EQ(c.get_string("experiment"), "quick");
  EXPECT_EQ(c.get_string("algo.beta_mode"), "tied");  // from configs/algo/safesac.yaml
  EXPECT_EQ(c.get_int("env.max_steps"), 300);         // from configs/env/pendulum_safe.yaml
  EXPECT_EQ(c.get_int("algo.batch_size"), 32);        // experiment beats the algo file
  EXPECT_EQ(c.get_int_list("algo.actor_hidden"), (std::vector<int64_t>{64, 64}));
  EXPECT_EQ(c.get_int("train.total_steps"), 10000);

  // The command line beats the experiment's choice of env.
  r.overrides.push_back("env=pendulum");
  c = ss::resolve_config(r, provider);
  EXPECT_EQ(seen_algo, "safesac");
  EXPECT_EQ(seen_env, "pendulum");
  EXPECT_DOUBLE_EQ(c.get_real("env.max_torque"), 2.5);
  EXPECT_FALSE(c.has("env.sector_lo"));

  // A config file's choice also beats the experiment's.
  fs::path f = root_ / "run.yaml";
  write(f, "experiment: quick\nalgo: sac\n");
  ConfigRequest r2 = request();
  r2.config_file = f;
  c = ss::resolve_config(r2, provider);
  EXPECT_EQ(seen_algo, "sac");
  EXPECT_EQ(seen_env, "pendulum_safe");
  EXPECT_EQ(c.get_string("algo"), "sac");
  EXPECT_FALSE(c.has("algo.beta_mode"));
  EXPECT_DOUBLE_EQ(c.get_real("algo.lr"), 0.001);  // configs/algo/sac.yaml
  EXPECT_EQ(c.get_int("algo.batch_size"), 32);     // experiment
}

TEST_F(ConfigTest, ExperimentCannotChooseAnExperiment) {
  write(dir_ / "experiment" / "loop.yaml", "experiment: quick\n");
  std::string err = resolve_error({"experiment=loop"});
  EXPECT_EQ(err.rfind("experiment:", 0), 0u) << err;
  EXPECT_NE(err.find("loop.yaml:1"), std::string::npos) << err;
}

TEST_F(ConfigTest, DuplicateOverridesLastWins) {
  Config c = resolve({"seed=1", "seed=2", "algo.batch_size=5", "seed=3"});
  EXPECT_EQ(c.get_int("seed"), 3);
  EXPECT_EQ(c.get_int("algo.batch_size"), 5);
}

TEST_F(ConfigTest, DuplicateKeyInsideOneFileRefused) {
  fs::path f = root_ / "run.yaml";
  write(f, "algo.batch_size: 1\nalgo:\n  batch_size: 2\n");
  ConfigRequest r = request();
  r.config_file = f;
  std::string err = request_error(r);
  EXPECT_EQ(err.rfind("algo.batch_size: given twice", 0), 0u) << err;
}

// ---- validation errors ---------------------------------------------------------------------

TEST_F(ConfigTest, UnknownKeyWithSuggestion) {
  std::string err = resolve_error({"algo.batchsize=3"});
  EXPECT_NE(err.find("unknown key 'algo.batchsize' (did you mean 'algo.batch_size'?)"), std::string::npos) << err;
  EXPECT_NE(err.find("command line"), std::string::npos) << err;

  write(dir_ / "algo" / "sac.yaml", "batch_size: 128\nlearning_rat: 0.1\n");
  err = resolve_error({});
  EXPECT_NE(err.find("unknown key 'algo.learning_rat'"), std::string::npos) << err;
  EXPECT_NE(err.find((dir_ / "algo" / "sac.yaml").string() + ":2"), std::string::npos) << err;

  // Far from every key: no suggestion.
  write(dir_ / "algo" / "sac.yaml", "batch_size: 128\n");
  err = resolve_error({"completely.different.thing=1"});
  EXPECT_NE(err.find("unknown key 'completely.different.thing'"), std::string::npos) << err;
  EXPECT_EQ(err.find("did you mean"), std::string::npos) << err;

  // A group is not a key.
  err = resolve_error({"train=1"});
  EXPECT_NE(err.find("unknown key 'train' (a group of keys: train.deterministic, "), std::string::npos) << err;

  // Missing group prefix: suggested by the last component.
  err = resolve_error({"total_steps=1"});
  EXPECT_NE(err.find("did you mean 'train.total_steps'"), std::string::npos) << err;
}

TEST_F(ConfigTest, WrongType) {
  std::string err = resolve_error({"algo.batch_size=abc"});
  EXPECT_EQ(err.rfind("algo.batch_size: 'abc' is not an integer", 0), 0u) << err;
  err = resolve_error({"algo.batch_size=1.5"});
  EXPECT_EQ(err.rfind("algo.batch_size: '1.5' is not an integer", 0), 0u) << err;
  err = resolve_error({"algo.lr=fast"});
  EXPECT_EQ(err.rfind("algo.lr: 'fast' is not a real", 0), 0u) << err;
  err = resolve_error({"train.deterministic=maybe"});
  EXPECT_EQ(err.rfind("train.deterministic:", 0), 0u) << err;
  err = resolve_error({"algo.batch_size="});
  EXPECT_EQ(err.rfind("algo.batch_size:", 0), 0u) << err;

  // Wrong shape in a file: a map or a list where a scalar is expected.
  fs::path f = root_ / "run.yaml";
  write(f, "seed: 1\nalgo.batch_size:\n  a: 1\n");
  ConfigRequest r = request();
  r.config_file = f;
  err = request_error(r);
  EXPECT_EQ(err.rfind("algo.batch_size: expected integer, got a map", 0), 0u) << err;
  EXPECT_NE(err.find(f.string()), std::string::npos) << err;
  write(f, "train:\n  total_steps: [1, 2]\n");
  err = request_error(r);
  EXPECT_EQ(err.rfind("train.total_steps: expected integer, got a list", 0), 0u) << err;
  EXPECT_NE(err.find(f.string() + ":2"), std::string::npos) << err;
  write(f, "algo: [sac]\n");
  err = request_error(r);
  EXPECT_EQ(err.rfind("algo: expected a name, got a list", 0), 0u) << err;
}

TEST_F(ConfigTest, OutOfRange) {
  std::string err = resolve_error({"train.total_steps=-5"});
  EXPECT_EQ(err.rfind("train.total_steps: -5 is out of range [1, 1000000000]", 0), 0u) << err;
  EXPECT_NE(err.find("command line"), std::string::npos) << err;
  err = resolve_error({"algo.tau=1.5"});
  EXPECT_EQ(err.rfind("algo.tau: 1.5 is out of range [0, 1]", 0), 0u) << err;
  // Inclusive bounds.
  Config c = resolve({"algo.tau=1", "train.total_steps=1000000000"});
  EXPECT_DOUBLE_EQ(c.get_real("algo.tau"), 1.0);
  EXPECT_EQ(c.get_int("train.total_steps"), 1000000000);
}

TEST_F(ConfigTest, NotAllowedString) {
  std::string err = resolve_error({"algo=safesac", "algo.beta_mode=foo"});
  EXPECT_EQ(err.rfind("algo.beta_mode: 'foo' is not allowed (allowed: fixed, tied, budget)", 0), 0u) << err;
  Config c = resolve({"algo=safesac", "algo.beta_mode=budget"});
  EXPECT_EQ(c.get_string("algo.beta_mode"), "budget");
}

TEST_F(ConfigTest, MalformedYamlReportsFileAndLine) {
  fs::path bad = dir_ / "algo" / "sac.yaml";
  write(bad, "batch_size: 128\nlr: 0.001\nactor_hidden: [64, 64\n");
  std::string err = resolve_error({});
  EXPECT_EQ(err.rfind(bad.string() + ":", 0), 0u) << err;
  EXPECT_NE(err.find("malformed YAML"), std::string::npos) << err;
  // The error is on (or reported at) line 3 or 4, 1-based: never the 0-based line 2.
  EXPECT_TRUE(err.find(bad.string() + ":3:") == 0 || err.find(bad.string() + ":4:") == 0) << err;

  write(bad, "batch_size: 128\n  lr: 1\n");
  err = resolve_error({});
  EXPECT_EQ(err.rfind(bad.string() + ":2:", 0), 0u) << err;

  ConfigRequest r = request();
  r.config_file = root_ / "does_not_exist.yaml";
  err = request_error(r);
  EXPECT_NE(err.find("does_not_exist.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("cannot read"), std::string::npos) << err;
}

TEST_F(ConfigTest, MissingSelectedFilesListAvailable) {
  std::string err = resolve_error({"algo=nope"});
  EXPECT_EQ(err.rfind("algo: unknown algorithm 'nope' (no " + (dir_ / "algo" / "nope.yaml").string() +
                          "; available: sac, safesac)",
                      0),
            0u)
      << err;
  err = resolve_error({"env=moon"});
  EXPECT_EQ(err.rfind("env: unknown environment 'moon'", 0), 0u) << err;
  EXPECT_NE(err.find("available: pendulum, pendulum_safe"), std::string::npos) << err;
  err = resolve_error({"experiment=huge"});
  EXPECT_EQ(err.rfind("experiment: unknown experiment 'huge'", 0), 0u) << err;
  EXPECT_NE(err.find("available: quick"), std::string::npos) << err;
  // Names cannot escape the config directory.
  err = resolve_error({"algo=../algo/sac"});
  EXPECT_EQ(err.rfind("algo: invalid name", 0), 0u) << err;
}

TEST_F(ConfigTest, SavedRunReadsLegacyValuesOfKeysItPredates) {
  // A key added after a run was made: its saved config.yaml lacks it. Reading the run gives the
  // legacy value (the behaviour it was made with), a fresh config the default, an override wins.
  auto provider = [](const std::string& a, const std::string& e) {
    Schema s = test_schema(a, e);
    s.boolean("algo.new_feature", true, "a feature added later").legacy("algo.new_feature", false);
    return s;
  };
  const fs::path saved = root_ / "run" / "config.yaml";
  write(saved, "algo: sac\nenv: pendulum\nseed: 3\nalgo.batch_size: 64\n");
  ConfigRequest r = request();
  r.config_file = saved;
  EXPECT_TRUE(ss::resolve_config(r, provider).get_bool("algo.new_feature"));  // a --config file: today's default
  r.saved_run = true;
  Config c = ss::resolve_config(r, provider);
  EXPECT_FALSE(c.get_bool("algo.new_feature"));
  EXPECT_EQ(c.get_int("algo.batch_size"), 64);
  r.overrides = {"algo.new_feature=true"};
  EXPECT_TRUE(ss::resolve_config(r, provider).get_bool("algo.new_feature"));
  // A saved config that has the key keeps its value.
  write(saved, "algo: sac\nenv: pendulum\nalgo.new_feature: true\n");
  r.overrides.clear();
  EXPECT_TRUE(ss::resolve_config(r, provider).get_bool("algo.new_feature"));
  Schema bad;
  bad.integer("k", 1, 0, 10, "k");
  EXPECT_THROW(bad.legacy("k", int64_t{11}), std::exception);
  EXPECT_THROW(bad.legacy("missing", int64_t{1}), std::logic_error);
}

TEST_F(ConfigTest, SchemaProviderErrorsPropagate) {
  write(dir_ / "algo" / "ppo.yaml", "");
  std::string err = resolve_error({"algo=ppo"});
  EXPECT_EQ(err, "algo: unknown algorithm 'ppo' (allowed: sac, safesac)");
}

TEST_F(ConfigTest, OverridesNeedEquals) {
  std::string err = resolve_error({"seed"});
  EXPECT_NE(err.find("'seed'"), std::string::npos) << err;
  EXPECT_NE(err.find("key=value"), std::string::npos) << err;
  err = resolve_error({"=5"});
  EXPECT_NE(err.find("empty key"), std::string::npos) << err;
  // An empty value is fine for a string.
  Config c = resolve({"train.device="});
  EXPECT_EQ(c.get_string("train.device"), "");
  // Values may contain '='.
  c = resolve({"train.device=a=b"});
  EXPECT_EQ(c.get_string("train.device"), "a=b");
}

// ---- int lists -----------------------------------------------------------------------------

TEST_F(ConfigTest, IntListFromYamlAndCommandLine) {
  write(dir_ / "algo" / "sac.yaml", "actor_hidden: [32, 48, 16]\n");
  EXPECT_EQ(resolve().get_int_list("algo.actor_hidden"), (std::vector<int64_t>{32, 48, 16}));
  write(dir_ / "algo" / "sac.yaml", "actor_hidden:\n  - 8\n  - 9\n");
  EXPECT_EQ(resolve().get_int_list("algo.actor_hidden"), (std::vector<int64_t>{8, 9}));
  write(dir_ / "algo" / "sac.yaml", "actor_hidden: 12\n");
  EXPECT_EQ(resolve().get_int_list("algo.actor_hidden"), (std::vector<int64_t>{12}));

  EXPECT_EQ(resolve({"algo.actor_hidden=[64,64]"}).get_int_list("algo.actor_hidden"),
            (std::vector<int64_t>{64, 64}));
  EXPECT_EQ(resolve({"algo.actor_hidden=[ 1, 2 ,3 ]"}).get_int_list("algo.actor_hidden"),
            (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(resolve({"algo.actor_hidden=64,32"}).get_int_list("algo.actor_hidden"),
            (std::vector<int64_t>{64, 32}));
  EXPECT_EQ(resolve({"algo.actor_hidden=7"}).get_int_list("algo.actor_hidden"), (std::vector<int64_t>{7}));

  std::string err = resolve_error({"algo.actor_hidden=[]"});
  EXPECT_EQ(err.rfind("algo.actor_hidden: empty list", 0), 0u) << err;
  err = resolve_error({"algo.actor_hidden=64,x"});
  EXPECT_EQ(err.rfind("algo.actor_hidden: element 2: 'x' is not an integer", 0), 0u) << err;
  err = resolve_error({"algo.actor_hidden=64,,64"});
  EXPECT_EQ(err.rfind("algo.actor_hidden: element 2", 0), 0u) << err;
  err = resolve_error({"algo.actor_hidden=[64,5000]"});
  EXPECT_EQ(err.rfind("algo.actor_hidden: element 2: 5000 is out of range [1, 4096]", 0), 0u) << err;

  write(dir_ / "algo" / "sac.yaml", "actor_hidden: []\n");
  err = resolve_error({});
  EXPECT_EQ(err.rfind("algo.actor_hidden: empty list", 0), 0u) << err;
  write(dir_ / "algo" / "sac.yaml", "actor_hidden: [64, 0]\n");
  err = resolve_error({});
  EXPECT_EQ(err.rfind("algo.actor_hidden: element 2: 0 is out of range", 0), 0u) << err;
  EXPECT_NE(err.find("sac.yaml:1"), std::string::npos) << err;
  write(dir_ / "algo" / "sac.yaml", "actor_hidden: [64, [1]]\n");
  err = resolve_error({});
  EXPECT_EQ(err.rfind("algo.actor_hidden: element 2", 0), 0u) << err;
}

// ---- round trip ----------------------------------------------------------------------------

TEST_F(ConfigTest, ToYamlRoundTrip) {
  for (const auto& overrides : std::vector<std::vector<std::string>>{
           {"algo.lr=0.1", "algo.tau=3e-4", "algo.bias=-2.5", "train.offset=-17", "train.eval_every=7",
            "train.deterministic=yes", "train.device=gpu:0 \"fast\" # not a comment", "algo.actor_hidden=400,300",
            "seed=123456789"},
           {"experiment=quick", "algo.bias=-0.1", "algo.tau=0.30000000000000004", "train.device=",
            "algo.beta_mode=budget", "env.sector_lo=-1e-7"},
           {"train.device=true", "algo.bias=1e-300", "train.eval_every=123456.789"},
           {"train.device=123", "algo.bias=-0", "train.eval_every=1e6"},
       }) {
    Config a = resolve(overrides);
    std::string text = a.to_yaml();
    fs::path f = root_ / "resolved.yaml";
    write(f, text);
    ConfigRequest r = request();
    r.config_file = f;
    Config b = ss::resolve_config(r, test_schema);
    EXPECT_EQ(a.values(), b.values()) << text;
    EXPECT_EQ(b.to_yaml(), text);
  }
}

TEST_F(ConfigTest, ToYamlFormat) {
  Config a = resolve({"algo.lr=0.1", "algo.tau=3e-4", "algo.bias=-2.5", "algo.actor_hidden=[64, 64]"});
  std::string y = a.to_yaml();
  EXPECT_EQ(y.rfind("algo: sac\nenv: pendulum\nexperiment: \"\"\n", 0), 0u) << y;
  EXPECT_NE(y.find("\nalgo.actor_hidden: [64, 64]\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nalgo.batch_size: 128\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nalgo.lr: 0.1\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nalgo.bias: -2.5\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nenv.max_torque: 2.5\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nseed: 0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\ntrain:\n  deterministic: false\n  device: cpu\n  eval_every: 0.5\n"), std::string::npos) << y;
  // Sorted: algo.* before env.* before seed before train.
  EXPECT_LT(y.find("algo.actor_hidden"), y.find("algo.tau"));
  EXPECT_LT(y.find("algo.tau"), y.find("env.max_steps"));
  EXPECT_LT(y.find("env.max_torque"), y.find("seed:"));
  EXPECT_LT(y.find("seed:"), y.find("train:"));
  // An integral real still reads as a real.
  Config b;
  b.set("x", 2.0);
  EXPECT_EQ(b.to_yaml(), "x: 2.0\n");
}

// ---- parse_value and getters ---------------------------------------------------------------

TEST(ParseValue, Scalars) {
  ss::KeySpec i{"k.i", ss::ValueType::integer, int64_t{0}, -1e18, 1e18, {}, "", std::nullopt};
  EXPECT_EQ(std::get<int64_t>(ss::parse_value(i, "42")), 42);
  EXPECT_EQ(std::get<int64_t>(ss::parse_value(i, "-42")), -42);
  EXPECT_EQ(std::get<int64_t>(ss::parse_value(i, "+7")), 7);
  EXPECT_EQ(std::get<int64_t>(ss::parse_value(i, "1e6")), 1000000);
  EXPECT_EQ(std::get<int64_t>(ss::parse_value(i, "2.5e3")), 2500);
  for (const char* bad : {"abc", "1.5", "1.0", "1e-3", "0x10", "1_000", "", "12abc", "nan", "- 1", "1e400"})
    EXPECT_THROW(ss::parse_value(i, bad), ConfigError) << bad;
  try {
    ss::parse_value(i, "abc");
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "k.i: 'abc' is not an integer");
  }

  ss::KeySpec r{"k.r", ss::ValueType::real, 0.0, -1e300, 1e300, {}, "", std::nullopt};
  EXPECT_DOUBLE_EQ(std::get<double>(ss::parse_value(r, "3e-4")), 3e-4);
  EXPECT_DOUBLE_EQ(std::get<double>(ss::parse_value(r, "5")), 5.0);
  EXPECT_DOUBLE_EQ(std::get<double>(ss::parse_value(r, "-.5")), -0.5);
  EXPECT_DOUBLE_EQ(std::get<double>(ss::parse_value(r, "+1.25")), 1.25);
  for (const char* bad : {"abc", "nan", "inf", "-inf", ".inf", "infinity", "1e999", "", "1.2.3", "0x1p3"})
    EXPECT_THROW(ss::parse_value(r, bad), ConfigError) << bad;

  ss::KeySpec b{"k.b", ss::ValueType::boolean, false, -1e300, 1e300, {}, "", std::nullopt};
  for (const char* t : {"true", "True", "TRUE", "yes", "YES"}) EXPECT_TRUE(std::get<bool>(ss::parse_value(b, t))) << t;
  for (const char* f : {"false", "False", "no", "No"}) EXPECT_FALSE(std::get<bool>(ss::parse_value(b, f))) << f;
  for (const char* bad : {"1", "0", "on", "maybe", ""}) EXPECT_THROW(ss::parse_value(b, bad), ConfigError) << bad;
}

TEST(ConfigGetters, ErrorsNameTheKey) {
  Config c;
  c.set("a.int", int64_t{3});
  c.set("a.real", 1.5);
  c.set("a.str", std::string("x"));
  EXPECT_DOUBLE_EQ(c.get_real("a.int"), 3.0);  // an integer is a real
  EXPECT_EQ(c.get_int("a.int"), 3);
  auto err = error_of([&] { c.get_int("a.real"); });
  EXPECT_EQ(err.rfind("a.real:", 0), 0u) << err;
  err = error_of([&] { c.get_string("a.missing"); });
  EXPECT_EQ(err.rfind("a.missing:", 0), 0u) << err;
  err = error_of([&] { c.get_bool("a.str"); });
  EXPECT_EQ(err.rfind("a.str:", 0), 0u) << err;
  err = error_of([&] { c.get_int_list("a.int"); });
  EXPECT_EQ(err.rfind("a.int:", 0), 0u) << err;
}

TEST(SchemaTest, AddReplacesAndChecksDefaults) {
  Schema s;
  s.integer("x", 1, 0, 10, "first");
  s.integer("x", 2, 0, 10, "second");
  ASSERT_EQ(s.keys().size(), 1u);
  EXPECT_EQ(s.find("x")->help, "second");
  EXPECT_EQ(s.find("y"), nullptr);
  EXPECT_THROW(s.integer("bad", 11, 0, 10, ""), std::logic_error);
  EXPECT_THROW(s.string("bad", "z", {"a", "b"}, ""), std::logic_error);
  EXPECT_THROW(s.int_list("bad", {}, 1, 10, ""), std::logic_error);
  s.add(ss::KeySpec{"r", ss::ValueType::real, int64_t{1}, 0, 5, {}, "", std::nullopt});  // int default coerced
  EXPECT_DOUBLE_EQ(std::get<double>(s.find("r")->default_value), 1.0);
  Schema t;
  t.real("r", 2.0, 0, 5, "").boolean("b", true, "");
  s.merge(t);
  EXPECT_EQ(s.keys().size(), 3u);
  EXPECT_DOUBLE_EQ(std::get<double>(s.find("r")->default_value), 2.0);
}

TEST(Describe, OneAlignedLinePerKey) {
  Schema s = test_schema("safesac", "pendulum");
  std::string d = ss::describe(s);
  std::vector<std::string> lines;
  for (size_t start = 0, nl; (nl = d.find('\n', start)) != std::string::npos; start = nl + 1)
    lines.push_back(d.substr(start, nl - start));
  ASSERT_EQ(lines.size(), s.keys().size() + 1);  // + header
  std::string beta;
  for (const auto& l : lines)
    if (l.find("algo.beta_mode") != std::string::npos) beta = l;
  EXPECT_NE(beta.find("string"), std::string::npos) << d;
  EXPECT_NE(beta.find("fixed|tied|budget"), std::string::npos) << d;
  EXPECT_NE(beta.find("how beta is chosen"), std::string::npos) << d;
  // The type column starts at the same offset on every line.
  size_t col = lines[0].find("TYPE");
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i][col - 1], ' ') << lines[i];
    EXPECT_NE(lines[i][col], ' ') << lines[i];
  }
  EXPECT_NE(d.find("[1, 1000000000]"), std::string::npos) << d;
}

TEST(DefaultConfigDir, EnvironmentVariableWins) {
  const char* old = std::getenv("SAFESAC_CONFIG_DIR");
  std::string saved = old ? old : "";
  ::setenv("SAFESAC_CONFIG_DIR", "/some/where/configs", 1);
  EXPECT_EQ(ss::default_config_dir(), fs::path("/some/where/configs"));
  ::unsetenv("SAFESAC_CONFIG_DIR");
  fs::path d = ss::default_config_dir();
  EXPECT_EQ(d.filename(), "configs");
  if (old) ::setenv("SAFESAC_CONFIG_DIR", saved.c_str(), 1);
}

TEST_F(ConfigTest, NoSideEffectsOnDisk) {
  auto listing = [&] {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(root_)) names.insert(e.path().string());
    return names;
  };
  auto before = listing();
  resolve({"experiment=quick", "seed=4"});
  resolve_error({"algo.batchsize=1"});
  EXPECT_EQ(listing(), before);
}

}  // namespace
