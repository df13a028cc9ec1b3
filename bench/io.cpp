// Snapshot and checkpoint cost: write, check and read times and file sizes for N particles on
// the ranks it runs on. No physics runs: the particles are random, the fields synthetic, so N
// can be far beyond what the direct sums reach. Each figure is the median of 3 repetitions,
// the slowest rank's time. Usage: mpirun -np P tidesph_io_bench N DIR

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tidesph/app/checkpoint.hpp"
#include "tidesph/app/physics.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/io/snapshot.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace {

using namespace tidesph;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Seconds of the slowest rank for f, started together.
template <class F>
double timed(const domain::Communicator& comm, F&& f) {
  comm.barrier();
  const auto start = std::chrono::steady_clock::now();
  f();
  const double mine =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return comm.max(mine);
}

}  // namespace

int main(int argc, char** argv) {
  const domain::MpiSession mpi(argc, argv);
  {
    const domain::Communicator comm = mpi.world();
    if (argc != 3) {
      if (comm.is_root()) std::fprintf(stderr, "usage: tidesph_io_bench N DIR\n");
      return 2;
    }
    const std::uint64_t n = std::stoull(argv[1]);
    const std::string dir = argv[2];
    if (comm.is_root()) std::filesystem::create_directories(dir);
    comm.barrier();
    const scene::Scene scene = scene::parse_scene(
        "bodies:\n  - {count: " + std::to_string(n) + "}\nblack_hole: {potential: newtonian}\n",
        "bench.yaml");

    const auto [first, last] = scene::initial_block(n, comm.rank(), comm.size());
    app::RunState state;
    std::mt19937_64 random(42 + static_cast<unsigned>(comm.rank()));
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (std::uint64_t k = first; k < last; ++k) {
      const Vec3 x(uniform(random), uniform(random), uniform(random));
      const Vec3 v(uniform(random), uniform(random), uniform(random));
      state.particles.add_local(k, x, v, 1.0 / static_cast<double>(n), 1.0 + uniform(random), 10.0);
      state.particles.smoothing_length.back() = 0.1;
    }
    state.initial_particle_count = n;
    const std::size_t local = state.particles.n_local;
    std::vector<Vec3> acceleration(local, Vec3(0.1, 0.2, 0.3));
    std::vector<double> scalar(local, 0.5);
    io::GasColumns gas{state.particles.id,
                       state.particles.position,
                       state.particles.velocity,
                       acceleration,
                       state.particles.mass,
                       state.particles.density,
                       state.particles.smoothing_length,
                       scalar,
                       scalar,
                       scalar,
                       scalar};
    io::SnapshotHeader header;
    header.model = app::snapshot_model_of(scene);
    header.scene_yaml = scene::to_yaml(scene);
    header.point_mass = true;
    header.point_mass_mass = 100.0;
    header.point_mass_id = n;

    std::vector<double> snapshot_write, checkpoint_write, checkpoint_check, checkpoint_read;
    std::string snapshot, checkpoint;
    for (int repeat = 0; repeat < 3; ++repeat) {
      snapshot = io::snapshot_path(dir, static_cast<std::uint64_t>(repeat));
      snapshot_write.push_back(
          timed(comm, [&] { io::write_snapshot(comm, snapshot, header, gas); }));
      state.step = static_cast<std::uint64_t>(repeat);
      checkpoint_write.push_back(timed(comm, [&] {
        checkpoint = app::write_checkpoint(comm, dir, header.scene_yaml, state, 3);
      }));
      checkpoint_check.push_back(timed(comm, [&] {
        if (comm.is_root() && !app::check_checkpoint(checkpoint).empty())
          domain::MpiSession::abort(1);
      }));
      checkpoint_read.push_back(timed(comm, [&] {
        const app::RunState back = app::read_checkpoint(comm, checkpoint);
        if (back.particles.n_local == 0 && n >= static_cast<std::uint64_t>(comm.size()))
          domain::MpiSession::abort(1);
      }));
    }
    if (comm.is_root()) {
      const double mb = 1.0 / (1024.0 * 1024.0);
      std::printf(
          "N=%llu ranks=%d  snapshot %.2f MiB write %.4f s | checkpoint %.2f MiB write %.4f s, "
          "check (rank 0) %.4f s, read %.4f s\n",
          static_cast<unsigned long long>(n), comm.size(),
          static_cast<double>(std::filesystem::file_size(snapshot)) * mb, median(snapshot_write),
          static_cast<double>(std::filesystem::file_size(checkpoint)) * mb,
          median(checkpoint_write), median(checkpoint_check), median(checkpoint_read));
      std::filesystem::remove_all(dir);
    }
  }
  return 0;
}
