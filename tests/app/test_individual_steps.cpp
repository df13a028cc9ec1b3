// Individual time steps (time.step_levels, integrate/steppers.hpp): the Evrard collapse, whose
// dense centre needs steps a hundred times shorter than its edge, with the block scheme against
// one global step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "run_measures.hpp"
#include "shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"

namespace tidesph::app {
namespace {

using tidesph::testing::largest_energy_change;
using tidesph::testing::shipped_scene;

TEST(IndividualSteps, EvrardTakesFewerUpdatesForTheSameCollapse) {
  // N = 2000 to t = 0.8 (the bounce), five levels against one global step. Measured (2 ranks,
  // tree and direct alike): 3.9 times fewer particle updates (38232 against 148000); the
  // largest energy error 1.9e-2 with the global step, where h lags the density by one
  // evaluation (SPEC 2), 3.9e-3 with levels, whose inactive particles' h follows their
  // predicted density at every substep; and so each energy 2.3 % higher (kinetic 0.325 against
  // 0.318), nearer the converged 1-D figures (0.411, 0.465, -1.493; both runs fall short of
  // them at this resolution, docs/accuracy.md). Asserted: at least 3 times fewer updates, an
  // energy error no larger than the global step's, each energy within 5 % of the global step's
  // run (the same collapse) and no farther than it from the 1-D figures.
  const domain::Communicator comm(MPI_COMM_WORLD);
  const std::vector<std::string> common = {"bodies.0.count=2000", "time.end=0.8"};
  std::vector<std::string> with_levels = common;
  with_levels.push_back("time.step_levels=5");
  const RunResult global = run_simulation(shipped_scene("evrard", common), comm, RunOptions::in_memory());
  const RunResult levels = run_simulation(shipped_scene("evrard", with_levels), comm, RunOptions::in_memory());
  const auto& a = global.history.back().totals;
  const auto& b = levels.history.back().totals;
  const double de_global = largest_energy_change(global), de_levels = largest_energy_change(levels);
  if (comm.is_root())
    std::printf("particle updates %llu (global step) vs %llu (levels), largest |dE|/|E0| %.2e vs %.2e; "
                "kinetic %.4f vs %.4f, thermal %.4f vs %.4f, potential %.4f vs %.4f\n",
                static_cast<unsigned long long>(global.particle_updates),
                static_cast<unsigned long long>(levels.particle_updates), de_global, de_levels, a.e_kin,
                b.e_kin, a.e_int, b.e_int, a.e_grav, b.e_grav);
  EXPECT_LT(3 * levels.particle_updates, global.particle_updates);
  EXPECT_LE(de_levels, de_global);
  const double reference[3] = {0.411, 0.465, -1.493};
  const double global_energy[3] = {a.e_kin, a.e_int, a.e_grav}, levels_energy[3] = {b.e_kin, b.e_int, b.e_grav};
  for (int e = 0; e < 3; ++e) {
    EXPECT_NEAR(levels_energy[e], global_energy[e], 0.05 * std::abs(global_energy[e])) << "energy " << e;
    EXPECT_LE(std::abs(levels_energy[e] - reference[e]), std::abs(global_energy[e] - reference[e])) << "energy " << e;
  }
}

TEST(IndividualSteps, OneAndTwoRanksAgree) {
  // The levels follow each particle's own bounds, the substeps the smallest next end over every
  // rank, and an inactive particle's predicted state is its own: with the direct sum the run
  // does not depend on the rank count, bit for bit (as Collision.OneAndTwoRanksAgree).
  if (tidesph::testing::testing_tree_gravity())
    GTEST_SKIP() << "tree gravity's cells depend on the decomposition (docs/scaling.md)";
  const domain::Communicator world(MPI_COMM_WORLD);
  const domain::Communicator self(MPI_COMM_SELF);
  const scene::Scene s = shipped_scene(
      "evrard", {"bodies.0.count=1000", "time.end=0.4", "time.step_levels=4", "gravity.self=direct"});
  const RunResult many = run_simulation(s, world, RunOptions::in_memory());
  const RunResult one = run_simulation(s, self, RunOptions::in_memory());
  ASSERT_EQ(many.steps, one.steps);
  EXPECT_EQ(many.evaluations, one.evaluations);
  EXPECT_GT(one.evaluations, one.steps + 1) << "every particle took the base step: no levels tested";
  double worst = 0;
  for (std::size_t i = 0; i < many.particles.n_local; ++i) {
    const ParticleId id = many.particles.id[i];
    const auto it = std::lower_bound(one.particles.id.begin(), one.particles.id.end(), id);
    const auto j = static_cast<std::size_t>(it - one.particles.id.begin());
    ASSERT_EQ(one.particles.id[j], id);
    worst = std::max({worst, (many.particles.position[i] - one.particles.position[j]).norm(),
                      (many.particles.velocity[i] - one.particles.velocity[j]).norm()});
  }
  worst = world.max(worst);
  if (world.is_root()) std::printf("largest position/velocity difference, %d ranks vs 1: %.3e\n", world.size(), worst);
  EXPECT_EQ(worst, 0.0);
}

}  // namespace
}  // namespace tidesph::app
