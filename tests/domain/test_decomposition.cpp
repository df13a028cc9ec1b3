#include <gtest/gtest.h>

#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::domain {
namespace {

std::vector<scene::InitialParticle> two_stars() {
  return scene::initial_particles(
      scene::parse_scene("bodies:\n  - {count: 300, center: [1.5, 0, 0]}\n  - {count: 100, radius: "
                         "0.5, center: [-2, 1, 0]}\n",
                         "t.yaml"));
}

// Rank r takes the particles whose index is r modulo the rank count: a spread unlike any
// spatial one, to show the decomposition depends only on the particles themselves.
Particles round_robin(const std::vector<scene::InitialParticle>& all, const Communicator& comm) {
  Particles p;
  for (std::size_t k = static_cast<std::size_t>(comm.rank()); k < all.size();
       k += static_cast<std::size_t>(comm.size()))
    p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, 1.0,
                1.0 + static_cast<double>(k % 7));
  return p;
}

TEST(Decomposition, BalancesCountedWorkAndOwnsEveryPoint) {
  const Communicator comm = Communicator::world();
  const auto all = two_stars();
  Particles p = round_robin(all, comm);
  const Decomposition d = build_decomposition(comm, {p.position.data(), p.n_local}, p.work);
  migrate_particles(comm, d, p);
  for (std::size_t i = 0; i < p.n_local; ++i) ASSERT_EQ(d.owner(p.position[i]), comm.rank());
  EXPECT_EQ(comm.sum(static_cast<std::uint64_t>(p.n_local)), all.size());
  // The cut puts at least the target weight below it and moves by one particle at most: with
  // weights up to 7 of a total W, the imbalance is at most 1 + 2 * 7 * P / W.
  double total = 0;
  for (std::size_t k = 0; k < all.size(); ++k) total += 1.0 + static_cast<double>(k % 7);
  EXPECT_LE(load_imbalance(comm, p.work), 1.0 + 2.0 * 7.0 * comm.size() / total);
  // Points far outside the particles' box still have an owner.
  EXPECT_GE(d.owner(Vec3(1e6, -1e6, 3e5)), 0);
  EXPECT_LT(d.owner(Vec3(1e6, -1e6, 3e5)), comm.size());
}

TEST(Decomposition, DependsOnParticlesNotOnHowTheyAreSpread) {
  const Communicator comm = Communicator::world();
  const auto all = two_stars();
  Particles a = round_robin(all, comm);
  Particles b;
  const auto [first, last] =
      scene::initial_block(all.size(), comm.size() - 1 - comm.rank(), comm.size());
  for (std::size_t k = first; k < last; ++k)
    b.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, 1.0,
                1.0 + static_cast<double>(k % 7));
  const Decomposition da = build_decomposition(comm, {a.position.data(), a.n_local}, a.work);
  const Decomposition db = build_decomposition(comm, {b.position.data(), b.n_local}, b.work);
  ASSERT_EQ(da.nodes().size(), db.nodes().size());
  for (std::size_t k = 0; k < da.nodes().size(); ++k) {
    EXPECT_EQ(da.nodes()[k].axis, db.nodes()[k].axis);
    EXPECT_EQ(da.nodes()[k].position, db.nodes()[k].position);  // bit-identical
    EXPECT_EQ(da.nodes()[k].rank, db.nodes()[k].rank);
  }
}

}  // namespace
}  // namespace tidesph::domain
