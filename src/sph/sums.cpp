#include "tidesph/sph/sums.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/tree/neighbours.hpp"

namespace tidesph::sph {

namespace {

// Slot-ordered source fields, for unit-stride and gathered vector loads.
struct Slots {
  const double* x;
  const double* y;
  const double* z;
  const double* h;
  std::vector<double> vx, vy, vz;
  std::vector<double> inv_h2;  // 1 / h_j^2
  std::vector<double> norm;    // m_j / (pi^(3/2) h_j^3): W's prefactor times the mass
};

// Per-neighbour terms of one target, in neighbour order.
struct Scratch {
  std::vector<std::uint32_t> slot;
  std::vector<double> dx, dy, dz, r2, w, gx, gy, gz, rate, ax, ay, az, floored, approach;
  void fit(std::size_t n) {
    if (slot.size() >= n) return;
    const std::size_t m = n + n / 2 + 64;
    slot.resize(m);
    for (auto* v : {&dx, &dy, &dz, &r2, &w, &gx, &gy, &gz, &rate, &ax, &ay, &az, &floored, &approach})
      v->resize(m);
  }
};

struct Target {
  double x, y, z, vx, vy, vz, h;
};

// m_j W(x_ij, h_j) for every neighbour; returns the pairs inside the density cut (SPEC 2).
TIDESPH_VECTOR_CLONES
std::size_t density_terms(const Slots& s, const Target& t, std::size_t n, double q2, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict r2 = b.r2.data();
  double* __restrict w = b.w.data();
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double ex = s.x[j] - t.x, ey = s.y[j] - t.y, ez = s.z[j] - t.z;
    const double rr = ex * ex + ey * ey + ez * ez;
    const double u2 = rr * s.inv_h2[j];
    const double e = exp(-u2);
    const bool inside = u2 < q2;
    w[k] = inside ? s.norm[j] * e : 0.0;
    pairs += inside ? 1 : 0;
    dx[k] = ex;
    dy[k] = ey;
    dz[k] = ez;
    r2[k] = rr;
  }
  return pairs;
}

// grad_i (m_j W) = 2 (x_j - x_i) m_j W / h_j^2 (3.3.18 with its sign erratum) and its product
// with v_ij = v_i - v_j (3.3.3).
TIDESPH_VECTOR_CLONES
void gradient_terms(const Slots& s, const Target& t, std::size_t n, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double g = 2.0 * b.w[k] * s.inv_h2[j];
    const double gx = g * b.dx[k], gy = g * b.dy[k], gz = g * b.dz[k];
    b.gx[k] = gx;
    b.gy[k] = gy;
    b.gz[k] = gz;
    b.rate[k] = (t.vx - s.vx[j]) * gx + (t.vy - s.vy[j]) * gy + (t.vz - s.vz[j]) * gz;
  }
}

// (x_j - x_i) q_ji of the seed's viscosity (SPEC 4); returns the pairs inside q_max h_i.
TIDESPH_VECTOR_CLONES
std::size_t viscosity_terms(const Slots& s, const Target& t, std::size_t n, double q2,
                            double softening, double compression, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double inv_h2 = 1.0 / (t.h * t.h);
  const double cut2 = q2 * t.h * t.h;
  const double soft2 = softening * softening * t.h * t.h;
  const double third = compression / 3.0;
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double rr = b.r2[k];
    const double approach =
        b.dx[k] * (s.vx[j] - t.vx) + b.dy[k] * (s.vy[j] - t.vy) + b.dz[k] * (s.vz[j] - t.vz);
    const double rate = approach / (rr + soft2);
    const double q = (rate * rate - third) * exp(-rr * inv_h2);
    // r = 0: self, or a force along no direction
    const bool inside = rr < cut2 && rr > 0.0;
    const bool acts = inside && approach <= 0.0 && q > 0.0;
    b.ax[k] = acts ? q * b.dx[k] : 0.0;
    b.ay[k] = acts ? q * b.dy[k] : 0.0;
    b.az[k] = acts ? q * b.dz[k] : 0.0;
    pairs += inside ? 1 : 0;
  }
  return pairs;
}

// Floored separations and approach times of the ordered pairs (i, j) and (j, i) (SPEC 6).
TIDESPH_VECTOR_CLONES
void bound_terms(const Slots& s, const Target& t, std::size_t n, double q2, double floor,
                 std::size_t self, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double cut2 = q2 * t.h * t.h;
  const double floor_i = floor * t.h;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double rr = b.r2[k];
    const double r = std::sqrt(rr);
    const double from_i = rr < cut2 ? std::max(r, floor_i) : no_bound;
    const double from_j = rr * s.inv_h2[j] < q2 ? std::max(r, floor * s.h[j]) : no_bound;
    const double f = k == self ? no_bound : std::min(from_i, from_j);
    const double ux = t.vx - s.vx[j], uy = t.vy - s.vy[j], uz = t.vz - s.vz[j];
    const double speed2 = ux * ux + uy * uy + uz * uz;
    b.floored[k] = f;
    b.approach[k] = speed2 > 0.0 ? f / std::sqrt(speed2) : no_bound;
  }
}

}  // namespace

void sum_neighbours(const SourceView& src, const tree::Cube& cube,
                    const NeighbourSettings& settings, const NeighbourSums& out) {
  constexpr std::uint32_t leaf_size = 12;
  const tree::Octree octree(src.position, src.smoothing_length, src.id, cube, leaf_size);
  const auto& nodes = octree.nodes();
  const auto& order = octree.order();
  const std::size_t n_slots = octree.size();
  if (n_slots == 0) return;

  Slots s{octree.x.data(), octree.y.data(), octree.z.data(), octree.h.data(), {}, {}, {}, {}, {}};
  s.inv_h2.resize(n_slots);
  s.norm.resize(n_slots);
  const bool velocities = settings.hydro || settings.step_bounds;
  if (velocities) {
    s.vx.resize(n_slots);
    s.vy.resize(n_slots);
    s.vz.resize(n_slots);
  }
  for (std::size_t k = 0; k < n_slots; ++k) {
    const std::uint32_t i = order[k];
    const double h = octree.h[k];
    s.inv_h2[k] = 1.0 / (h * h);
    s.norm[k] = src.mass[i] / (pi_to_1_5 * h * h * h);
    if (velocities) {
      s.vx[k] = src.velocity[i][0];
      s.vy[k] = src.velocity[i][1];
      s.vz[k] = src.velocity[i][2];
    }
  }

  const double q2 = settings.q_max * settings.q_max;
  const bool viscosity = settings.hydro && settings.viscosity;
  Scratch b;
  tree::NeighbourFinder finder(octree, settings.q_max);
  for (const tree::Node& bucket : nodes) {
    if (!bucket.leaf()) continue;
    tree::Box targets;
    double h_targets = 0.0;
    for (std::uint32_t t = bucket.begin; t < bucket.end; ++t) {
      if (order[t] >= src.n_local) continue;
      targets.add(s.x[t], s.y[t], s.z[t]);
      h_targets = std::max(h_targets, s.h[t]);
    }
    if (targets.empty()) continue;  // only ghosts here
    b.fit(finder.gather_candidates(targets, h_targets));

    for (std::uint32_t ts = bucket.begin; ts < bucket.end; ++ts) {
      const std::uint32_t i = order[ts];
      if (i >= src.n_local) continue;
      Target t{s.x[ts], s.y[ts], s.z[ts], 0, 0, 0, s.h[ts]};
      if (velocities) {
        t.vx = s.vx[ts];
        t.vy = s.vy[ts];
        t.vz = s.vz[ts];
      }
      const std::size_t n = finder.find(ts, b.slot.data());

      const std::size_t density_pairs = density_terms(s, t, n, q2, b);
      const double rho = lane_sum(b.w.data(), n);
      out.density[i] = rho;
      double pairs = static_cast<double>(density_pairs);
      if (settings.hydro) {
        gradient_terms(s, t, n, b);
        out.density_gradient[i] =
            Vec3(lane_sum(b.gx.data(), n), lane_sum(b.gy.data(), n), lane_sum(b.gz.data(), n));
        const double rate = lane_sum(b.rate.data(), n);
        out.density_rate[i] = rate;
        // q_ij = 0 where rho-dot_i / rho_i < 0 (SPEC 4): expanding flow feels no viscosity.
        const double compression = rate / rho;
        if (viscosity && compression >= 0.0) {
          pairs += static_cast<double>(viscosity_terms(s, t, n, q2, settings.viscosity_softening,
                                                       compression, b));
          out.acceleration[i] -=
              Vec3(lane_sum(b.ax.data(), n), lane_sum(b.ay.data(), n), lane_sum(b.az.data(), n));
        }
      }
      if (settings.step_bounds) {
        const auto self = static_cast<std::size_t>(
            std::lower_bound(b.slot.begin(), b.slot.begin() + static_cast<std::ptrdiff_t>(n), ts) -
            b.slot.begin());
        bound_terms(s, t, n, q2, settings.pair_separation_floor, self, b);
        out.separation[i] = lane_min(b.floored.data(), n);
        out.approach_time[i] = lane_min(b.approach.data(), n);
      }
      out.interactions[i] = pairs;
    }
  }
}

}  // namespace tidesph::sph
