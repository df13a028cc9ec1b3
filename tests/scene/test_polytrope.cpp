#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/polytrope.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::scene {
namespace {

// The analytic solutions: n = 0, theta = 1 - xi^2 / 6, xi_1 = sqrt(6); n = 1, theta = sin(xi) / xi,
// xi_1 = pi. The integration's tolerance is 1e-10 relative and the table's Hermite error
// ~(1/512)^4 = 1.5e-11: 1e-8 leaves a margin of 100 over both.
TEST(LaneEmden, MatchesTheAnalyticSolutions) {
  const LaneEmden n0(0.0), n1(1.0);
  EXPECT_NEAR(n0.surface(), std::sqrt(6.0), 1e-8);
  EXPECT_NEAR(n1.surface(), pi, 1e-8);
  EXPECT_NEAR(n1.mass_constant(), pi, 1e-8);  // -xi^2 theta' at pi = pi
  for (double xi : {0.1, 0.7, 1.3, 2.2, 3.0}) {
    if (xi < n0.surface()) {
      EXPECT_NEAR(n0.theta(xi), 1.0 - xi * xi / 6.0, 1e-8) << xi;
    }
    EXPECT_NEAR(n1.theta(xi), std::sin(xi) / xi, 1e-8) << xi;
    // mass inside xi for n = 1: (sin xi - xi cos xi) / pi
    EXPECT_NEAR(n1.mass_fraction(xi), (std::sin(xi) - xi * std::cos(xi)) / pi, 1e-8) << xi;
    EXPECT_NEAR(n1.xi_at_mass_fraction(n1.mass_fraction(xi)), xi, 1e-8) << xi;
  }
}

// Chandrasekhar (1939), table 4: xi_1 and rho_c / rho_mean to the
// six digits tabulated.
TEST(LaneEmden, MatchesTheTabulatedSurfacesAndConcentrations) {
  const LaneEmden n15(1.5), n3(3.0);
  EXPECT_NEAR(n15.surface(), 3.65375, 5e-6);
  EXPECT_NEAR(n15.central_concentration(), 5.99071, 5e-5);
  EXPECT_NEAR(n3.surface(), 6.89685, 5e-6);
  EXPECT_NEAR(n3.central_concentration(), 54.1825, 5e-4);
  EXPECT_THROW(LaneEmden(5.0), std::invalid_argument);
}

// K of an n = 1 star is 2 G R^2 / pi (alpha^2 = K / (2 pi G), R = pi alpha), whatever its mass;
// the radius of a second star under the same K inverts the first.
TEST(Polytrope, PressureConstantAndRadiusInvertEachOther) {
  const LaneEmden n1(1.0), n15(1.5);
  const Polytrope p = polytrope_of_mass_and_radius(n1, 0.7, 3.0, 2.0);
  // to the solution's 1e-10 (xi_1 and omega_n enter squared)
  EXPECT_NEAR(p.pressure_constant, 2.0 * 0.7 * 4.0 / pi, 1e-10);
  EXPECT_NEAR(polytrope_radius(n1, 0.7, 5.0, p.pressure_constant), 2.0,
              1e-12);  // n = 1: R free of M
  const Polytrope q = polytrope_of_mass_and_radius(n15, 1.0, 1.0, 1.0);
  EXPECT_NEAR(q.central_density, 5.99071 * 3.0 / (4.0 * pi), 1e-4);
  // n = 1.5: R ∝ M^(-1/3)
  EXPECT_NEAR(polytrope_radius(n15, 1.0, 8.0, q.pressure_constant), 0.5, 1e-10);
  EXPECT_THROW(polytrope_radius(LaneEmden(3.0), 1.0, 1.0, 1.0), std::invalid_argument);
}

// The stretched lattice: the k-th particle by radius holds (k + 1/2) / N of the mass inside it,
// so the enclosed count follows Lane-Emden to within one particle at every radius; and it is
// not random noise: the counts in the octants of a shell spread by under sqrt(N) (random points
// would spread by some 2.8 sqrt(N), the expected range of 8 Poisson counts).
TEST(Polytrope, LatticeFollowsTheEnclosedMassProfile) {
  const LaneEmden n15(1.5);
  const Polytrope star = polytrope_of_mass_and_radius(n15, 1.0, 1.0, 1.0);
  const std::int64_t count = 5000;
  const std::vector<Vec3> x = polytrope_positions(n15, star, count);
  ASSERT_EQ(x.size(), 5000u);
  std::vector<double> r(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) r[k] = x[k].norm();
  std::sort(r.begin(), r.end());
  for (std::size_t k = 0; k < r.size(); k += 97) {
    const double f = n15.mass_fraction(r[k] / star.length_scale);
    EXPECT_NEAR(f * count, static_cast<double>(k) + 0.5, 1e-6) << k;
  }
  EXPECT_LE(r.back(), 1.0);
  int octant[8] = {0};
  for (const Vec3& p : x)
    if (p.norm() > 0.3 && p.norm() < 0.6) ++octant[(p.x() > 0) + 2 * (p.y() > 0) + 4 * (p.z() > 0)];
  const auto [lo, hi] = std::minmax_element(octant, octant + 8);
  EXPECT_LT(*hi - *lo, std::sqrt(*hi)) << *lo << " " << *hi;
}

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The first polytrope sets K (c_s0^2 = gamma K), the next one's radius follows from its mass;
// what contradicts that is refused naming the key.
TEST(Polytrope, SceneDerivesTheSoundSpeedAndLaterRadii) {
  const std::string two =
      "units: {G: 1}\nbodies:\n"
      "  - {layout: polytrope, count: 100, mass: 1, radius: 1.5}\n"
      "  - {layout: polytrope, count: 100, mass: 3, center: [5, 0, 0]}\n";
  const Scene s = parse_scene(two + "hydro: {gamma: 2, viscosity: none}\n", "s.yaml");
  EXPECT_NEAR(s.hydro.sound_speed, std::sqrt(2.0 * 2.0 * 1.5 * 1.5 / pi), 1e-10);
  EXPECT_NEAR(s.bodies[1].radius, 1.5, 1e-12);  // n = 1: one K, one radius
  EXPECT_EQ(parse_scene(to_yaml(s), "s.yaml").hydro.sound_speed, s.hydro.sound_speed);
  EXPECT_NE(error_of(two + "hydro: {gamma: 2, viscosity: none, sound_speed: 0.3}\n")
                .find("hydro.sound_speed"),
            std::string::npos);
  EXPECT_NE(error_of("units: {G: 1}\nhydro: {gamma: 2, viscosity: none}\nbodies:\n"
                     "  - {layout: polytrope, count: 100, mass: 1, radius: 1.5}\n"
                     "  - {layout: polytrope, count: 100, mass: 3, radius: 2}\n")
                .find("bodies.1.radius"),
            std::string::npos);
  // gamma = 4/3 (n = 3 only to rounding): K fixes the mass, the radius is free
  const std::string n3 =
      "units: {G: 1}\nhydro: {gamma: 4/3, viscosity: none}\nbodies:\n"
      "  - {layout: polytrope, count: 10, mass: 1, radius: 1}\n";
  EXPECT_NEAR(
      parse_scene(
          n3 + "  - {layout: polytrope, count: 10, mass: 1, radius: 2, center: [5, 0, 0]}\n",
          "s.yaml")
          .bodies[1]
          .radius,
      2.0, 1e-12);
  EXPECT_NE(error_of(n3 + "  - {layout: polytrope, count: 10, mass: 2, center: [5, 0, 0]}\n")
                .find("bodies.1.mass"),
            std::string::npos);
  EXPECT_NE(error_of("hydro: {gamma: 1.1}\nbodies:\n  - {layout: polytrope, count: 10}\n")
                .find("bodies.0.layout"),
            std::string::npos);
  EXPECT_NE(error_of("bodies:\n  - {layout: polytrope, count: 10, profile: inverse_r}\n")
                .find("bodies.0.profile"),
            std::string::npos);
  EXPECT_NE(error_of("bodies:\n  - {layout: file, count: 10}\n").find("bodies.0.file"),
            std::string::npos);
  EXPECT_NE(
      error_of("bodies:\n  - {layout: file, file: /nonexistent.h5}\n").find("no such star file"),
      std::string::npos);
}

}  // namespace
}  // namespace tidesph::scene
