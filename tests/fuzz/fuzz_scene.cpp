// Fuzz target: the scene text, as `tidesph SCENE.yaml --set KEY=VALUE ...` reads it. The input
// is the YAML text, then optionally a NUL byte and one override per line after it. Every input
// must end as a scene or as an InputError (exit 2 with one line); anything else (a crash, another
// exception, a hang) is a finding. A scene that parses must also survive the round trip through
// --print-scene's YAML unchanged, since a restart rebuilds the scene from that text.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tidesph/core/errors.hpp"
#include "tidesph/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string yaml = input.substr(0, split);
  std::vector<std::string> overrides;
  if (split != std::string::npos) {
    std::size_t start = split + 1;
    while (start <= input.size()) {
      std::size_t end = input.find('\n', start);
      if (end == std::string::npos) end = input.size();
      overrides.push_back(input.substr(start, end - start));
      start = end + 1;
    }
  }
  tidesph::scene::Scene scene;
  try {
    scene = tidesph::scene::parse_scene(yaml, "fuzz.yaml", overrides);
  } catch (const tidesph::InputError& e) {
    const std::string line = e.what();
    if (line.empty() || line.find('\n') != std::string::npos) {
      std::fprintf(stderr, "finding: the error is not one line: '%s'\n", line.c_str());
      std::abort();
    }
    return 0;
  }
  const std::string printed = tidesph::scene::to_yaml(scene);
  tidesph::scene::Scene again;
  try {
    again = tidesph::scene::parse_scene(printed, "printed.yaml", {});
  } catch (const tidesph::InputError& e) {
    std::fprintf(stderr, "finding: the printed scene does not parse: %s\n%s\n", e.what(),
                 printed.c_str());
    std::abort();
  }
  const auto changed = tidesph::scene::differing_keys(scene, again);
  if (!changed.empty()) {
    std::fprintf(stderr, "finding: the printed scene reads back with %s changed\n%s\n",
                 changed.front().c_str(), printed.c_str());
    std::abort();
  }
  return 0;
}
