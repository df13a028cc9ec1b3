#pragma once
// Figures of a run's time series that the physics tests assert on.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tidesph/app/simulation.hpp"

namespace tidesph::testing {

// Largest |P| over the run, relative to the momentum scale sqrt(2 M E_kin) >= sum m |v| / sqrt(N).
inline double largest_relative_momentum(const app::RunResult& r) {
  double worst = 0;
  for (const auto& row : r.history) {
    if (row.totals.e_kin == 0) continue;
    worst = std::max(
        worst, row.totals.momentum.norm() / std::sqrt(2 * row.totals.mass_gas * row.totals.e_kin));
  }
  return worst;
}

// Largest |L_z - L_z(0)| / |L_z(0)| over the run.
inline double largest_lz_change(const app::RunResult& r) {
  const double lz0 = r.history.front().totals.lz;
  double worst = 0;
  for (const auto& row : r.history)
    worst = std::max(worst, std::abs(row.totals.lz - lz0) / std::abs(lz0));
  return worst;
}

// Largest |E_tot - E_tot(0)| / |E_tot(0)| over the run.
inline double largest_energy_change(const app::RunResult& r) {
  const double e0 = r.history.front().totals.e_tot();
  double worst = 0;
  for (const auto& row : r.history)
    worst = std::max(worst, std::abs(row.totals.e_tot() - e0) / std::abs(e0));
  return worst;
}

// The largest |x - x'| and |v - v'| between the particles `many` holds on this rank and the
// same particles (by id) in `one`, a run that holds them all, over every rank of `world`;
// infinity where `one` lacks one of them.
inline double largest_difference_by_id(const app::RunResult& many, const app::RunResult& one,
                                       const domain::Communicator& world) {
  double worst = 0;
  const auto& ids = one.particles.id;
  for (std::size_t i = 0; i < many.particles.n_local; ++i) {
    const auto it = std::lower_bound(ids.begin(), ids.end(), many.particles.id[i]);
    if (it == ids.end() || *it != many.particles.id[i]) {
      worst = std::numeric_limits<double>::infinity();
      continue;
    }
    const auto j = static_cast<std::size_t>(it - ids.begin());
    worst = std::max({worst, (many.particles.position[i] - one.particles.position[j]).norm(),
                      (many.particles.velocity[i] - one.particles.velocity[j]).norm()});
  }
  return world.max(worst);
}

}  // namespace tidesph::testing
