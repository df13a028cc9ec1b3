// Cost of one force evaluation at N particles: a star with tidal-v3's physics (SPH, the seed's
// viscosity, self-gravity, the point mass) made of N particles, its h settled, decomposed over
// the ranks it runs on; then K times the four evaluations of an RK4 step (the first with step
// bounds and potentials, three without). Prints, for the slowest rank: seconds per evaluation,
// the mean over a step's four (the fastest of K steps: this machine's timings vary by up to
// 30 % between processes; the median beside), the first evaluation of a step alone,
// microseconds per particle per evaluation per core (ranks x OMP_NUM_THREADS threads: the work
// one core does), the interactions
// per particle (SPH pairs and gravity pairs and cells, the load-balance weight), bytes sent and
// received per rank per evaluation, and the peak resident memory per particle. Usage: mpirun -np P
// tidesph_force_bench N [K] [gravity: tree|direct] [opening angle]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tidesph/app/physics.hpp"
#include "tidesph/core/allocator.hpp"
#include "tidesph/core/threads.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace {

using namespace tidesph;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Linux: resets the resident high-water mark (VmHWM), so the peak measured after is the
// evaluations' own, not the set-up's.
void reset_peak_memory() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

// VmHWM of /proc/self/status in bytes (ru_maxrss where it is missing).
double peak_memory_bytes() {
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      long kb = 0;
      if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) {
        std::fclose(f);
        return static_cast<double>(kb) * 1024.0;
      }
    }
    std::fclose(f);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  tidesph::keep_freed_memory();
  const domain::MpiSession mpi(argc, argv);
  {
    const domain::Communicator comm = mpi.world();
    if (argc < 2) {
      if (comm.is_root())
        std::fprintf(stderr,
                     "usage: tidesph_force_bench N [K] [tree|direct|none] [opening_angle] "
                     "[softening_clearance]\n");
      return 2;
    }
    const std::string n_text = argv[1];
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
    const std::string gravity = argc > 3 ? argv[3] : "tree";
    const std::string angle = argc > 4 ? argv[4] : "0.5";
    const std::string clearance = argc > 5 ? argv[5] : "3.5";
    const scene::Scene s = scene::parse_scene(
        "bodies:\n  - {count: " + n_text +
            ", radius: 1.0, center: [4, 0, 0], velocity: [0, 3, 0]}\n"
            "hydro: {model: sph, gamma: 4/3, sound_speed: 0.45, viscosity: seed}\n"
            "gravity: {self: " +
            gravity + ", opening_angle: " + angle + ", softening_clearance: " + clearance +
            "}\n"
            "black_hole: {potential: newtonian, mass_ratio: 100, schwarzschild_radius: 0.3}\n",
        "bench.yaml");
    std::vector<scene::InitialParticle> all = scene::initial_particles(s);
    Particles p;
    const auto [first, last] = scene::initial_block(all.size(), comm.rank(), comm.size());
    for (std::size_t k = first; k < last; ++k)
      p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass,
                  1.0 / s.particle_mass() * all[k].mass, 1.0);
    double gas = 0;
    for (const auto& q : all) gas += q.mass;
    const double n = static_cast<double>(all.size());
    // The initial conditions are the benchmark's, not the code's: free them before memory counts.
    std::vector<scene::InitialParticle>().swap(all);
    const integrate::Physics physics = app::physics_of(s);
    const external::PointMassState hole = app::initial_point_mass(s, gas);
    // Uniform star: the density is 1 (R0 = rho0 = 1); two passes settle h as a run starts.
    std::fill(p.density.begin(), p.density.end(), 1.0);
    domain::Decomposition d =
        domain::build_decomposition(comm, {p.position.data(), p.n_local}, p.work);
    domain::migrate_particles(comm, d, p);
    integrate::settle_smoothing_lengths(comm, physics, p, s.kernel.initial_passes);
    integrate::Evaluation ev;
    // One evaluation sets the counted work; the decomposition is then rebuilt on it, as runs do.
    integrate::evaluate_forces(comm, physics, p, hole, integrate::Extras::step_bounds_and_potential,
                               ev);
    d = domain::build_decomposition(comm, {p.position.data(), p.n_local}, p.work);
    domain::migrate_particles(comm, d, p);
    release_freed_memory();
    reset_peak_memory();

    // One repetition is one RK4 step's four evaluations: the first with the step bounds and
    // potentials (as runs do it), three without.
    std::vector<double> wall, first_wall;
    std::vector<double> sent, received;
    double interactions = 0;
    for (int r = 0; r < repeats; ++r) {
      comm.barrier();
      comm.reset_traffic();
      const auto start = std::chrono::steady_clock::now();
      integrate::evaluate_forces(comm, physics, p, hole,
                                 integrate::Extras::step_bounds_and_potential, ev);
      first_wall.push_back(comm.max(seconds_since(start)));
      for (int k = 0; k < 3; ++k)
        integrate::evaluate_forces(comm, physics, p, hole, integrate::Extras::none, ev);
      wall.push_back(comm.max(seconds_since(start)) / 4.0);
      sent.push_back(comm.max(static_cast<double>(comm.traffic().sent)) / 4.0);
      received.push_back(comm.max(static_cast<double>(comm.traffic().received)) / 4.0);
      if (r == 0) {
        double local = 0;
        for (std::size_t i = 0; i < p.n_local; ++i) local += p.work[i] - 1.0;
        interactions = comm.sum(local) / n;
      }
    }
    const double peak_bytes =
        comm.max(peak_memory_bytes() / static_cast<double>(std::max<std::size_t>(p.n_local, 1)));
    const double per_eval = *std::min_element(wall.begin(), wall.end());
    if (comm.is_root())
      std::printf(
          "N %.0f ranks %d threads %d gravity %s angle %s: %.4f s/evaluation (median %.4f), %.2f "
          "us/particle/evaluation "
          "per core, %.0f interactions/particle, sent %.3g B received %.3g B per rank per "
          "evaluation, peak %.0f B/particle; first evaluation of a step %.4f s\n",
          n, comm.size(), core::thread_count(), gravity.c_str(), angle.c_str(), per_eval,
          median(wall), per_eval * 1e6 * comm.size() * core::thread_count() / n, interactions,
          median(sent), median(received), peak_bytes,
          *std::min_element(first_wall.begin(), first_wall.end()));
  }
  return 0;
}
