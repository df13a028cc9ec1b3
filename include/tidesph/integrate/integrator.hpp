#pragma once
// The integrators as values of one type: the run loop asks the scene's integrator for a step
// and never branches on which it is.

#include <cstdint>
#include <variant>

#include "tidesph/integrate/steppers.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::integrate {

// The seed's classic Runge-Kutta: four evaluations a step (rk4_step).
struct RungeKutta4 {};
// Kick-drift-kick on one global step (open_leapfrog_step, close_leapfrog_step).
struct Leapfrog {};
// Individual time steps on the leapfrog: one base step of up to 2^levels times the chosen step
// (block_leapfrog_step).
struct BlockLeapfrog {
  int levels = 1;
  double dt_min = 0.0;
};
using Integrator = std::variant<RungeKutta4, Leapfrog, BlockLeapfrog>;

// What a step is asked to do: the step the criteria chose (or time.dt_fixed), the run's last
// step, where it starts and must stop, and the particles on every rank.
struct StepRequest {
  timestep::StepChoice choice;
  double previous_dt = 0.0;
  double time = 0.0;
  double end_time = 0.0;
  std::uint64_t particles = 0;
};

// What it did.
struct StepTaken {
  double dt = 0.0;            // its length (a block step's base)
  double smallest = 0.0;      // the shortest particle step in it
  bool lands_on_end = false;  // a block base that ends at end_time without the choice saying so
  bool smallest_is_a_step =
      true;  // false for a landing base's own sliver (no step of the criteria)
  bool closing_kick_pending =
      false;                      // the leapfrogs: close_leapfrog_step after the next evaluation
  std::uint64_t evaluations = 0;  // beyond `first`
  std::uint64_t updates = 0;      // particle updates of those evaluations, on every rank
};

// Advances the local particles (and a live point mass) by one step of `integrator` from the
// state `first` was evaluated at. Particles stay on their rank: migration follows the step.
StepTaken take_step(const Integrator& integrator, const domain::Communicator& comm,
                    const Physics& physics, Particles& particles, external::PointMassState& hole,
                    const StepRequest& request, const Evaluation& first, Evaluation& scratch);

}  // namespace tidesph::integrate
