// The seed's collision outcomes (docs/physics.md §8), measured from full or shortened runs.
// Registered on 2 ranks only: these are the suite's long runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"

namespace tidesph::app {
namespace {

using tidesph::testing::shipped_scene;

const RunOptions in_memory = RunOptions::in_memory();

TEST(CollisionSph, MergesIntoOneStarOfBoundedSize) {
  // Thesis 4.2: the two stars merge into one whose size stays roughly constant. Each star's
  // centre starts 1.5 R0 from the centre of mass, so r80 = 2.04 at t = 0; one merged star has
  // r80 under 1.5. Measured (2 ranks, this code): r80 falls to 0.105 at the merged star's
  // deepest contraction (t ~ 6; gamma = 4/3 has no bound equilibrium) and re-expands to 1.27 at
  // t = 15, the largest value after t = 7.5 being 1.28. The bound 1.5 over the last half of the
  // run is what "merged" means here; two stars that missed or bounced apart would exceed it.
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult r = run_simulation(shipped_scene("collision-sph", {}), comm, in_memory);
  double largest_late = 0, smallest = 1e9;
  for (const auto& row : r.history) {
    smallest = std::min(smallest, row.totals.r80);
    if (row.time >= 7.5) largest_late = std::max(largest_late, row.totals.r80);
  }
  if (comm.is_root())
    std::printf(
        "collision-sph: r80(0) %.3f, smallest %.3f, largest after t = 7.5 %.3f, r80(15) %.3f, %llu "
        "steps\n",
        r.history.front().totals.r80, smallest, largest_late, r.history.back().totals.r80,
        static_cast<unsigned long long>(r.steps));
  EXPECT_NEAR(r.history.front().totals.r80, 2.04, 0.05);
  EXPECT_LT(largest_late, 1.5);
  EXPECT_LT(smallest, 1.0);  // the stars did meet
}

TEST(CollisionNbody, DispersesWithItsEnergyKept) {
  // Thesis 4.2: with gravity only, the particles fly apart after the collision and r80 grows
  // without bound. docs/physics.md §8's note asks whether that is physics or energy error. With the
  // softening floor of the scene (kernel.h_min 0.05) this code measures: e_tot departs from its
  // start by up to 12.7 % of |W(0)| during the deep collapse (t ~ 1.5 to 5; e_grav is the
  // softened energy with the h of that moment, which shrinks with the density) and returns to
  // within 0.8 % by t = 15, while r80 grows from 2.04 to 6.83 and some 120 particles leave the
  // merger on their own. The growth is physics (escapers of the violent relaxation and of close
  // encounters) with the energy the run started with. Asserted: e_tot(15) within 3 % of
  // |W(0)| of e_tot(0), and r80(15) above twice r80(0).
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult r = run_simulation(shipped_scene("collision-nbody", {}), comm, in_memory);
  const auto& first = r.history.front().totals;
  const auto& last = r.history.back().totals;
  double worst = 0;
  for (const auto& row : r.history)
    worst = std::max(worst, std::abs(row.totals.e_tot() - first.e_tot()) / std::abs(first.e_grav));
  const double final_change = (last.e_tot() - first.e_tot()) / std::abs(first.e_grav);
  if (comm.is_root())
    std::printf(
        "collision-nbody: e_tot change over |W(0)|: largest %.4f, at t = 15 %.4f; r80 %.3f -> "
        "%.3f\n",
        worst, final_change, first.r80, last.r80);
  EXPECT_LT(std::abs(final_change), 0.03);
  EXPECT_GT(last.r80, 2 * first.r80);
}

TEST(CollisionGamma1, CollapsesIntoAPointLikeClump) {
  // Thesis 4.3.1: the isothermal stars collapse into a tiny, point-like clump. The report's rule
  // (docs/reproduction.md): over half of the particles within 0.5 R0 of the densest one at
  // t = 15. At the scene's virial c_s0 (run/reproduce --scan, one rank, the same bits as two)
  // seeds 1, 2, 3 give 0.70, 0.66, 0.70; with c_s0 1.2 times the virial value, too much
  // pressure for the clump to form fully, 0.47, 0.45, 0.51. So 0.5 lies eight seed-spreads
  // (0.02) below the principled runs, at the edge of a gas 20 % too warm, and far above a
  // merger that does not collapse (at 1.4 times: 0.18, 0.23, 0.20).
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult r = run_simulation(shipped_scene("collision-gamma1", {}), comm, in_memory);
  struct Point {
    double x, y, z, density;
  };
  std::vector<Point> mine;
  for (std::size_t i = 0; i < r.particles.n_local; ++i) {
    const Vec3& x = r.particles.position[i];
    mine.push_back({x[0], x[1], x[2], r.particles.density[i]});
  }
  const std::vector<Point> all = comm.allgather(mine);
  ASSERT_EQ(all.size(), 400u);
  const Point densest = *std::max_element(
      all.begin(), all.end(), [](const Point& a, const Point& b) { return a.density < b.density; });
  double within = 0;
  for (const Point& p : all)
    if (Vec3(p.x - densest.x, p.y - densest.y, p.z - densest.z).norm() < 0.5) within += 1;
  within /= static_cast<double>(all.size());
  if (comm.is_root())
    std::printf(
        "collision-gamma1 at t = %.3g: %.3f of the particles within 0.5 R0 of the densest\n",
        r.time, within);
  EXPECT_EQ(r.time, 15.0);
  EXPECT_GT(within, 0.5);
}

// Time at which the point mass has taken `fraction` of the star's mass (infinity if never).
// mass_bh - M(0) is a difference of numbers 100 times the star's mass, each a sum of up to 400
// terms, so it is known to ~1e-12 of the star: 1e-9 is the tolerance of "all of it".
double time_to_absorb(const RunResult& r, double fraction) {
  const double star = r.history.front().totals.mass_gas;
  const double hole = r.history.front().accretion.mass_bh;
  for (const auto& row : r.history)
    if (row.accretion.mass_bh - hole >= fraction * star * (1 - 1e-9)) return row.time;
  return INFINITY;
}

double absorbed_fraction(const RunResult& r) {
  return (r.history.back().accretion.mass_bh - r.history.front().accretion.mass_bh) /
         r.history.front().totals.mass_gas;
}

// The gas mass left on orbits bound to the point mass at the end (the hole at rest at the
// origin, Newtonian energy per unit mass v^2 / 2 - G M / r < 0), summed over the ranks.
double bound_to_hole(const domain::Communicator& comm, const RunResult& r) {
  const double gm = seed_gravitational_constant * r.history.back().accretion.mass_bh;
  double bound = 0;
  for (std::size_t i = 0; i < r.particles.n_local; ++i) {
    const double specific =
        0.5 * r.particles.velocity[i].squaredNorm() - gm / r.particles.position[i].norm();
    if (specific < 0) bound += r.particles.mass[i];
  }
  return comm.sum(bound);
}

TEST(Tidal, PlungesAreSwallowedWholePaczynskiWiitaSooner) {
  // Thesis 5.1 and 6.2 (fig. 6.2.5): from rest at x = 4 the whole star is swallowed, and the
  // PW potential, deeper near the hole, swallows it sooner.
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult newton = run_simulation(shipped_scene("tidal-v0", {}), comm, in_memory);
  const RunResult pw = run_simulation(shipped_scene("pw-v0", {}), comm, in_memory);
  const double newton_half = time_to_absorb(newton, 0.5), pw_half = time_to_absorb(pw, 0.5);
  const double newton_all = time_to_absorb(newton, 1.0), pw_all = time_to_absorb(pw, 1.0);
  if (comm.is_root())
    std::printf(
        "tidal-v0: 50 %% at t = %.4f, 100 %% at %.4f; pw-v0: 50 %% at %.4f, 100 %% at %.4f\n",
        newton_half, newton_all, pw_half, pw_all);
  EXPECT_TRUE(newton.all_absorbed);
  EXPECT_TRUE(pw.all_absorbed);
  EXPECT_LT(pw_half, newton_half);
  EXPECT_LT(pw_all, newton_all);
}

TEST(Tidal, AtVy3PaczynskiWiitaSwallowsTheStarNewtonianLeavesItOrbiting) {
  // Thesis 5.2 and 6.3: at vy = 3 (Newtonian pericentre 0.68) PW swallows the whole star while
  // stretching it; the Newtonian star is disrupted and most of it keeps orbiting, bound to the
  // hole. Shortened to t = 3, past the first pericentre (the orbit's period is 2.03).
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult pw = run_simulation(shipped_scene("pw-v3", {}), comm, in_memory);
  // "The whole star" as docs/reproduction.md judges it: over 0.99 of the gas, so that at most 3
  // of the 399 particles may be flung out on the way in (at the scene's virial c_s0 one is:
  // absorbed 0.997 by t = 10, seed 1); a Newtonian plunge of this orbit keeps over half.
  EXPECT_GT(absorbed_fraction(pw), 0.99);
  const RunResult newton =
      run_simulation(shipped_scene("tidal-v3", {"time.end=3"}), comm, in_memory);
  const double bound = bound_to_hole(comm, newton) / newton.history.front().totals.mass_gas;
  if (comm.is_root())
    std::printf(
        "pw-v3: %.3f absorbed by t = %.3f; tidal-v3 at t = 3: %.3f absorbed, %.3f of the star "
        "bound and orbiting\n",
        absorbed_fraction(pw), pw.time, absorbed_fraction(newton), bound);
  EXPECT_LT(absorbed_fraction(newton), 0.5);
  EXPECT_GT(bound, 0.5);
}

TEST(Tidal, AtVy6TheStarIsDisruptedAndItsDebrisOrbits) {
  // Thesis 5.2: at vy = 6 (bound, e = 0.17, pericentre 4) the star is disrupted on its wider orbit
  // and the debris orbits the hole. The report's rule at t = 25: r80 over 3 (the star's own is
  // 0.92) and over half of what is left bound. The scan (docs/reproduction.md) gives r80 7.85,
  // 8.01, 8.32 and all of it bound on seeds 1 to 3, and 7.8 to 8.6 over every c_s0 and a of its
  // grid: 3 is nine seed-spreads (0.5) below, and a star that holds together stays near 1.
  // Bound here is to the hole alone, without the debris' own gravity (which binds it more): a
  // stricter count than the report's.
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult r = run_simulation(shipped_scene("tidal-v6", {}), comm, in_memory);
  const double left = r.history.back().totals.mass_gas;
  const double bound = left > 0 ? bound_to_hole(comm, r) / left : 0.0;
  if (comm.is_root())
    std::printf(
        "tidal-v6 at t = %.3g: r80 %.3f, %.3f of the gas absorbed, %.3f of the rest bound\n",
        r.time, r.history.back().totals.r80, absorbed_fraction(r), bound);
  EXPECT_EQ(r.time, 25.0);
  EXPECT_GT(r.history.back().totals.r80, 3.0);
  EXPECT_GT(bound, 0.5);
}

TEST(Tidal, AtVy10TheStarRecedesUnbound) {
  // Thesis 5.2: at vy = 10 (unbound: v^2 / 2 = 50 > G M / r = 30.8) the star is distorted, not
  // disrupted, and recedes. Shortened to t = 2: nothing absorbed, the centre of mass moving
  // outwards with positive orbital energy.
  const domain::Communicator comm = domain::Communicator::world();
  const RunResult r = run_simulation(shipped_scene("tidal-v10", {"time.end=2"}), comm, in_memory);
  EXPECT_EQ(r.absorbed.size(), 0u);
  const auto& last = r.history.back().totals;
  const Vec3 velocity = last.momentum / last.mass_gas;
  const double gm = seed_gravitational_constant * r.history.back().accretion.mass_bh;
  const double energy = 0.5 * velocity.squaredNorm() - gm / last.center_of_mass.norm();
  if (comm.is_root())
    std::printf("tidal-v10 at t = 2: centre of mass at r = %.3f, v_r = %.3f, orbital energy %.3f\n",
                last.center_of_mass.norm(), velocity.dot(last.center_of_mass.normalized()), energy);
  EXPECT_GT(last.center_of_mass.norm(), r.history.front().totals.center_of_mass.norm());
  EXPECT_GT(velocity.dot(last.center_of_mass), 0.0);
  EXPECT_GT(energy, 0.0);
}

}  // namespace
}  // namespace tidesph::app
