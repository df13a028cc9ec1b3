#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tidesph/app/physics.hpp"
#include "tidesph/core/errors.hpp"

#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::integrate {
namespace {

// Two stars of 3000 and 1500 particles decomposed over the ranks, as a run holds them.
Particles decomposed(const domain::Communicator& comm, const scene::Scene& s) {
  const auto all = scene::initial_particles(s);
  Particles p;
  const auto [first, last] = scene::initial_block(all.size(), comm.rank(), comm.size());
  for (std::size_t k = first; k < last; ++k)
    p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, 1.0, 1.0);
  const domain::Decomposition d =
      domain::build_decomposition(comm, {p.position.data(), p.n_local}, p.work);
  domain::migrate_particles(comm, d, p);
  return p;
}

TEST(TreeGravityOnRanks, ForcesMatchDirectSummationWithEssentialsFromOtherRanks) {
  // The whole evaluation (domains, ghosts, essential trees sent point to point) with tree
  // gravity against the same evaluation with the direct sum: the tree's tolerance at opening
  // angle 0.5 (p99 |da|/|a| < 3e-3, largest |da| < 3e-2 rms |a|) must hold for the gravity on
  // every rank. Hydro is off so the acceleration is gravity alone.
  const domain::Communicator comm = domain::Communicator::world();
  const std::string text =
      "bodies:\n  - {count: 3000, center: [1.1, 0, 0]}\n  - {count: 1500, radius: 0.6, center: "
      "[-1.0, 0.4, 0]}\n"
      "hydro: {model: none}\n";
  const scene::Scene direct_scene = scene::parse_scene(text, "t.yaml", {"gravity.self=direct"});
  const scene::Scene tree_scene = scene::parse_scene(text, "t.yaml", {"gravity.self=tree"});
  Particles p = decomposed(comm, direct_scene);
  const Physics direct = app::physics_of(direct_scene);
  const Physics tree = app::physics_of(tree_scene);
  const external::PointMassState hole = app::initial_point_mass(direct_scene, 1.0);
  settle_smoothing_lengths(comm, direct, p, 2);
  Particles q = p;
  Evaluation want, got;
  comm.reset_traffic();
  evaluate_forces(comm, direct, p, hole, Extras::step_bounds_and_potential, want);
  const double direct_bytes = comm.max(static_cast<double>(comm.traffic().received));
  comm.reset_traffic();
  evaluate_forces(comm, tree, q, hole, Extras::step_bounds_and_potential, got);
  const double tree_bytes = comm.max(static_cast<double>(comm.traffic().received));
  ASSERT_EQ(p.id, q.id);

  std::vector<double> rel, rel_phi;
  double sum_a2 = 0, largest = 0;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    const double da = (got.acceleration[i] - want.acceleration[i]).norm();
    rel.push_back(da / want.acceleration[i].norm());
    rel_phi.push_back(std::abs(got.potential[i] - want.potential[i]) / std::abs(want.potential[i]));
    sum_a2 += want.acceleration[i].squaredNorm();
    largest = std::max(largest, da);
  }
  const std::vector<double> all_rel = comm.allgather(rel);
  const std::vector<double> all_phi = comm.allgather(rel_phi);
  const double rms = std::sqrt(comm.sum(sum_a2) / static_cast<double>(all_rel.size()));
  largest = comm.max(largest);
  const auto p99 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1))];
  };
  if (comm.is_root())
    std::printf(
        "%d ranks: p99 |da|/|a| %.2e, max |da|/rms %.2e, p99 dphi/phi %.2e; bytes received "
        "per rank: tree %.3g, direct %.3g\n",
        comm.size(), p99(all_rel), largest / rms, p99(all_phi), tree_bytes, direct_bytes);
  EXPECT_LT(p99(all_rel), 3e-3);
  EXPECT_LT(largest / rms, 3e-2);
  EXPECT_LT(p99(all_phi), 3e-3);
  // Everything but gravity is the same evaluation.
  for (std::size_t i = 0; i < p.n_local; ++i) EXPECT_EQ(p.density[i], q.density[i]);
}

TEST(TreeGravityOnRanks, NonFinitePositionStopsBeforeAnyTreeNamingTheParticle) {
  // A NaN or infinite coordinate would make every Morton key equal (one leaf of N points, O(N^2)
  // walks) before the check after the sums; it is caught first, on every rank, naming the
  // particle.
  const domain::Communicator comm = domain::Communicator::world();
  const scene::Scene s =
      scene::parse_scene("bodies:\n  - {count: 400}\n", "t.yaml", {"gravity.self=tree"});
  const Physics physics = app::physics_of(s);
  const external::PointMassState hole = app::initial_point_mass(s, 1.0);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    Particles p = decomposed(comm, s);
    settle_smoothing_lengths(comm, physics, p, 1);
    ParticleId victim = 0;
    if (comm.rank() == comm.size() - 1 && p.n_local > 0) {
      p.position[p.n_local / 2].y() = bad;
      victim = p.id[p.n_local / 2];
    }
    victim = static_cast<ParticleId>(comm.max(static_cast<double>(victim)));
    Evaluation ev;
    try {
      evaluate_forces(comm, physics, p, hole, Extras::none, ev);
      ADD_FAILURE() << "no error for a position of " << bad;
    } catch (const NumericalError& e) {
      EXPECT_NE(
          std::string(e.what()).find("particle " + std::to_string(victim) + " has a non-finite"),
          std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace tidesph::integrate
