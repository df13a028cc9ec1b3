#pragma once
// Snapshots: one HDF5 file per output time in the layout GADGET, SWIFT and yt users know
// (Header attributes, gas under PartType0, the point mass under PartType5), written
// collectively with each rank's particles as one hyperslab, and an XDMF file beside it for
// ParaView and VisIt. docs/snapshots.md describes every group, attribute and dataset.

#include <span>
#include <string>
#include <tuple>

#include "tidesph/core/models.hpp"
#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/external/point_mass.hpp"

namespace tidesph::io {

// What a snapshot's Header and Units say of the run's model (app/physics.cpp fills it from the
// scene).
struct SnapshotModel {
  std::string scene_name;
  // The physical units of the code's: cgs per code unit, and G in code units.
  double length_in_cm = 1.0;
  double mass_in_g = 1.0;
  double time_in_s = 1.0;
  double velocity_in_cm_per_s = 1.0;
  double gravitational_constant = 1.0;
  double kernel_support = 4.0;  // q_max
  HydroModel hydro = HydroModel::sph;
  Formulation formulation = Formulation::seed;
  EquationOfState equation_of_state = EquationOfState::polytropic;
  double gamma = 1.0;
  double sound_speed = 0.0;  // c_s0
  external::Potential potential = external::Potential::none;
  double schwarzschild_radius = 0.0;
};

struct SnapshotHeader {
  double time = 0.0;
  std::uint64_t step = 0;
  SnapshotModel model;
  std::string scene_yaml;  // the scene as resolved
  std::string code_paths;  // the code paths the run took (app::RunState::code_paths)
  bool point_mass = false;
  double point_mass_mass = 0.0;
  Vec3 point_mass_position = Vec3::Zero();
  Vec3 point_mass_velocity = Vec3::Zero();
  ParticleId point_mass_id = 0;
};

// This rank's gas particles, one entry each.
struct GasColumns {
  std::span<const ParticleId> id;
  std::span<const Vec3> position;
  std::span<const Vec3> velocity;
  std::span<const Vec3> acceleration;
  std::span<const double> mass;
  std::span<const double> density;
  std::span<const double> smoothing_length;
  std::span<const double> internal_energy;  // specific, of the EOS (docs/snapshots.md)
  std::span<const double> sound_speed;
  std::span<const double> pressure;
  std::span<const double> potential;  // self-gravity plus the point mass's, per unit mass
};

// One row per dataset of a snapshot's PartType0: its name (GADGET's, where GADGET has one), its
// column of GasColumns, its unit and meaning. Both the HDF5 file and its XDMF description are
// written from it, so a column added here appears in both.
template <class T>
struct GasField {
  const char* name;
  std::span<const T> GasColumns::*column;
  const char* unit;
  const char* meaning;
};
inline const auto gas_fields = std::make_tuple(
    GasField<Vec3>{"Coordinates", &GasColumns::position, "length", "position"},
    GasField<Vec3>{"Velocities", &GasColumns::velocity, "length / time", "velocity"},
    GasField<Vec3>{"Acceleration", &GasColumns::acceleration, "length / time^2",
                   "total acceleration"},
    GasField<ParticleId>{"ParticleIDs", &GasColumns::id, "", "unique id, 0 to N - 1"},
    GasField<double>{"Masses", &GasColumns::mass, "mass", "mass"},
    GasField<double>{"Density", &GasColumns::density, "mass / length^3", "SPH density"},
    GasField<double>{"SmoothingLength", &GasColumns::smoothing_length, "length",
                     "h of the Gaussian kernel"},
    GasField<double>{"InternalEnergy", &GasColumns::internal_energy, "length^2 / time^2",
                     "specific internal energy of the EOS"},
    GasField<double>{"SoundSpeed", &GasColumns::sound_speed, "length / time", "sound speed"},
    GasField<double>{"Pressure", &GasColumns::pressure, "mass / (length time^2)", "pressure"},
    GasField<double>{"Potential", &GasColumns::potential, "length^2 / time^2",
                     "gravitational potential per unit mass, self-gravity plus the point mass's"});

// Writes `path` (atomically: a temporary file renamed into place) and `path` with .xmf for .h5.
// Collective. Throws IoError naming the file.
void write_snapshot(const domain::Communicator& comm, const std::string& path,
                    const SnapshotHeader& header, const GasColumns& gas);

// "snapshot_0007.h5" in `directory`.
std::string snapshot_path(const std::string& directory, std::uint64_t number);

}  // namespace tidesph::io
