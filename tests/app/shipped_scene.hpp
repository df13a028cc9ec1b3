#pragma once
// The scenes of run/scenes/, as the tests load them.
#include <cstdlib>
#include <string>
#include <vector>

#include "tidesph/scene/scene.hpp"

namespace tidesph::testing {

// TIDESPH_TEST_GRAVITY=tree runs the physics tests with tree gravity in place of the direct sum
// (ctest registers them both ways), to show the tree keeps every tolerance they state.
inline std::vector<std::string> with_test_gravity(std::vector<std::string> sets) {
  if (const char* g = std::getenv("TIDESPH_TEST_GRAVITY"))
    if (*g) sets.push_back(std::string("gravity.self=") + g);
  return sets;
}

inline bool testing_tree_gravity() {
  const char* g = std::getenv("TIDESPH_TEST_GRAVITY");
  return g && std::string(g) == "tree";
}

inline scene::Scene shipped_scene(const std::string& id, const std::vector<std::string>& sets) {
  const std::string path = std::string(TIDESPH_SCENES_DIR) + "/" + id + ".yaml";
  return scene::parse_scene(scene::read_scene_file(path), path, with_test_gravity(sets));
}

}  // namespace tidesph::testing
