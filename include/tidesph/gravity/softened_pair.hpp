#pragma once
// The pull of one Gaussian mass cloud (docs/physics.md §3, thesis 3.3.19-21): the mass of cloud j
// inside radius x_ij pulls as a point, so
//   a_i = -G m_j x_ij / r^3 * [erf(u) - (2/sqrt(pi)) u exp(-u^2)],  u = r / h_j,
//   phi_j(x_i) = -G m_j erf(u) / r.
// These are the scalar forms, by the library functions, that the tests hold the kernels to; the
// loops evaluate the same terms branch-free (src/gravity/pair_formulas.hpp).

#include <algorithm>
#include <cmath>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/particles.hpp"
#include "tidesph/core/vector_math.hpp"

namespace tidesph::gravity {

// Beyond u = 6.5 the bracket is 1 to double precision ((2/sqrt(pi)) 6.5 e^-42 = 3e-18), and
// erfc(6) = 2e-17 makes erf(u) / r equal 1 / r: the clouds pull as points, so skip erf and exp.
inline constexpr double newtonian_beyond_u = 6.5;
// Below u = 0.1 the bracket loses digits to cancellation; its series (to u^8) errs < 1e-13.
inline constexpr double series_below_u = 0.1;

// [erf(u) - (2/sqrt(pi)) u e^{-u^2}] / u^3, finite at u = 0 (4 / (3 sqrt(pi))).
inline double enclosed_mass_over_u3(double u) {
  if (u < series_below_u) {
    // (2/sqrt(pi)) sum_k (-1)^(k+1) 2k / ((2k+1) k!) u^(2k-2), k = 1..5
    const double u2 = u * u;
    return (2.0 / sqrt_pi) *
           (2.0 / 3.0 + u2 * (-2.0 / 5.0 + u2 * (1.0 / 7.0 + u2 * (-1.0 / 27.0 + u2 / 132.0))));
  }
  const double bracket = std::erf(u) - 2.0 / sqrt_pi * u * std::exp(-u * u);
  return bracket / (u * u * u);
}

// Acceleration of a point at separation x_ij = x_i - x_j from cloud (m_j, h_j); zero at r = 0.
inline Vec3 softened_acceleration(const Vec3& separation, double source_mass,
                                  double source_smoothing_length, double gravitational_constant) {
  const double r2 = separation.squaredNorm();
  const double h = source_smoothing_length;
  const double u2 = r2 / (h * h);
  double factor;  // G m_j * [bracket] / r^3
  if (u2 > newtonian_beyond_u * newtonian_beyond_u) {
    const double r = std::sqrt(r2);
    factor = gravitational_constant * source_mass / (r2 * r);
  } else {
    factor =
        gravitational_constant * source_mass * enclosed_mass_over_u3(std::sqrt(u2)) / (h * h * h);
  }
  return -factor * separation;
}

// Potential of cloud j at distance r: -G m_j erf(r/h_j) / r, and -G m_j 2 / (sqrt(pi) h_j) at 0.
inline double softened_potential(double distance, double source_mass,
                                 double source_smoothing_length, double gravitational_constant) {
  const double h = source_smoothing_length;
  const double u = distance / h;
  if (u > newtonian_beyond_u) return -gravitational_constant * source_mass / distance;
  if (u < 1e-8) return -gravitational_constant * source_mass * 2.0 / (sqrt_pi * h);
  return -gravitational_constant * source_mass * std::erf(u) / distance;
}

}  // namespace tidesph::gravity
