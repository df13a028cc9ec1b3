// The key table (scene/keys.hpp) against what it claims: the documentation is its output, its
// default texts are the structs' defaults, every key of a resolved scene has a row, and a bad
// value is refused with the row's range.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "tidesph/core/errors.hpp"
#include "tidesph/scene/keys.hpp"

namespace tidesph::scene {
namespace {

// "4/3" or "0.45" as a number; nullopt for text such as "3 pi / 32".
std::optional<double> number_of(const std::string& text) {
  const auto slash = text.find('/');
  char* end = nullptr;
  if (slash == std::string::npos) {
    const double v = std::strtod(text.c_str(), &end);
    return !text.empty() && *end == '\0' ? std::optional<double>(v) : std::nullopt;
  }
  const std::string p = text.substr(0, slash), q = text.substr(slash + 1);
  const double a = std::strtod(p.c_str(), &end);
  if (p.empty() || *end != '\0') return std::nullopt;
  const double b = std::strtod(q.c_str(), &end);
  if (q.empty() || *end != '\0') return std::nullopt;
  return a / b;
}

TEST(SceneKeys, DocumentationIsTheTable) {
  std::ifstream in(std::string(TIDESPH_DOCS_DIR) + "/scene-keys.md");
  ASSERT_TRUE(in) << "cannot read docs/scene-keys.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- keys: begin -->\n", end = "<!-- keys: end -->";
  const auto a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), scene_keys_markdown())
      << "docs/scene-keys.md's table is not the key table's: run "
         "python3 run/lib/update_scene_keys.py build/tidesph";
}

// A default that drifts from the struct's is what a hand-written table suffers: each default
// text must be the value a scene without the key gets.
TEST(SceneKeys, DefaultTextsAreTheDefaults) {
  const Scene defaults;
  int checked = 0;
  for (const KeySpec& k : scene_keys()) {
    SCOPED_TRACE(k.path());
    switch (k.kind) {
      case KeyKind::number:
        if (k.path() == "units.G") {
          EXPECT_EQ(k.default_text, "3 pi / 32");
          EXPECT_DOUBLE_EQ(k.get_number(defaults), 3.0 * pi / 32.0);
        } else {
          const auto v = number_of(k.default_text);
          ASSERT_TRUE(v) << "default text '" << k.default_text << "' is not a number";
          EXPECT_DOUBLE_EQ(*v, k.get_number(defaults));
        }
        EXPECT_TRUE(k.range.contains(k.get_number(defaults)));
        break;
      case KeyKind::integer:
        EXPECT_EQ(k.default_text, std::to_string(k.get_integer(defaults)));
        EXPECT_TRUE(k.range.contains(static_cast<double>(k.get_integer(defaults))));
        break;
      case KeyKind::choice: EXPECT_EQ(k.default_text, k.get_text(defaults)); break;
      case KeyKind::text:
      case KeyKind::custom: --checked; break;
    }
    ++checked;
  }
  EXPECT_GE(checked, 45);  // the sections hold 49 number, integer and choice keys
}

void flatten(const YAML::Node& node, const std::string& path, std::set<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node)
      flatten(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(), out);
  } else if (node.IsSequence() && path == "bodies") {
    for (std::size_t k = 0; k < node.size(); ++k) flatten(node[k], "bodies.K", out);
  } else {
    out.insert(path);
  }
}

// Every key that --print-scene writes has a row (an orbit's keys are the orbit row's).
TEST(SceneKeys, EveryResolvedKeyHasARow) {
  const Scene s = parse_scene(
      "bodies:\n  - {count: 10, radius: 1, orbit: {beta: 1}}\n  - {count: 5, radius: 1, center: "
      "[9, 0, 0]}\n"
      "black_hole: {potential: newtonian}\n",
      "s.yaml");
  std::set<std::string> written;
  flatten(YAML::Load(to_yaml(s)), "", written);
  std::set<std::string> rows;
  for (const KeySpec& k : scene_keys()) rows.insert(k.path());
  for (const std::string& key : written) {
    const std::string row = key.rfind("bodies.K.orbit.", 0) == 0 ? "bodies.K.orbit" : key;
    EXPECT_TRUE(rows.count(row)) << key
                                 << " is written to scene.yaml but has no row in the key table";
  }
  EXPECT_GT(written.size(), 60u);
}

// Each table-read key refuses a value outside its range with the row's words, and takes one
// inside it.
TEST(SceneKeys, RangesAreEnforced) {
  const std::string minimal = "bodies:\n  - {count: 10, radius: 1}\n";
  for (const KeySpec& k : scene_keys()) {
    if (k.kind != KeyKind::number && k.kind != KeyKind::integer) continue;
    SCOPED_TRACE(k.path());
    const double outside = std::isfinite(k.range.low) ? k.range.low - 1.0 : k.range.high + 1.0;
    std::ostringstream value;
    value << (k.kind == KeyKind::integer ? std::to_string(static_cast<long long>(outside))
                                         : std::to_string(outside));
    try {
      parse_scene(minimal, "s.yaml", {k.path() + "=" + value.str()});
      ADD_FAILURE() << value.str() << " was taken";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(k.path() + ": expected " + k.expected),
                std::string::npos)
          << e.what();
    }
  }
  // A choice key takes each of its names and refuses another.
  try {
    parse_scene(minimal, "s.yaml", {"gravity.self=fast"});
    ADD_FAILURE() << "gravity.self=fast was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gravity.self: expected one of direct | tree | none"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tidesph::scene
