#include <gtest/gtest.h>

#include <set>

#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::domain {
namespace {

// Two stars decomposed over the ranks, with h varying by a factor 8 across particles.
Particles decomposed_particles(const Communicator& comm) {
  const auto all = scene::initial_particles(scene::parse_scene(
      "bodies:\n  - {count: 500, center: [1.2, 0, 0]}\n  - {count: 300, center: [-1.2, 0.5, 0]}\n",
      "t.yaml"));
  Particles p;
  const auto [first, last] = scene::initial_block(all.size(), comm.rank(), comm.size());
  for (std::size_t k = first; k < last; ++k)
    p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, 1.0, 1.0);
  const Decomposition d = build_decomposition(comm, {p.position.data(), p.n_local}, p.work);
  migrate_particles(comm, d, p);
  for (std::size_t i = 0; i < p.n_local; ++i)
    p.smoothing_length[i] = 0.05 + 0.35 * static_cast<double>(p.id[i] % 5) / 4.0;
  return p;
}

TEST(MpiCalls, CountsBeyondAnIntAreRefusedNotWrapped) {
  // MPI counts are ints: 2^31 records would wrap to a negative count (and 2^32 + 5 to 5, a
  // silent truncation); the call is refused instead, naming itself.
  EXPECT_EQ(mpi_count(2147483647u, "MPI_Isend"), 2147483647);
  for (const std::size_t n : {std::size_t{2147483648u}, (std::size_t{1} << 32) + 5}) {
    try {
      mpi_count(n, "MPI_Isend");
      ADD_FAILURE() << n << " was accepted";
    } catch (const MpiError& e) {
      EXPECT_NE(std::string(e.what()).find("MPI_Isend"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::to_string(n)), std::string::npos) << e.what();
    }
  }
  // A failed call names itself and MPI's reason (MPI_ERRORS_RETURN is set by MpiSession).
  EXPECT_THROW(check_mpi(MPI_ERR_COUNT, "MPI_Alltoall"), MpiError);
  EXPECT_NO_THROW(check_mpi(MPI_SUCCESS, "MPI_Alltoall"));
}

TEST(GhostExchange, EveryParticleInReachArrivesOnce) {
  const Communicator comm = Communicator::world();
  const double q_max = 3.0;
  Particles p = decomposed_particles(comm);
  const GatheredParticles everyone = allgather_gravity_sources(comm, p);
  exchange_ghosts(comm, q_max, p);

  std::set<ParticleId> local(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(p.n_local));
  std::set<ParticleId> ghosts;
  for (std::size_t g = p.n_local; g < p.n_total(); ++g) {
    EXPECT_FALSE(local.count(p.id[g])) << "a ghost of a local particle";
    EXPECT_TRUE(ghosts.insert(p.id[g]).second) << "ghost " << p.id[g] << " twice";
  }
  // What the sums need: every j with r_ij < q_max max(h_i, h_j) for some local i.
  std::size_t needed = 0;
  for (std::size_t j = 0; j < everyone.id.size(); ++j) {
    if (local.count(everyone.id[j])) continue;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      const double reach = q_max * std::max(p.smoothing_length[i], everyone.smoothing_length[j]);
      if ((p.position[i] - everyone.position[j]).norm() < reach) {
        ++needed;
        EXPECT_TRUE(ghosts.count(everyone.id[j])) << "particle " << everyone.id[j] << " missing";
        break;
      }
    }
  }
  // On 2 ranks the stars touch the cut, so ghosts are really exchanged.
  if (comm.size() > 1) {
    EXPECT_GT(needed, 10u);
  }
  // And the ghosts carry their owner's data, and name the owner: the rank holding them locally.
  const std::vector<int> ranks_of = [&] {
    std::vector<int> mine(p.n_local, comm.rank());
    const std::vector<int> all = comm.allgather(mine);
    const std::vector<ParticleId> ids = comm.allgather(std::vector<ParticleId>(
        p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(p.n_local)));
    std::vector<int> by_id(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) by_id[ids[k]] = all[k];
    return by_id;
  }();
  ASSERT_EQ(p.ghost_owner.size(), p.n_ghost());
  for (std::size_t g = p.n_local; g < p.n_total(); ++g) {
    EXPECT_EQ(p.ghost_owner[g - p.n_local], ranks_of[p.id[g]]);
    EXPECT_NE(p.ghost_owner[g - p.n_local], comm.rank());
    const auto it = std::lower_bound(everyone.id.begin(), everyone.id.end(), p.id[g]);
    const auto j = static_cast<std::size_t>(it - everyone.id.begin());
    EXPECT_EQ(p.position[g], everyone.position[j]);
    EXPECT_EQ(p.smoothing_length[g], everyone.smoothing_length[j]);
  }
}

TEST(Allgather, GivesEveryParticleSortedById) {
  const Communicator comm = Communicator::world();
  Particles p = decomposed_particles(comm);
  const GatheredParticles everyone = allgather_gravity_sources(comm, p);
  ASSERT_EQ(everyone.id.size(), 800u);
  for (std::size_t k = 0; k < everyone.id.size(); ++k) EXPECT_EQ(everyone.id[k], k);
}

}  // namespace
}  // namespace tidesph::domain
