// A snapshot read back with HDF5 alone holds exactly the run's state: every field of every
// particle, matched by id, equal bit for bit to what the run had at that step; the header's
// counts, time and point mass agree with the run.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <map>

#include "../app/shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"
#include "tidesph/io/hdf5.hpp"
#include "tidesph/io/snapshot.hpp"

namespace tidesph {
namespace {

using app::RunOptions;
using app::RunResult;

// One particle's state as the run had it, gathered to every rank.
struct Row {
  ParticleId id;
  double x[3], v[3], a[3];
  double mass, density, h, sound_speed, potential;
};

std::vector<std::uint32_t> read_counts(hid_t group, const char* name) {
  std::vector<std::uint32_t> out(6);
  const hid_t attribute = H5Aopen(group, name, H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << name;
  H5Aread(attribute, H5T_NATIVE_UINT32, out.data());
  H5Aclose(attribute);
  return out;
}

TEST(Snapshot, HoldsTheRunStateField_by_field) {
  const domain::Communicator comm = domain::Communicator::world();
  std::string dir;
  if (comm.is_root())
    dir =
        std::filesystem::temp_directory_path() / ("tidesph-snapshot-" + std::to_string(::getpid()));
  dir = comm.broadcast(dir);
  // tidal-v0 with 100 particles to t = 0.9: the star falls in and the hole has absorbed part of
  // it, so the point mass's mass has changed and some ids are gone.
  const scene::Scene s = testing::shipped_scene(
      "tidal-v0",
      {"bodies.0.count=100", "time.end=0.9", "output.snapshot_every=0.3", "output.dir=" + dir});

  std::vector<Row> last;  // this rank's rows at the last evaluation: the final state
  RunOptions options = RunOptions::in_memory();
  options.write_output = true;
  options.on_evaluation = [&](double, const Particles& p, const integrate::Evaluation& e) {
    last.clear();
    for (std::size_t i = 0; i < p.n_local; ++i) {
      Row r{};
      r.id = p.id[i];
      for (int d = 0; d < 3; ++d) {
        r.x[d] = p.position[i][d];
        r.v[d] = p.velocity[i][d];
        r.a[d] = e.acceleration[i][d];
      }
      r.mass = p.mass[i];
      r.density = p.density[i];
      r.h = p.smoothing_length[i];
      r.sound_speed = e.sound_speed[i];
      r.potential = (e.potential.empty() ? 0.0 : e.potential[i]) +
                    (e.external_potential.empty() ? 0.0 : e.external_potential[i]);
      last.push_back(r);
    }
  };
  const RunResult result = app::run_simulation(s, comm, options);
  const std::vector<Row> all = comm.allgather(last);
  ASSERT_GT(result.absorbed.size(), 0u) << "the test needs absorbed particles";
  ASSERT_LT(result.absorbed.size(), 100u);
  EXPECT_EQ(result.snapshots, 4u);  // t = 0, >= 0.3, >= 0.6, and the end at 0.9

  if (comm.is_root()) {
    const std::string path = io::snapshot_path(dir, 3);
    io::h5::Handle file = io::h5::open_serial(path);
    const hid_t f = file.get();
    io::h5::Handle header = io::h5::open_group(f, "Header");
    EXPECT_EQ(io::h5::read_double(header.get(), "Time"), 0.9);
    EXPECT_EQ(read_counts(header.get(), "NumPart_Total")[0], all.size());
    EXPECT_EQ(read_counts(header.get(), "NumPart_ThisFile")[5], 1u);

    const std::uint64_t n = io::h5::dataset_shape(f, "PartType0/ParticleIDs").rows;
    ASSERT_EQ(n, all.size());
    auto column = [&](const char* name, int columns) {
      return io::h5::read_rows<double>(f, std::string("PartType0/") + name, 0, n, columns, false);
    };
    const auto ids = io::h5::read_rows<std::uint64_t>(f, "PartType0/ParticleIDs", 0, n, 1, false);
    const auto x = column("Coordinates", 3), v = column("Velocities", 3),
               a = column("Acceleration", 3);
    const auto m = column("Masses", 1), rho = column("Density", 1),
               h = column("SmoothingLength", 1);
    const auto cs = column("SoundSpeed", 1), phi = column("Potential", 1);
    const auto u = column("InternalEnergy", 1), p = column("Pressure", 1);
    std::map<ParticleId, std::size_t> row_of;
    for (std::size_t k = 0; k < n; ++k) row_of[ids[k]] = k;
    const eos::Polytropic eos{s.hydro.gamma, s.hydro.sound_speed, 1.0};
    double gas_mass = 0.0;
    for (const Row& r : all) {
      ASSERT_TRUE(row_of.count(r.id)) << "particle " << r.id << " missing";
      const std::size_t k = row_of[r.id];
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(x[3 * k + d], r.x[d]);
        EXPECT_EQ(v[3 * k + d], r.v[d]);
        EXPECT_EQ(a[3 * k + d], r.a[d]);
      }
      EXPECT_EQ(m[k], r.mass);
      EXPECT_EQ(rho[k], r.density);
      EXPECT_EQ(h[k], r.h);
      EXPECT_EQ(cs[k], r.sound_speed);
      EXPECT_EQ(phi[k], r.potential);
      EXPECT_EQ(u[k], eos.specific_internal_energy(r.density));
      // P = rho c_s^2 / gamma for P = K rho^gamma; rounding of the product allows 1 ulp or so.
      EXPECT_NEAR(p[k], r.density * r.sound_speed * r.sound_speed / s.hydro.gamma, 1e-15 * p[k]);
      gas_mass += r.mass;
    }
    for (const auto& e : result.absorbed)
      EXPECT_FALSE(row_of.count(e.id)) << "absorbed " << e.id << " still there";
    // The point mass: its mass now is what it started with plus what it took.
    const auto bh = io::h5::read_rows<double>(f, "PartType5/Masses", 0, 1, 1, false);
    double absorbed = 0.0;
    for (const auto& e : result.absorbed) absorbed += e.mass;
    EXPECT_NEAR(bh[0], s.black_hole.mass_ratio * (gas_mass + absorbed) + absorbed, 1e-12 * bh[0]);
    EXPECT_EQ(bh[0], result.history.back().accretion.mass_bh);
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace tidesph
