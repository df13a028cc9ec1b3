#include "section.hpp"

#include <sstream>

namespace tidesph::scene {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) {
    // A long value (a pasted block) is cut: the message must stay a readable line.
    const std::string& v = node.Scalar();
    return "'" + (v.size() <= 60 ? v : v.substr(0, 57) + "...") + "'";
  }
  if (node.IsSequence()) return "a list";
  return "a mapping";
}

std::optional<double> parse_number(const std::string& text) {
  auto whole = [](const std::string& s) -> std::optional<double> {
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
    return v;
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) return whole(text);
  const auto p = whole(text.substr(0, slash));
  const auto q = whole(text.substr(slash + 1));
  if (!p || !q || *q == 0.0 || !std::isfinite(*p / *q)) return std::nullopt;
  return *p / *q;
}

void apply_override(YAML::Node& root, const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected KEY=VALUE, for example time.end=2.5");
  const std::string path = assignment.substr(0, eq);
  const std::string value_text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + path + ": value '" + value_text + "' is not valid YAML");
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw InputError("--set " + path + ": empty key component");
    parts.push_back(part);
  }
  // yaml-cpp nodes are handles: walking by reassignment would overwrite, so recurse.
  std::function<void(YAML::Node, std::size_t)> set = [&](YAML::Node node, std::size_t k) {
    const std::string& part = parts[k];
    const bool last = k + 1 == parts.size();
    if (node.IsSequence()) {
      char* end = nullptr;
      const long index = std::strtol(part.c_str(), &end, 10);
      if (end != part.c_str() + part.size() || index < 0 ||
          static_cast<std::size_t>(index) >= node.size())
        throw InputError(source + ": --set " + path + ": '" + part +
                         "' is not an index of the list (0.." + std::to_string(node.size()) + ")");
      if (last)
        node[static_cast<std::size_t>(index)] = value;
      else
        set(node[static_cast<std::size_t>(index)], k + 1);
      return;
    }
    if (!node.IsMap() && !node.IsNull() && node.IsDefined())
      throw InputError(source + ": --set " + path + ": '" + part +
                       "' is under a value, not a section");
    if (last) {
      node[part] = value;
    } else {
      if (!node[part].IsDefined() || node[part].IsNull())
        node[part] = YAML::Node(YAML::NodeType::Map);
      set(node[part], k + 1);
    }
  };
  set(root, 0);
}

}  // namespace tidesph::scene
