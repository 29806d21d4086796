// The YAML files under configs/ against the schema: every value they hold differs from what it
// overrides (an algo/env file: the schema default; an experiment file: the defaults composed with its
// algo and env files), and every value has its reason, a comment on its line or one opening its
// paragraph. The schema is the only home of a default.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "algos/registry.hpp"
#include "test_util.hpp"
#include "base/config.hpp"
#include "envs/registry.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(SAFESAC_SOURCE_DIR) / "configs";

struct Leaf {
  std::string key;
  YAML::Node value;
  int line = 0;  // 1-based
};

void flatten(const YAML::Node& map, const std::string& prefix, std::vector<Leaf>& out) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string key = prefix + it->first.Scalar();
    if (it->second.IsMap())
      flatten(it->second, key + ".", out);
    else
      out.push_back({key, it->second, it->first.Mark().line + 1});
  }
}

ConfigValue value_of(const KeySpec& spec, const YAML::Node& n) {
  if (n.IsSequence()) {
    std::string text;
    for (size_t i = 0; i < n.size(); ++i) text += (i ? "," : "") + n[i].Scalar();
    return parse_value(spec, text);
  }
  return parse_value(spec, n.IsNull() ? std::string() : n.Scalar());
}

// Whether line `line` (1-based) has a reason: a trailing comment, or a comment line above it in the
// same paragraph (no blank line between).
bool has_reason(const std::vector<std::string>& lines, int line) {
  const std::string& own = lines[line - 1];
  if (own.find(" #") != std::string::npos) return true;
  for (int i = line - 2; i >= 0; --i) {
    const std::string& l = lines[i];
    if (l.find_first_not_of(" \t") == std::string::npos) return false;
    if (l[l.find_first_not_of(" \t")] == '#') return true;
  }
  return false;
}

std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

bool is_selector(const std::string& key) { return key == "algo" || key == "env" || key == "experiment"; }

// Checks one file's leaves against `base` (what the file overrides); `prefix` is prepended to its keys.
void check_file(const fs::path& file, const std::string& prefix, const Schema& schema, const Config& base) {
  const std::vector<std::string> lines = read_lines(file);
  std::vector<Leaf> leaves;
  const YAML::Node root = YAML::LoadFile(file.string());
  if (root.IsMap()) flatten(root, prefix, leaves);
  for (const Leaf& leaf : leaves) {
    const std::string where = file.filename().string() + ":" + std::to_string(leaf.line);
    EXPECT_TRUE(has_reason(lines, leaf.line)) << where << ": " << leaf.key << " has no comment saying why";
    if (is_selector(leaf.key)) continue;
    const KeySpec* spec = schema.find(leaf.key);
    ASSERT_NE(spec, nullptr) << where << ": unknown key " << leaf.key;
    const ConfigValue value = value_of(*spec, leaf.value);
    EXPECT_NE(value, base.values().at(leaf.key))
        << where << ": " << leaf.key << " = " << format_value(value) << " is what it overrides already; drop it";
  }
}

std::vector<fs::path> yaml_files(const std::string& group) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kConfigs / group))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ConfigsDir, AlgoFilesHoldOnlyWhatDiffersFromTheSchema) {
  for (const auto& file : yaml_files("algo")) {
    const Schema schema = algo_schema(file.stem().string());
    check_file(file, "algo.", schema, defaults_of(schema));
  }
}

TEST(ConfigsDir, EnvFilesHoldOnlyWhatDiffersFromTheSchema) {
  for (const auto& file : yaml_files("env")) {
    const Schema schema = env_schema(file.stem().string());
    check_file(file, "env.", schema, defaults_of(schema));
  }
}

// Loaded as the world, an env file gives exactly its world's schema values: it describes, never retunes.
TEST(ConfigsDir, EnvFilesLoadAsTheirWorldsDefaults) {
  const test::TempDir dir("env-cfg");
  fs::create_directories(dir / "algo");
  std::ofstream(dir / "algo" / "none.yaml") << "# no algorithm keys\n";
  fs::create_directory_symlink(kConfigs / "env", dir / "env");
  const auto files = yaml_files("env");
  ASSERT_FALSE(files.empty());
  for (const auto& file : files) {
    const std::string name = file.stem().string();
    ConfigRequest req;
    req.config_dir = dir;
    req.default_algo = "none";
    req.default_env = name;
    const Config cfg = resolve_config(req, [](const std::string&, const std::string& env) { return env_schema(env); });
    const Schema schema = env_schema(name);
    const Config def = defaults_of(schema);
    for (const KeySpec& k : schema.keys())
      EXPECT_EQ(cfg.values().at(k.key), def.values().at(k.key)) << name << ": " << k.key;
  }
}

TEST(ConfigsDir, ExperimentFilesHoldOnlyWhatDiffersFromTheirAlgoAndEnv) {
  const auto files = yaml_files("experiment");
  ASSERT_FALSE(files.empty());
  for (const auto& file : files) {
    const YAML::Node root = YAML::LoadFile(file.string());
    const std::string algo = root["algo"] ? root["algo"].Scalar() : "safesac";
    const std::string env = root["env"] ? root["env"].Scalar() : "pendulum_safe";
    ConfigRequest without_experiment;
    without_experiment.config_dir = kConfigs;
    without_experiment.overrides = {"algo=" + algo, "env=" + env};
    const Config base = resolve_config(without_experiment, run_schema);
    check_file(file, "", run_schema(algo, env), base);
  }
}

// The check itself: a value equal to the default, or one without a comment, is caught.
TEST(ConfigsDir, TheCheckFindsARepeatedDefaultAndAMissingReason) {
  const test::TempDir dir("configs");
  std::ofstream(dir / "sac.yaml") << "# why: a reason\nbatch_size: 64\n\ngamma: 0.99\n";
  const std::vector<std::string> lines = read_lines(dir / "sac.yaml");
  EXPECT_TRUE(has_reason(lines, 2));
  EXPECT_FALSE(has_reason(lines, 4));
  const Schema schema = algo_schema("sac");
  EXPECT_EQ(value_of(*schema.find("algo.gamma"), YAML::Load("0.99")), defaults_of(schema).values().at("algo.gamma"));
  EXPECT_NE(value_of(*schema.find("algo.batch_size"), YAML::Load("64")),
            defaults_of(schema).values().at("algo.batch_size"));
}

}  // namespace
}  // namespace ss
