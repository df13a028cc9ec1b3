#pragma once
// Code units of docs/physics.md §1: rho0 = R0 = t_ff = 1.

#include <numbers>

namespace tidesph {

inline constexpr double pi = std::numbers::pi;
inline constexpr double sqrt_pi = 1.7724538509055160273;
inline constexpr double pi_to_1_5 = pi * sqrt_pi;  // pi^(3/2), the Gaussian's normalisation

// docs/physics.md §1 erratum: t_ff = sqrt(3 pi / (32 G rho0)) = 1 gives G = 3 pi / 32.
inline constexpr double seed_gravitational_constant = 3.0 * pi / 32.0;

inline constexpr double gravitational_constant_cgs = 6.67430e-8;  // CODATA 2018

// Free-fall time of a uniform sphere of density rho under constant G.
double free_fall_time(double gravitational_constant, double density);

}  // namespace tidesph
