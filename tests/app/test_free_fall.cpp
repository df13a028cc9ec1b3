#include <gtest/gtest.h>

#include <cmath>

#include "shipped_scene.hpp"
#include "tidesph/app/simulation.hpp"

namespace tidesph::app {
namespace {

// The cold uniform sphere's shells fall homologously: r / r0 = cos^2(beta) with
// beta + sin(beta) cos(beta) = (pi / 2) t / t_ff (t_ff = 1 in code units).
double cycloid_radius_ratio(double t) {
  double lo = 0.0, hi = pi / 2;
  for (int k = 0; k < 200; ++k) {
    const double beta = 0.5 * (lo + hi);
    (beta + std::sin(beta) * std::cos(beta) < 0.5 * pi * t ? lo : hi) = beta;
  }
  return std::pow(std::cos(0.5 * (lo + hi)), 2);
}

TEST(FreeFall, CycloidRatioAtHalfTheFreeFallTime) {
  // The cycloid's r / R0 at t = t_ff / 2, to the four digits given.
  EXPECT_NEAR(cycloid_radius_ratio(0.5), 0.8368, 5e-5);
  // docs/physics.md §1: collapse at t = 1 (beta = pi/2, where the bisection only resolves beta to
  // ~1e-6).
  EXPECT_LT(cycloid_radius_ratio(1.0), 1e-9);
}

TEST(FreeFall, ColdSphereFollowsTheCycloid) {
  // N = 1000 particles, gravity only. The Gaussian softening (h ~ (m / rho)^(1/3) = 0.16 R0)
  // weakens the pull inside each particle's cloud, so the collapse lags: measured lag of the
  // r80 ratio +0.0114 at N = 500 and +0.0054 at N = 2000 (two seeds each, within 4e-4), about
  // +0.008 at N = 1000. So the ratio must lie in [0.8368, 0.8368 + 0.012]: a G off by 5 % moves
  // it by 0.016, a missing erratum fix (G = 32 / (3 pi)) far more.
  const domain::Communicator comm = domain::Communicator::world();
  const scene::Scene s = scene::parse_scene(
      "bodies:\n  - {count: 1000, radius: 1}\nhydro: {model: none}\ntime: {end: 0.5}\n",
      "cold.yaml", testing::with_test_gravity({}));
  const RunResult r = run_simulation(s, comm, RunOptions::in_memory());
  ASSERT_DOUBLE_EQ(r.time, 0.5);
  const double ratio = r.history.back().totals.r80 / r.history.front().totals.r80;
  const double expected = cycloid_radius_ratio(0.5);
  if (comm.is_root()) std::printf("r80(0.5) / r80(0) = %.5f, cycloid %.5f\n", ratio, expected);
  EXPECT_GE(ratio, expected);
  EXPECT_LE(ratio, expected + 0.012);
}

}  // namespace
}  // namespace tidesph::app
