#pragma once
// The scenes of run/scenes/, as the tests load them.
#include <string>
#include <vector>

#include "tidesph/scene/scene.hpp"

namespace tidesph::testing {

inline scene::Scene shipped_scene(const std::string& id, const std::vector<std::string>& sets) {
  const std::string path = std::string(TIDESPH_SCENES_DIR) + "/" + id + ".yaml";
  return scene::parse_scene(scene::read_scene_file(path), path, sets);
}

}  // namespace tidesph::testing
