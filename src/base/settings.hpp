#pragma once
// A typed settings struct whose keys are listed once. One function template names each field with its
// key, range and help, and is run with either visitor:
//   DeclareSettings adds every key to a Schema, its default being the field's value in the struct passed
//                   (a struct of defaults, such as one world's description);
//   ReadSettings    fills the struct from a resolved Config.
// So a key cannot be declared under one name and read under another, nor declared and never read.
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/config.hpp"

namespace ss {

template <class E>
using SettingChoices = std::vector<std::pair<std::string, E>>;

class DeclareSettings {
 public:
  explicit DeclareSettings(Schema& schema) : schema_(schema) {}

  template <class I>
  void integer(const std::string& key, I& field, double min, double max, std::string help) {
    static_assert(std::is_integral_v<I>);
    schema_.integer(key, static_cast<int64_t>(field), min, max, std::move(help));
  }
  void real(const std::string& key, double& field, double min, double max, std::string help) {
    schema_.real(key, field, min, max, std::move(help));
  }
  void boolean(const std::string& key, bool& field, std::string help) { schema_.boolean(key, field, std::move(help)); }
  template <class E>
  void choice(const std::string& key, E& field, const SettingChoices<E>& choices, std::string help) {
    std::vector<std::string> names;
    std::string def;
    for (const auto& [name, value] : choices) {
      names.push_back(name);
      if (value == field) def = name;
    }
    schema_.string(key, def, std::move(names), std::move(help));
  }

 private:
  Schema& schema_;
};

class ReadSettings {
 public:
  explicit ReadSettings(const Config& config) : config_(config) {}

  template <class I>
  void integer(const std::string& key, I& field, double, double, const std::string&) {
    static_assert(std::is_integral_v<I>);
    field = static_cast<I>(config_.get_int(key));
  }
  void real(const std::string& key, double& field, double, double, const std::string&) {
    field = config_.get_real(key);
  }
  void boolean(const std::string& key, bool& field, const std::string&) { field = config_.get_bool(key); }
  // The schema admits only the listed names, so one of them matches.
  template <class E>
  void choice(const std::string& key, E& field, const SettingChoices<E>& choices, const std::string&) {
    const std::string name = config_.get_string(key);
    for (const auto& [choice_name, value] : choices)
      if (choice_name == name) field = value;
  }

 private:
  const Config& config_;
};

}  // namespace ss
