#pragma once
// The time steppers: classic fourth-order Runge-Kutta for x'' = a(x, v) (SPEC 5: the thesis's
// "Runge-Kutta"), and kick-drift-kick leapfrog.

#include "tidesph/integrate/forces.hpp"

namespace tidesph::integrate {

// Advances the local particles by dt. `first` holds the evaluation at the current state (k1),
// already made to choose dt; the three further evaluations use `scratch`. Particles stay on
// their rank during the step: migration happens between steps.
void rk4_step(const domain::Communicator& comm, const Physics& physics, Particles& particles,
              double dt, const Evaluation& first, Evaluation& scratch);

// Kick-drift-kick leapfrog (Verlet), split at the force evaluation so that a step costs one:
// the opening half kick and the drift, v += dt/2 a(x), x += dt v, here; the closing half kick
// v += dt/2 a(x_new) after the next step's first evaluation (close_leapfrog_step). Between the
// two the velocities are the half-step ones, and velocity-dependent forces (the viscosity, the
// pair bounds) see those. With a fixed dt and position-only forces this is symplectic.
void open_leapfrog_step(Particles& particles, double dt, const Evaluation& first);
void close_leapfrog_step(Particles& particles, double dt, const Evaluation& first);

}  // namespace tidesph::integrate
