#pragma once
// Everything a run carries from one step to the next: what a checkpoint holds, so a run
// restarted from it goes on as if it had never stopped.

#include <cstdint>
#include <limits>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/diagnostics/energy_guard.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/io/timeseries.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::app {

struct RunState {
  Particles particles;  // this rank's local particles (no ghosts between steps)
  domain::Decomposition decomposition;
  bool decomposition_valid = false;  // false: rebuild it from the particles (new rank count)

  double time = 0.0;
  std::uint64_t step = 0;
  timestep::StepChoice last_step;  // its dt is the growth cap's previous dt
  double smallest_dt = std::numeric_limits<double>::infinity();
  std::uint64_t evaluations = 0;
  // Leapfrog: the last step's closing kick (by last_step.dt / 2, with the forces at the new
  // positions) is still to come; the particles hold the predicted v and u and the half-step ones.
  bool half_kick_pending = false;
  // Read from a checkpoint: whether it held Particles/InternalEnergy (a run that evolves u
  // cannot go on from one that did not: its u would be zeros).
  bool internal_energy_stored = false;

  std::uint64_t initial_particle_count = 0;
  // The random generator (GSL mt19937 seeded by particles.seed): numbers drawn so far, which
  // with the seed is its whole state. Only the initial conditions draw (0 for given particles).
  std::uint64_t random_draws = 0;
  double initial_gas_mass = 0.0;  // sets the point mass's starting mass
  io::AccretionTotals accretion;  // mass_bh is the point mass's current mass
  // A live point mass's position and velocity (and, between leapfrog's kicks, its half-step
  // velocity); a fixed one stays at the origin.
  Vec3 hole_position = Vec3::Zero();
  Vec3 hole_velocity = Vec3::Zero();
  Vec3 hole_half_step_velocity = Vec3::Zero();
  std::vector<io::AccretionEvent> absorbed;  // every absorption so far, on every rank

  // Output schedule: written "at the first step end at or after" slot * every.
  std::uint64_t snapshots_written = 0;  // also the next snapshot's number
  std::uint64_t next_snapshot_slot = 1;
  std::uint64_t next_checkpoint_slot = 1;
  // The intervals the slots count in: a restart that changes one (--set) starts counting anew.
  double snapshot_every = 0.0;
  double checkpoint_every = 0.0;
  // time.energy_guard's memory of the states before this one (the lowest E and its scale).
  diagnostics::EnergyGuardMemory energy_guard;
};

}  // namespace tidesph::app
