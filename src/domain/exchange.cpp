#include "tidesph/domain/exchange.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <type_traits>

namespace tidesph::domain {

namespace {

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

Vec3 to_vec(const double (&a)[3]) { return Vec3(a[0], a[1], a[2]); }
void from_vec(const Vec3& v, double (&a)[3]) {
  a[0] = v[0];
  a[1] = v[1];
  a[2] = v[2];
}

// A migrant travels as one row of doubles: each migrating field that the particles hold, in
// the order of particle_fields (ids copied bit for bit).
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(ParticleId) == sizeof(double));
std::size_t migrant_row_width(const Particles& p) {
  std::size_t width = 0;
  for_each_field([&](const FieldSpec& spec, auto) {
    if (spec.migrates && p.holds(spec.presence)) width += static_cast<std::size_t>(spec.components);
  });
  return width;
}

template <class T>
void append_value(std::vector<double>& row, const T& value) {
  const std::size_t at = row.size();
  row.resize(at + sizeof(T) / sizeof(double));
  std::memcpy(row.data() + at, &value, sizeof(T));
}

template <class T>
T read_value(const double*& row) {
  T value;
  if constexpr (std::is_same_v<T, Vec3>)
    std::memcpy(value.data(), row, sizeof(T));
  else
    std::memcpy(&value, row, sizeof(T));
  row += sizeof(T) / sizeof(double);
  return value;
}

// Appends a local particle from its row; fields that do not migrate start at 0 (h is set again
// before it is read).
void append_migrant(Particles& p, const double*& row) {
  for_each_field([&](const FieldSpec& spec, auto column) {
    if (!p.holds(spec.presence)) return;
    auto& values = p.*column;
    using T = typename std::remove_reference_t<decltype(values)>::value_type;
    values.push_back(spec.migrates ? read_value<T>(row) : zero_of<T>());
  });
  ++p.n_local;
}

}  // namespace

void migrate_particles(const Communicator& comm, const Decomposition& decomposition,
                       Particles& particles) {
  particles.drop_ghosts();
  const std::size_t width = migrant_row_width(particles);
  std::vector<std::vector<double>> outgoing(static_cast<std::size_t>(comm.size()));
  std::vector<bool> stays(particles.n_local, true);
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const int owner = decomposition.owner(particles.position[i]);
    if (owner == comm.rank()) continue;
    stays[i] = false;
    std::vector<double>& row = outgoing[static_cast<std::size_t>(owner)];
    for_each_field([&](const FieldSpec& spec, auto column) {
      if (spec.migrates && particles.holds(spec.presence))
        append_value(row, (particles.*column)[i]);
    });
  }
  const std::vector<double> incoming = comm.exchange_rows(outgoing, width);
  particles.keep_local(stays);
  const double* row = incoming.data();
  for (std::size_t k = 0; width > 0 && k < incoming.size() / width; ++k)
    append_migrant(particles, row);
  particles.sort_local_by_id();
}

DomainMap map_domains(const Communicator& comm, const Particles& particles,
                      const tree::Cube& cube) {
  constexpr std::uint32_t leaf_size = 16;
  constexpr std::size_t regions_per_rank = 32;
  DomainMap map;
  if (comm.size() == 1) return map;  // no other rank to plan for
  const std::size_t n = particles.n_local;
  map.local_tree =
      tree::Octree({particles.position.data(), n}, {particles.smoothing_length.data(), n},
                   {particles.id.data(), n}, cube, leaf_size);
  const auto most =
      static_cast<std::uint32_t>(std::max<std::size_t>(leaf_size, n / regions_per_rank));
  const std::vector<tree::Region> mine = tree::covering_regions(map.local_tree, most);
  std::vector<int> counts;
  const std::vector<tree::Region> all = comm.allgather(mine, &counts);
  map.regions.resize(static_cast<std::size_t>(comm.size()));
  map.extent.resize(map.regions.size());
  std::size_t next = 0;
  for (std::size_t r = 0; r < map.regions.size(); ++r) {
    for (int k = 0; k < counts[r]; ++k, ++next) {
      map.regions[r].push_back(all[next]);
      map.extent[r].box.add(all[next].box);
      map.extent[r].h_max = std::max(map.extent[r].h_max, all[next].h_max);
    }
  }
  return map;
}

namespace {

// Local particles within q_max max(h_j, h_region) of one of `regions`, by a walk of the local
// octree that drops nodes out of every region's reach.
std::vector<std::uint32_t> particles_in_reach(const tree::Octree& octree, double q_max,
                                              const std::vector<tree::Region>& regions,
                                              const tree::Region& extent) {
  std::vector<std::uint32_t> slots;
  const auto& nodes = octree.nodes();
  if (nodes.empty() || regions.empty()) return slots;
  const auto near = [&](const tree::Box& box, double h, const tree::Region& r) {
    // 1e-12 wider than the sums' exact cut, which rounds differently (docs/scaling.md).
    const double reach = q_max * std::max(h, r.h_max) * (1.0 + 1e-12);
    return tree::distance_squared(box, r.box) < reach * reach;
  };
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const tree::Node& node = nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (!near(node.box, node.h_max, extent)) continue;
    if (std::none_of(regions.begin(), regions.end(),
                     [&](const tree::Region& r) { return near(node.box, node.h_max, r); }))
      continue;
    if (!node.leaf()) {
      for (int c = node.n_children - 1; c >= 0; --c) stack.push_back(node.first_child + c);
      continue;
    }
    for (std::uint32_t s = node.begin; s < node.end; ++s) {
      tree::Box point;
      point.add(octree.x[s], octree.y[s], octree.z[s]);
      if (std::any_of(regions.begin(), regions.end(),
                      [&](const tree::Region& r) { return near(point, octree.h[s], r); }))
        slots.push_back(s);
    }
  }
  return slots;
}

}  // namespace

std::size_t exchange_ghosts(const Communicator& comm, double q_max, const DomainMap& map,
                            Particles& particles, GhostPlan* plan) {
  particles.drop_ghosts();
  if (plan) plan->sent.assign(static_cast<std::size_t>(comm.size()), {});
  if (comm.size() == 1) return 0;
  std::vector<std::vector<GhostRecord>> outgoing(static_cast<std::size_t>(comm.size()));
  for (int rank = 0; rank < comm.size(); ++rank) {
    if (rank == comm.rank()) continue;
    const auto ur = static_cast<std::size_t>(rank);
    for (std::uint32_t s :
         particles_in_reach(map.local_tree, q_max, map.regions[ur], map.extent[ur])) {
      const std::uint32_t i = map.local_tree.order()[s];
      GhostRecord r{};
      r.id = particles.id[i];
      from_vec(particles.position[i], r.position);
      from_vec(particles.velocity[i], r.velocity);
      r.mass = particles.mass[i];
      r.smoothing_length = particles.smoothing_length[i];
      outgoing[ur].push_back(r);
      if (plan) plan->sent[ur].push_back(i);
    }
  }
  const std::vector<GhostRecord> incoming = comm.exchange(outgoing, &particles.ghost_owner);
  for (const GhostRecord& r : incoming) {
    particles.id.push_back(r.id);
    particles.position.push_back(to_vec(r.position));
    particles.velocity.push_back(to_vec(r.velocity));
    particles.mass.push_back(r.mass);
    particles.smoothing_length.push_back(r.smoothing_length);
  }
  return incoming.size();
}

std::vector<GhostFields> exchange_ghost_fields(const Communicator& comm, const GhostPlan& plan,
                                               const std::vector<GhostFields>& local) {
  if (comm.size() == 1) return {};
  std::vector<std::vector<GhostFields>> outgoing(plan.sent.size());
  for (std::size_t r = 0; r < plan.sent.size(); ++r)
    for (std::uint32_t i : plan.sent[r]) outgoing[r].push_back(local[i]);
  return comm.exchange(outgoing);
}

std::size_t exchange_ghosts(const Communicator& comm, double q_max, Particles& particles) {
  particles.drop_ghosts();
  const DomainMap map = map_domains(comm, particles, global_cube(comm, particles));
  return exchange_ghosts(comm, q_max, map, particles);
}

tree::Cube global_cube(const Communicator& comm, const Particles& particles) {
  const double inf = std::numeric_limits<double>::infinity();
  std::array<double, 6> extent{inf, inf, inf, inf, inf, inf};  // lo and -hi, both minimised
  for (std::size_t i = 0; i < particles.n_local; ++i)
    for (int d = 0; d < 3; ++d) {
      extent[static_cast<std::size_t>(d)] =
          std::min(extent[static_cast<std::size_t>(d)], particles.position[i][d]);
      extent[static_cast<std::size_t>(d) + 3] =
          std::min(extent[static_cast<std::size_t>(d) + 3], -particles.position[i][d]);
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
