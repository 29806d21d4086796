// Configuration composition, parsing and validation. See config.hpp for the contract.
//
// Accepted YAML (all files):
//   * configs/algo/<name>.yaml: keys relative to "algo." (`batch_size: 256`), either flat, nested
//     (`lagrange: {lr: 0.1}`) or dotted (`lagrange.lr: 0.1`); or the whole file wrapped in a single
//     top-level `algo:` map. configs/env/<name>.yaml likewise relative to "env.".
//   * experiment files and --config files: full trees. A top-level scalar `algo:`, `env:` or
//     `experiment:` selects; any other key is a dotted path, given nested, dotted, or mixed
//     (`algo.batch_size: 100`, `train: {total_steps: 10}`, `train.total_steps: 10`). A top-level
//     `algo:` whose value is a map is read as algo.* parameters (it does not select).
// Scalars are interpreted by the schema type, not by YAML tags, so `"256"` is an integer for an
// integer key and `123` is a string for a string key.
//
// Integers: optional sign and decimal digits; scientific notation ("1e6", "2.5e5") is accepted
// only when the value is an exact integer of magnitude <= 2^53. "1.5", "1.0", "0x10", "1_000"
// are refused. Reals: anything std::from_chars reads in general format (plus a leading '+'),
// finite only. Booleans: true/false/yes/no, case-insensitive.
#include "base/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

namespace ss {
namespace {

namespace fs = std::filesystem;

// In ValueType's order.
const char* type_name(ValueType t) {
  static constexpr const char* kNames[] = {"integer", "real", "boolean", "string", "integer list"};
  return kNames[static_cast<int>(t)];
}

// ValueType enumerators are in the order of the ConfigValue alternatives.
const char* held_type_name(const ConfigValue& v) { return type_name(static_cast<ValueType>(v.index())); }

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Shortest representation that reads back to the same double.
std::string shortest_real(double v) { return fmt::format("{}", v); }

// Range bounds: integral values as integers, others in shortest real form.
std::string format_bound(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e18)
    return std::to_string(static_cast<int64_t>(v));
  return shortest_real(v);
}

bool unbounded_min(double v) { return v <= -1e300; }
bool unbounded_max(double v) { return v >= 1e300; }

std::string format_range(double min, double max) {
  return "[" + format_bound(min) + ", " + format_bound(max) + "]";
}

bool is_yaml_special_word(const std::string& s) {
  static const std::set<std::string> words = {"null", "~", "true", "false", "yes", "no", "on", "off",
                                              "y", "n", ".inf", "-.inf", "+.inf", ".nan"};
  return words.count(lower(s)) != 0;
}

bool looks_numeric(const std::string& s) {
  double d;
  const char* b = s.data();
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) ++b;
  auto res = std::from_chars(b, s.data() + s.size(), d);
  return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

// A YAML scalar for `s`: plain when unambiguous, otherwise double-quoted with escapes.
std::string yaml_string(const std::string& s) {
  bool plain = !s.empty() && !is_yaml_special_word(s) && !looks_numeric(s);
  if (plain) {
    unsigned char c0 = static_cast<unsigned char>(s[0]);
    if (!(std::isalnum(c0) || c0 == '_' || c0 == '/' || c0 == '.')) plain = false;
    for (char ch : s) {
      unsigned char c = static_cast<unsigned char>(ch);
      if (!(std::isalnum(c) || c == '_' || c == '.' || c == '/' || c == '-' || c == '+')) {
        plain = false;
        break;
      }
    }
  }
  if (plain) return s;
  std::string out = "\"";
  for (char ch : s) {
    unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f)
          out += fmt::format("\\x{:02x}", c);
        else
          out += ch;
    }
  }
  out += "\"";
  return out;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// ---- scalar parsing ---------------------------------------------------------------------------

// Parses an integer; on failure returns an explanation (without the key).
std::optional<std::string> parse_integer(const std::string& raw, int64_t& out) {
  std::string t = trim(raw);
  if (t.empty()) return std::string("empty value is not an integer");
  std::string digits = t;
  if (digits[0] == '+') digits.erase(0, 1);
  bool plain = !digits.empty();
  for (size_t i = 0; i < digits.size(); ++i) {
    char c = digits[i];
    if (!(std::isdigit(static_cast<unsigned char>(c)) || (i == 0 && c == '-' && digits.size() > 1))) {
      plain = false;
      break;
    }
  }
  if (plain) {
    auto res = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    if (res.ec == std::errc::result_out_of_range)
      return fmt::format("'{}' is too large for a 64-bit integer", t);
    if (res.ec != std::errc() || res.ptr != digits.data() + digits.size())
      return fmt::format("'{}' is not an integer", t);
    return std::nullopt;
  }
  // Scientific notation denoting an exact integer, e.g. "1e6".
  if (digits.find_first_of("eE") != std::string::npos &&
      digits.find_first_not_of("0123456789.eE+-") == std::string::npos) {
    double d;
    auto res = std::from_chars(digits.data(), digits.data() + digits.size(), d);
    if (res.ec == std::errc() && res.ptr == digits.data() + digits.size() && std::isfinite(d) &&
        d == std::floor(d) && std::fabs(d) <= 9007199254740992.0) {
      out = static_cast<int64_t>(d);
      return std::nullopt;
    }
  }
  return fmt::format("'{}' is not an integer", t);
}

std::optional<std::string> parse_real(const std::string& raw, double& out) {
  std::string t = trim(raw);
  if (t.empty()) return std::string("empty value is not a real number");
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (*b == '+') ++b;
  auto res = std::from_chars(b, e, out);
  if (res.ec == std::errc::result_out_of_range)
    return fmt::format("'{}' is out of the range of a double", t);
  if (res.ec != std::errc() || res.ptr != e || b == e)
    return fmt::format("'{}' is not a real number", t);
  if (!std::isfinite(out)) return fmt::format("'{}' is not a finite real number", t);
  return std::nullopt;
}

std::optional<std::string> parse_bool(const std::string& raw, bool& out) {
  std::string t = lower(trim(raw));
  if (t == "true" || t == "yes") {
    out = true;
    return std::nullopt;
  }
  if (t == "false" || t == "no") {
    out = false;
    return std::nullopt;
  }
  return fmt::format("'{}' is not a boolean (use true/false or yes/no)", trim(raw));
}

std::optional<std::string> check_range(const KeySpec& spec, double v, const std::string& shown) {
  if (v < spec.min || v > spec.max)
    return fmt::format("{} is out of range {}", shown, format_range(spec.min, spec.max));
  return std::nullopt;
}

[[noreturn]] void fail(const KeySpec& spec, const std::string& why) {
  throw ConfigError(spec.key + ": " + why);
}

int64_t list_element(const KeySpec& spec, const std::string& text, size_t index) {
  int64_t v = 0;
  if (auto err = parse_integer(text, v)) fail(spec, fmt::format("element {}: {}", index + 1, *err));
  if (auto err = check_range(spec, static_cast<double>(v), std::to_string(v)))
    fail(spec, fmt::format("element {}: {}", index + 1, *err));
  return v;
}

ConfigValue check_string(const KeySpec& spec, const std::string& s) {
  if (!spec.allowed.empty() && std::find(spec.allowed.begin(), spec.allowed.end(), s) == spec.allowed.end())
    fail(spec, fmt::format("'{}' is not allowed (allowed: {})", s, join(spec.allowed, ", ")));
  return s;
}

// ---- YAML loading ----------------------------------------------------------------------------

// One value from one layer, before the schema is known.
struct Entry {
  std::string key;
  std::optional<YAML::Node> node;  // from a file
  std::string text;                // from the command line
  std::string where;               // "in FILE:LINE" or "on the command line"
};

struct Layer {
  std::string name;  // for messages
  std::vector<Entry> entries;
};

std::string where_in(const fs::path& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line >= 0) return fmt::format("in {}:{}", file.string(), m.line + 1);
  return "in " + file.string();
}

std::string with_where(const std::string& msg, const std::string& where) {
  return msg + " (" + where + ")";
}

YAML::Node load_yaml(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot read file: {}", file.string(), std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(fmt::format("{}: error while reading file", file.string()));
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    if (e.mark.line >= 0)
      throw ConfigError(fmt::format("{}:{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1,
                                    e.mark.column + 1, e.msg));
    throw ConfigError(fmt::format("{}: malformed YAML: {}", file.string(), e.msg));
  }
}

void flatten(const YAML::Node& map, const std::string& prefix, const fs::path& file, std::vector<Entry>& out) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node k = it->first;  // copies: the iterator's operator-> yields a temporary
    const YAML::Node v = it->second;
    if (!k.IsScalar())
      throw ConfigError(fmt::format("{}: keys must be plain strings ({})", prefix.empty() ? file.string() : prefix,
                                    where_in(file, k)));
    std::string key = prefix + k.Scalar();
    if (v.IsMap() && v.size() > 0) {
      flatten(v, key + ".", file, out);
    } else {
      Entry e;
      e.key = key;
      e.node = v;
      e.where = where_in(file, k);
      out.push_back(std::move(e));
    }
  }
}

void reject_duplicates(const std::vector<Entry>& entries) {
  std::map<std::string, const Entry*> seen;
  for (const auto& e : entries) {
    auto [it, fresh] = seen.emplace(e.key, &e);
    if (!fresh)
      throw ConfigError(fmt::format("{}: given twice ({}, and again {})", e.key, it->second->where, e.where));
  }
}

// A file whose keys are relative to `group.` (algo/env files).
Layer load_group_file(const fs::path& file, const std::string& group) {
  Layer layer{file.string(), {}};
  YAML::Node root = load_yaml(file);
  if (root.IsNull()) return layer;
  if (!root.IsMap())
    throw ConfigError(fmt::format("{}: expected a map of {}.* keys at the top level ({})", file.string(), group,
                                  where_in(file, root)));
  if (root.size() == 0) return layer;  // `{}`: a file that sets nothing
  const YAML::Node first_key = root.begin()->first;
  const YAML::Node first_value = root.begin()->second;
  if (root.size() == 1 && first_key.IsScalar() && first_key.Scalar() == group && first_value.IsMap()) {
    flatten(first_value, group + ".", file, layer.entries);
  } else {
    flatten(root, group + ".", file, layer.entries);
  }
  reject_duplicates(layer.entries);
  return layer;
}

// A full-tree file (experiment or --config).
Layer load_tree_file(const fs::path& file) {
  Layer layer{file.string(), {}};
  YAML::Node root = load_yaml(file);
  if (root.IsNull()) return layer;
  if (!root.IsMap())
    throw ConfigError(fmt::format("{}: expected a map of keys at the top level ({})", file.string(),
                                  where_in(file, root)));
  flatten(root, "", file, layer.entries);
  reject_duplicates(layer.entries);
  return layer;
}

Layer parse_overrides(const std::vector<std::string>& overrides) {
  Layer layer{"command line", {}};
  for (const auto& tok : overrides) {
    auto eq = tok.find('=');
    if (eq == std::string::npos)
      throw ConfigError(fmt::format("override '{}' is not of the form key=value", tok));
    std::string key = trim(tok.substr(0, eq));
    if (key.empty()) throw ConfigError(fmt::format("override '{}' has an empty key", tok));
    Entry e;
    e.key = key;
    e.text = tok.substr(eq + 1);
    e.where = "on the command line";
    layer.entries.push_back(std::move(e));
  }
  return layer;
}

// ---- selectors -------------------------------------------------------------------------------

bool is_selector(const std::string& key) { return key == "algo" || key == "env" || key == "experiment"; }

struct Selected {
  std::string value;
  std::string where;  // empty = request default
};

// The selector value of an entry (an empty string for experiment means "none").
std::string selector_value(const Entry& e) {
  std::string v;
  if (e.node) {
    const YAML::Node& n = *e.node;
    if (n.IsNull()) {
      v = "";
    } else if (n.IsScalar()) {
      v = n.Scalar();
    } else {
      throw ConfigError(with_where(e.key + ": expected a name, got a " + (n.IsSequence() ? "list" : "map"), e.where));
    }
  } else {
    v = e.text;
  }
  v = trim(v);
  if (v.empty() && e.key != "experiment")
    throw ConfigError(with_where(e.key + ": empty name", e.where));
  if (!v.empty()) {
    bool ok = v[0] != '.' && v[0] != '-';
    for (char ch : v) {
      unsigned char c = static_cast<unsigned char>(ch);
      if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.')) ok = false;
    }
    if (!ok) throw ConfigError(with_where(fmt::format("{}: invalid name '{}'", e.key, v), e.where));
  }
  return v;
}

// Applies a layer's selector entries to `sel` (later entries win).
// An empty map ("algo: {}") is an empty group of parameters, not a choice.
void select_from(const Layer& layer, const std::string& key, std::optional<Selected>& sel) {
  for (const auto& e : layer.entries)
    if (e.key == key && !(e.node && e.node->IsMap())) sel = Selected{selector_value(e), e.where};
}

std::vector<std::string> available(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    std::error_code ec2;
    if (p.extension() == ".yaml" && fs::is_regular_file(p, ec2)) names.push_back(p.stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

fs::path selected_file(const fs::path& config_dir, const char* group, const char* what, const Selected& sel) {
  fs::path dir = config_dir / group;
  fs::path file = dir / (sel.value + ".yaml");
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) return file;
  auto names = available(dir);
  std::string msg = fmt::format("{}: unknown {} '{}' (no {}; available: {})", group, what, sel.value, file.string(),
                                names.empty() ? std::string("none") : join(names, ", "));
  if (!sel.where.empty()) msg = with_where(msg, sel.where);
  throw ConfigError(msg);
}

// ---- validation ------------------------------------------------------------------------------

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const Schema& schema, const std::string& key) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const auto& s : schema.keys()) {
    size_t d = edit_distance(key, s.key);
    if (d < best_d) {
      best_d = d;
      best = s.key;
    }
  }
  size_t limit = std::max<size_t>(2, key.size() / 4);
  if (!best.empty() && best_d <= limit) return best;
  // A key given without (or with the wrong) group prefix: "batch_size" -> "algo.batch_size".
  std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  for (const auto& s : schema.keys()) {
    auto dot = s.key.rfind('.');
    if (dot != std::string::npos && s.key.substr(dot + 1) == last) return s.key;
  }
  return "";
}

ConfigValue value_from_node(const KeySpec& spec, const YAML::Node& n) {
  if (n.IsNull()) {
    if (spec.type == ValueType::string) return check_string(spec, "");
    fail(spec, fmt::format("no value given (expected {})", type_name(spec.type)));
  }
  if (n.IsMap()) fail(spec, fmt::format("expected {}, got a map", type_name(spec.type)));
  if (n.IsSequence()) {
    if (spec.type != ValueType::int_list) fail(spec, fmt::format("expected {}, got a list", type_name(spec.type)));
    if (n.size() == 0) fail(spec, "empty list is not allowed");
    std::vector<int64_t> out;
    for (size_t i = 0; i < n.size(); ++i) {
      const YAML::Node& el = n[i];
      if (!el.IsScalar()) fail(spec, fmt::format("element {}: expected an integer", i + 1));
      out.push_back(list_element(spec, el.Scalar(), i));
    }
    return out;
  }
  return parse_value(spec, n.Scalar());
}

void apply(const Layer& layer, const Schema& schema, Config& cfg) {
  for (const auto& e : layer.entries) {
    if (is_selector(e.key)) continue;
    const KeySpec* spec = schema.find(e.key);
    if (!spec) {
      // An empty map naming a group of keys ("train: {}") is harmless.
      if (e.node && e.node->IsMap()) {
        bool group = false;
        for (const auto& s : schema.keys())
          if (s.key.rfind(e.key + ".", 0) == 0) group = true;
        if (group) continue;
      }
      // A map given where a value is expected ("algo.batch_size: {a: 1}" flattens to a.b.c).
      for (auto dot = e.key.find('.'); dot != std::string::npos; dot = e.key.find('.', dot + 1)) {
        if (const KeySpec* parent = schema.find(e.key.substr(0, dot)))
          throw ConfigError(with_where(
              fmt::format("{}: expected {}, got a map", parent->key, type_name(parent->type)), e.where));
      }
      std::string msg = fmt::format("unknown key '{}'", e.key);
      std::vector<std::string> members;
      for (const auto& s : schema.keys())
        if (s.key.rfind(e.key + ".", 0) == 0) members.push_back(s.key);
      std::sort(members.begin(), members.end());
      if (!members.empty()) {
        if (members.size() > 4) members.resize(4), members.push_back("...");
        msg += fmt::format(" (a group of keys: {})", join(members, ", "));
      } else if (std::string s = suggestion(schema, e.key); !s.empty()) {
        msg += fmt::format(" (did you mean '{}'?)", s);
      }
      throw ConfigError(with_where(msg, e.where));
    }
    try {
      cfg.set(spec->key, e.node ? value_from_node(*spec, *e.node) : parse_value(*spec, e.text));
    } catch (const ConfigError& err) {
      throw ConfigError(with_where(err.what(), e.where));
    }
  }
}

void check_default(const KeySpec& s) {
  auto bad = [&](const std::string& why) {
    throw std::logic_error("schema: default of '" + s.key + "' " + why);
  };
  // ValueType enumerators are in the order of the ConfigValue alternatives.
  if (s.default_value.index() != static_cast<size_t>(s.type))
    bad(fmt::format("holds a {} but the key is a {}", held_type_name(s.default_value), type_name(s.type)));
  switch (s.type) {
    case ValueType::integer: {
      double v = static_cast<double>(std::get<int64_t>(s.default_value));
      if (v < s.min || v > s.max) bad("is out of range " + format_range(s.min, s.max));
      break;
    }
    case ValueType::real: {
      double v = std::get<double>(s.default_value);
      if (!std::isfinite(v) || v < s.min || v > s.max) bad("is out of range " + format_range(s.min, s.max));
      break;
    }
    case ValueType::string:
      if (!s.allowed.empty() && std::find(s.allowed.begin(), s.allowed.end(),
                                          std::get<std::string>(s.default_value)) == s.allowed.end())
        bad("is not among the allowed values");
      break;
    case ValueType::int_list: {
      const auto& l = std::get<std::vector<int64_t>>(s.default_value);
      if (l.empty()) bad("is an empty list");
      for (int64_t x : l)
        if (static_cast<double>(x) < s.min || static_cast<double>(x) > s.max)
          bad("has an element out of range " + format_range(s.min, s.max));
      break;
    }
    case ValueType::boolean: break;
  }
}

}  // namespace

// ---- values ----------------------------------------------------------------------------------

std::string format_value(const ConfigValue& v, ValueStyle style) {
  switch (v.index()) {
    case 0: return std::to_string(std::get<int64_t>(v));
    case 1: {
      std::string s = shortest_real(std::get<double>(v));
      if (style == ValueStyle::yaml && std::isfinite(std::get<double>(v)) && s.find_first_of(".eE") == std::string::npos)
        s += ".0";
      return s;
    }
    case 2: return std::get<bool>(v) ? "true" : "false";
    case 3: return style == ValueStyle::yaml ? yaml_string(std::get<std::string>(v)) : std::get<std::string>(v);
    case 4: {
      std::string s = "[";
      const auto& l = std::get<std::vector<int64_t>>(v);
      for (size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + std::to_string(l[i]);
      return s + "]";
    }
  }
  return "";
}

Config defaults_of(const Schema& schema) {
  Config cfg;
  for (const auto& s : schema.keys())
    if (!is_selector(s.key)) cfg.set(s.key, s.default_value);
  return cfg;
}

// ---- Schema ----------------------------------------------------------------------------------

Schema& Schema::add(KeySpec spec) {
  if (spec.key.empty()) throw std::logic_error("schema: empty key");
  if (spec.type == ValueType::real && std::holds_alternative<int64_t>(spec.default_value))
    spec.default_value = static_cast<double>(std::get<int64_t>(spec.default_value));
  check_default(spec);
  for (auto& k : keys_)
    if (k.key == spec.key) {
      k = std::move(spec);
      return *this;
    }
  keys_.push_back(std::move(spec));
  return *this;
}

Schema& Schema::integer(const std::string& key, int64_t def, double min, double max, std::string help) {
  return add(KeySpec{key, ValueType::integer, def, min, max, {}, std::move(help), std::nullopt});
}
Schema& Schema::real(const std::string& key, double def, double min, double max, std::string help) {
  return add(KeySpec{key, ValueType::real, def, min, max, {}, std::move(help), std::nullopt});
}
Schema& Schema::boolean(const std::string& key, bool def, std::string help) {
  return add(KeySpec{key, ValueType::boolean, def, -1e300, 1e300, {}, std::move(help), std::nullopt});
}
Schema& Schema::string(const std::string& key, std::string def, std::vector<std::string> allowed, std::string help) {
  return add(KeySpec{key, ValueType::string, std::move(def), -1e300, 1e300, std::move(allowed), std::move(help), std::nullopt});
}
Schema& Schema::int_list(const std::string& key, std::vector<int64_t> def, double min, double max, std::string help) {
  return add(KeySpec{key, ValueType::int_list, std::move(def), min, max, {}, std::move(help), std::nullopt});
}

Schema& Schema::legacy(const std::string& key, ConfigValue value) {
  for (auto& k : keys_)
    if (k.key == key) {
      KeySpec probe = k;
      if (probe.type == ValueType::real && std::holds_alternative<int64_t>(value))
        value = static_cast<double>(std::get<int64_t>(value));
      probe.default_value = value;
      check_default(probe);
      k.legacy = std::move(value);
      return *this;
    }
  throw std::logic_error("schema: legacy value for undeclared key " + key);
}

const KeySpec* Schema::find(const std::string& key) const {
  for (const auto& k : keys_)
    if (k.key == key) return &k;
  return nullptr;
}

void Schema::merge(const Schema& other) {
  for (const auto& k : other.keys_) add(k);
}

// ---- Config ----------------------------------------------------------------------------------

namespace {
const ConfigValue& lookup(const std::map<std::string, ConfigValue>& values, const std::string& key) {
  auto it = values.find(key);
  if (it == values.end()) throw ConfigError(key + ": no such key in the config");
  return it->second;
}
[[noreturn]] void wrong_type(const std::string& key, const ConfigValue& v, const char* wanted) {
  throw ConfigError(fmt::format("{}: holds a {}, not {}", key, held_type_name(v), wanted));
}
}  // namespace

int64_t Config::get_int(const std::string& key) const {
  const auto& v = lookup(values_, key);
  if (auto p = std::get_if<int64_t>(&v)) return *p;
  wrong_type(key, v, "an integer");
}

double Config::get_real(const std::string& key) const {
  const auto& v = lookup(values_, key);
  if (auto p = std::get_if<double>(&v)) return *p;
  if (auto p = std::get_if<int64_t>(&v)) return static_cast<double>(*p);
  wrong_type(key, v, "a real");
}

bool Config::get_bool(const std::string& key) const {
  const auto& v = lookup(values_, key);
  if (auto p = std::get_if<bool>(&v)) return *p;
  wrong_type(key, v, "a boolean");
}

const std::string& Config::get_string(const std::string& key) const {
  const auto& v = lookup(values_, key);
  if (auto p = std::get_if<std::string>(&v)) return *p;
  wrong_type(key, v, "a string");
}

std::vector<int64_t> Config::get_int_list(const std::string& key) const {
  const auto& v = lookup(values_, key);
  if (auto p = std::get_if<std::vector<int64_t>>(&v)) return *p;
  wrong_type(key, v, "an integer list");
}

namespace {
// A tree of the keys written nested; a key that is also a prefix of another is written dotted.
struct Tree {
  const ConfigValue* value = nullptr;
  std::map<std::string, Tree> children;
};

void emit_tree(const std::map<std::string, Tree>& children, int indent, std::string& out) {
  for (const auto& [name, t] : children) {
    out.append(static_cast<size_t>(indent), ' ');
    out += yaml_string(name);
    if (t.value) {
      out += ": " + format_value(*t.value) + "\n";
    } else {
      out += ":\n";
      emit_tree(t.children, indent + 2, out);
    }
  }
}
}  // namespace

std::string Config::to_yaml() const {
  std::string out;
  for (const char* sel : {"algo", "env", "experiment"}) {
    auto it = values_.find(sel);
    if (it != values_.end()) out += std::string(sel) + ": " + format_value(it->second) + "\n";
  }
  // Top-level items, sorted by their label: dotted keys (algo.*, env.*, experiment.*, and any key
  // whose path collides with another's) and nested groups.
  std::map<std::string, std::string> dotted;  // key -> value text
  std::map<std::string, Tree> tree;
  auto segments = [](const std::string& key) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
      parts.push_back(key.substr(start, dot - start));
    parts.push_back(key.substr(start));
    return parts;
  };
  std::set<std::string> leaf_keys;
  for (const auto& [k, v] : values_) leaf_keys.insert(k);
  for (const auto& [k, v] : values_) {
    if (is_selector(k)) continue;
    auto parts = segments(k);
    bool as_dotted = k.rfind("algo.", 0) == 0 || k.rfind("env.", 0) == 0 || k.rfind("experiment.", 0) == 0;
    for (const auto& p : parts)
      if (p.empty()) as_dotted = true;
    // Collisions: some proper prefix of k is itself a key, or k is a proper prefix of another key.
    std::string prefix;
    for (size_t i = 0; i + 1 < parts.size() && !as_dotted; ++i) {
      prefix += (i ? "." : "") + parts[i];
      if (leaf_keys.count(prefix)) as_dotted = true;
    }
    auto child = leaf_keys.lower_bound(k + ".");
    if (child != leaf_keys.end() && child->rfind(k + ".", 0) == 0) as_dotted = true;
    if (as_dotted) {
      dotted[k] = format_value(v);
      continue;
    }
    std::map<std::string, Tree>* level = &tree;
    for (size_t i = 0; i + 1 < parts.size(); ++i) level = &(*level)[parts[i]].children;
    (*level)[parts.back()].value = &v;
  }
  // Merge the two sorted sequences by label.
  auto d = dotted.begin();
  auto t = tree.begin();
  while (d != dotted.end() || t != tree.end()) {
    if (t == tree.end() || (d != dotted.end() && d->first < t->first)) {
      out += yaml_string(d->first) + ": " + d->second + "\n";
      ++d;
    } else {
      std::map<std::string, Tree> one;
      one.emplace(t->first, t->second);
      emit_tree(one, 0, out);
      ++t;
    }
  }
  return out;
}

// ---- parsing and resolution ------------------------------------------------------------------

ConfigValue parse_value(const KeySpec& spec, const std::string& text) {
  switch (spec.type) {
    case ValueType::integer: {
      int64_t v = 0;
      if (auto err = parse_integer(text, v)) fail(spec, *err);
      if (auto err = check_range(spec, static_cast<double>(v), std::to_string(v))) fail(spec, *err);
      return v;
    }
    case ValueType::real: {
      double v = 0.0;
      if (auto err = parse_real(text, v)) fail(spec, *err);
      if (auto err = check_range(spec, v, trim(text))) fail(spec, *err);
      return v;
    }
    case ValueType::boolean: {
      bool v = false;
      if (auto err = parse_bool(text, v)) fail(spec, *err);
      return v;
    }
    case ValueType::string: return check_string(spec, text);
    case ValueType::int_list: {
      std::string t = trim(text);
      if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = trim(t.substr(1, t.size() - 2));
      if (t.empty()) fail(spec, "empty list is not allowed");
      std::vector<int64_t> out;
      size_t start = 0;
      while (true) {
        size_t comma = t.find(',', start);
        out.push_back(list_element(spec, t.substr(start, comma == std::string::npos ? std::string::npos : comma - start),
                                   out.size()));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      return out;
    }
  }
  fail(spec, "unsupported type");
}

Config resolve_config(const ConfigRequest& request, const SchemaProvider& schema_for) {
  // 1. Read the layers that may select: command line and --config file.
  Layer cli = parse_overrides(request.overrides);
  std::optional<Layer> file_layer;
  if (request.config_file) file_layer = load_tree_file(*request.config_file);

  // 2. The experiment: overrides > config file.
  std::optional<Selected> experiment;
  if (file_layer) select_from(*file_layer, "experiment", experiment);
  select_from(cli, "experiment", experiment);
  std::optional<Layer> exp_layer;
  if (experiment && !experiment->value.empty()) {
    exp_layer = load_tree_file(selected_file(request.config_dir, "experiment", "experiment", *experiment));
    for (const auto& e : exp_layer->entries)
      if (e.key == "experiment")
        throw ConfigError(with_where("experiment: cannot be chosen inside an experiment file", e.where));
  }

  // 3. algo and env: overrides > config file > experiment file > request defaults.
  std::optional<Selected> algo = Selected{request.default_algo, ""};
  std::optional<Selected> env = Selected{request.default_env, ""};
  for (const Layer* l : {exp_layer ? &*exp_layer : nullptr, file_layer ? &*file_layer : nullptr, &cli}) {
    if (!l) continue;
    select_from(*l, "algo", algo);
    select_from(*l, "env", env);
  }
  if (algo->value.empty()) throw ConfigError("algo: no algorithm chosen");
  if (env->value.empty()) throw ConfigError("env: no environment chosen");
  Layer algo_layer = load_group_file(selected_file(request.config_dir, "algo", "algorithm", *algo), "algo");
  Layer env_layer = env->value == request.host_env
                        ? Layer{"the program's environment " + env->value, {}}
                        : load_group_file(selected_file(request.config_dir, "env", "environment", *env), "env");

  // 4. Schema of the chosen pair; defaults, then each layer in order.
  Schema schema = schema_for(algo->value, env->value);
  Config cfg = defaults_of(schema);
  for (const auto& [key, sel] : {std::pair<const char*, const Selected*>{"algo", &*algo}, {"env", &*env}}) {
    if (const KeySpec* spec = schema.find(key); spec && spec->type == ValueType::string) {
      try {
        check_string(*spec, sel->value);
      } catch (const ConfigError& err) {
        throw ConfigError(sel->where.empty() ? std::string(err.what()) : with_where(err.what(), sel->where));
      }
    }
  }
  apply(algo_layer, schema, cfg);
  apply(env_layer, schema, cfg);
  if (exp_layer) apply(*exp_layer, schema, cfg);
  if (file_layer) apply(*file_layer, schema, cfg);
  if (file_layer && request.saved_run) {
    std::set<std::string> saved;
    for (const auto& e : file_layer->entries) saved.insert(e.key);
    for (const auto& k : schema.keys())
      if (k.legacy && !saved.count(k.key)) cfg.set(k.key, *k.legacy);
  }
  apply(cli, schema, cfg);

  cfg.set("algo", algo->value);
  cfg.set("env", env->value);
  cfg.set("experiment", experiment ? experiment->value : std::string());
  return cfg;
}

fs::path default_config_dir() {
  if (const char* env = std::getenv("SAFESAC_CONFIG_DIR"); env && *env) return fs::path(env);
  std::error_code ec;
  if (fs::is_directory("configs", ec)) return fs::absolute("configs", ec);
  if (const fs::path data = installed_data_dir(); !data.empty() && fs::is_directory(data / "configs", ec))
    return data / "configs";
#ifdef SAFESAC_SOURCE_DIR
  return fs::path(SAFESAC_SOURCE_DIR) / "configs";
#else
  return fs::path("configs");
#endif
}

std::string describe(const Schema& schema) {
  struct Row {
    std::string key, type, def, range, help;
  };
  std::vector<Row> rows;
  rows.push_back({"KEY", "TYPE", "DEFAULT", "RANGE/ALLOWED", "HELP"});
  std::vector<const KeySpec*> specs;
  for (const auto& s : schema.keys()) specs.push_back(&s);
  std::sort(specs.begin(), specs.end(), [](const KeySpec* a, const KeySpec* b) { return a->key < b->key; });
  for (const KeySpec* s : specs) {
    Row r;
    r.key = s->key;
    r.def = format_value(s->default_value);
    switch (s->type) {
      case ValueType::integer: r.type = "int"; break;
      case ValueType::real: r.type = "real"; break;
      case ValueType::boolean: r.type = "bool"; break;
      case ValueType::string: r.type = "string"; break;
      case ValueType::int_list: r.type = "int list"; break;
    }
    if (s->type == ValueType::boolean) {
      r.range = "true|false";
    } else if (s->type == ValueType::string) {
      r.range = s->allowed.empty() ? "any" : join(s->allowed, "|");
    } else if (unbounded_min(s->min) && unbounded_max(s->max)) {
      r.range = "any";
    } else if (unbounded_max(s->max)) {
      r.range = ">= " + format_bound(s->min);
    } else if (unbounded_min(s->min)) {
      r.range = "<= " + format_bound(s->max);
    } else {
      r.range = format_range(s->min, s->max);
    }
    r.help = s->help;
    rows.push_back(std::move(r));
  }
  size_t w[4] = {0, 0, 0, 0};
  for (const auto& r : rows) {
    w[0] = std::max(w[0], r.key.size());
    w[1] = std::max(w[1], r.type.size());
    w[2] = std::max(w[2], std::min<size_t>(r.def.size(), 24));
    w[3] = std::max(w[3], std::min<size_t>(r.range.size(), 32));
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line = fmt::format("  {:<{}}  {:<{}}  {:<{}}  {:<{}}  {}", r.key, w[0], r.type, w[1], r.def, w[2],
                                   r.range, w[3], r.help);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

}  // namespace ss
