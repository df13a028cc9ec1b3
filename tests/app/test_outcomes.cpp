// The seed's collision outcomes (SPEC 8), measured from full or shortened runs. Registered on
// 2 ranks only: these are the suite's long runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tidesph/app/simulation.hpp"

namespace tidesph::app {
namespace {

scene::Scene shipped(const std::string& id, const std::vector<std::string>& sets) {
  const std::string path = std::string(TIDESPH_SCENES_DIR) + "/" + id + ".yaml";
  return scene::parse_scene(scene::read_scene_file(path), path, sets);
}

constexpr RunOptions in_memory{false, false, true};

TEST(CollisionSph, MergesIntoOneStarOfBoundedSize) {
  // Thesis 4.2: the two stars merge into one whose size stays roughly constant. Each star's
  // centre starts 1.5 R0 from the centre of mass, so r80 = 2.04 at t = 0; one merged star has
  // r80 well under 1.5. Measured (2 ranks, this code): r80 falls to 0.28 at the merged star's
  // deepest contraction (t ~ 6) and re-expands to 1.17 at t = 15, growing by 0.04 per t_ff at
  // the end. The bound 1.5 over the last half of the run is what "merged" means here.
  const domain::Communicator comm(MPI_COMM_WORLD);
  const RunResult r = run_simulation(shipped("collision-sph", {}), comm, in_memory);
  double largest_late = 0, smallest = 1e9;
  for (const auto& row : r.history) {
    smallest = std::min(smallest, row.totals.r80);
    if (row.time >= 7.5) largest_late = std::max(largest_late, row.totals.r80);
  }
  if (comm.is_root())
    std::printf("collision-sph: r80(0) %.3f, smallest %.3f, largest after t = 7.5 %.3f, r80(15) %.3f, %llu steps\n",
                r.history.front().totals.r80, smallest, largest_late, r.history.back().totals.r80,
                static_cast<unsigned long long>(r.steps));
  EXPECT_NEAR(r.history.front().totals.r80, 2.04, 0.05);
  EXPECT_LT(largest_late, 1.5);
  EXPECT_LT(smallest, 1.0);  // the stars did meet
}

TEST(CollisionNbody, EnergyChangeComesFromTheFormsNotTheStepSize) {
  // SPEC 8's note: an exact N-body integration of the two cold clouds stays bound; the seed's
  // softening shrinks with the density, so its energy is not conserved. Through the first
  // collapse (t = 2) the energy change is a property of the equations, not of the step: halving
  // every step constant changes it by under 20 %, while it is several per cent of |W(0)|.
  const domain::Communicator comm(MPI_COMM_WORLD);
  auto energy_change = [&](double scale) {
    const double c = 0.3 * scale;
    const RunResult r = run_simulation(
        shipped("collision-nbody", {"time.end=2", "time.fffl=" + std::to_string(c),
                                    "time.frcv=" + std::to_string(c)}),
        comm, in_memory);
    return (r.history.back().totals.e_tot() - r.history.front().totals.e_tot()) /
           std::abs(r.history.front().totals.e_grav);
  };
  const double coarse = energy_change(1.0);
  const double fine = energy_change(0.5);
  if (comm.is_root())
    std::printf("collision-nbody: energy change to t = 2 over |W(0)|: %.4f (default step), %.4f (half)\n",
                coarse, fine);
  EXPECT_GT(std::abs(fine), 0.02);
  EXPECT_LT(std::abs(coarse - fine), 0.2 * std::abs(fine));
}

}  // namespace
}  // namespace tidesph::app
