#pragma once
// The time steppers: classic fourth-order Runge-Kutta for x'' = a(x, v) (docs/physics.md §5: the
// thesis's "Runge-Kutta"), and kick-drift-kick leapfrog.

#include "tidesph/integrate/forces.hpp"

namespace tidesph::integrate {

// Advances the local particles by dt. `first` holds the evaluation at the current state (k1),
// already made to choose dt; the three further evaluations use `scratch`. Particles stay on
// their rank during the step: migration happens between steps.
// A live point mass (physics.live_hole) is stepped alike, its state in `hole`.
void rk4_step(const domain::Communicator& comm, const Physics& physics, Particles& particles,
              external::PointMassState& hole, double dt, const Evaluation& first,
              Evaluation& scratch);

// Kick-drift-kick leapfrog (Verlet), split at the force evaluation so that a step costs one:
// the opening half kick and the drift, v += dt/2 a(x), x += dt v, here; the closing half kick
// v += dt/2 a(x_new) after the next step's first evaluation (close_leapfrog_step). The
// adiabatic EOS's u is kicked alike with du/dt. Between the two, the store holds the
// predicted v + dt/2 a_n and u + dt/2 (du/dt)_n (Springel 2005, section 3; Price et al. 2018,
// eq. 70), so that velocity- and u-dependent forces (pressure, viscosity, pair bounds) see
// full-step values: without the prediction, they lag half a step and the energy error is first
// order in dt (a Sedov blast gained 12 % of its energy). The half-step values are kept
// (Particles::half_step_velocity) and the closing kick starts from them, so with a fixed dt
// and position-only forces the scheme is the symplectic leapfrog, bit for bit.
// With physics.substeps_external (time.external_substep), the drift x += dt v_half becomes the
// particle's orbit in the point mass's pull alone over dt (follow_orbit), and the kicks carry the
// other forces only (the evaluations leave the pull out): the multiple-time-step split of
// r-RESPA (Tuckerman, Berne & Martyna 1992) and of Phantom's external forces (Price et al. 2018),
// symplectic with a position-only pull. half_step_velocity is then the velocity
// at the orbit's end, before the closing kick.
void open_leapfrog_step(Particles& particles, external::PointMassState& hole,
                        const Physics& physics, double dt, const Evaluation& first);
// With particles.carries_step_length (individual steps), each particle closes its own step.
void close_leapfrog_step(Particles& particles, external::PointMassState& hole,
                         const Physics& physics, double dt, const Evaluation& first);

// A particle's orbit in the point mass's pull alone over `duration`: kick-drift-kick substeps,
// as many as make each at most substep_factor * PointMass::orbit_time at the start (at most
// max_orbit_substeps). A velocity-dependent pull's closing kicks are solved implicitly (as
// Phantom's), so that each substep is time-symmetric. An absorbing hole's particle that is inside
// r < a, or gets there, stops there, to be absorbed at the step's end.
inline constexpr std::int64_t max_orbit_substeps = std::int64_t{1} << 20;
void follow_orbit(const external::PointMass& hole, double substep_factor, double duration, Vec3& x,
                  Vec3& v);

// Individual time steps (time.step_levels > 0), the block scheme of GADGET-2 (Springel 2005,
// section 3) and Phantom (Price et al. 2018, section 2.3.4) on the leapfrog above. From a state
// where every particle is synchronised (`first` evaluated there), one base step: each particle
// takes steps of base / 2^k, k its level, the shallowest whose step its bound allows: its own
// criteria (timestep::particle_step: the seed's dT1..dT4 and ext, per particle) and at most
// twice its last step (twice `previous_dt`, the run's last step, where the particles carry
// none; time.dt_initial when previous_dt is 0). The base is the largest bound, but at most
// 2^levels times the step rank 0 chose (`choice`: the smallest bound, with the growth cap), or
// what is left to end_time; no particle's step exceeds its own bound.
// Each particle is kicked, drifted and kicked as by the leapfrog above on its own step. Every
// particle drifts at every substep (x += dt v_half, or follow_orbit) and carries its predicted v
// and u (v_half + (t - t_mid) a) and density (rho_0 exp((rho-dot / rho) (t - t_0)), from its last
// evaluation; Springel 2005, section 3), which the active particles' forces read, and from which
// every evaluation takes h: where docs/physics.md §2 takes h from the density of the evaluation
// before, a particle's h here follows its density predicted to the evaluation's time (as
// GADGET-2's; step_levels = 0 keeps the seed's lag). Between substeps only the active particles are
// summed (evaluate_forces' `active`); after that an active particle closes its step, takes its new
// level (next_level: aligned, so that every step ends on the base's end) and opens the next. The
// base ends with every particle drifted and predicted, its closing kick pending
// (close_leapfrog_step after the caller's next evaluation, as above), and particles.work the
// interactions each particle took part in over the base (the decomposition's weight: the centre of
// a collapse does most of the work); particles stay on their rank throughout. Throws
// NumericalError, on every rank, when a particle's bound falls under dt_min, or its step would be
// below base / 2^40.
struct BlockStep {
  double base = 0.0;              // the base step taken
  double smallest = 0.0;          // the shortest particle step in it
  int deepest = 0;                // its level
  std::uint64_t evaluations = 0;  // evaluations inside the base (the next one not counted)
  std::uint64_t updates = 0;      // active particles summed over those, on every rank
};
BlockStep block_leapfrog_step(const domain::Communicator& comm, const Physics& physics,
                              Particles& particles, const external::PointMassState& hole,
                              const timestep::StepChoice& choice, int levels, double previous_dt,
                              double time, double end_time, double dt_min, const Evaluation& first,
                              Evaluation& scratch);

}  // namespace tidesph::integrate
