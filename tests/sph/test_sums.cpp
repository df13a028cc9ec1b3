#include <gtest/gtest.h>

#include <numeric>

#include "tidesph/sph/kernel.hpp"
#include "tidesph/sph/sums.hpp"

namespace tidesph::sph {
namespace {

// A cubic lattice of unit spacing and unit masses (density 1), 17^3 points, with a homologous
// velocity field v = -H x. Particle 0 sits at the centre.
struct Lattice {
  std::vector<ParticleId> id;
  std::vector<Vec3> x, v;
  std::vector<double> m, h;
  std::vector<std::uint32_t> order;
  SourceView view() const { return {id, x, v, m, h, order, 1}; }
};

Lattice lattice(double smoothing_length, double hubble) {
  Lattice l;
  const int half = 8;
  l.x.push_back(Vec3::Zero());
  for (int i = -half; i <= half; ++i)
    for (int j = -half; j <= half; ++j)
      for (int k = -half; k <= half; ++k)
        if (i || j || k) l.x.emplace_back(i, j, k);
  for (const Vec3& p : l.x) l.v.push_back(-hubble * p);
  l.id.resize(l.x.size());
  std::iota(l.id.begin(), l.id.end(), ParticleId{0});
  l.m.assign(l.x.size(), 1.0);
  l.h.assign(l.x.size(), smoothing_length);
  l.order.resize(l.x.size());
  std::iota(l.order.begin(), l.order.end(), std::uint32_t{0});
  return l;
}

TEST(SphSums, LatticeDensityRateAndGradientMatchTheContinuum) {
  // By Poisson summation a Gaussian of width h sampled on a unit lattice errs by
  // ~(pi h)^2 exp(-pi^2 h^2) relative in its second moment: 5e-9 at h = 1.5; the cut at q = 5
  // (inside the lattice's half-width 8) drops < 1e-8. So density 1, rho-dot = -rho div v = 3 H,
  // and grad rho = 0 (by symmetry, to round-off); 1e-7 catches a wrong sign or factor of the
  // gradient in the rate sum.
  const double H = 0.3;
  const Lattice l = lattice(1.5, H);
  double rho = 0, rate = 0, pairs = 0;
  Vec3 grad;
  sum_density(l.view(), 5.0, true, {{&rho, 1}, {&grad, 1}, {&rate, 1}, {&pairs, 1}});
  EXPECT_NEAR(rho, 1.0, 1e-7);
  EXPECT_NEAR(rate, 3.0 * H, 1e-7 * 3.0 * H);
  EXPECT_LT(grad.norm(), 1e-12);
  // Every lattice point within q h = 7.5 of the centre, the centre included.
  std::size_t inside = 0;
  for (const Vec3& p : l.x) inside += p.squaredNorm() < 7.5 * 7.5 ? 1 : 0;
  EXPECT_EQ(pairs, static_cast<double>(inside));
}

TEST(SphSums, DensityUsesTheSourcesSmoothingLength) {
  // rho_i = sum_j m_j W(x_ij, h_j) (thesis 3.3.13): with h_0 = 0.3, h_1 = 0.6 at distance 0.4,
  // particle 0's density is m W(0, 0.3) + m W(0.4, 0.6); with h_i in place of h_j it would be
  // m W(0, 0.3) + m W(0.4, 0.3), 40 % less.
  std::vector<ParticleId> id{0, 1};
  std::vector<Vec3> x{Vec3::Zero(), Vec3(0.4, 0, 0)}, v{Vec3::Zero(), Vec3::Zero()};
  std::vector<double> m{2.0, 2.0}, h{0.3, 0.6};
  std::vector<std::uint32_t> order{0, 1};
  const SourceView view{id, x, v, m, h, order, 2};
  std::vector<double> rho(2), rate(2), pairs(2);
  std::vector<Vec3> grad(2);
  sum_density(view, 4.0, true, {rho, grad, rate, pairs});
  EXPECT_NEAR(rho[0], 2.0 * (gaussian_kernel(0, 0.3) + gaussian_kernel(0.16, 0.6)), 1e-13);
  EXPECT_NEAR(rho[1], 2.0 * (gaussian_kernel(0, 0.6) + gaussian_kernel(0.16, 0.3)), 1e-13);
  // grad rho_0 = m grad_0 W(x_01, h_1) points towards particle 1 (+x).
  EXPECT_NEAR(grad[0].x(), 2.0 * gaussian_kernel_gradient(Vec3(-0.4, 0, 0), 0.6).x(), 1e-12);
  EXPECT_GT(grad[0].x(), 0.0);
}

TEST(SphSums, SeedViscosityOfAnApproachingPair) {
  // Two particles on the x axis closing at 2u; the target is particle 0. With softening s:
  // q = [((x_ji . v_ji) / (r^2 + s^2 h^2))^2 - rhodot/(3 rho)] exp(-r^2/h^2), a_0 = -x_ji q.
  const double r = 0.3, u = 0.5, h = 0.4, s = 0.1, rho = 2.0, rhodot = 0.6;
  std::vector<ParticleId> id{0, 1};
  std::vector<Vec3> x{Vec3::Zero(), Vec3(r, 0, 0)}, v{Vec3(u, 0, 0), Vec3(-u, 0, 0)};
  std::vector<double> m{1, 1}, hh{h, h};
  std::vector<std::uint32_t> order{0, 1};
  const SourceView view{id, x, v, m, hh, order, 1};
  std::vector<Vec3> acc{Vec3::Zero()};
  double pairs = 0;
  std::vector<double> density{rho}, rate{rhodot};
  add_seed_viscosity(view, density, rate, 4.0, s, acc, {&pairs, 1});
  const double approach = -2.0 * u * r / (r * r + s * s * h * h);
  const double q = (approach * approach - rhodot / (3 * rho)) * std::exp(-r * r / (h * h));
  EXPECT_NEAR(acc[0].x(), -r * q, 1e-14);
  EXPECT_LT(acc[0].x(), 0.0);  // pushed away from the particle it approaches
  EXPECT_EQ(acc[0].y(), 0.0);
  // Receding, the same pair feels nothing.
  v = {Vec3(-u, 0, 0), Vec3(u, 0, 0)};
  const SourceView receding{id, x, v, m, hh, order, 1};
  acc = {Vec3::Zero()};
  add_seed_viscosity(receding, density, rate, 4.0, s, acc, {&pairs, 1});
  EXPECT_EQ(acc[0].norm(), 0.0);
}

TEST(SphSums, PairBoundsUseFlooredSeparationsOfNeighbours) {
  // Particles 0 and 1 are 0.01 apart (under the floor 0.1 h = 0.05), closing at 1; particle 2
  // is beyond q_max h of both.
  std::vector<ParticleId> id{0, 1, 2};
  std::vector<Vec3> x{Vec3::Zero(), Vec3(0.01, 0, 0), Vec3(10, 0, 0)};
  std::vector<Vec3> v{Vec3(0.5, 0, 0), Vec3(-0.5, 0, 0), Vec3::Zero()};
  std::vector<double> m{1, 1, 1}, h{0.5, 0.5, 0.5};
  std::vector<std::uint32_t> order{0, 1, 2};
  const SourceView view{id, x, v, m, h, order, 1};
  double approach = 0, separation = 0;
  pair_step_bounds(view, 4.0, 0.1, {{&approach, 1}, {&separation, 1}});
  EXPECT_DOUBLE_EQ(separation, 0.05);
  EXPECT_DOUBLE_EQ(approach, 0.05);
  pair_step_bounds(view, 4.0, 0.0, {{&approach, 1}, {&separation, 1}});  // the seed's form
  EXPECT_DOUBLE_EQ(separation, 0.01);
}

}  // namespace
}  // namespace tidesph::sph
