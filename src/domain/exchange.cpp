#include "tidesph/domain/exchange.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace tidesph::domain {

namespace {

struct MigrantRecord {
  ParticleId id;
  double position[3];
  double velocity[3];
  double mass;
  double density;
  double work;
};

struct GhostRecord {
  ParticleId id;
  double position[3];
  double velocity[3];
  double mass;
  double smoothing_length;
};

struct SourceRecord {
  ParticleId id;
  double position[3];
  double mass;
  double smoothing_length;
};

struct DomainExtent {
  double lo[3];
  double hi[3];
  double largest_smoothing_length;
};

Vec3 to_vec(const double (&a)[3]) { return Vec3(a[0], a[1], a[2]); }
void from_vec(const Vec3& v, double (&a)[3]) {
  a[0] = v[0];
  a[1] = v[1];
  a[2] = v[2];
}

double distance_to_box(const Vec3& x, const DomainExtent& box) {
  double d2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double below = box.lo[d] - x[d];
    const double above = x[d] - box.hi[d];
    const double gap = std::max({below, above, 0.0});
    d2 += gap * gap;
  }
  return std::sqrt(d2);
}

}  // namespace

void migrate_particles(const Communicator& comm, const Decomposition& decomposition,
                       Particles& particles) {
  particles.drop_ghosts();
  std::vector<std::vector<MigrantRecord>> outgoing(static_cast<std::size_t>(comm.size()));
  std::vector<bool> stays(particles.n_local, true);
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const int owner = decomposition.owner(particles.position[i]);
    if (owner == comm.rank()) continue;
    stays[i] = false;
    MigrantRecord r{};
    r.id = particles.id[i];
    from_vec(particles.position[i], r.position);
    from_vec(particles.velocity[i], r.velocity);
    r.mass = particles.mass[i];
    r.density = particles.density[i];
    r.work = particles.work[i];
    outgoing[static_cast<std::size_t>(owner)].push_back(r);
  }
  const std::vector<MigrantRecord> incoming = comm.exchange(outgoing);
  particles.keep_local(stays);
  for (const MigrantRecord& r : incoming)
    particles.add_local(r.id, to_vec(r.position), to_vec(r.velocity), r.mass, r.density, r.work);
  particles.sort_local_by_id();
}

std::size_t exchange_ghosts(const Communicator& comm, double q_max, Particles& particles) {
  particles.drop_ghosts();
  if (comm.size() == 1) return 0;
  const double inf = std::numeric_limits<double>::infinity();
  DomainExtent mine{{inf, inf, inf}, {-inf, -inf, -inf}, 0.0};
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    for (int d = 0; d < 3; ++d) {
      mine.lo[d] = std::min(mine.lo[d], particles.position[i][d]);
      mine.hi[d] = std::max(mine.hi[d], particles.position[i][d]);
    }
    mine.largest_smoothing_length = std::max(mine.largest_smoothing_length,
                                             particles.smoothing_length[i]);
  }
  const std::vector<DomainExtent> extents = comm.allgather(std::vector<DomainExtent>{mine});

  std::vector<std::vector<GhostRecord>> outgoing(static_cast<std::size_t>(comm.size()));
  for (int rank = 0; rank < comm.size(); ++rank) {
    if (rank == comm.rank()) continue;
    const DomainExtent& box = extents[static_cast<std::size_t>(rank)];
    if (!(box.lo[0] <= box.hi[0])) continue;  // a rank without particles needs no ghosts
    for (std::size_t i = 0; i < particles.n_local; ++i) {
      const double reach = q_max * std::max(particles.smoothing_length[i], box.largest_smoothing_length);
      if (distance_to_box(particles.position[i], box) > reach) continue;
      GhostRecord r{};
      r.id = particles.id[i];
      from_vec(particles.position[i], r.position);
      from_vec(particles.velocity[i], r.velocity);
      r.mass = particles.mass[i];
      r.smoothing_length = particles.smoothing_length[i];
      outgoing[static_cast<std::size_t>(rank)].push_back(r);
    }
  }
  const std::vector<GhostRecord> incoming = comm.exchange(outgoing);
  for (const GhostRecord& r : incoming) {
    particles.id.push_back(r.id);
    particles.position.push_back(to_vec(r.position));
    particles.velocity.push_back(to_vec(r.velocity));
    particles.mass.push_back(r.mass);
    particles.smoothing_length.push_back(r.smoothing_length);
  }
  return incoming.size();
}

tree::Cube global_cube(const Communicator& comm, const Particles& particles) {
  const double inf = std::numeric_limits<double>::infinity();
  std::array<double, 6> extent{inf, inf, inf, inf, inf, inf};  // lo and -hi, both minimised
  for (std::size_t i = 0; i < particles.n_local; ++i)
    for (int d = 0; d < 3; ++d) {
      extent[static_cast<std::size_t>(d)] = std::min(extent[static_cast<std::size_t>(d)], particles.position[i][d]);
      extent[static_cast<std::size_t>(d) + 3] = std::min(extent[static_cast<std::size_t>(d) + 3], -particles.position[i][d]);
    }
  comm.min(extent);
  if (!(extent[0] < inf)) return tree::Cube{};
  return tree::cube_around(Vec3(extent[0], extent[1], extent[2]),
                           Vec3(-extent[3], -extent[4], -extent[5]));
}

GatheredParticles allgather_gravity_sources(const Communicator& comm, const Particles& particles) {
  std::vector<SourceRecord> mine(particles.n_local);
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    mine[i].id = particles.id[i];
    from_vec(particles.position[i], mine[i].position);
    mine[i].mass = particles.mass[i];
    mine[i].smoothing_length = particles.smoothing_length[i];
  }
  std::vector<SourceRecord> all = comm.allgather(mine);
  std::sort(all.begin(), all.end(),
            [](const SourceRecord& a, const SourceRecord& b) { return a.id < b.id; });
  GatheredParticles out;
  out.id.reserve(all.size());
  out.position.reserve(all.size());
  out.mass.reserve(all.size());
  out.smoothing_length.reserve(all.size());
  for (const SourceRecord& r : all) {
    out.id.push_back(r.id);
    out.position.push_back(to_vec(r.position));
    out.mass.push_back(r.mass);
    out.smoothing_length.push_back(r.smoothing_length);
  }
  return out;
}

}  // namespace tidesph::domain
