#pragma once
// Classic fourth-order Runge-Kutta for x'' = a(x, v) (SPEC 5: the thesis's "Runge-Kutta").

#include "tidesph/integrate/forces.hpp"

namespace tidesph::integrate {

// Advances the local particles by dt. `first` holds the evaluation at the current state (k1),
// already made to choose dt; the three further evaluations use `scratch`. Particles stay on
// their rank during the step: migration happens between steps.
void rk4_step(const domain::Communicator& comm, const Physics& physics, Particles& particles,
              double dt, const Evaluation& first, Evaluation& scratch);

}  // namespace tidesph::integrate
