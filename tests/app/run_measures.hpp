#pragma once
// Figures of a run's time series that the physics tests assert on.
#include <algorithm>
#include <cmath>

#include "tidesph/app/simulation.hpp"

namespace tidesph::testing {

// Largest |P| over the run, relative to the momentum scale sqrt(2 M E_kin) >= sum m |v| / sqrt(N).
inline double largest_relative_momentum(const app::RunResult& r) {
  double worst = 0;
  for (const auto& row : r.history) {
    if (row.totals.e_kin == 0) continue;
    worst = std::max(worst, row.totals.momentum.norm() / std::sqrt(2 * row.totals.mass_gas * row.totals.e_kin));
  }
  return worst;
}

// Largest |L_z - L_z(0)| / |L_z(0)| over the run.
inline double largest_lz_change(const app::RunResult& r) {
  const double lz0 = r.history.front().totals.lz;
  double worst = 0;
  for (const auto& row : r.history) worst = std::max(worst, std::abs(row.totals.lz - lz0) / std::abs(lz0));
  return worst;
}

// Largest |E_tot - E_tot(0)| / |E_tot(0)| over the run.
inline double largest_energy_change(const app::RunResult& r) {
  const double e0 = r.history.front().totals.e_tot();
  double worst = 0;
  for (const auto& row : r.history) worst = std::max(worst, std::abs(row.totals.e_tot() - e0) / std::abs(e0));
  return worst;
}

}  // namespace tidesph::testing
