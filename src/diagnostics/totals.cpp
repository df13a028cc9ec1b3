#include "tidesph/diagnostics/totals.hpp"

#include <bit>
#include <cmath>
#include <vector>

namespace tidesph::diagnostics {

double radius_enclosing(const domain::Communicator& comm, std::span<const Vec3> positions,
                        const Vec3& center, double fraction) {
  std::vector<double> d2(positions.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    d2[i] = (positions[i] - center).squaredNorm();
    largest = std::max(largest, d2[i]);
  }
  const std::uint64_t n = comm.sum(static_cast<std::uint64_t>(positions.size()));
  if (n == 0) return 0.0;
  largest = comm.max(largest);
  const auto wanted = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(n)));
  // Non-negative doubles order as their bit patterns do.
  std::uint64_t lo = 0;
  std::uint64_t hi = std::bit_cast<std::uint64_t>(largest);
  while (lo < hi) {  // the same bounds on every rank, so the same number of collectives
    const std::uint64_t mid = lo + (hi - lo) / 2;
    const double value = std::bit_cast<double>(mid);
    std::uint64_t inside = 0;
    for (double v : d2) inside += v <= value ? 1 : 0;
    if (comm.sum(inside) >= wanted)
      hi = mid;
    else
      lo = mid + 1;
  }
  return std::sqrt(std::bit_cast<double>(lo));
}

Totals measure_totals(const domain::Communicator& comm, const Particles& p,
                      std::span<const double> specific_internal_energy,
                      std::span<const double> potential, std::span<const double> external_potential,
                      std::span<const double> angular_momentum_factor) {
  // mass, m x (3), e_kin, e_int, e_grav, p (3), e_ext, lz
  std::vector<double> sums(12, 0.0);
  for (std::size_t i = 0; i < p.n_local; ++i) {
    const double m = p.mass[i];
    sums[0] += m;
    for (int d = 0; d < 3; ++d) sums[1 + d] += m * p.position[i][d];
    sums[4] += 0.5 * m * p.velocity[i].squaredNorm();
    if (!specific_internal_energy.empty()) sums[5] += m * specific_internal_energy[i];
    if (!potential.empty()) sums[6] += 0.5 * m * potential[i];
    for (int d = 0; d < 3; ++d) sums[7 + d] += m * p.velocity[i][d];
    if (!external_potential.empty()) sums[10] += m * external_potential[i];
    const double k = angular_momentum_factor.empty() ? 1.0 : angular_momentum_factor[i];
    sums[11] +=
        m * k * (p.position[i].x() * p.velocity[i].y() - p.position[i].y() * p.velocity[i].x());
  }
  comm.sum(sums);
  Totals t;
  t.n_gas = comm.sum(static_cast<std::uint64_t>(p.n_local));
  t.mass_gas = sums[0];
  if (t.mass_gas > 0.0) t.center_of_mass = Vec3(sums[1], sums[2], sums[3]) / t.mass_gas;
  t.e_kin = sums[4];
  t.e_int = sums[5];
  t.e_grav = sums[6];
  t.momentum = Vec3(sums[7], sums[8], sums[9]);
  t.e_ext = sums[10];
  t.lz = sums[11];
  t.r80 = radius_enclosing(comm, std::span<const Vec3>(p.position.data(), p.n_local),
                           t.center_of_mass, 0.8);
  return t;
}

}  // namespace tidesph::diagnostics
