// A settings struct listed once (base/settings.hpp): declared from a struct of defaults, read back.
#include "base/settings.hpp"

#include <gtest/gtest.h>
#include "test_util.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using ss::Config;
using ss::ConfigRequest;
using ss::Schema;

enum class Shape { round, square };

struct Example {
  double size = 0.5;
  int count = 3;
  uint64_t world_seed = 7;
  bool visible = true;
  Shape shape = Shape::square;
  double weights[2] = {0.25, 0.75};
};

template <class Visitor>
void example_settings(Visitor& v, Example& e) {
  v.real("env.size", e.size, 0.0, 10.0, "size");
  v.integer("env.count", e.count, 0, 100, "count");
  v.integer("env.world_seed", e.world_seed, 0, 1e12, "seed of the world");
  v.boolean("env.visible", e.visible, "visible");
  v.choice("env.shape", e.shape, ss::SettingChoices<Shape>{{"round", Shape::round}, {"square", Shape::square}},
           "shape");
  v.real("env.weight_a", e.weights[0], 0.0, 1.0, "first weight");
  v.real("env.weight_b", e.weights[1], 0.0, 1.0, "second weight");
}

Schema example_schema(const Example& defaults) {
  Schema s;
  s.integer("seed", 0, 0, 1e9, "seed");
  Example d = defaults;
  ss::DeclareSettings declare(s);
  example_settings(declare, d);
  return s;
}

// Resolves through configs/ files that set nothing, so every value is the schema's or an override's.
Config resolve(const Example& defaults, std::vector<std::string> overrides) {
  const ss::test::TempDir tmp("settings");
  const std::filesystem::path dir = tmp.path() / "configs";
  for (const char* file : {"algo/a.yaml", "env/e.yaml"}) {
    std::filesystem::create_directories((dir / file).parent_path());
    std::ofstream(dir / file) << "{}\n";
  }
  ConfigRequest req;
  req.config_dir = dir;
  req.overrides = std::move(overrides);
  req.default_algo = "a";
  req.default_env = "e";
  return ss::resolve_config(req, [&](const std::string&, const std::string&) { return example_schema(defaults); });
}

std::string refusal(const Example& defaults, std::vector<std::string> overrides) {
  try {
    resolve(defaults, std::move(overrides));
  } catch (const ss::ConfigError& e) {
    return e.what();
  }
  return "<accepted>";
}

Example read(const Config& cfg) {
  Example e{};
  e.size = -1;  // every field is overwritten by the read, whatever it held
  e.count = -1;
  e.world_seed = 0;
  e.visible = false;
  e.shape = Shape::round;
  e.weights[0] = e.weights[1] = -1;
  ss::ReadSettings reader(cfg);
  example_settings(reader, e);
  return e;
}

TEST(Settings, TheDeclaredDefaultsAreTheStructsValues) {
  Example world;
  world.size = 2.5;
  world.shape = Shape::round;
  const Schema s = example_schema(world);
  ASSERT_NE(s.find("env.size"), nullptr);
  EXPECT_EQ(std::get<double>(s.find("env.size")->default_value), 2.5);
  EXPECT_EQ(std::get<int64_t>(s.find("env.world_seed")->default_value), 7);
  EXPECT_EQ(std::get<std::string>(s.find("env.shape")->default_value), "round");
  EXPECT_EQ(s.find("env.shape")->allowed, (std::vector<std::string>{"round", "square"}));
  EXPECT_EQ(std::get<double>(s.find("env.weight_b")->default_value), 0.75);
}

TEST(Settings, ReadingGivesBackTheDefaultsOrTheOverrides) {
  const Example defaults;
  const Example same = read(resolve(defaults, {}));
  EXPECT_EQ(same.size, 0.5);
  EXPECT_EQ(same.count, 3);
  EXPECT_EQ(same.world_seed, 7u);
  EXPECT_TRUE(same.visible);
  EXPECT_EQ(same.shape, Shape::square);
  EXPECT_EQ(same.weights[0], 0.25);
  EXPECT_EQ(same.weights[1], 0.75);

  const Example changed = read(resolve(defaults, {"env.size=4", "env.count=9", "env.world_seed=123456789012",
                                                  "env.visible=false", "env.shape=round", "env.weight_b=0.5"}));
  EXPECT_EQ(changed.size, 4.0);
  EXPECT_EQ(changed.count, 9);
  EXPECT_EQ(changed.world_seed, 123456789012u);
  EXPECT_FALSE(changed.visible);
  EXPECT_EQ(changed.shape, Shape::round);
  EXPECT_EQ(changed.weights[1], 0.5);
}

TEST(Settings, TheSchemaStillRefusesWhatTheListDoesNotAllow) {
  const Example defaults;
  EXPECT_NE(refusal(defaults, {"env.shape=triangle"}).find("env.shape"), std::string::npos);
  EXPECT_NE(refusal(defaults, {"env.size=11"}).find("env.size"), std::string::npos);
  EXPECT_EQ(refusal(defaults, {"env.size=9"}), "<accepted>");
}

}  // namespace
