#include "tidesph/scene/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "tidesph/core/errors.hpp"
#include "tidesph/external/orbit.hpp"
#include "tidesph/io/star_file.hpp"
#include "tidesph/scene/polytrope.hpp"

namespace tidesph::scene {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  return "a mapping";
}

// Full-string number: a decimal or a fraction p/q (so gamma: 4/3 reads as written).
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
      if (!kv.first.IsScalar()) throw InputError(source_ + ": " + path_ + ": a key that is not a plain name");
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

bool positive(double v) { return v > 0.0; }
// Equal to the 15 digits a scene written by to_yaml carries, and more.
bool close_to(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }
bool non_negative(double v) { return v >= 0.0; }

// "a.b.0.c=value": walks (creating) mappings and indexing sequences, then sets the YAML value.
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
      throw InputError(source + ": --set " + path + ": '" + part + "' is under a value, not a section");
    if (last) {
      node[part] = value;
    } else {
      if (!node[part].IsDefined() || node[part].IsNull()) node[part] = YAML::Node(YAML::NodeType::Map);
      set(node[part], k + 1);
    }
  };
  set(root, 0);
}

// Polytrope and file bodies: the first sets the gas's K (hydro.sound_speed, c_s0^2 = gamma K),
// the later polytropes' radii follow from their masses under it, and the later files must agree.
// `stars` holds the header of each file body's star (read once, where the body is parsed).
template <class Check>
void resolve_stars(Scene& scene, const YAML::Node& root, const std::vector<std::optional<io::StarFile>>& stars,
                   const Check& top) {
  const bool hydro = scene.hydro.model == HydroModel::sph;
  const double gamma = scene.hydro.gamma, G = scene.units.G;
  std::optional<double> sound_speed;  // of the first star
  std::string set_by;
  std::optional<LaneEmden> solution;
  for (std::size_t k = 0; k < scene.bodies.size(); ++k) {
    Body& b = scene.bodies[k];
    const std::string key = "bodies." + std::to_string(k);
    if (b.layout == Layout::random) continue;
    double c0 = 0.0;
    if (b.layout == Layout::polytrope) {
      if (!(gamma > 1.2))
        top.conflict(key + ".layout", "polytrope needs hydro.gamma above 6/5 (index n = 1 / (gamma - 1) "
                     "below 5, a finite radius)");
      if (!solution) {
        try {
          solution.emplace(1.0 / (gamma - 1.0));
        } catch (const std::exception& e) {
          top.conflict("hydro.gamma", std::string("gives no polytrope for ") + key + ": " + e.what());
        }
      }
      const double mass = scene.particle_mass(b) * static_cast<double>(b.count);
      if (sound_speed && hydro) {
        const double K = *sound_speed * *sound_speed / gamma;
        double radius = b.radius;
        try {
          radius = polytrope_radius(*solution, G, mass, K);
        } catch (const std::invalid_argument&) {  // n = 3: K fixes the mass, any radius
          const Polytrope p = polytrope_of_mass_and_radius(*solution, G, mass, b.radius);
          if (!close_to(p.pressure_constant, K))
            top.conflict(key + ".mass", "an n = 3 polytrope's mass is fixed by K, which " + set_by +
                         " sets: give it the same mass");
        }
        if (root["bodies"][k]["radius"].IsDefined() && !close_to(radius, b.radius))
          top.conflict(key + ".radius", "follows from its mass and the K that " + set_by +
                       " sets (leave it out, or give that body's K through its radius)");
        b.radius = radius;
        continue;
      }
      c0 = std::sqrt(gamma * polytrope_of_mass_and_radius(*solution, G, mass, b.radius).pressure_constant);
    } else {
      const io::StarFile& star = *stars[k];
      // An adiabatic gas may have another gamma than the star's structure (an n = 3 star of
      // gamma = 5/3 gas): it starts with the file's pressure, u = P / ((gamma - 1) rho).
      const bool adiabatic = hydro && scene.hydro.eos == EquationOfState::adiabatic;
      if (!close_to(star.gamma, gamma) && !adiabatic)
        top.conflict(key + ".file", b.file + " holds a star of gamma " + std::to_string(star.gamma) +
                     ", not hydro.gamma " + std::to_string(gamma) + " (only an adiabatic gas may differ)");
      if (!close_to(star.gravitational_constant, G))
        top.conflict(key + ".file", b.file + " was made with units.G = " +
                     std::to_string(star.gravitational_constant) + ", not " + std::to_string(G));
      // c_s0 of this gamma at the star's K: c_s0^2 = gamma K, K = c_s0(file)^2 / gamma(file).
      c0 = star.sound_speed0 * std::sqrt(gamma / star.gamma);
      if (sound_speed && hydro && !close_to(c0, *sound_speed))
        top.conflict(key + ".file", b.file + "'s K (c_s0 " + std::to_string(c0) + ") is not the one " +
                     set_by + " sets (" + std::to_string(*sound_speed) + ")");
    }
    if (!sound_speed) {
      sound_speed = c0;
      set_by = key;
    }
  }
  if (!sound_speed || !hydro) return;
  if (root["hydro"]["sound_speed"].IsDefined() && !close_to(scene.hydro.sound_speed, *sound_speed))
    top.conflict("hydro.sound_speed", "is set by " + set_by + " (K from its mass and radius, or its "
                 "file): leave it out");
  scene.hydro.sound_speed = *sound_speed;
}

// Bodies on orbits: their centre and velocity from the Kepler orbit about the point mass, whose
// mass is mass_ratio times the gas mass at the start (Physics::from_scene).
template <class Check>
void resolve_orbits(Scene& scene, const std::vector<std::optional<io::StarFile>>& stars, const Check& top) {
  double gas_mass = 0.0;
  for (const Body& b : scene.bodies) gas_mass += scene.particle_mass(b) * static_cast<double>(b.count);
  const double hole_mass = scene.black_hole.mass_ratio * gas_mass;
  const bool live = scene.black_hole.live;
  Vec3 momentum = Vec3::Zero(), moment = Vec3::Zero();  // of the orbiting bodies, about the hole
  double orbiting_mass = 0.0;
  for (std::size_t k = 0; k < scene.bodies.size(); ++k) {
    Body& b = scene.bodies[k];
    if (!b.orbit) continue;
    const std::string key = "bodies." + std::to_string(k) + ".orbit";
    if (scene.black_hole.potential == external::Potential::none)
      top.conflict(key, "needs a point mass (black_hole.potential)");
    Orbit& o = *b.orbit;
    const double mass = scene.particle_mass(b) * static_cast<double>(b.count);
    const double radius = b.layout == Layout::file ? stars[k]->radius : b.radius;
    o.tidal_radius = external::tidal_radius(radius, mass, hole_mass);
    if (o.beta > 0.0) o.pericentre = o.tidal_radius / o.beta;
    try {
      // A fixed point mass: the star's centre moves in G M_bh alone; a live one: the relative
      // orbit is the two-body one, in G (M_bh + m).
      const external::OrbitState state = external::incoming_orbit_state(
          scene.units.G * (hole_mass + (live ? mass : 0.0)), o.pericentre, o.eccentricity, o.start * o.tidal_radius);
      o.pericentre_time = state.time_to_pericentre;
      for (int d = 0; d < 3; ++d) {
        b.center[static_cast<std::size_t>(d)] = state.position[d];
        b.velocity[static_cast<std::size_t>(d)] = state.velocity[d];
      }
      moment += mass * state.position;
      momentum += mass * state.velocity;
      orbiting_mass += mass;
    } catch (const std::invalid_argument& e) {
      top.conflict(key, std::string(e.what()) + " (start " + std::to_string(o.start) + " r_t = " +
                   std::to_string(o.start * o.tidal_radius) + ", pericentre " + std::to_string(o.pericentre) + ")");
    }
  }
  if (!live || orbiting_mass == 0.0) return;
  // The hole and the orbiting bodies about their common centre of mass, at rest at the origin;
  // the relative positions and velocities stay as the orbits give them.
  const Vec3 shift = -moment / (hole_mass + orbiting_mass);
  const Vec3 drift = -momentum / (hole_mass + orbiting_mass);
  for (int d = 0; d < 3; ++d) {
    const auto c = static_cast<std::size_t>(d);
    scene.black_hole.position[c] = shift[d];
    scene.black_hole.velocity[c] = drift[d];
    for (Body& b : scene.bodies)
      if (b.orbit) {
        b.center[c] += shift[d];
        b.velocity[c] += drift[d];
      }
  }
}

}  // namespace

std::int64_t Scene::particle_count() const {
  std::int64_t n = 0;
  for (const Body& b : bodies) n += b.count;
  return n;
}

double Scene::particle_mass() const {
  if (particles.mass) return *particles.mass;
  return 4.0 * pi / (3.0 * static_cast<double>(particle_count()));
}

double Scene::particle_mass(const Body& body) const {
  if (body.mass) return *body.mass / static_cast<double>(body.count);
  return particle_mass();
}

std::string read_scene_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no such scene file");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scene parse_scene(const std::string& yaml_text, const std::string& source,
                  const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) +
                     "): " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(source + ": expected a mapping of sections at the top");
  for (const std::string& assignment : overrides) apply_override(root, assignment, source);

  Scene scene;
  Section top(root, "", source);
  std::string stem = std::filesystem::path(source).stem().string();
  scene.name = top.text("name", stem.empty() ? "scene" : stem);

  {
    Section s(top.child("units"), "units", source);
    auto& u = scene.units;
    u.G = s.number("G", u.G, positive, "a positive number");
    u.length_in_cm = s.number("length_in_cm", u.length_in_cm, positive, "a positive number");
    u.mass_in_g = s.number("mass_in_g", u.mass_in_g, positive, "a positive number");
    s.finish();
  }

  {
    Section s(top.child("particles"), "particles", source);
    scene.particles.seed = static_cast<std::uint64_t>(
        s.integer("seed", 1, [](std::int64_t v) { return v >= 0; }, "a non-negative integer"));
    const YAML::Node mass = s.child("mass");
    if (mass.IsDefined() && !mass.IsNull() && !(mass.IsScalar() && mass.Scalar() == "auto")) {
      const auto v = mass.IsScalar() ? parse_number(mass.Scalar()) : std::nullopt;
      if (!v || *v <= 0.0) s.fail("particles.mass", "a positive number or auto", mass);
      scene.particles.mass = *v;
    }
    s.finish();
  }

  std::vector<std::optional<io::StarFile>> stars;  // per body: its star file's header
  {
    const YAML::Node bodies = top.child("bodies");
    if (!bodies.IsDefined() || !bodies.IsSequence() || bodies.size() == 0)
      top.fail("bodies", "a non-empty list of bodies (count, radius, center, velocity)", bodies);
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      Section s(bodies[k], "bodies." + std::to_string(k), source);
      Body b;
      stars.emplace_back();
      const YAML::Node given = bodies[k];
      b.layout = s.choice("layout", b.layout,
                          {{"random", Layout::random}, {"polytrope", Layout::polytrope}, {"file", Layout::file}});
      // 2^40 particles is far beyond any machine; the bound keeps N's sum and its memory finite.
      b.count = s.integer("count", 0, [](std::int64_t v) { return v > 0 && v <= (std::int64_t{1} << 40); },
                          "a positive integer (at most 2^40)");
      if (b.layout != Layout::file && !given["count"].IsDefined())
        s.fail(s.key_path("count"), "a positive integer", YAML::Node());
      b.radius = s.number("radius", 1.0, positive, "a positive number");
      b.center = s.vector3("center", b.center);
      b.velocity = s.vector3("velocity", b.velocity);
      b.profile = s.choice("profile", b.profile,
                           {{"uniform", Profile::uniform}, {"inverse_r", Profile::inverse_r}});
      if (b.layout != Layout::random && given["profile"].IsDefined())
        s.conflict(s.key_path("profile"), "applies only to layout: random (a polytrope's profile is "
                   "Lane-Emden's, a file's is the file's)");
      if (given["mass"].IsDefined())
        b.mass = s.number("mass", 1.0, positive, "a positive number (the body's total mass)");
      b.file = s.text("file", "");
      if ((b.layout == Layout::file) != !b.file.empty())
        s.conflict(s.key_path("file"), b.file.empty() ? "layout: file needs file: PATH (a snapshot)"
                                                      : "applies only with layout: file");
      if (b.layout == Layout::file) {
        // Relative to the scene file's folder, so that a scene finds its stars wherever it runs.
        std::filesystem::path path(b.file);
        const std::filesystem::path scene_path(source);
        if (path.is_relative() && std::filesystem::is_regular_file(scene_path))
          path = scene_path.parent_path() / path;
        // Absolute, so that the resolved scene (scene.yaml, checkpoints) finds it from anywhere.
        b.file = std::filesystem::absolute(path).lexically_normal().string();
        const io::StarFile& star = stars.back().emplace(io::read_star_file(b.file, false));
        const auto n = static_cast<std::int64_t>(star.mass.size());
        if (given["count"].IsDefined() && b.count != n)
          s.conflict(s.key_path("count"), std::to_string(b.count) + " is not the file's " + std::to_string(n) +
                     " particles (leave it out)");
        if (b.mass && !close_to(*b.mass, star.total_mass()))
          s.conflict(s.key_path("mass"), "is not the file's total mass (leave it out)");
        if (given["radius"].IsDefined())
          s.conflict(s.key_path("radius"), "does not apply to layout: file (the star is as the file holds it)");
        b.count = n;
        b.mass = star.total_mass();
      }
      if (bodies[k]["internal_energy"].IsDefined())
        b.internal_energy = s.number("internal_energy", 0.0, non_negative,
                                     "a number >= 0 (specific internal energy)");
      if (given["orbit"].IsDefined()) {
        Section o(s.child("orbit"), s.key_path("orbit"), source);
        Orbit orbit;
        orbit.beta = o.number("beta", 0.0, positive, "a positive penetration factor r_t / r_p");
        orbit.pericentre = o.number("pericentre", 0.0, positive, "a positive distance");
        orbit.eccentricity = o.number("eccentricity", orbit.eccentricity, non_negative, "a number >= 0 (1: parabolic)");
        orbit.start = o.number("start", orbit.start, positive, "a positive number of tidal radii");
        o.finish();
        if ((orbit.beta > 0.0) == (orbit.pericentre > 0.0))
          s.conflict(s.key_path("orbit"), "give one of beta and pericentre");
        for (const char* key : {"center", "velocity"})
          if (given[key].IsDefined())
            s.conflict(s.key_path(key), "follows from the orbit (leave it out)");
        b.orbit = orbit;
      }
      b.blast_energy = s.number("blast_energy", b.blast_energy, non_negative, "a number >= 0");
      b.blast_particles = s.integer("blast_particles", b.blast_particles,
                                    [](std::int64_t v) { return v > 0; }, "a positive integer");
      if (b.blast_energy > 0.0 && b.blast_particles > b.count)
        s.conflict(s.key_path("blast_particles"),
                   std::to_string(b.blast_particles) + (bodies[k]["blast_particles"].IsDefined() ? "" : " (the default)") +
                       " is more than the body's count " + std::to_string(b.count));
      s.finish();
      scene.bodies.push_back(b);
    }
  }

  {
    Section s(top.child("hydro"), "hydro", source);
    auto& h = scene.hydro;
    h.model = s.choice("model", h.model, {{"sph", HydroModel::sph}, {"none", HydroModel::none}});
    h.gamma = s.number("gamma", h.gamma, [](double v) { return v >= 1.0; }, "a number >= 1");
    h.sound_speed = s.number("sound_speed", h.sound_speed, non_negative, "a number >= 0");
    h.viscosity = s.choice("viscosity", h.viscosity,
                           {{"seed", Viscosity::seed}, {"monaghan", Viscosity::monaghan}, {"none", Viscosity::none}});
    h.viscosity_softening = s.number("viscosity_softening", h.viscosity_softening, non_negative,
                                     "a number >= 0 (0: the seed's exact form)");
    h.formulation = s.choice("formulation", h.formulation,
                             {{"seed", Formulation::seed}, {"conservative", Formulation::conservative}});
    h.eos = s.choice("eos", h.eos,
                     {{"polytropic", EquationOfState::polytropic}, {"adiabatic", EquationOfState::adiabatic}});
    h.alpha = s.number("alpha", h.alpha, non_negative, "a number >= 0");
    h.beta = s.number("beta", h.beta, non_negative, "a number >= 0");
    h.balsara = s.choice("balsara", h.balsara, {{"true", true}, {"false", false}});
    if (h.model == HydroModel::sph) {
      // The combinations that have no consistent meaning stop here, naming the key to change.
      if (h.eos == EquationOfState::adiabatic && h.formulation != Formulation::conservative)
        s.conflict("hydro.eos", "adiabatic needs hydro.formulation = conservative (the seed's "
                   "pressure term -(c_s^2 / rho) grad rho holds only for P = P(rho))");
      if (h.eos == EquationOfState::adiabatic && h.gamma <= 1.0)
        s.conflict("hydro.gamma", "must be above 1 with hydro.eos = adiabatic (P = (gamma - 1) rho u)");
      if (h.formulation == Formulation::conservative && h.viscosity == Viscosity::seed)
        s.conflict("hydro.viscosity", "seed (the default) is not pairwise antisymmetric, so "
                   "hydro.formulation = conservative needs monaghan or none");
      // SPEC 4: the seed viscosity's two terms differ in dimension, so it means what the thesis
      // meant only in the seed's units.
      if (h.viscosity == Viscosity::seed && scene.units.G != seed_gravitational_constant)
        s.conflict("hydro.viscosity", "seed (the default) is defined only in the seed's units "
                   "(SPEC 4); with units.G other than 3 pi / 32 use monaghan or none");
    }
    s.finish();
  }
  for (std::size_t k = 0; k < scene.bodies.size(); ++k) {
    const Body& b = scene.bodies[k];
    const bool adiabatic = scene.hydro.model == HydroModel::sph && scene.hydro.eos == EquationOfState::adiabatic;
    const std::string body = "bodies." + std::to_string(k);
    if (adiabatic && b.blast_energy > 0.0 && !b.internal_energy)
      top.conflict(body + ".internal_energy", "must be set with blast_energy (the energy of the "
                   "gas the blast goes into)");
    if (!adiabatic && (b.internal_energy || b.blast_energy > 0.0))
      top.conflict(body + (b.internal_energy ? ".internal_energy" : ".blast_energy"),
                   "applies only with hydro.model = sph and hydro.eos = adiabatic (a polytropic gas's u "
                   "follows from its density)");
  }

  resolve_stars(scene, root, stars, top);

  {
    Section s(top.child("kernel"), "kernel", source);
    auto& k = scene.kernel;
    k.eta = s.number("eta", k.eta, positive, "a positive number");
    k.q_max = s.number("q_max", k.q_max, positive, "a positive number");
    k.h_max = s.number("h_max", k.h_max, positive, "a positive number");
    k.h_min = s.number("h_min", k.h_min, non_negative, "a number >= 0 (0: no floor, the seed)");
    if (k.h_min >= k.h_max)
      s.fail("kernel.h_min", "a number below kernel.h_max", root["kernel"]["h_min"]);
    k.initial_passes = static_cast<int>(s.integer("initial_passes", k.initial_passes,
        [](std::int64_t v) { return v >= 0 && v <= 100; }, "an integer from 0 to 100"));
    s.finish();
  }

  {
    Section s(top.child("gravity"), "gravity", source);
    scene.gravity.self = s.choice("self", scene.gravity.self,
                                  {{"direct", SelfGravity::direct},
                                   {"tree", SelfGravity::tree},
                                   {"none", SelfGravity::none}});
    scene.gravity.opening_angle =
        s.number("opening_angle", scene.gravity.opening_angle,
                 [](double v) { return v > 0.0 && v <= 1.5; }, "a number in (0, 1.5]");
    scene.gravity.softening_clearance =
        s.number("softening_clearance", scene.gravity.softening_clearance,
                 [](double v) { return v >= 2.0; }, "a number >= 2 (the cells' h beyond which they act as points)");
    scene.gravity.single_precision_far_field =
        s.choice("far_field", scene.gravity.single_precision_far_field,
                 {{"single", true}, {"double", false}});
    s.finish();
  }

  {
    Section s(top.child("black_hole"), "black_hole", source);
    auto& b = scene.black_hole;
    b.potential = s.choice("potential", b.potential,
                           {{"none", external::Potential::none},
                            {"newtonian", external::Potential::newtonian},
                            {"paczynski_wiita", external::Potential::paczynski_wiita}});
    b.mass_ratio = s.number("mass_ratio", b.mass_ratio, positive, "a positive number");
    b.schwarzschild_radius = s.number("schwarzschild_radius", b.schwarzschild_radius, non_negative,
                                      "a number >= 0");
    if (b.potential == external::Potential::paczynski_wiita && !(b.schwarzschild_radius > 0.0))
      s.fail("black_hole.schwarzschild_radius", "a positive number with paczynski_wiita",
             root["black_hole"]["schwarzschild_radius"]);
    b.absorb = s.choice("absorb", b.absorb, {{"true", true}, {"false", false}});
    b.live = s.choice("live", b.live, {{"true", true}, {"false", false}});
    s.finish();
  }
  resolve_orbits(scene, stars, top);

  {
    Section s(top.child("time"), "time", source);
    auto& t = scene.time;
    t.end = s.number("end", t.end, positive, "a positive end time (runs start at t = 0)");
    t.dt_initial = s.number("dt_initial", t.dt_initial, positive, "a positive number");
    t.fffl = s.number("fffl", t.fffl, positive, "a positive number");
    t.fhcc = s.number("fhcc", t.fhcc, positive, "a positive number");
    t.frcv = s.number("frcv", t.frcv, positive, "a positive number");
    t.fhcv = s.number("fhcv", t.fhcv, positive, "a positive number");
    t.dtgmax = s.number("dtgmax", t.dtgmax, [](double v) { return v >= 1.0; }, "a number >= 1");
    t.pair_separation_floor = s.number("pair_separation_floor", t.pair_separation_floor,
                                       non_negative, "a number >= 0 (0: the seed's exact form)");
    t.dt_min = s.number("dt_min", t.dt_min, positive, "a positive number");
    t.energy_guard = s.number("energy_guard", t.energy_guard, non_negative,
                              "a number >= 0 (0: no check of the energy's rise)");
    t.fext = s.number("fext", t.fext, non_negative, "a number >= 0 (0: no external-force criterion)");
    t.integrator = s.choice("integrator", t.integrator,
                            {{"rk4", Integrator::rk4}, {"leapfrog", Integrator::leapfrog}});
    t.dt_fixed = s.number("dt_fixed", t.dt_fixed, non_negative,
                          "a number >= 0 (0: the step criteria choose dt)");
    if (t.dt_fixed > 0.0 && t.dt_fixed < t.dt_min)
      s.fail("time.dt_fixed", "0 or a number of at least time.dt_min", root["time"]["dt_fixed"]);
    t.step_levels = static_cast<int>(
        s.integer("step_levels", t.step_levels, [](std::int64_t v) { return v >= 0 && v <= 20; },
                  "an integer from 0 (one global step) to 20"));
    if (t.step_levels > 0) {
      // The block scheme kicks each particle on its own step: that is the leapfrog's kick, and
      // a fixed step, a moving point mass (stepped with the gas) and absorption (at the ends
      // of base steps only) are not part of it yet.
      if (t.integrator != Integrator::leapfrog)
        s.conflict("time.step_levels", "individual steps need time.integrator = leapfrog");
      if (t.dt_fixed > 0.0) s.conflict("time.step_levels", "individual steps and time.dt_fixed exclude each other");
      if (scene.black_hole.potential != external::Potential::none &&
          (scene.black_hole.live || scene.black_hole.absorb))
        s.conflict("time.step_levels", "individual steps need a fixed point mass that does not "
                                       "absorb (black_hole.live = false, black_hole.absorb = false)");
    }
    if (t.dt_min >= t.dt_initial)
      s.fail("time.dt_min", "a number below time.dt_initial",
             root["time"]["dt_min"]);
    s.finish();
  }

  {
    Section s(top.child("output"), "output", source);
    scene.output.dir = s.text("dir", "output/" + scene.name);
    if (scene.output.dir.empty()) s.fail("output.dir", "a directory path", root["output"]["dir"]);
    scene.output.progress_every = s.number("progress_every", scene.output.progress_every,
                                           positive, "a positive number of seconds");
    auto& o = scene.output;
    o.snapshot_every = s.number("snapshot_every", o.snapshot_every, non_negative,
                                "a number >= 0 (0: only the first and last snapshot)");
    o.checkpoint_every = s.number("checkpoint_every", o.checkpoint_every, non_negative,
                                  "a number >= 0 (0: none by simulated time)");
    o.checkpoint_wall = s.number("checkpoint_wall", o.checkpoint_wall, non_negative,
                                 "a number of seconds >= 0 (0: none by wall time)");
    // Intervals so short that a run would hold more than 10^9 outputs are a mistake (and would
    // overflow the output counters).
    if (o.snapshot_every > 0.0 && o.snapshot_every < 1e-9 * scene.time.end)
      s.fail("output.snapshot_every", "0 or at least time.end / 10^9", root["output"]["snapshot_every"]);
    if (o.checkpoint_every > 0.0 && o.checkpoint_every < 1e-9 * scene.time.end)
      s.fail("output.checkpoint_every", "0 or at least time.end / 10^9", root["output"]["checkpoint_every"]);
    o.checkpoint_keep = s.integer("checkpoint_keep", o.checkpoint_keep,
                                  [](std::int64_t v) { return v >= 1 && v <= 1000; },
                                  "an integer from 1 to 1000");
    s.finish();
  }

  {
    Section s(top.child("domain"), "domain", source);
    scene.domain.rebalance_threshold = s.number("rebalance_threshold",
        scene.domain.rebalance_threshold, [](double v) { return v >= 1.0; }, "a number >= 1");
    s.finish();
  }

  {
    Section s(top.child("relaxation"), "relaxation", source);
    scene.relaxation.damping_time = s.number("damping_time", scene.relaxation.damping_time, non_negative,
                                             "a number >= 0 (0: no damping)");
    s.finish();
  }

  top.finish();
  return scene;
}

std::string to_yaml(const Scene& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  auto vec = [&](const std::array<double, 3>& v) {
    out << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << v[2] << YAML::EndSeq;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "units" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "G" << YAML::Value << s.units.G;
  out << YAML::Key << "length_in_cm" << YAML::Value << s.units.length_in_cm;
  out << YAML::Key << "mass_in_g" << YAML::Value << s.units.mass_in_g;
  out << YAML::EndMap;
  out << YAML::Key << "particles" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "seed" << YAML::Value << s.particles.seed;
  out << YAML::Key << "mass" << YAML::Value << s.particle_mass();
  out << YAML::EndMap;
  out << YAML::Key << "bodies" << YAML::Value << YAML::BeginSeq;
  for (const Body& b : s.bodies) {
    out << YAML::BeginMap;
    const char* layout_names[] = {"random", "polytrope", "file"};
    out << YAML::Key << "layout" << YAML::Value << layout_names[static_cast<int>(b.layout)];
    if (b.layout == Layout::file) out << YAML::Key << "file" << YAML::Value << b.file;
    out << YAML::Key << "count" << YAML::Value << b.count;
    if (b.layout != Layout::file) out << YAML::Key << "radius" << YAML::Value << b.radius;
    if (b.orbit) {  // the centre and velocity follow from it
      out << YAML::Key << "orbit" << YAML::Value << YAML::BeginMap;
      if (b.orbit->beta > 0.0)
        out << YAML::Key << "beta" << YAML::Value << b.orbit->beta;
      else
        out << YAML::Key << "pericentre" << YAML::Value << b.orbit->pericentre;
      out << YAML::Key << "eccentricity" << YAML::Value << b.orbit->eccentricity;
      out << YAML::Key << "start" << YAML::Value << b.orbit->start;
      out << YAML::EndMap;
    } else {
      out << YAML::Key << "center" << YAML::Value;
      vec(b.center);
      out << YAML::Key << "velocity" << YAML::Value;
      vec(b.velocity);
    }
    if (b.layout == Layout::random)
      out << YAML::Key << "profile" << YAML::Value << (b.profile == Profile::uniform ? "uniform" : "inverse_r");
    if (b.mass) out << YAML::Key << "mass" << YAML::Value << *b.mass;
    if (b.internal_energy) out << YAML::Key << "internal_energy" << YAML::Value << *b.internal_energy;
    out << YAML::Key << "blast_energy" << YAML::Value << b.blast_energy;
    out << YAML::Key << "blast_particles" << YAML::Value << b.blast_particles;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "hydro" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << (s.hydro.model == HydroModel::sph ? "sph" : "none");
  out << YAML::Key << "gamma" << YAML::Value << s.hydro.gamma;
  out << YAML::Key << "sound_speed" << YAML::Value << s.hydro.sound_speed;
  const char* viscosity_names[] = {"seed", "monaghan", "none"};
  out << YAML::Key << "viscosity" << YAML::Value << viscosity_names[static_cast<int>(s.hydro.viscosity)];
  out << YAML::Key << "viscosity_softening" << YAML::Value << s.hydro.viscosity_softening;
  out << YAML::Key << "formulation" << YAML::Value
      << (s.hydro.formulation == Formulation::seed ? "seed" : "conservative");
  out << YAML::Key << "eos" << YAML::Value
      << (s.hydro.eos == EquationOfState::polytropic ? "polytropic" : "adiabatic");
  out << YAML::Key << "alpha" << YAML::Value << s.hydro.alpha;
  out << YAML::Key << "beta" << YAML::Value << s.hydro.beta;
  out << YAML::Key << "balsara" << YAML::Value << (s.hydro.balsara ? "true" : "false");
  out << YAML::EndMap;
  out << YAML::Key << "kernel" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "eta" << YAML::Value << s.kernel.eta;
  out << YAML::Key << "q_max" << YAML::Value << s.kernel.q_max;
  out << YAML::Key << "h_max" << YAML::Value << s.kernel.h_max;
  out << YAML::Key << "h_min" << YAML::Value << s.kernel.h_min;
  out << YAML::Key << "initial_passes" << YAML::Value << s.kernel.initial_passes;
  out << YAML::EndMap;
  out << YAML::Key << "gravity" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "self" << YAML::Value
      << (s.gravity.self == SelfGravity::direct ? "direct"
                                                : s.gravity.self == SelfGravity::tree ? "tree" : "none");
  out << YAML::Key << "opening_angle" << YAML::Value << s.gravity.opening_angle;
  out << YAML::Key << "softening_clearance" << YAML::Value << s.gravity.softening_clearance;
  out << YAML::Key << "far_field" << YAML::Value
      << (s.gravity.single_precision_far_field ? "single" : "double");
  out << YAML::EndMap;
  out << YAML::Key << "black_hole" << YAML::Value << YAML::BeginMap;
  const char* potential_names[] = {"none", "newtonian", "paczynski_wiita"};
  out << YAML::Key << "potential" << YAML::Value << potential_names[static_cast<int>(s.black_hole.potential)];
  out << YAML::Key << "mass_ratio" << YAML::Value << s.black_hole.mass_ratio;
  out << YAML::Key << "schwarzschild_radius" << YAML::Value << s.black_hole.schwarzschild_radius;
  out << YAML::Key << "absorb" << YAML::Value << (s.black_hole.absorb ? "true" : "false");
  out << YAML::Key << "live" << YAML::Value << (s.black_hole.live ? "true" : "false");
  out << YAML::EndMap;
  out << YAML::Key << "time" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "end" << YAML::Value << s.time.end;
  out << YAML::Key << "dt_initial" << YAML::Value << s.time.dt_initial;
  out << YAML::Key << "fffl" << YAML::Value << s.time.fffl;
  out << YAML::Key << "fhcc" << YAML::Value << s.time.fhcc;
  out << YAML::Key << "frcv" << YAML::Value << s.time.frcv;
  out << YAML::Key << "fhcv" << YAML::Value << s.time.fhcv;
  out << YAML::Key << "dtgmax" << YAML::Value << s.time.dtgmax;
  out << YAML::Key << "pair_separation_floor" << YAML::Value << s.time.pair_separation_floor;
  out << YAML::Key << "dt_min" << YAML::Value << s.time.dt_min;
  out << YAML::Key << "energy_guard" << YAML::Value << s.time.energy_guard;
  out << YAML::Key << "fext" << YAML::Value << s.time.fext;
  out << YAML::Key << "integrator" << YAML::Value
      << (s.time.integrator == Integrator::rk4 ? "rk4" : "leapfrog");
  out << YAML::Key << "dt_fixed" << YAML::Value << s.time.dt_fixed;
  out << YAML::Key << "step_levels" << YAML::Value << s.time.step_levels;
  out << YAML::EndMap;
  out << YAML::Key << "output" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "dir" << YAML::Value << s.output.dir;
  out << YAML::Key << "progress_every" << YAML::Value << s.output.progress_every;
  out << YAML::Key << "snapshot_every" << YAML::Value << s.output.snapshot_every;
  out << YAML::Key << "checkpoint_every" << YAML::Value << s.output.checkpoint_every;
  out << YAML::Key << "checkpoint_wall" << YAML::Value << s.output.checkpoint_wall;
  out << YAML::Key << "checkpoint_keep" << YAML::Value << s.output.checkpoint_keep;
  out << YAML::EndMap;
  out << YAML::Key << "domain" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rebalance_threshold" << YAML::Value << s.domain.rebalance_threshold;
  out << YAML::EndMap;
  out << YAML::Key << "relaxation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "damping_time" << YAML::Value << s.relaxation.damping_time;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

namespace {

// Every scalar of a YAML tree under its dotted path.
void flatten(const YAML::Node& node, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node)
      flatten(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(), out);
  } else if (node.IsSequence()) {
    for (std::size_t k = 0; k < node.size(); ++k) flatten(node[k], path + "." + std::to_string(k), out);
    if (node.size() == 0) out.emplace_back(path, "[]");
  } else {
    out.emplace_back(path, node.IsScalar() ? node.Scalar() : "");
  }
}

}  // namespace

double UnitsSection::time_in_s() const {
  return std::sqrt(G * length_in_cm * length_in_cm * length_in_cm /
                   (gravitational_constant_cgs * mass_in_g));
}

double UnitsSection::velocity_in_cm_per_s() const { return length_in_cm / time_in_s(); }

std::vector<std::string> differing_keys(const Scene& a, const Scene& b) {
  std::vector<std::pair<std::string, std::string>> fa, fb;
  flatten(YAML::Load(to_yaml(a)), "", fa);
  flatten(YAML::Load(to_yaml(b)), "", fb);
  std::map<std::string, std::pair<std::string, std::string>> both;
  for (const auto& [k, v] : fa) both[k].first = v;
  for (const auto& [k, v] : fb) both[k].second = v;
  // Numbers as the shortest text that reads back to them (0.1, not 0.10000000000000001).
  auto shown = [](const std::string& v) {
    if (v.empty()) return std::string("absent");
    const auto number = parse_number(v);
    if (!number) return v;
    char text[32];
    const auto [end, ec] = std::to_chars(text, text + sizeof text, *number);
    return ec == std::errc() ? std::string(text, end) : v;
  };
  std::vector<std::string> out;
  for (const auto& [k, v] : both) {
    if (v.first == v.second) continue;
    out.push_back(k + " (" + shown(v.first) + " vs " + shown(v.second) + ")");
  }
  return out;
}

}  // namespace tidesph::scene
