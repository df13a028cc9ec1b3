#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include "tidesph/gravity/softened_pair.hpp"
#include "tidesph/sph/kernel.hpp"

namespace tidesph::gravity {
namespace {

// Mass of a Gaussian cloud (m, h) inside radius r, by quadrature of its density m W(s, h).
double enclosed_mass(double m, double h, double r) {
  struct Params {
    double h;
  } params{h};
  gsl_set_error_handler_off();  // a tolerance not met shows in the result, not as abort()
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
  gsl_function F;
  F.function = [](double s, void* p) {
    const double hh = static_cast<Params*>(p)->h;
    return 4 * pi * s * s * sph::gaussian_kernel(s * s, hh);
  };
  F.params = &params;
  double result = 0, error = 0;
  gsl_integration_qag(&F, 0, r, 0, 1e-12, 1000, GSL_INTEG_GAUSS61, w, &result, &error);
  gsl_integration_workspace_free(w);
  return m * result;
}

TEST(SoftenedGravity, PullEqualsEnclosedMassOfGaussianCloud) {
  // Gauss's law: a spherical cloud pulls with G M(<r) / r^2 toward its centre. The quadrature is
  // good to ~1e-12; 1e-10 relative covers the series branch (u < 0.1, < 1e-13) and the erf
  // branch, while a wrong bracket (a missing factor 2/sqrt(pi), u for u^2) errs by > 1e-2.
  const double G = seed_gravitational_constant, m = 0.7, h = 0.3;
  for (double u : {1e-3, 0.01, 0.05, 0.0999, 0.1001, 0.5, 1.0, 2.0, 4.0, 6.4, 6.6, 9.0}) {
    const double r = u * h;
    const Vec3 x(r * 0.6, -r * 0.8, 0.0);
    const Vec3 a = softened_acceleration(x, m, h, G);
    const double expected = G * enclosed_mass(m, h, r) / (r * r);
    EXPECT_NEAR(a.norm(), expected, 1e-10 * expected) << "u = " << u;
    EXPECT_NEAR(a.normalized().dot(x.normalized()), -1.0, 1e-14) << "attracts, u = " << u;
  }
}

TEST(SoftenedGravity, NewtonianFarAwayAndLinearAtTheCentre) {
  const double G = 2.5, m = 1.3, h = 0.2;
  // Beyond u = 6.5 the Gaussian's mass outside r is < 1e-17: exactly Newtonian in doubles.
  const Vec3 far(3.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(softened_acceleration(far, m, h, G).x(), -G * m / 9.0);
  // At the centre the pull vanishes exactly (docs/physics.md §3: handle x_ij = 0), and near it it
  // grows linearly as -G m (4 / (3 sqrt(pi))) x / h^3, with a relative correction -(3/5) u^2
  // = 1.5e-11 at u = 5e-6.
  EXPECT_EQ(softened_acceleration(Vec3::Zero(), m, h, G).norm(), 0.0);
  const Vec3 near(1e-6, 0.0, 0.0);
  const double linear = -G * m * 4.0 / (3.0 * sqrt_pi) * 1e-6 / (h * h * h);
  EXPECT_NEAR(softened_acceleration(near, m, h, G).x(), linear, 1e-10 * std::abs(linear));
}

TEST(SoftenedGravity, PotentialIsTheForcesIntegral) {
  // -d(phi)/dr = |a| by central differences (step 1e-6 r: error ~1e-12, round-off ~1e-10).
  const double G = 1.0, m = 1.0, h = 0.5;
  for (double r : {0.02, 0.3, 1.0, 2.9, 3.5}) {
    const double d = 1e-6 * r;
    const double slope =
        (softened_potential(r + d, m, h, G) - softened_potential(r - d, m, h, G)) / (2 * d);
    const double pull = softened_acceleration(Vec3(r, 0, 0), m, h, G).norm();
    EXPECT_NEAR(slope, pull, 1e-7 * pull) << "r = " << r;
  }
  EXPECT_NEAR(softened_potential(0.0, m, h, G), -2.0 / (sqrt_pi * h), 1e-15);
}

}  // namespace
}  // namespace tidesph::gravity
