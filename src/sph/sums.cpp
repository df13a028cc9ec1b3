#include "tidesph/sph/sums.hpp"

#include <algorithm>
#include <cmath>

#include "tidesph/sph/kernel.hpp"

namespace tidesph::sph {

namespace {

template <bool WithHydro>
void sum_density_impl(const SourceView& s, double q_max, const DensitySums& out) {
  const double q2 = q_max * q_max;
  for (std::size_t i = 0; i < s.n_local; ++i) {
    const Vec3 xi = s.position[i];
    const Vec3 vi = s.velocity[i];
    double rho = 0.0;
    double rate = 0.0;
    Vec3 grad = Vec3::Zero();
    std::size_t pairs = 0;
    for (std::uint32_t j : s.order) {
      const Vec3 xij = xi - s.position[j];
      const double r2 = xij.squaredNorm();
      const double hj = s.smoothing_length[j];
      if (r2 >= q2 * hj * hj) continue;
      ++pairs;
      const double w = s.mass[j] * gaussian_kernel(r2, hj);
      rho += w;
      if constexpr (WithHydro) {
        const Vec3 grad_w = (-2.0 * w / (hj * hj)) * xij;
        grad += grad_w;
        rate += (vi - s.velocity[j]).dot(grad_w);
      }
    }
    out.density[i] = rho;
    if constexpr (WithHydro) {
      out.density_gradient[i] = grad;
      out.density_rate[i] = rate;
    }
    out.interactions[i] = static_cast<double>(pairs);
  }
}

}  // namespace

void sum_density(const SourceView& sources, double q_max, bool with_hydro, const DensitySums& out) {
  if (with_hydro)
    sum_density_impl<true>(sources, q_max, out);
  else
    sum_density_impl<false>(sources, q_max, out);
}

void add_seed_viscosity(const SourceView& s, std::span<const double> density,
                        std::span<const double> density_rate, double q_max, double softening,
                        std::span<Vec3> acceleration, std::span<double> interactions) {
  const double q2 = q_max * q_max;
  for (std::size_t i = 0; i < s.n_local; ++i) {
    const double compression = density_rate[i] / density[i];
    // q_ij = 0 where rho-dot_i / rho_i < 0 (SPEC 4): expanding flow feels no viscosity.
    if (compression < 0.0) continue;
    const Vec3 xi = s.position[i];
    const Vec3 vi = s.velocity[i];
    const double hi = s.smoothing_length[i];
    const double inv_h2 = 1.0 / (hi * hi);
    const double soft2 = softening * softening * hi * hi;
    Vec3 q_sum = Vec3::Zero();  // Q_i = sum_j (x_j - x_i) q_ji
    std::size_t pairs = 0;
    for (std::uint32_t j : s.order) {
      const Vec3 xji = s.position[j] - xi;
      const double r2 = xji.squaredNorm();
      if (r2 >= q2 * hi * hi || r2 == 0.0) continue;  // r = 0: self, or a force along no direction
      ++pairs;
      const double approach = xji.dot(s.velocity[j] - vi);
      if (approach > 0.0) continue;  // receding
      const double rate = approach / (r2 + soft2);
      const double q = (rate * rate - compression / 3.0) * std::exp(-r2 * inv_h2);
      if (q <= 0.0) continue;
      q_sum += q * xji;
    }
    acceleration[i] -= q_sum;
    interactions[i] += static_cast<double>(pairs);
  }
}

void pair_step_bounds(const SourceView& s, double q_max, double floor, const PairStepBounds& out) {
  const double q2 = q_max * q_max;
  for (std::size_t i = 0; i < s.n_local; ++i) {
    const Vec3 xi = s.position[i];
    const Vec3 vi = s.velocity[i];
    const double hi = s.smoothing_length[i];
    double approach_time = no_bound;
    double separation = no_bound;
    for (std::uint32_t j : s.order) {
      if (j == i) continue;
      const double r2 = (xi - s.position[j]).squaredNorm();
      const double hj = s.smoothing_length[j];
      // Ordered pairs (i, j) inside q_max h_i and (j, i) inside q_max h_j; each is floored with
      // the h of the particle whose neighbourhood admits it.
      const bool in_i = r2 < q2 * hi * hi;
      const bool in_j = r2 < q2 * hj * hj;
      if (!in_i && !in_j) continue;
      const double r = std::sqrt(r2);
      double floored = no_bound;
      if (in_i) floored = std::max(r, floor * hi);
      if (in_j) floored = std::min(floored, std::max(r, floor * hj));
      separation = std::min(separation, floored);
      const double relative_speed = (vi - s.velocity[j]).norm();
      if (relative_speed > 0.0) approach_time = std::min(approach_time, floored / relative_speed);
    }
    out.approach_time[i] = approach_time;
    out.separation[i] = separation;
  }
}

}  // namespace tidesph::sph
