#include "tidesph/io/star_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <numeric>

#include "tidesph/core/errors.hpp"
#include "tidesph/io/hdf5.hpp"

namespace tidesph::io {

double StarFile::total_mass() const { return std::accumulate(mass.begin(), mass.end(), 0.0); }

namespace {

// The radius of the one polytrope or profile body of the scene that made the file, 0 if it was
// not that.
double model_radius_of(hid_t file) {
  if (!h5::has_link(file, "Code")) return 0.0;
  h5::Handle code = h5::open_group(file, "Code");
  if (!h5::has_link(code.get(), "SceneYAML")) return 0.0;
  try {
    const YAML::Node scene = YAML::Load(h5::read_text(code.get(), "SceneYAML"));
    const YAML::Node bodies = scene["bodies"];
    if (!bodies.IsSequence() || bodies.size() != 1) return 0.0;
    if (!bodies[0]["layout"] || !bodies[0]["radius"]) return 0.0;
    const std::string layout = bodies[0]["layout"].as<std::string>();
    if (layout != "polytrope" && layout != "profile") return 0.0;
    return bodies[0]["radius"].as<double>();
  } catch (const YAML::Exception&) {
    return 0.0;
  }
}

}  // namespace

StarFile read_star_file(const std::string& path, bool particles) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such star file");
  StarFile star;
  try {
    h5::Handle file = h5::open_serial(path);
    for (const char* group : {"Header", "Units", "PartType0"})
      if (!h5::has_link(file.get(), group))
        throw InputError(path + ": not a tidesph snapshot (no /" + std::string(group) + ")");
    h5::Handle header = h5::open_group(file.get(), "Header");
    h5::Handle units = h5::open_group(file.get(), "Units");
    h5::Handle gas = h5::open_group(file.get(), "PartType0");
    for (const char* name : {"Gamma", "SoundSpeed0", "EquationOfState", "Time"})
      if (!h5::has_attribute(header.get(), name))
        throw InputError(path + ": not a tidesph snapshot (no /Header attribute " +
                         std::string(name) + ")");
    star.gamma = h5::read_double(header.get(), "Gamma");
    star.sound_speed0 = h5::read_double(header.get(), "SoundSpeed0");
    star.time = h5::read_double(header.get(), "Time");
    star.gravitational_constant = h5::read_double(units.get(), "GravitationalConstant");
    const bool adiabatic =
        h5::read_string(header.get(), "EquationOfState").rfind("adiabatic", 0) == 0;
    const std::uint64_t n = h5::dataset_shape(gas.get(), "Masses").rows;
    if (n == 0) throw InputError(path + ": the snapshot holds no gas particles");
    star.mass = h5::read_rows<double>(gas.get(), "Masses", 0, n, 1, false);
    auto vectors = [&](const char* name) {
      std::vector<Vec3> out(n);
      h5::read_rows(gas.get(), name, 0, n, 3, H5T_NATIVE_DOUBLE, out.data(), false);
      return out;
    };
    star.position = vectors("Coordinates");
    star.radius = model_radius_of(file.get());
    if (!(star.radius > 0.0)) {
      Vec3 com = Vec3::Zero();
      const double total = star.total_mass();
      for (std::uint64_t k = 0; k < n; ++k) com += (star.mass[k] / total) * star.position[k];
      for (const Vec3& x : star.position) star.radius = std::max(star.radius, (x - com).norm());
    }
    if (!particles) {
      star.position.clear();
      return star;
    }
    star.velocity = vectors("Velocities");
    star.density = h5::read_rows<double>(gas.get(), "Density", 0, n, 1, false);
    if (adiabatic)
      star.internal_energy = h5::read_rows<double>(gas.get(), "InternalEnergy", 0, n, 1, false);
  } catch (const IoError& e) {
    throw InputError(std::string(e.what()));
  }
  return star;
}

}  // namespace tidesph::io
