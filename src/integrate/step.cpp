#include "tidesph/integrate/step.hpp"

#include <algorithm>
#include <sstream>
#include <string>

#include "tidesph/core/errors.hpp"
#include "tidesph/domain/exchange.hpp"

namespace tidesph::integrate {

namespace {

// Rank 0 takes every rank's candidates (a gather), their minimum and the growth cap, and
// decides; the others follow (a broadcast). time.dt_fixed needs neither.
timestep::StepChoice choose_step(const domain::Communicator& comm, const Physics& physics,
                                 const StepLimits& limits, const StepState& state,
                                 const Evaluation& first) {
  timestep::StepChoice choice;
  if (limits.dt_fixed > 0.0) {
    choice = timestep::fixed_step(limits.dt_fixed, state.time, limits.end_time);
  } else {
    // After an evaluation the store holds local particles only.
    const timestep::Candidates mine = timestep::local_candidates(
        step_fields(state.particles, first), physics.step, physics.gravitational_constant);
    const std::vector<timestep::Candidates> all = comm.gather_to_root(mine);
    if (comm.is_root()) {
      timestep::Candidates global;
      for (const auto& c : all) global = timestep::combine(global, c);
      choice = timestep::choose_step(global, physics.step, state.last_step.proposed, state.time,
                                     limits.end_time);
    }
    comm.broadcast_record(choice);
  }
  if (choice.dt < limits.dt_min && choice.limiter != timestep::Limiter::end) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "time step " << choice.dt << " fell under time.dt_min = " << limits.dt_min << ", set by "
        << timestep::limiter_name(choice.limiter);
    if (choice.particle != timestep::no_particle) msg << " at particle " << choice.particle;
    throw NumericalError(msg.str());
  }
  return choice;
}

// The clock and the counts after the integrator's step.
void record_step(StepState& state, timestep::StepChoice choice, const StepTaken& taken,
                 double end_time) {
  state.half_kick_pending = taken.closing_kick_pending;
  choice.dt = taken.dt;
  if (taken.lands_on_end) choice.limiter = timestep::Limiter::end;
  if (choice.limiter != timestep::Limiter::end || (taken.lands_on_end && taken.smallest_is_a_step))
    state.smallest_dt = std::min(state.smallest_dt, taken.smallest);
  state.time = choice.limiter == timestep::Limiter::end ? end_time : state.time + choice.dt;
  ++state.step;
  state.last_step = choice;
  state.evaluations += taken.evaluations;
}

// Each particle to its domain's owner (exchange_rows), and new domains when the load (an
// allreduce of the work) is out of balance by more than `threshold`.
void rebalance_and_migrate(const domain::Communicator& comm, double threshold,
                           domain::Decomposition& decomposition, Particles& particles) {
  if (comm.size() == 1) return;
  domain::migrate_particles(comm, decomposition, particles);
  if (domain::load_imbalance(comm, particles.work) > threshold) {
    decomposition = domain::build_decomposition(
        comm, std::span<const Vec3>(particles.position.data(), particles.n_local), particles.work);
    domain::migrate_particles(comm, decomposition, particles);
  }
}

// Removes the particles inside the point mass's Schwarzschild radius (docs/physics.md §7) on
// whichever rank owns them (their count an allreduce, their events an allgather, in id order), adds
// their mass (and a live hole, their momentum) to the point mass, and re-evaluates the forces
// without them. The whole change of e_tot and lz that the event causes goes into the accretion
// totals, so that e_tot + e_absorbed is the conserved figure. Returns the number absorbed on all
// ranks.
std::uint64_t absorb_particles(const domain::Communicator& comm, const Physics& physics,
                               StepState& state, Evaluation& first) {
  Particles& particles = state.particles;
  const external::PointMass hole{physics.black_hole, state.hole};
  std::vector<bool> keep(particles.n_local, true);
  std::vector<io::AccretionEvent> mine;
  const std::vector<double> u = specific_internal_energies(physics, particles);
  Vec3 taken_momentum = Vec3::Zero();
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const Vec3& x = particles.position[i];
    if (!(hole.distance(x) < physics.black_hole.schwarzschild_radius)) continue;
    taken_momentum += particles.mass[i] * particles.velocity[i];
    keep[i] = false;
    const double m = particles.mass[i];
    io::AccretionEvent e{};
    e.id = particles.id[i];
    e.time = state.time;
    e.mass = m;
    e.energy = 0.5 * m * particles.velocity[i].squaredNorm() + (u.empty() ? 0.0 : m * u[i]) +
               (first.potential.empty() ? 0.0 : m * first.potential[i]) +
               m * first.external_potential[i];
    e.lz = m * (first.angular_momentum_factor.empty() ? 1.0 : first.angular_momentum_factor[i]) *
           (x.x() * particles.velocity[i].y() - x.y() * particles.velocity[i].x());
    for (int d = 0; d < 3; ++d) e.position[d] = x[d];
    e.rank = comm.rank();
    mine.push_back(e);
  }
  const std::uint64_t count = comm.sum(static_cast<std::uint64_t>(mine.size()));
  if (count == 0) return 0;

  const diagnostics::Totals before = with_hole(
      diagnostics::measure_totals(comm, particles, u, first.potential, first.external_potential,
                                  first.angular_momentum_factor),
      physics, state.hole);
  std::vector<io::AccretionEvent> events = comm.allgather(mine);
  std::sort(events.begin(), events.end(),
            [](const io::AccretionEvent& a, const io::AccretionEvent& b) { return a.id < b.id; });
  double absorbed_mass = 0.0;
  for (const auto& e : events) {
    absorbed_mass += e.mass;
    state.absorbed.push_back(e);
  }
  particles.keep_local(keep);
  external::PointMassState& moving = state.hole;
  if (physics.live_hole) {  // the hole takes the particles' momentum with their mass
    double p[3] = {taken_momentum.x(), taken_momentum.y(), taken_momentum.z()};
    comm.sum(std::span<double>(p, 3));
    const Vec3 taken(p[0], p[1], p[2]);
    moving.velocity = (moving.mass * moving.velocity + taken) / (moving.mass + absorbed_mass);
    moving.half_step_velocity =
        (moving.mass * moving.half_step_velocity + taken) / (moving.mass + absorbed_mass);
  }
  moving.mass += absorbed_mass;
  evaluate_forces(comm, physics, particles, state.hole, Extras::step_bounds_and_potential, first,
                  SmoothingLengths::keep);
  const diagnostics::Totals after =
      with_hole(diagnostics::measure_totals(
                    comm, particles, specific_internal_energies(physics, particles),
                    first.potential, first.external_potential, first.angular_momentum_factor),
                physics, state.hole);
  state.accretion.mass_bh = moving.mass;
  state.accretion.n_accreted += count;
  state.accretion.e_absorbed += before.e_tot() - after.e_tot();
  state.accretion.lz_absorbed += before.lz - after.lz;
  return count;
}

}  // namespace

std::vector<double> specific_internal_energies(const Physics& physics, const Particles& particles) {
  if (!physics.has_pressure()) return {};
  if (physics.evolves_internal_energy())
    return std::vector<double>(
        particles.internal_energy.begin(),
        particles.internal_energy.begin() + static_cast<std::ptrdiff_t>(particles.n_local));
  std::vector<double> u(particles.n_local);
  for (std::size_t i = 0; i < particles.n_local; ++i)
    u[i] = physics.eos.specific_internal_energy(particles.density[i]);
  return u;
}

diagnostics::Totals with_hole(diagnostics::Totals t, const Physics& physics,
                              const external::PointMassState& hole) {
  if (!physics.live_hole) return t;
  t.e_kin += 0.5 * hole.mass * hole.velocity.squaredNorm();
  t.momentum += hole.mass * hole.velocity;
  t.lz +=
      hole.mass * (hole.position.x() * hole.velocity.y() - hole.position.y() * hole.velocity.x());
  return t;
}

Observation observe(const domain::Communicator& comm, const Physics& physics, StepState& state,
                    Evaluation& first) {
  Particles& particles = state.particles;
  // The first evaluation: the ghosts, the SPH passes, self-gravity (evaluate_forces names them).
  evaluate_forces(comm, physics, particles, state.hole, Extras::step_bounds_and_potential, first);
  ++state.evaluations;
  if (state.half_kick_pending) {  // leapfrog: the last step's closing kick, at these forces
    close_leapfrog_step(particles, state.hole, physics, state.last_step.dt, first);
    state.half_kick_pending = false;
    // A velocity-dependent pull's energy terms, at the kicked velocities.
    if (physics.black_hole.velocity_dependent())
      external_energies(physics, particles, state.hole, first);
  }
  Observation seen;
  const std::size_t events_before = state.absorbed.size();
  if (physics.absorb && absorb_particles(comm, physics, state, first) > 0) ++state.evaluations;
  seen.new_events = state.absorbed.size() - events_before;
  // The diagnostics: the totals' reductions.
  seen.specific_energy = specific_internal_energies(physics, particles);
  io::TimeseriesRow& row = seen.row;
  row.step = state.step;
  row.time = state.time;
  row.step_choice = state.last_step;
  row.totals = with_hole(
      diagnostics::measure_totals(comm, particles, seen.specific_energy, first.potential,
                                  first.external_potential, first.angular_momentum_factor),
      physics, state.hole);
  seen.particles = row.totals.n_gas;  // every rank's particles, as the totals count them
  row.h_capped = comm.sum(static_cast<std::uint64_t>(first.h_capped));
  row.accretion = state.accretion;
  return seen;
}

Observation step(const domain::Communicator& comm, const Physics& physics,
                 const Integrator& integrator, const StepLimits& limits, StepState& state,
                 const Observation& now, Evaluation& first, Evaluation& scratch,
                 const std::function<bool()>& arrived) {
  // 1. The step's length: rank 0's choice from every rank's bounds (a gather and a broadcast).
  const timestep::StepChoice choice = choose_step(comm, physics, limits, state, first);
  // 2. The integrator's step: its drifts and kicks, and its own force evaluations (each with
  //    its ghost exchanges; a live point mass moves with the particles).
  const StepTaken taken = take_step(integrator, comm, physics, state.particles, state.hole,
                                    {choice, state.step > 0 ? state.last_step.dt : 0.0, state.time,
                                     limits.end_time, now.particles},
                                    first, scratch);
  record_step(state, choice, taken, limits.end_time);
  // 3. Migration to the domains, rebuilt when the load is out of balance.
  rebalance_and_migrate(comm, limits.rebalance_threshold, state.decomposition, state.particles);
  if (!arrived()) {
    Observation unobserved;
    unobserved.taken = taken;
    unobserved.observed = false;
    return unobserved;
  }
  // 4. The new state: its first evaluation, the closing kick, absorption and the diagnostics.
  Observation seen = observe(comm, physics, state, first);
  seen.taken = taken;
  return seen;
}

}  // namespace tidesph::integrate
