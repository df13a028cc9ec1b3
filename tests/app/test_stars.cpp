// Relaxed polytropes: a star from run/stars/ left alone keeps its Lane-Emden density
// profile and its size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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

// The relaxed stars of run/stars/ (N = 10^4) with the options docs/physics.md recommends, for 10
// dynamical times. The profile's bound, 5 %: at t = 0 the shells lie within 0.7 % of Lane-Emden
// (the relaxation's residual and the kernel's smoothing bias, ~(h/L)^2 with h ~ 0.06 and the
// density's scale L ~ 0.5 inside 85 % of the mass); in 10 dynamical times the outer shells
// (65-85 % of the mass, where h reaches 0.1 R) settle by 2.6-3.1 %, the inner ones stay within
// 1 %. r80's bound is 2 %, 1.4 to 2.3 times the change measured (0.9 % for n = 1.5 and
// 1.4 % for n = 1); a star out of equilibrium moves it by far more (the slightly unbound
// n = 3 star of gamma = 4/3 gas in docs/tde.md doubled its r80 in 6 dynamical times).
TEST(RelaxedStar, PolytropeN1p5KeepsItsProfileAndSize) {
  check_star("5/3", "polytrope-g5_3-n10000.h5", 0.05);
}
TEST(RelaxedStar, PolytropeN1KeepsItsProfileAndSize) {
  check_star("2", "polytrope-g2-n10000.h5", 0.05);
}

}  // namespace
}  // namespace tidesph::app
