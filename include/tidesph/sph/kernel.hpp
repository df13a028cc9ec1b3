#pragma once
// The seed's 3-D Gaussian kernel (docs/physics.md §2, thesis 3.3.9 and 3.3.18 with its sign
// erratum).

#include <cmath>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/particles.hpp"

namespace tidesph::sph {

// W(r, h) = exp(-r^2/h^2) / (pi^(3/2) h^3), from the squared distance.
inline double gaussian_kernel(double distance_squared, double smoothing_length) {
  const double inv_h = 1.0 / smoothing_length;
  return std::exp(-distance_squared * inv_h * inv_h) * inv_h * inv_h * inv_h / pi_to_1_5;
}

// grad_i W(x_i - x_j, h) = -2 (x_i - x_j) / h^2 * W.
inline Vec3 gaussian_kernel_gradient(const Vec3& separation, double smoothing_length) {
  const double w = gaussian_kernel(separation.squaredNorm(), smoothing_length);
  return (-2.0 * w / (smoothing_length * smoothing_length)) * separation;
}

// Mass fraction of the Gaussian outside r = q h: erfc(q) + (2/sqrt(pi)) q exp(-q^2)
// (docs/physics.md §2).
inline double truncated_mass_fraction(double q) {
  return std::erfc(q) + 2.0 / sqrt_pi * q * std::exp(-q * q);
}

// h = eta (m / rho)^(1/3) (docs/physics.md §2, thesis 3.3.11-12), kept within [h_min, h_max].
inline double smoothing_length_from_density(double mass, double density, double eta, double h_min,
                                            double h_max) {
  const double h = eta * std::cbrt(mass / density);
  return h < h_min ? h_min : (h < h_max ? h : h_max);
}

}  // namespace tidesph::sph
