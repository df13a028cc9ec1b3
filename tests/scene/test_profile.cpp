// Stars from tabulated profiles (bodies.K.layout: profile): a MESA-format file written from the
// n = 3 Lane-Emden solution must give the particles of layout: polytrope.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mesa_profile.hpp"
#include "tidesph/core/constants.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/polytrope.hpp"
#include "tidesph/scene/profile.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::scene {
namespace {

// The scene's units: G = 1, the Sun (MESA's constants), so that the n = 3 star of M_sun and
// R_sun is M = R = 1 in code units.
const std::string units_text =
    "units: {G: 1, length_in_cm: " + std::to_string(mesa_solar_radius_cm) +
    ", mass_in_g: " + std::to_string(mesa_solar_mass_g) + "}\n";
const std::string gas_text =
    "hydro: {gamma: 5/3, eos: adiabatic, formulation: conservative, viscosity: monaghan}\n";

// The code's time unit under these units.
double time_unit() {
  return parse_scene(units_text + "hydro: {model: none}\nbodies:\n  - {count: 1}\n", "u.yaml")
      .units.time_in_s();
}

std::filesystem::path temporary(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         (name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".txt");
}

std::filesystem::path write_mesa_profile(int rows, double time_in_s) {
  const auto path = temporary("n3-mesa");
  testing::write_n3_mesa_profile(path, rows, time_in_s);
  return path;
}

TEST(Profile, AMesaFileOfTheLaneEmdenStarLoadsAsThePolytrope) {
  // 4000 zones: linear interpolation in m^(1/3) between zones of 2.5e-4 R errs by the square
  // of the spacing times the curvature of r(m^(1/3)), measured 2.2e-7 of a particle's radius at
  // the worst; 1e-5 bounds it, while a profile read in the wrong units (R in cm taken as R_sun)
  // or with its log columns read as values misplaces every particle by orders of magnitude,
  // and one off by a zone (its rows shifted against the masses) by 2.5e-4 of R, 1e-3 of the
  // outer particles' radii.
  const double time_in_s = time_unit();
  const auto path = write_mesa_profile(4000, time_in_s);
  const Scene from_profile =
      parse_scene(units_text + gas_text + "bodies:\n  - {layout: profile, file: " + path.string() +
                      ", count: 2000}\n",
                  "p.yaml");
  const Scene from_polytrope =
      parse_scene(units_text +
                      "hydro: {gamma: 4/3, viscosity: monaghan}\nbodies:\n  - {layout: polytrope, "
                      "count: 2000, mass: 1, "
                      "radius: 1}\n",
                  "q.yaml");
  EXPECT_NEAR(*from_profile.bodies[0].mass, 1.0, 1e-6);
  EXPECT_NEAR(from_profile.bodies[0].radius, 1.0, 1e-5);
  const auto a = initial_particles(from_profile), b = initial_particles(from_polytrope);
  ASSERT_EQ(a.size(), b.size());
  const LaneEmden n3(3.0);
  const Polytrope star = polytrope_of_mass_and_radius(n3, 1.0, 1.0, 1.0);
  double worst = 0.0, worst_u = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, (a[k].position - b[k].position).norm() / b[k].position.norm());
    // u = P / ((gamma - 1) rho) with the profile's P = K rho^(4/3): the star's entropy, carried by
    // a gamma = 5/3 gas.
    const double expected = star.pressure_constant * std::cbrt(a[k].density) / (2.0 / 3.0);
    worst_u = std::max(worst_u, std::abs(a[k].internal_energy - expected) / expected);
  }
  std::printf("profile against polytrope: largest |dx| / r %.2e, largest |du| / u %.2e\n", worst,
              worst_u);
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_u, 1e-5);
  std::filesystem::remove(path);
}

TEST(Profile, ThreeColumnsAndMassOnlyTablesGiveTheSameStar) {
  // A uniform sphere of density 3 / (4 pi) (M = R = 1), P = 1 - r^2 + 1e-3: as r, rho, P in code
  // units, and as a MESA-style table with mass but no radius (r from dm = 4 pi r^2 rho dr). Both
  // give r(f) = f^(1/3) exactly (a uniform density: the shell rule is exact).
  const auto three = temporary("three"), mesa = temporary("mass-only");
  {
    std::ofstream t(three), m(mesa);
    t.precision(17);
    m.precision(17);
    m << "mass rho pressure\n";
    const double rho = 3.0 / (4.0 * pi);
    const double density_unit = mesa_solar_mass_g / std::pow(mesa_solar_radius_cm, 3);
    const double time_in_s = time_unit();
    const double pressure_unit = mesa_solar_mass_g / (mesa_solar_radius_cm * time_in_s * time_in_s);
    for (int k = 1; k <= 100; ++k) {
      const double r = k / 100.0;
      t << r << " " << rho << " " << 1.0 - r * r + 1e-3 << "\n";
      m << r * r * r << " " << rho * density_unit << " " << (1.0 - r * r + 1e-3) * pressure_unit
        << "\n";
    }
  }
  for (const auto& path : {three, mesa}) {
    const StellarProfile s =
        read_profile(path.string(), {mesa_solar_radius_cm, mesa_solar_mass_g, time_unit()});
    EXPECT_NEAR(s.total_mass(), 1.0, 1e-12) << path;
    EXPECT_NEAR(s.surface_radius(), 1.0, 1e-12) << path;
    for (double f : {0.001, 0.1, 0.5, 0.9})
      EXPECT_NEAR(s.radius_at_mass_fraction(f), std::cbrt(f), 1e-12) << path << " f " << f;
    EXPECT_NEAR(s.pressure_at(0.5), 0.751, 1e-4) << path;  // 1 - r^2 + 1e-3, linear between rows
  }
  std::filesystem::remove(three);
  std::filesystem::remove(mesa);
}

TEST(Profile, BadProfilesAreRefusedNamingTheProblem) {
  auto error_of = [](const std::string& text, const std::string& scene_extra = "") {
    const auto path = temporary("bad");
    { std::ofstream(path) << text; }
    std::string message;
    try {
      parse_scene(units_text + gas_text + scene_extra +
                      "bodies:\n  - {layout: profile, file: " + path.string() + ", count: 100}\n",
                  "bad.yaml");
    } catch (const InputError& e) {
      message = e.what();
    }
    std::filesystem::remove(path);
    return message;
  };
  EXPECT_NE(error_of("zone mass logP\n1 1 2\n2 0.5 3\n").find("no density column"),
            std::string::npos);
  EXPECT_NE(error_of("zone logRho logP\n1 1 2\n2 0.5 3\n").find("no radius column"),
            std::string::npos);
  EXPECT_NE(error_of("radius rho pressure\n1 1 2\n0.5 x 3\n").find("not numbers"),
            std::string::npos);
  EXPECT_NE(error_of("radius rho pressure\n1 -1 2\n0.5 1 3\n").find("not a positive number"),
            std::string::npos);
  EXPECT_NE(error_of("radius mass rho pressure\n1 0.5 1 2\n0.5 1 1 3\n").find("rise together"),
            std::string::npos);
  EXPECT_NE(error_of("1 1 1\n").find("fewer than two rows"), std::string::npos);
  // The gas must carry the profile's entropy.
  const auto ok = temporary("ok");
  { std::ofstream(ok) << "0.5 1 2\n1 1 1\n"; }
  std::string message;
  try {
    parse_scene(units_text + "hydro: {viscosity: monaghan}\nbodies:\n  - {layout: profile, file: " +
                    ok.string() + ", count: 100}\n",
                "poly.yaml");
  } catch (const InputError& e) {
    message = e.what();
  }
  std::filesystem::remove(ok);
  EXPECT_NE(message.find("profile needs hydro.model = sph and hydro.eos = adiabatic"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace tidesph::scene
