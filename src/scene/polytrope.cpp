#include "tidesph/scene/polytrope.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "tidesph/core/constants.hpp"

namespace tidesph::scene {

namespace {

// y = (theta, theta'); beyond the surface theta^n is taken as 0 (theta < 0 has no meaning, and
// the integration only steps a little past the zero to bracket it).
int lane_emden_rhs(double xi, const double y[], double dydxi[], void* params) {
  const double n = *static_cast<const double*>(params);
  const double source = y[0] > 0.0 ? std::pow(y[0], n) : 0.0;
  dydxi[0] = y[1];
  dydxi[1] = -source - 2.0 * y[1] / xi;
  return GSL_SUCCESS;
}

double hermite(double t, double h, double y0, double y1, double m0, double m1) {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * m0 + (-2 * t3 + 3 * t2) * y1 +
         (t3 - t2) * h * m1;
}

constexpr double table_spacing = 1.0 / 512.0;  // in xi; Hermite error ~ spacing^4 theta''''

}  // namespace

LaneEmden::LaneEmden(double n) : n_(n) {
  if (!(n >= 0.0 && n < 5.0))
    throw std::invalid_argument("the Lane-Emden index n = " + std::to_string(n) +
                                " has no finite radius (need 0 <= n < 5)");
  gsl_odeiv2_system system{lane_emden_rhs, nullptr, 2, &n_};
  std::unique_ptr<gsl_odeiv2_driver, decltype(&gsl_odeiv2_driver_free)> driver(
      gsl_odeiv2_driver_alloc_y_new(&system, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-13),
      &gsl_odeiv2_driver_free);
  // The series theta = 1 - xi^2/6 + n xi^4/120 starts the integration off the singular centre.
  double xi = 1e-4;
  double y[2] = {1.0 - xi * xi / 6.0 + n * xi * xi * xi * xi / 120.0,
                 -xi / 3.0 + n * xi * xi * xi / 30.0};
  table_.push_back({0.0, 1.0, 0.0});
  for (std::size_t k = 1;; ++k) {
    const double target = static_cast<double>(k) * table_spacing;
    if (gsl_odeiv2_driver_apply(driver.get(), &xi, target, y) != GSL_SUCCESS)
      throw std::runtime_error("the Lane-Emden integration failed at xi = " + std::to_string(xi));
    if (y[0] <= 0.0) {
      // Bracketed: the zero by bisection, each trial integrated afresh from the last node, so
      // that the source switched off past the zero (a jump for n = 0) spoils no trial.
      const Node a = table_.back();
      double lo = a.xi, hi = target;
      double at[2] = {a.theta, a.slope};
      for (int it = 0; it < 200 && hi - lo > 4e-16 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        double trial[2] = {a.theta, a.slope};
        double from = a.xi;
        gsl_odeiv2_driver_reset(driver.get());
        if (gsl_odeiv2_driver_apply(driver.get(), &from, mid, trial) != GSL_SUCCESS)
          throw std::runtime_error("the Lane-Emden integration failed near its surface");
        if (trial[0] > 0.0) {
          lo = mid;
          at[0] = trial[0];
          at[1] = trial[1];
        } else {
          hi = mid;
        }
      }
      xi1_ = lo;
      table_.push_back({xi1_, 0.0, at[1]});
      break;
    }
    table_.push_back({target, y[0], y[1]});
    if (k > 200000) throw std::runtime_error("the Lane-Emden solution has no zero below xi = 390");
  }
  omega_ = -xi1_ * xi1_ * table_.back().slope;
}

double LaneEmden::central_concentration() const { return xi1_ * xi1_ * xi1_ / (3.0 * omega_); }

template <class Value, class Slope>
double LaneEmden::interpolate(double xi, Value value, Slope slope) const {
  const std::size_t k = std::min(static_cast<std::size_t>(xi / table_spacing), table_.size() - 2);
  const Node& a = table_[k];
  const Node& b = table_[k + 1];
  const double h = b.xi - a.xi;
  return hermite((xi - a.xi) / h, h, value(a), value(b), slope(a), slope(b));
}

double LaneEmden::theta(double xi) const {
  if (xi >= xi1_) return 0.0;
  if (xi <= 0.0) return 1.0;
  const double value = interpolate(
      xi, [](const Node& p) { return p.theta; }, [](const Node& p) { return p.slope; });
  return std::max(0.0, value);
}

double LaneEmden::mass_fraction(double xi) const {
  if (xi >= xi1_) return 1.0;
  if (xi <= 0.0) return 0.0;
  // mu(xi) = -xi^2 theta', whose derivative is xi^2 theta^n (the Lane-Emden equation).
  const double mu = interpolate(
      xi, [](const Node& p) { return -p.xi * p.xi * p.slope; },
      [&](const Node& p) { return p.xi * p.xi * std::pow(std::max(p.theta, 0.0), n_); });
  return std::clamp(mu / omega_, 0.0, 1.0);
}

double LaneEmden::xi_at_mass_fraction(double f) const {
  if (f <= 0.0) return 0.0;
  if (f >= 1.0) return xi1_;
  double lo = 0.0, hi = xi1_;
  for (int it = 0; it < 100 && hi - lo > 1e-15 * xi1_; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mass_fraction(mid) < f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double Polytrope::density(const LaneEmden& solution, double r) const {
  return central_density * std::pow(solution.theta(r / length_scale), solution.index());
}

Polytrope polytrope_of_mass_and_radius(const LaneEmden& s, double G, double mass, double radius) {
  // R = alpha xi_1, M = 4 pi alpha^3 rho_c omega_n, alpha^2 = (n + 1) K rho_c^(1/n - 1) / (4 pi G).
  Polytrope p;
  p.mass = mass;
  p.radius = radius;
  p.length_scale = radius / s.surface();
  const double alpha = p.length_scale;
  p.central_density = mass / (4.0 * pi * alpha * alpha * alpha * s.mass_constant());
  const double n = s.index();
  p.pressure_constant = n == 0.0 ? 0.0  // incompressible: K has no meaning
                                 : 4.0 * pi * G * alpha * alpha *
                                       std::pow(p.central_density, 1.0 - 1.0 / n) / (n + 1.0);
  return p;
}

double polytrope_radius(const LaneEmden& s, double G, double mass, double pressure_constant) {
  const double n = s.index();
  // n = 1 / (gamma - 1) from gamma = 4/3 is 3 only to rounding
  if (std::abs(n - 3.0) < 1e-9 || n == 0.0)
    throw std::invalid_argument("an n = " + std::to_string(n) +
                                " polytrope's radius does not follow from its mass and K");
  // alpha^((3 - n)/n) = (n + 1) K / (4 pi G) (M / (4 pi omega_n))^((1 - n)/n)
  const double rhs = (n + 1.0) * pressure_constant / (4.0 * pi * G) *
                     std::pow(mass / (4.0 * pi * s.mass_constant()), (1.0 - n) / n);
  return std::pow(rhs, n / (3.0 - n)) * s.surface();
}

}  // namespace tidesph::scene
