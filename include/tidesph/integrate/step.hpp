#pragma once
// One step of a run, from a state whose first evaluation is done to the next state, evaluated
// likewise: integrate::step() reads as its phases, each with the exchanges it makes. The run
// loop (app/simulation.cpp) keeps only the scheduling around it: outputs, checkpoints, signals,
// the energy guard and failure recovery.

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/external/point_mass.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/integrate/integrator.hpp"
#include "tidesph/io/timeseries.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::integrate {

// What a step changes: the bodies, where they live, the clock and the counts. (app::RunState
// adds what only the run loop reads: the output schedule, the energy guard's memory.)
struct StepState {
  Particles particles;  // this rank's local particles (no ghosts between steps)
  domain::Decomposition decomposition;
  bool decomposition_valid = false;  // false: rebuild it from the particles (new rank count)
  // The point mass's mass, and a live one's position and velocity (and, between leapfrog's
  // kicks, its half-step velocity); a fixed one stays where the scene put it.
  external::PointMassState hole;

  double time = 0.0;
  std::uint64_t step = 0;
  timestep::StepChoice last_step;  // its dt is the growth cap's previous dt
  double smallest_dt = std::numeric_limits<double>::infinity();
  std::uint64_t evaluations = 0;
  // Leapfrog: the last step's closing kick (by last_step.dt / 2, with the forces at the new
  // positions) is still to come; the particles hold the predicted v and u and the half-step ones.
  bool half_kick_pending = false;

  io::AccretionTotals accretion;             // its mass_bh is hole.mass, as the rows report it
  std::vector<io::AccretionEvent> absorbed;  // every absorption so far, on every rank
};

// The scene's limits on a step.
struct StepLimits {
  double end_time = 0.0;
  double dt_fixed = 0.0;  // > 0: every step this long (time.dt_fixed)
  double dt_min = 0.0;    // a chosen step below it is a numerical failure
  double rebalance_threshold = 0.0;
};

// A state seen: its diagnostics row, its particles' u (for the snapshot), the particles on
// every rank after absorption, and the absorption events it added to StepState::absorbed.
struct Observation {
  io::TimeseriesRow row;
  std::vector<double> specific_energy;
  std::uint64_t particles = 0;
  std::size_t new_events = 0;  // the last new_events of StepState::absorbed
  StepTaken taken;             // by step(): the step that led here
  bool observed = true;        // false: step() stopped at the state unobserved (see arrived)
};

// The state's first evaluation (with potentials and step bounds: first), the closing kick a
// leapfrog step left pending, absorption by the point mass, and the totals.
Observation observe(const domain::Communicator& comm, const Physics& physics, StepState& state,
                    Evaluation& first);

// One step from `state`, observed as `now` with its first evaluation in `first`, to the next
// state, observed (the same `first` then holds the new state's evaluation). `arrived` is the run
// loop's turn once the step and the migration are done, before the new state's first
// evaluation: it keeps its copy of the state there (the one a checkpoint or a failure falls back
// to), and returns false to stop the run at that state, which is then left unobserved.
Observation step(const domain::Communicator& comm, const Physics& physics,
                 const Integrator& integrator, const StepLimits& limits, StepState& state,
                 const Observation& now, Evaluation& first, Evaluation& scratch,
                 const std::function<bool()>& arrived);

// The specific internal energy of every local particle (empty without pressure).
std::vector<double> specific_internal_energies(const Physics& physics, const Particles& particles);

// A live point mass's kinetic energy, momentum and L_z added to the gas's (its interaction energy
// with the gas is already e_ext), so that the totals are the whole system's.
diagnostics::Totals with_hole(diagnostics::Totals t, const Physics& physics,
                              const external::PointMassState& hole);

}  // namespace tidesph::integrate
