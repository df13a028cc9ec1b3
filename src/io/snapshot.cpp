#include "tidesph/io/snapshot.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/version.hpp"
#include "tidesph/io/hdf5.hpp"

namespace tidesph::io {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

const char* potential_name(external::Potential p) {
  switch (p) {
    case external::Potential::none: return "none";
    case external::Potential::newtonian: return "newtonian";
    case external::Potential::paczynski_wiita: return "paczynski_wiita";
    case external::Potential::generalized_newtonian: return "generalized_newtonian";
  }
  return "?";
}

// The physical units: GADGET's names (Header and Parameters, as GADGET-4 writes them) and
// SWIFT's (the Units group), so that either of yt's readers finds them.
void write_units(hid_t file, const SnapshotModel& u) {
  const double length = u.length_in_cm, mass = u.mass_in_g, time = u.time_in_s;
  const double velocity = u.velocity_in_cm_per_s;
  for (const char* group : {"Header", "Parameters"}) {
    h5::Handle g =
        h5::has_link(file, group) ? h5::open_group(file, group) : h5::create_group(file, group);
    h5::write_attribute(g.get(), "UnitLength_in_cm", length);
    h5::write_attribute(g.get(), "UnitMass_in_g", mass);
    h5::write_attribute(g.get(), "UnitVelocity_in_cm_per_s", velocity);
    h5::write_attribute(g.get(), "UnitTime_in_s", time);
    h5::write_attribute(g.get(), "GravityConstantInternal", u.gravitational_constant);
  }
  {  // in words, for a reader who opens the Header: whether the figures above mean anything
    h5::Handle header = h5::open_group(file, "Header");
    h5::write_attribute(
        header.get(), "UnitSystem",
        std::string(length == 1.0 && mass == 1.0
                        ? "dimensionless: the scene sets no units (units.length_in_cm and "
                          "units.mass_in_g are 1), so 1 cm and 1 g stand for its code length and "
                          "mass (in the seed's scenes R0 and rho0 R0^3)"
                        : "physical: code length and mass from the scene's units.length_in_cm and "
                          "units.mass_in_g, the time unit from them and units.G"));
  }
  h5::Handle units = h5::create_group(file, "Units");
  h5::write_attribute(units.get(), "Unit length in cgs (U_L)", length);
  h5::write_attribute(units.get(), "Unit mass in cgs (U_M)", mass);
  h5::write_attribute(units.get(), "Unit time in cgs (U_t)", time);
  h5::write_attribute(units.get(), "Unit current in cgs (U_I)", 1.0);
  h5::write_attribute(units.get(), "Unit temperature in cgs (U_T)", 1.0);
  h5::write_attribute(units.get(), "GravitationalConstant", u.gravitational_constant);
  h5::write_attribute(units.get(), "GravitationalConstant_cgs", gravitational_constant_cgs);
}

void write_header(hid_t file, const SnapshotHeader& h, std::uint64_t n_gas) {
  const SnapshotModel& s = h.model;
  h5::Handle header = h5::create_group(file, "Header");
  const std::uint64_t counts[6] = {n_gas, 0, 0, 0, 0, h.point_mass ? 1u : 0u};
  std::uint32_t low[6], high[6];
  for (int k = 0; k < 6; ++k) {
    low[k] = static_cast<std::uint32_t>(counts[k] & 0xffffffffu);
    high[k] = static_cast<std::uint32_t>(counts[k] >> 32);
  }
  const double mass_table[6] = {0, 0, 0, 0, 0, 0};  // 0: masses are in each Masses dataset
  const hid_t g = header.get();
  h5::write_attribute(g, "NumPart_ThisFile", std::span<const std::uint32_t>(low));
  h5::write_attribute(g, "NumPart_Total", std::span<const std::uint32_t>(low));
  h5::write_attribute(g, "NumPart_Total_HighWord", std::span<const std::uint32_t>(high));
  h5::write_attribute(g, "MassTable", std::span<const double>(mass_table));
  h5::write_attribute(g, "Time", h.time);
  h5::write_attribute(g, "Redshift", 0.0);
  h5::write_attribute(g, "BoxSize", 0.0);
  h5::write_attribute(g, "NumFilesPerSnapshot", std::int32_t{1});
  h5::write_attribute(g, "Omega0", 0.0);
  h5::write_attribute(g, "OmegaLambda", 0.0);
  h5::write_attribute(g, "HubbleParam", 1.0);
  for (const char* flag : {"Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals",
                           "Flag_Feedback", "Flag_Entropy_ICs", "Flag_IC_Info"})
    h5::write_attribute(g, flag, std::int32_t{0});
  h5::write_attribute(g, "Flag_DoublePrecision", std::int32_t{1});
  h5::write_attribute(g, "Dimension", std::int32_t{3});
  h5::write_attribute(g, "Step", h.step);
  h5::write_attribute(g, "Kernel", std::string("gaussian"));
  h5::write_attribute(g, "KernelSupport", s.kernel_support);
  h5::write_attribute(
      g, "SmoothingLengthDefinition",
      std::string("h of the Gaussian kernel W(r, h) = exp(-(r/h)^2) / (pi^1.5 h^3), "
                  "truncated at r = KernelSupport * h"));
  const bool hydro = s.hydro == HydroModel::sph;
  const bool conservative = s.formulation == Formulation::conservative;
  h5::write_attribute(
      g, "GravitationalSoftening",
      std::string(conservative ? "erf-softened with h_ij = sqrt((h_i^2 + h_j^2) / 2)"
                               : "erf-softened with the source's h (Gaussian mass distribution)"));
  h5::write_attribute(g, "Hydro",
                      std::string(!hydro         ? "none (pure N-body)"
                                  : conservative ? "sph (conservative formulation)"
                                                 : "sph (the seed's formulation)"));
  const bool adiabatic = hydro && s.equation_of_state == EquationOfState::adiabatic;
  h5::write_attribute(
      g, "EquationOfState",
      std::string(adiabatic        ? "adiabatic: P = (gamma - 1) rho u, u evolved"
                  : s.gamma == 1.0 ? "isothermal: P = c_s0^2 rho"
                                   : "barotropic: P = K rho^gamma, c_s^2 = c_s0^2 rho^(gamma-1)"));
  h5::write_attribute(g, "Gamma", s.gamma);
  h5::write_attribute(g, "SoundSpeed0", s.sound_speed);
  h5::write_attribute(g, "ExternalPotential", std::string(potential_name(s.potential)));
  h5::write_attribute(g, "SchwarzschildRadius", s.schwarzschild_radius);
}

void write_code(const domain::Communicator& comm, hid_t file, const SnapshotHeader& h) {
  h5::Handle code = h5::create_group(file, "Code");
  h5::write_attribute(code.get(), "Code", std::string("tidesph"));
  h5::write_attribute(code.get(), "Version", std::string(version()));
  h5::write_attribute(code.get(), "Scene", h.model.scene_name);
  h5::write_attribute(code.get(), "CodePaths", h.code_paths);
  h5::write_text(code.get(), "SceneYAML", h.scene_yaml, comm);
}

// The point mass: rank 0 holds its one row, the others none (the writes are collective).
void write_point_mass(const domain::Communicator& comm, hid_t file, const SnapshotHeader& h) {
  h5::Handle group = h5::create_group(file, "PartType5");
  h5::RowBlock block{1, 0, comm.is_root() ? 1u : 0u, &comm};
  const double mass = h.point_mass_mass;
  const std::uint64_t id = h.point_mass_id;
  const double radius = h.model.schwarzschild_radius;
  h5::write_rows(group.get(), "Coordinates", block, 3,
                 std::span<const double>(h.point_mass_position.data(), 3));
  h5::write_rows(group.get(), "Velocities", block, 3,
                 std::span<const double>(h.point_mass_velocity.data(), 3));
  h5::write_rows(group.get(), "Masses", block, 1, std::span<const double>(&mass, 1));
  h5::write_rows(group.get(), "ParticleIDs", block, 1, std::span<const std::uint64_t>(&id, 1));
  h5::write_rows(group.get(), "SchwarzschildRadius", block, 1, std::span<const double>(&radius, 1));
}

std::span<const double> flat(std::span<const Vec3> v) {
  return {v.empty() ? nullptr : v.front().data(), 3 * v.size()};
}
template <class T>
std::span<const T> flat(std::span<const T> v) {
  return v;
}

template <class Visit>
void for_each_gas_field(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field), ...); }, gas_fields);
}

void write_gas(hid_t file, const h5::RowBlock& block, const GasColumns& gas) {
  h5::Handle group = h5::create_group(file, "PartType0");
  for_each_gas_field([&](const auto& field) {
    const auto values = gas.*field.column;
    using T = typename decltype(values)::value_type;
    h5::write_rows(group.get(), field.name, block, std::is_same_v<T, Vec3> ? 3 : 1, flat(values));
  });
}

std::string data_item(const std::string& file, const std::string& path, std::uint64_t rows,
                      int columns, const char* number_type) {
  std::ostringstream out;
  out << "<DataItem Dimensions=\"" << rows;
  if (columns > 1) out << " " << columns;
  out << "\" NumberType=\"" << number_type << "\" Precision=\"8\" Format=\"HDF\">" << file << ":"
      << path << "</DataItem>";
  return out.str();
}

void write_xdmf(const std::string& h5_path, const SnapshotHeader& h, std::uint64_t n_gas) {
  const std::string file = std::filesystem::path(h5_path).filename().string();
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n "
       "<Domain>\n";
  auto grid = [&](const char* name, const char* group, std::uint64_t n,
                  const std::vector<std::tuple<const char*, int, const char*>>& fields) {
    x << "  <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
    x << "   <Time Value=\"" << h.time << "\"/>\n";
    x << "   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n";
    x << "   <Geometry GeometryType=\"XYZ\">\n    "
      << data_item(file, std::string("/") + group + "/Coordinates", n, 3, "Float")
      << "\n   </Geometry>\n";
    for (const auto& [field, columns, type] : fields) {
      x << "   <Attribute Name=\"" << field << "\" AttributeType=\""
        << (columns == 3 ? "Vector" : "Scalar") << "\" Center=\"Node\">\n    "
        << data_item(file, std::string("/") + group + "/" + field, n, columns, type)
        << "\n   </Attribute>\n";
    }
    x << "  </Grid>\n";
  };
  std::vector<std::tuple<const char*, int, const char*>> gas;  // every field but the positions
  for_each_gas_field([&](const auto& field) {
    using T = typename std::remove_reference_t<decltype(GasColumns{}.*field.column)>::value_type;
    if (std::string(field.name) != "Coordinates")
      gas.emplace_back(field.name, std::is_same_v<T, Vec3> ? 3 : 1,
                       std::is_same_v<T, ParticleId> ? "UInt" : "Float");
  });
  grid("gas", "PartType0", n_gas, gas);
  if (h.point_mass)
    grid("point_mass", "PartType5", 1,
         {{"Masses", 1, "Float"}, {"SchwarzschildRadius", 1, "Float"}});
  x << " </Domain>\n</Xdmf>\n";

  std::filesystem::path xmf(h5_path);
  xmf.replace_extension(".xmf");
  const std::string temporary = xmf.string() + ".tmp";
  {
    std::ofstream out(temporary);
    out << x.str();
    out.flush();
    if (!out) throw IoError(temporary + ": cannot write");
  }
  if (std::rename(temporary.c_str(), xmf.c_str()) != 0)
    throw IoError(xmf.string() + ": cannot rename into place");
}

}  // namespace

std::string snapshot_path(const std::string& directory, std::uint64_t number) {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%04llu.h5", static_cast<unsigned long long>(number));
  return (std::filesystem::path(directory) / name).string();
}

void write_snapshot(const domain::Communicator& comm, const std::string& path,
                    const SnapshotHeader& header, const GasColumns& gas) {
  const std::string temporary = path + ".tmp";
  const h5::RowBlock block = h5::rank_block(comm, gas.id.size());
  std::string problem;
  try {
    h5::Handle file = h5::create_parallel(temporary, comm);
    write_header(file.get(), header, block.total_rows);
    write_units(file.get(), header.model);
    write_code(comm, file.get(), header);
    write_gas(file.get(), block, gas);
    if (header.point_mass) write_point_mass(comm, file.get(), header);
    h5::close_file(file, temporary, comm);
  } catch (const IoError& e) {
    problem = e.what();
  }
  // Every collective step agrees on failure (h5::agree), so all ranks are here together.
  h5::finish_or_discard(comm, problem, temporary, path);
  problem.clear();
  if (comm.is_root()) {
    try {
      write_xdmf(path, header, block.total_rows);
    } catch (const IoError& e) {
      problem = e.what();
    }
  }
  problem = comm.broadcast(problem);
  if (!problem.empty()) throw IoError(problem);
}

}  // namespace tidesph::io
