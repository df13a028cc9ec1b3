// Relaxed polytropes: a star from run/stars/ left alone keeps its Lane-Emden density
// profile and its size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../scene/mesa_profile.hpp"
#include "shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"
#include "tidesph/scene/polytrope.hpp"

namespace tidesph::app {
namespace {

using tidesph::testing::shipped_scene;

// The largest relative difference, over shells each holding a tenth of the mass from 5 % to
// 85 % of it, between the median SPH density of the shell's particles and Lane-Emden's at the
// shell's median radius. Outside 85 % the Gaussian kernel (h ~ 0.1 R there at N = 10^4) reaches
// past the surface and the SPH density falls below the profile by construction.
double profile_error(const domain::Communicator& comm, const Particles& p,
                     const scene::LaneEmden& solution, const scene::Polytrope& star) {
  std::vector<double> radius, density;
  std::vector<double> mass;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    radius.push_back(p.position[i].norm());  // the star stays at the origin (momentum is zero)
    density.push_back(p.density[i]);
  }
  radius = comm.allgather(radius);
  density = comm.allgather(density);
  std::vector<std::size_t> order(radius.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return radius[a] < radius[b]; });
  double worst = 0.0;
  const auto n = static_cast<double>(order.size());
  for (double lo = 0.05; lo < 0.84; lo += 0.1) {
    std::vector<double> rho;
    for (auto k = static_cast<std::size_t>(lo * n); k < static_cast<std::size_t>((lo + 0.1) * n);
         ++k)
      rho.push_back(density[order[k]]);
    std::nth_element(rho.begin(), rho.begin() + static_cast<std::ptrdiff_t>(rho.size() / 2),
                     rho.end());
    const double r = radius[order[static_cast<std::size_t>((lo + 0.05) * n)]];
    const double expected = star.density(solution, r);
    const double error = std::abs(rho[rho.size() / 2] / expected - 1.0);
    if (comm.is_root())
      std::printf("  mass %.2f-%.2f: r %.3f, rho %.4f vs Lane-Emden %.4f (%.1f %%)\n", lo, lo + 0.1,
                  r, rho[rho.size() / 2], expected, 100 * error);
    worst = std::max(worst, error);
  }
  return worst;
}

void check_star(const char* gamma, const char* file, double profile_tolerance) {
  const domain::Communicator comm = domain::Communicator::world();
  const scene::Scene s = shipped_scene(
      "star-isolated",
      {std::string("hydro.gamma=") + gamma, std::string("bodies.0.file=../stars/") + file});
  const scene::LaneEmden solution(1.0 / (s.hydro.gamma - 1.0));
  const scene::Polytrope star = polytrope_of_mass_and_radius(solution, 1.0, 1.0, 1.0);
  double initial_error = -1.0;
  RunOptions options = RunOptions::in_memory();
  options.on_row = [&](double time, const Particles& p) {
    if (time == 0.0) {
      if (comm.is_root()) std::printf(" gamma %s at t = 0:\n", gamma);
      initial_error = profile_error(comm, p, solution, star);
    }
  };
  const RunResult r = run_simulation(s, comm, options);
  ASSERT_DOUBLE_EQ(r.time, 10.0);
  if (comm.is_root()) std::printf(" gamma %s at t = 10:\n", gamma);
  const double final_error = profile_error(comm, r.particles, solution, star);
  const double r80 = r.history.front().totals.r80;
  double worst = 0.0;
  for (const auto& row : r.history) worst = std::max(worst, std::abs(row.totals.r80 / r80 - 1.0));
  const double e0 = r.history.front().totals.e_tot();
  const double de = std::abs(r.history.back().totals.e_tot() / e0 - 1.0);
  if (comm.is_root())
    std::printf(
        "gamma %s: profile error %.3f at t = 0, %.3f at t = 10; r80 %.4f, largest change %.2e; "
        "dE/E %.1e; %llu steps\n",
        gamma, initial_error, final_error, r80, worst, de,
        static_cast<unsigned long long>(r.steps));
  EXPECT_LT(initial_error, profile_tolerance);
  EXPECT_LT(final_error, profile_tolerance);
  EXPECT_LT(worst, 0.02);  // r80's bound (below)
}

// The relaxed stars of run/stars/ (N = 10^4) with the options docs/physics.md recommends
// (run/scenes/star-isolated.yaml, individual time steps included), for 10 dynamical times. The
// profile's bound, 5 %: at t = 0 the shells lie within 0.7 % of Lane-Emden (the relaxation's
// residual and the kernel's smoothing bias, ~(h/L)^2 with h ~ 0.06 and the density's scale
// L ~ 0.5 inside 85 % of the mass). The files were relaxed without the softening correction
// (docs/physics.md §3), which the scene has on, so the stars settle a little: in 10 dynamical
// times, measured, the n = 1.5 star's worst shell moves to 3.4 % (its centre gains 2 % in
// density), the n = 1 star's to 2.4 %. r80's bound is 2 %, 1.3 and 1.5 times the change measured
// (1.57 % for n = 1.5, 1.34 % for n = 1); a star out of equilibrium moves it by far more (the
// slightly unbound n = 3 star of gamma = 4/3 gas in docs/tde.md doubled its r80 in 6 dynamical
// times).
TEST(RelaxedStar, PolytropeN1p5KeepsItsProfileAndSize) {
  check_star("5/3", "polytrope-g5_3-n10000.h5", 0.05);
}
TEST(RelaxedStar, PolytropeN1KeepsItsProfileAndSize) {
  check_star("2", "polytrope-g2-n10000.h5", 0.05);
}

// A star from a MESA-format profile (the n = 3 polytrope of M_sun and R_sun, gamma = 5/3 gas,
// N = 10^4), relaxed as run/stars/make relaxes one (damped by -v / 0.1 for 5 dynamical times),
// then left alone for 10 (with individual time steps, as the polytropes above): its shells stay
// on the profile's density within 3 % between 5 % and 85 % of the mass, and r80 within 2 %.
// Measured (2 ranks): 2.0 % at t = 0 and 1.7 % at t = 10, all of it in the outermost shell (the
// kernel's smoothing bias there, as for the polytropes above; the inner shells within 1.1 %),
// r80 moving by 0.92 %. A gas that did not carry the profile's
// entropy (u from a wrong pressure unit, or the polytropic relation) would be out of
// equilibrium by the unit's error and collapse or expand by tens of per cent in a dynamical time.
TEST(RelaxedStar, FromAMesaProfileKeepsItsProfileAndSize) {
  const domain::Communicator comm = domain::Communicator::world();
  const std::string units =
      "units: {G: 1, length_in_cm: " + std::to_string(scene::mesa_solar_radius_cm) +
      ", mass_in_g: " + std::to_string(scene::mesa_solar_mass_g) + "}\n";
  const std::string physics =
      "hydro: {gamma: 5/3, eos: adiabatic, formulation: conservative, viscosity: monaghan}\n"
      "kernel: {q_max: 3}\ngravity: {self: tree}\n";
  const double time_in_s =
      scene::parse_scene(units + "hydro: {model: none}\nbodies:\n  - {count: 1}\n", "u.yaml")
          .units.time_in_s();
  // One file per rank: the ranks write at once.
  const auto path = std::filesystem::temp_directory_path() /
                    ("n3-profile-rank" + std::to_string(comm.rank()) + ".data");
  testing::write_n3_mesa_profile(path, 4000, time_in_s);
  const scene::Scene relax = scene::parse_scene(
      units + physics + "bodies:\n  - {layout: profile, file: " + path.string() +
          ", count: 10000}\ntime: {integrator: leapfrog, end: 5}\nrelaxation: {damping_time: "
          "0.1}\n",
      "relax-profile.yaml");
  const RunResult relaxed = run_simulation(relax, comm, RunOptions::in_memory());
  std::filesystem::remove(path);
  // The relaxed star, every rank's particles, as the free run's start.
  const Particles& p = relaxed.particles;
  std::vector<double> fields;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    for (int d = 0; d < 3; ++d) fields.push_back(p.position[i][d]);
    for (int d = 0; d < 3; ++d) fields.push_back(p.velocity[i][d]);
    fields.push_back(p.mass[i]);
    fields.push_back(p.density[i]);
    fields.push_back(p.internal_energy[i]);
  }
  fields = comm.allgather(fields);
  std::vector<scene::InitialParticle> start;
  for (std::size_t k = 0; k + 9 <= fields.size(); k += 9)
    start.push_back({start.size(), Vec3(fields[k], fields[k + 1], fields[k + 2]),
                     Vec3(fields[k + 3], fields[k + 4], fields[k + 5]), fields[k + 6],
                     fields[k + 7], fields[k + 8]});
  const scene::Scene alone = scene::parse_scene(
      units + physics +
          "bodies:\n  - {count: 10000}\ntime: {integrator: leapfrog, step_levels: 8, end: 10}\n",
      "profile-star.yaml");
  const scene::LaneEmden solution(3.0);
  const scene::Polytrope star = polytrope_of_mass_and_radius(solution, 1.0, 1.0, 1.0);
  double initial_error = -1.0;
  RunOptions options = RunOptions::in_memory();
  options.on_row = [&](double time, const Particles& q) {
    if (time == 0.0) {
      if (comm.is_root()) std::printf(" profile star at t = 0:\n");
      initial_error = profile_error(comm, q, solution, star);
    }
  };
  const RunResult r = run_simulation(alone, start, comm, options);
  if (comm.is_root()) std::printf(" profile star at t = 10:\n");
  const double final_error = profile_error(comm, r.particles, solution, star);
  const double r80 = r.history.front().totals.r80;
  double worst = 0.0;
  for (const auto& row : r.history) worst = std::max(worst, std::abs(row.totals.r80 / r80 - 1.0));
  if (comm.is_root())
    std::printf(
        "profile star: profile error %.3f at t = 0, %.3f at t = 10; r80 %.4f, largest "
        "change %.2e\n",
        initial_error, final_error, r80, worst);
  EXPECT_LT(initial_error, 0.03);
  EXPECT_LT(final_error, 0.03);
  EXPECT_LT(worst, 0.02);
}

}  // namespace
}  // namespace tidesph::app
