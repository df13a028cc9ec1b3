#pragma once
// The table of scene keys: for each its section, name, kind, default, accepted range and
// meaning. parse_scene reads the sections' keys through it, to_yaml writes them, and
// docs/scene-keys.md is generated from it (tidesph --print-keys), so that a key is written once.
// The keys whose reading depends on others (name, particles.mass, the bodies) are read by
// scene.cpp's own code and have their row here for the documentation.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tidesph/scene/scene.hpp"

namespace tidesph::scene {

enum class KeyKind { number, integer, choice, text, custom };

// The values a number or an integer key accepts: between low and high, each end open or closed.
struct Range {
  double low = -std::numeric_limits<double>::infinity();
  bool low_open = false;
  double high = std::numeric_limits<double>::infinity();
  bool high_open = false;
  bool contains(double v) const {
    return (low_open ? v > low : v >= low) && (high_open ? v < high : v <= high);
  }
};

struct KeySpec {
  std::string section;  // "hydro"; "" at the top; "bodies.K" for each body
  std::string name;     // "gamma"
  KeyKind kind = KeyKind::custom;
  std::string default_text;  // the default as the documentation shows it
  std::string meaning;
  Range range;                       // number and integer keys
  std::string expected;              // what a bad value is told it should be
  std::vector<std::string> choices;  // choice keys: the accepted names
  // The key's value in a scene: numbers, integers, and the names of choices and texts.
  std::function<double(const Scene&)> get_number;
  std::function<void(Scene&, double)> set_number;
  std::function<std::int64_t(const Scene&)> get_integer;
  std::function<void(Scene&, std::int64_t)> set_integer;
  std::function<std::string(const Scene&)> get_text;
  std::function<void(Scene&, const std::string&)> set_text;

  std::string path() const { return section.empty() ? name : section + "." + name; }
};

// Every key, in the order of the documentation and of the resolved scene.
const std::vector<KeySpec>& scene_keys();

// The keys' table of docs/scene-keys.md, in Markdown.
std::string scene_keys_markdown();

}  // namespace tidesph::scene
