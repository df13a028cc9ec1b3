#pragma once
// Reading a scene's YAML: one mapping at a time, each value checked where it is read, every key
// not asked for an error. Used by scene.cpp only.

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "tidesph/core/errors.hpp"

namespace tidesph::scene {

// What a node holds, for messages: 'value', a list, a mapping, nothing.
std::string describe(const YAML::Node& node);

// Whether a key holds a value: `count:` with nothing after it (a YAML null) is as absent.
inline bool has_value(const YAML::Node& node) { return node.IsDefined() && !node.IsNull(); }

// Full-string number: a decimal or a fraction p/q (so gamma: 4/3 reads as written).
std::optional<double> parse_number(const std::string& text);

// "a.b.0.c=value": walks (creating) mappings and indexing sequences, then sets the YAML value.
void apply_override(YAML::Node& root, const std::string& assignment, const std::string& source);

// Reads one mapping of the scene, remembering the keys it consumed so that every other key is
// reported as unknown.
class Section {
 public:
  Section(YAML::Node node, std::string path, const std::string& source)
      : node_(std::move(node)), path_(std::move(path)), source_(source) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      fail(path_, "expected a mapping of keys", node_);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const YAML::Node& got) const {
    throw InputError(source_ + ": " + key + ": expected " + expected + ", got " + describe(got));
  }

  // A value valid alone that does not go with another key's.
  [[noreturn]] void conflict(const std::string& key, const std::string& why) const {
    throw InputError(source_ + ": " + key + ": " + why);
  }

  std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  YAML::Node child(const std::string& key) {
    used_.insert(key);
    if (!node_.IsDefined() || node_.IsNull()) return YAML::Node();
    const YAML::Node& view = node_;  // const lookup never inserts the key
    return view[key];
  }

  double number(const std::string& key, double fallback, const std::function<bool(double)>& ok,
                const std::string& expected) {
    const YAML::Node n = child(key);
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) fail(key_path(key), expected, n);
    const auto v = parse_number(n.Scalar());
    if (!v || !ok(*v)) fail(key_path(key), expected, n);
    return *v;
  }

  std::int64_t integer(const std::string& key, std::int64_t fallback,
                       const std::function<bool(std::int64_t)>& ok, const std::string& expected) {
    const YAML::Node n = child(key);
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) fail(key_path(key), expected, n);
    const std::string& s = n.Scalar();
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !ok(v))
      fail(key_path(key), expected, n);
    return v;
  }

  std::string text(const std::string& key, const std::string& fallback) {
    const YAML::Node n = child(key);
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) fail(key_path(key), "a string", n);
    return n.Scalar();
  }

  template <class Enum>
  Enum choice(const std::string& key, Enum fallback,
              const std::vector<std::pair<std::string, Enum>>& options) {
    const YAML::Node n = child(key);
    if (!n.IsDefined() || n.IsNull()) return fallback;
    std::string expected = "one of";
    for (std::size_t k = 0; k < options.size(); ++k)
      expected += (k == 0 ? " " : " | ") + options[k].first;
    if (!n.IsScalar()) fail(key_path(key), expected, n);
    for (const auto& [name, value] : options)
      if (n.Scalar() == name) return value;
    fail(key_path(key), expected, n);
  }

  std::array<double, 3> vector3(const std::string& key, std::array<double, 3> fallback) {
    const YAML::Node n = child(key);
    if (!n.IsDefined() || n.IsNull()) return fallback;
    const std::string expected = "a list of 3 numbers [x, y, z]";
    if (!n.IsSequence() || n.size() != 3) fail(key_path(key), expected, n);
    std::array<double, 3> out{};
    for (std::size_t d = 0; d < 3; ++d) {
      const auto v = n[d].IsScalar() ? parse_number(n[d].Scalar()) : std::nullopt;
      if (!v) fail(key_path(key) + "[" + std::to_string(d) + "]", "a number", n[d]);
      out[d] = *v;
    }
    return out;
  }

  // Every key present but never asked for is a mistake (a misspelt key silently ignored is how
  // runs are lost).
  void finish() const {
    if (!node_.IsDefined() || node_.IsNull()) return;
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        throw InputError(source_ + ": " + path_ + ": a key that is not a plain name");
      const std::string key = kv.first.Scalar();
      // yaml-cpp keeps a repeated key and reads the first: say so rather than drop the other.
      if (!seen.insert(key).second)
        throw InputError(source_ + ": " + key_path(key) + ": given twice");
      if (!used_.count(key)) {
        std::string known;
        for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
        throw InputError(source_ + ": " + key_path(key) + ": unknown key (known here: " + known +
                         ")");
      }
    }
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

}  // namespace tidesph::scene
