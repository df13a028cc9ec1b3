#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <functional>

#include "tidesph/sph/kernel.hpp"

namespace tidesph::sph {
namespace {

// Adaptive quadrature of f on [a, b] (b = inf for a semi-infinite range), to 1e-13 relative.
double integrate(const std::function<double(double)>& f, double a, double b) {
  gsl_set_error_handler_off();  // a tolerance not met shows in the result, not as abort()
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
  gsl_function F;
  F.function = [](double x, void* p) {
    return (*static_cast<const std::function<double(double)>*>(p))(x);
  };
  F.params = const_cast<std::function<double(double)>*>(&f);
  double result = 0, error = 0;
  if (std::isinf(b))
    gsl_integration_qagiu(&F, a, 0, 1e-13, 1000, w, &result, &error);
  else
    gsl_integration_qag(&F, a, b, 0, 1e-13, 1000, GSL_INTEG_GAUSS61, w, &result, &error);
  gsl_integration_workspace_free(w);
  return result;
}

TEST(GaussianKernel, IntegratesToOne) {
  // The quadrature's own error is ~1e-13, so 1e-11 leaves room and still catches a wrong
  // normalisation constant (pi^(3/2) against, say, pi^(1/2) or a missing h^3).
  for (double h : {0.05, 0.3, 1.0, 2.7}) {
    const double total = integrate(
        [h](double r) { return 4 * pi * r * r * gaussian_kernel(r * r, h); }, 0, INFINITY);
    EXPECT_NEAR(total, 1.0, 1e-11) << "h = " << h;
  }
}

TEST(GaussianKernel, GradientMatchesFiniteDifferences) {
  // Central differences with step d err by ~d^2 W''' / 6, about 1e-10 relative at d = 1e-5 h,
  // plus round-off of ~1e-16 / 1e-5: 1e-7 relative is a safe bound, and a sign error (the
  // thesis's 3.3.18 erratum) would be off by 2.
  const double h = 0.4;
  for (const Vec3& x : {Vec3(0.1, -0.2, 0.05), Vec3(0.5, 0.3, -0.4), Vec3(-0.9, 0.0, 0.2)}) {
    const Vec3 g = gaussian_kernel_gradient(x, h);
    const double d = 1e-5 * h;
    for (int k = 0; k < 3; ++k) {
      Vec3 up = x, down = x;
      up[k] += d;
      down[k] -= d;
      const double numeric =
          (gaussian_kernel(up.squaredNorm(), h) - gaussian_kernel(down.squaredNorm(), h)) / (2 * d);
      EXPECT_NEAR(g[k], numeric, 1e-7 * g.norm()) << "component " << k;
    }
  }
}

TEST(GaussianKernel, TruncatedMassFractionMatchesSpecTableAndQuadrature) {
  // docs/physics.md §2's table gives two significant digits: 4.6e-2, 4.4e-4, 5.2e-7, 8e-11.
  const std::pair<double, double> table[] = {{2, 4.6e-2}, {3, 4.4e-4}, {4, 5.2e-7}, {5, 8e-11}};
  for (auto [q, fraction] : table) {
    EXPECT_NEAR(truncated_mass_fraction(q), fraction, 0.03 * fraction) << "q = " << q;
    // And against the mass inside q h by quadrature, to the quadrature's accuracy.
    const double h = 0.7;
    const double inside =
        integrate([h](double r) { return 4 * pi * r * r * gaussian_kernel(r * r, h); }, 0, q * h);
    EXPECT_NEAR(truncated_mass_fraction(q), 1.0 - inside, 1e-12) << "q = " << q;
  }
}

TEST(GaussianKernel, SmoothingLengthFollowsDensityAndIsCapped) {
  // h = eta (m / rho)^(1/3), exact up to cbrt's rounding.
  EXPECT_NEAR(smoothing_length_from_density(8.0, 1.0, 1.0, 0.0, 10.0), 2.0, 1e-15);
  EXPECT_NEAR(smoothing_length_from_density(1.0, 27.0, 1.5, 0.0, 10.0), 0.5, 1e-15);
  EXPECT_EQ(smoothing_length_from_density(1.0, 1e-9, 1.0, 0.0, 3.0), 3.0);
  EXPECT_EQ(smoothing_length_from_density(1.0, 1e9, 1.0, 0.05, 3.0), 0.05);
}

}  // namespace
}  // namespace tidesph::sph
