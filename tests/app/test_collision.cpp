#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "run_measures.hpp"
#include "shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"

namespace tidesph::app {
namespace {

using tidesph::testing::shipped_scene;

const RunOptions in_memory = RunOptions::in_memory();

using tidesph::testing::largest_relative_momentum;

TEST(Collision, MirrorSymmetricCollisionKeepsItsMomentum) {
  // Star B is the point reflection of star A, so the seed's forces, though not pairwise
  // symmetric, cancel particle by particle: P stays at round-off. Round-off enters because
  // mirror images sum their neighbours in different orders (~1e-16 per term) and the collision
  // amplifies it; 1e-10 of the momentum scale leaves room for that and is 10^8 below what the
  // same collision without the mirror shows.
  const domain::Communicator comm = domain::Communicator::world();
  const scene::Scene s = shipped_scene("collision-sph", {"time.end=2.5"});
  std::vector<scene::InitialParticle> particles = scene::initial_particles(s);
  const std::size_t half = particles.size() / 2;
  for (std::size_t k = 0; k < half; ++k) {
    particles[half + k].position = -particles[k].position;
    particles[half + k].velocity = -particles[k].velocity;
  }
  const double mirrored = largest_relative_momentum(run_simulation(s, particles, comm, in_memory));
  const double plain = largest_relative_momentum(run_simulation(s, comm, in_memory));
  if (comm.is_root())
    std::printf("largest |P| / sqrt(2 M E_kin): mirrored %.3e, plain %.3e\n", mirrored, plain);
  if (tidesph::testing::testing_tree_gravity()) {
    // Tree forces are not pairwise antisymmetric, and the two ranks' essential trees are not
    // mirror images, so the mirror no longer cancels exactly: what is left is the tree's force
    // error (p99 1.3e-3 of |a| at opening angle 0.5, TreeGravity tests) acting where the seed's
    // whole asymmetry acts without the mirror. Measured 5e-4 of the plain run's |P|; 3e-3 is
    // twice the tree's p99 error.
    EXPECT_LT(mirrored, 3e-3 * plain);
  } else {
    EXPECT_LT(mirrored, 1e-10);
  }
  EXPECT_GT(plain, 1e-4);  // the seed's forms do not conserve momentum by themselves
}

TEST(Collision, OneAndTwoRanksAgree) {
  // Every SPH sum runs over the same neighbours in (global Morton key, id) order, the direct
  // gravity sum in id order, and dt is a minimum, so the
  // trajectories do not depend on the rank count: bit-identical, asserted exactly, over t = 1.5,
  // the stars' first approach. (Registered at 1 rank too, where it compares a run with itself.)
  // The diagnostics add rank partial sums in a different order, so energies, and r80 (an exact
  // order statistic about a centre of mass that is such a sum), agree to 1e-13 relative.
  if (tidesph::testing::testing_tree_gravity())
    GTEST_SKIP() << "tree gravity's cells depend on the decomposition (docs/scaling.md)";
  const domain::Communicator world = domain::Communicator::world();
  const domain::Communicator self = domain::Communicator::self();
  const scene::Scene s = shipped_scene("collision-sph", {"time.end=1.5"});
  const RunResult many = run_simulation(s, world, in_memory);
  const RunResult one = run_simulation(s, self, in_memory);
  ASSERT_EQ(many.steps, one.steps);
  const double worst = tidesph::testing::largest_difference_by_id(many, one, world);
  if (world.is_root())
    std::printf("largest position/velocity difference, %d ranks vs 1: %.3e\n", world.size(), worst);
  EXPECT_EQ(worst, 0.0);
  for (std::size_t k = 0; k < many.history.size(); ++k) {
    EXPECT_EQ(many.history[k].step_choice.dt, one.history[k].step_choice.dt);
    EXPECT_NEAR(many.history[k].totals.r80, one.history[k].totals.r80,
                1e-13 * one.history[k].totals.r80);
    EXPECT_NEAR(many.history[k].totals.e_tot(), one.history[k].totals.e_tot(),
                1e-13 * std::abs(one.history[k].totals.e_tot()));
  }
}

}  // namespace
}  // namespace tidesph::app
