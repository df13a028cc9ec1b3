#pragma once
// Everything a run carries from one step to the next: what a checkpoint holds, so a run
// restarted from it goes on as if it had never stopped.

#include <cstdint>
#include <limits>
#include <vector>

#include "tidesph/diagnostics/energy_guard.hpp"
#include "tidesph/integrate/step.hpp"

namespace tidesph::app {

// The step's state (integrate::StepState: the particles, the point mass, the clock, the
// absorption record) and what only the run loop reads.
struct RunState : integrate::StepState {
  // Read from a checkpoint: whether it held Particles/InternalEnergy (a run that evolves u
  // cannot go on from one that did not: its u would be zeros).
  bool internal_energy_stored = false;

  std::uint64_t initial_particle_count = 0;
  // The random generator (GSL mt19937 seeded by particles.seed): numbers drawn so far, which
  // with the seed is its whole state. Only the initial conditions draw (0 for given particles).
  std::uint64_t random_draws = 0;
  double initial_gas_mass = 0.0;  // sets the point mass's starting mass
  // Every code path the run has taken (CodePath::describe), in order, joined by " | ": one
  // entry while it stays bit-reproducible from its start. Empty from checkpoints before it.
  std::string code_paths;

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
