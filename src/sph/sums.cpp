#include "tidesph/sph/sums.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/vector_math.hpp"
#include "tidesph/tree/neighbours.hpp"

namespace tidesph::sph {

// Named, not anonymous: GCC 12 does not vectorise multi-versioned functions of internal
// linkage (and a function taking a type of internal linkage has internal linkage).
namespace pass_kernels {

// Slot-ordered source fields, for gathered vector loads, and one more: a massless dummy far away
// that pads every neighbour list to a multiple of the vector width, so no loop has a scalar
// remainder. Its terms are exactly zero and the bounds it gives infinite, so sums are unchanged.
struct Slots {
  std::vector<double> x, y, z, h;
  std::vector<double> vx, vy, vz;
  std::vector<double> inv_h2;  // 1 / h_j^2
  std::vector<double> norm;    // m_j / (pi^(3/2) h_j^3): W's prefactor times the mass
};

// Per-neighbour terms of one target, in neighbour order.
struct Scratch {
  std::vector<std::uint32_t> slot;
  // Per neighbour: x_j - x_i, r^2, 1/h_j^2, v_i - v_j (gathered once, read by every pass).
  std::vector<double> dx, dy, dz, r2, ih2, ux, uy, uz;
  std::vector<double> w, gx, gy, gz, rate, ax, ay, az, floored, approach;
  void fit(std::size_t n) {
    if (slot.size() >= n) return;
    const std::size_t m = n + n / 2 + 64;
    slot.resize(m);
    for (auto* v : {&dx, &dy, &dz, &r2, &ih2, &ux, &uy, &uz, &w, &gx, &gy, &gz, &rate, &ax, &ay, &az,
                    &floored, &approach})
      v->resize(m);
  }
};

struct Target {
  double x, y, z, vx, vy, vz, h;
};

struct DensityResult {
  double density;
  std::size_t pairs;  // inside the density cut
};

// rho_i = sum_j m_j W(x_ij, h_j) (SPEC 2), keeping what the passes after read of each neighbour
// (its velocity only `with_velocity`).
TIDESPH_VECTOR_CLONES
DensityResult density_terms(const Slots& s, const Target& t, std::size_t n, double q2,
                            bool with_velocity, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict z = s.z.data();
  const double* __restrict inv_h2 = s.inv_h2.data();
  const double* __restrict norm = s.norm.data();
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict r2 = b.r2.data();
  double* __restrict ih2 = b.ih2.data();
  double* __restrict w = b.w.data();
  std::size_t pairs = 0;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double ex = x[j] - t.x, ey = y[j] - t.y, ez = z[j] - t.z;
    const double rr = ex * ex + ey * ey + ez * ez;
    // exp of every pair, its argument kept inside exp's range (libmvec hands |x| > ~700 lane
    // by lane to the scalar exp, 10x slower), stored before the cut is applied: a select right
    // after the call lets GCC sink the call under the select, and libmvec has no masked exp.
    const double ihh = inv_h2[j];
    w[k] = exp(std::max(-rr * ihh, -700.0));
    dx[k] = ex;
    dy[k] = ey;
    dz[k] = ez;
    r2[k] = rr;
    ih2[k] = ihh;
  }
#pragma omp simd reduction(+ : pairs)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const bool inside = r2[k] * ih2[k] < q2;
    w[k] = inside ? norm[j] * w[k] : 0.0;
    pairs += inside ? 1 : 0;
  }
  if (with_velocity) {
    const double* __restrict vx = s.vx.data();
    const double* __restrict vy = s.vy.data();
    const double* __restrict vz = s.vz.data();
    double* __restrict ux = b.ux.data();
    double* __restrict uy = b.uy.data();
    double* __restrict uz = b.uz.data();
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t j = slot[k];
      ux[k] = t.vx - vx[j];
      uy[k] = t.vy - vy[j];
      uz[k] = t.vz - vz[j];
    }
  }
  return {lane_sum(w, n), pairs};
}

struct GradientResult {
  Vec3 gradient;
  double rate;
};

// grad rho_i = sum_j grad_i (m_j W) = sum_j 2 (x_j - x_i) m_j W / h_j^2 (3.3.18 with its sign
// erratum) and rho-dot_i = sum_j v_ij . grad_i (m_j W), v_ij = v_i - v_j (3.3.3).
TIDESPH_VECTOR_CLONES
GradientResult gradient_terms(std::size_t n, Scratch& b) {
  const double* __restrict ih2 = b.ih2.data();
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict w = b.w.data();
  const double* __restrict dx = b.dx.data();
  const double* __restrict dy = b.dy.data();
  const double* __restrict dz = b.dz.data();
  double* __restrict gx_out = b.gx.data();
  double* __restrict gy_out = b.gy.data();
  double* __restrict gz_out = b.gz.data();
  double* __restrict rate = b.rate.data();
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double g = 2.0 * w[k] * ih2[k];
    const double gx = g * dx[k], gy = g * dy[k], gz = g * dz[k];
    gx_out[k] = gx;
    gy_out[k] = gy;
    gz_out[k] = gz;
    rate[k] = ux[k] * gx + uy[k] * gy + uz[k] * gz;
  }
  return {Vec3(lane_sum(gx_out, n), lane_sum(gy_out, n), lane_sum(gz_out, n)), lane_sum(rate, n)};
}

struct ViscosityResult {
  Vec3 q_sum;         // sum_j (x_j - x_i) q_ji
  std::size_t pairs;  // inside q_max h_i
};

// The seed's viscosity (SPEC 4).
TIDESPH_VECTOR_CLONES
ViscosityResult viscosity_terms(const Target& t, std::size_t n, double q2,
                            double softening, double compression, Scratch& b) {
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict r2 = b.r2.data();
  const double* __restrict dx = b.dx.data();
  const double* __restrict dy = b.dy.data();
  const double* __restrict dz = b.dz.data();
  double* __restrict ax = b.ax.data();
  double* __restrict ay = b.ay.data();
  double* __restrict az = b.az.data();
  const double inv_h2 = 1.0 / (t.h * t.h);
  const double cut2 = q2 * t.h * t.h;
  const double soft2 = softening * softening * t.h * t.h;
  const double third = compression / 3.0;
  std::size_t pairs = 0;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd reduction(+ : pairs)
  for (std::size_t k = 0; k < n; ++k) {
    const double rr = r2[k];
    // x_ji . v_ji, with v_ji = v_j - v_i = -u
    const double approach = -(dx[k] * ux[k] + dy[k] * uy[k] + dz[k] * uz[k]);
    const double rate = approach / (rr + soft2);
    // Clamped: libmvec's exp is slow beyond |x| ~ 700; only pairs inside q_max h_i act.
    const double q = (rate * rate - third) * exp(std::max(-rr * inv_h2, -700.0));
    // r = 0: self, or a force along no direction
    const bool inside = rr < cut2 && rr > 0.0;
    const bool acts = inside && approach <= 0.0 && q > 0.0;
    ax[k] = acts ? q * dx[k] : 0.0;
    ay[k] = acts ? q * dy[k] : 0.0;
    az[k] = acts ? q * dz[k] : 0.0;
    pairs += inside ? 1 : 0;
  }
  return {Vec3(lane_sum(ax, n), lane_sum(ay, n), lane_sum(az, n)), pairs};
}

struct BoundResult {
  double separation;
  double approach_time;
};

// Floored separations and approach times of the ordered pairs (i, j) and (j, i) (SPEC 6).
TIDESPH_VECTOR_CLONES
BoundResult bound_terms(const Slots& s, const Target& t, std::size_t n, double q2, double floor,
                 std::size_t self, Scratch& b) {
  const std::uint32_t* __restrict slot = b.slot.data();
  const double* __restrict h = s.h.data();
  const double* __restrict ih2 = b.ih2.data();
  const double* __restrict ux = b.ux.data();
  const double* __restrict uy = b.uy.data();
  const double* __restrict uz = b.uz.data();
  const double* __restrict r2 = b.r2.data();
  double* __restrict floored = b.floored.data();
  double* __restrict approach = b.approach.data();
  const double cut2 = q2 * t.h * t.h;
  const double floor_i = floor * t.h;
  // The vectoriser needs the pragma to see these loops as independent (GCC 12).
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = slot[k];
    const double rr = r2[k];
    const double r = std::sqrt(rr);
    const double from_i = rr < cut2 ? std::max(r, floor_i) : no_bound;
    const double from_j = rr * ih2[k] < q2 ? std::max(r, floor * h[j]) : no_bound;
    const double f = k == self ? no_bound : std::min(from_i, from_j);
    const double speed2 = ux[k] * ux[k] + uy[k] * uy[k] + uz[k] * uz[k];
    floored[k] = f;
    approach[k] = speed2 > 0.0 ? f / std::sqrt(speed2) : no_bound;
  }
  return {lane_min(floored, n), lane_min(approach, n)};
}

}  // namespace pass_kernels

using namespace pass_kernels;

void sum_neighbours(const SourceView& src, const tree::Cube& cube,
                    const NeighbourSettings& settings, const NeighbourSums& out) {
  constexpr std::uint32_t leaf_size = 32;
  const tree::Octree octree(src.position, src.smoothing_length, src.id, cube, leaf_size);
  const auto& nodes = octree.nodes();
  const auto& order = octree.order();
  const std::size_t n_slots = octree.size();
  if (n_slots == 0) return;

  const std::size_t dummy = n_slots;
  const double far = 1e150;  // r^2 ~ 3e300 stays finite; the dummy's mass is 0
  Slots s;
  s.x.assign(n_slots + 1, far);
  s.y.assign(n_slots + 1, far);
  s.z.assign(n_slots + 1, far);
  s.h.assign(n_slots + 1, 1.0);
  std::copy(octree.x.begin(), octree.x.end(), s.x.begin());
  std::copy(octree.y.begin(), octree.y.end(), s.y.begin());
  std::copy(octree.z.begin(), octree.z.end(), s.z.begin());
  std::copy(octree.h.begin(), octree.h.end(), s.h.begin());
  s.inv_h2.assign(n_slots + 1, 1.0);
  s.norm.assign(n_slots + 1, 0.0);
  const bool velocities = settings.hydro || settings.step_bounds;
  if (velocities) {
    s.vx.assign(n_slots + 1, 0.0);
    s.vy.assign(n_slots + 1, 0.0);
    s.vz.assign(n_slots + 1, 0.0);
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
  constexpr std::uint32_t bucket_size = 32;
  for (std::uint32_t bucket_node : tree::covering_nodes(octree, bucket_size)) {
    const tree::Node& bucket = nodes[bucket_node];
    tree::Box targets;
    double h_targets = 0.0;
    for (std::uint32_t t = bucket.begin; t < bucket.end; ++t) {
      if (order[t] >= src.n_local) continue;
      targets.add(s.x[t], s.y[t], s.z[t]);
      h_targets = std::max(h_targets, s.h[t]);
    }
    if (targets.empty()) continue;  // only ghosts here
    b.fit(finder.gather_candidates(targets, h_targets) + 16);

    for (std::uint32_t ts = bucket.begin; ts < bucket.end; ++ts) {
      const std::uint32_t i = order[ts];
      if (i >= src.n_local) continue;
      Target t{s.x[ts], s.y[ts], s.z[ts], 0, 0, 0, s.h[ts]};
      if (velocities) {
        t.vx = s.vx[ts];
        t.vy = s.vy[ts];
        t.vz = s.vz[ts];
      }
      const std::size_t found = finder.find(ts, b.slot.data());
      // 16: the loops run 16 wide (32-bit slot indices), so this leaves them no remainder.
      const std::size_t n = (found + 15) / 16 * 16;
      std::fill(b.slot.begin() + static_cast<std::ptrdiff_t>(found),
                b.slot.begin() + static_cast<std::ptrdiff_t>(n), static_cast<std::uint32_t>(dummy));

      const DensityResult density = density_terms(s, t, n, q2, velocities, b);
      out.density[i] = density.density;
      double pairs = static_cast<double>(density.pairs);
      if (settings.hydro) {
        const GradientResult gradient = gradient_terms(n, b);
        out.density_gradient[i] = gradient.gradient;
        out.density_rate[i] = gradient.rate;
        // q_ij = 0 where rho-dot_i / rho_i < 0 (SPEC 4): expanding flow feels no viscosity.
        const double compression = gradient.rate / density.density;
        if (viscosity && compression >= 0.0) {
          const ViscosityResult v =
              viscosity_terms(t, n, q2, settings.viscosity_softening, compression, b);
          pairs += static_cast<double>(v.pairs);
          out.acceleration[i] -= v.q_sum;
        }
      }
      if (settings.step_bounds) {
        const auto self = static_cast<std::size_t>(
            std::lower_bound(b.slot.begin(), b.slot.begin() + static_cast<std::ptrdiff_t>(found), ts) -
            b.slot.begin());
        const BoundResult bounds = bound_terms(s, t, n, q2, settings.pair_separation_floor, self, b);
        out.separation[i] = bounds.separation;
        out.approach_time[i] = bounds.approach_time;
      }
      out.interactions[i] = pairs;
    }
  }
}

}  // namespace tidesph::sph
