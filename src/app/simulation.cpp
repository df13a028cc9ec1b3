#include "tidesph/app/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "tidesph/app/progress.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/eos/polytropic.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/integrate/rk4.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::app {

namespace {

// Rank 0 creates the output directory and writes the resolved scene; every rank learns whether
// that worked, so a failure is the same InputError everywhere.
// Rank 0 also opens the time series and, with absorption, the accretion log; a file that cannot
// be opened is reported on every rank before anything else is written.
struct OutputFiles {
  std::unique_ptr<io::TimeseriesWriter> timeseries;
  std::unique_ptr<io::AccretionLog> accretion;
};

OutputFiles prepare_output(const domain::Communicator& comm, const scene::Scene& scene,
                           bool with_accretion_log) {
  OutputFiles files;
  std::string problem;
  if (comm.is_root()) {
    try {
      std::filesystem::create_directories(scene.output.dir);
      files.timeseries = std::make_unique<io::TimeseriesWriter>(scene.output.dir + "/timeseries.csv");
      if (with_accretion_log)
        files.accretion = std::make_unique<io::AccretionLog>(scene.output.dir + "/accretion.csv");
      std::ofstream out(std::filesystem::path(scene.output.dir) / "scene.yaml");
      out << scene::to_yaml(scene);
      if (!out) problem = "output.dir: cannot write " + scene.output.dir + "/scene.yaml";
    } catch (const std::filesystem::filesystem_error& e) {
      problem = "output.dir: cannot create '" + scene.output.dir + "' (" + e.code().message() + ")";
    } catch (const InputError& e) {
      problem = std::string("output.dir: ") + e.what();
    }
  }
  problem = comm.broadcast(problem);
  if (!problem.empty()) throw InputError(problem);
  return files;
}

Particles initial_local_particles(const std::vector<scene::InitialParticle>& all,
                                  const domain::Communicator& comm) {
  const auto [first, last] = scene::initial_block(all.size(), comm.rank(), comm.size());
  Particles p;
  for (std::size_t k = first; k < last; ++k)
    p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, all[k].density, 1.0);
  return p;
}

// Rank 0 takes every rank's candidates, their minimum and the growth cap, and decides; the
// others follow (the user's design).
timestep::StepChoice decide_step(const domain::Communicator& comm,
                                 const timestep::Candidates& mine,
                                 const timestep::Constants& constants, double previous_dt,
                                 double time, double end_time) {
  const std::vector<timestep::Candidates> all = comm.gather_to_root(mine);
  timestep::StepChoice choice;
  if (comm.is_root()) {
    timestep::Candidates global;
    for (const auto& c : all) global = timestep::combine(global, c);
    choice = timestep::choose_step(global, constants, previous_dt, time, end_time);
  }
  comm.broadcast_record(choice);
  return choice;
}

std::vector<double> specific_internal_energies(const integrate::Physics& physics,
                                               const Particles& particles) {
  if (!physics.hydro) return {};
  std::vector<double> u(particles.n_local);
  for (std::size_t i = 0; i < particles.n_local; ++i)
    u[i] = physics.eos.specific_internal_energy(particles.density[i]);
  return u;
}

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

// Removes the particles inside the point mass's Schwarzschild radius (SPEC 7) on whichever rank
// owns them, adds their mass to M, logs them, and re-evaluates the forces without them. The
// whole change of e_tot and lz that the event causes goes into the accretion totals, so that
// e_tot + e_absorbed is the conserved figure. Returns the number absorbed on all ranks.
std::uint64_t absorb_particles(const domain::Communicator& comm, integrate::Physics& physics,
                               Particles& particles, integrate::Evaluation& first, double time,
                               io::AccretionTotals& accretion, io::AccretionLog* log,
                               std::vector<io::AccretionEvent>& record) {
  const double radius = physics.black_hole.schwarzschild_radius;
  std::vector<bool> keep(particles.n_local, true);
  std::vector<io::AccretionEvent> mine;
  const std::vector<double> u = specific_internal_energies(physics, particles);
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const Vec3& x = particles.position[i];
    if (!(x.norm() < radius)) continue;
    keep[i] = false;
    const double m = particles.mass[i];
    io::AccretionEvent e{};
    e.id = particles.id[i];
    e.time = time;
    e.mass = m;
    e.energy = 0.5 * m * particles.velocity[i].squaredNorm() + (u.empty() ? 0.0 : m * u[i]) +
               (first.potential.empty() ? 0.0 : m * first.potential[i]) +
               m * first.external_potential[i];
    e.lz = m * (x.x() * particles.velocity[i].y() - x.y() * particles.velocity[i].x());
    for (int d = 0; d < 3; ++d) e.position[d] = x[d];
    e.rank = comm.rank();
    mine.push_back(e);
  }
  const std::uint64_t count = comm.sum(static_cast<std::uint64_t>(mine.size()));
  if (count == 0) return 0;

  const diagnostics::Totals before =
      diagnostics::measure_totals(comm, particles, u, first.potential, first.external_potential);
  std::vector<io::AccretionEvent> events = comm.allgather(mine);
  std::sort(events.begin(), events.end(),
            [](const io::AccretionEvent& a, const io::AccretionEvent& b) { return a.id < b.id; });
  double absorbed_mass = 0.0;
  for (const auto& e : events) {
    absorbed_mass += e.mass;
    if (log) log->write(e);
    record.push_back(e);
  }
  particles.keep_local(keep);
  physics.black_hole.mass += absorbed_mass;
  integrate::evaluate_forces(comm, physics, particles,
                             integrate::Extras::step_bounds_and_potential, first,
                             integrate::SmoothingLengths::keep);
  const diagnostics::Totals after = diagnostics::measure_totals(
      comm, particles, specific_internal_energies(physics, particles), first.potential,
      first.external_potential);
  accretion.mass_bh = physics.black_hole.mass;
  accretion.n_accreted += count;
  accretion.e_absorbed += before.e_tot() - after.e_tot();
  accretion.lz_absorbed += before.lz - after.lz;
  return count;
}

std::string describe_small_step(const timestep::StepChoice& c, double dt_min) {
  std::ostringstream msg;
  msg.precision(6);
  msg << "time step " << c.dt << " fell under time.dt_min = " << dt_min << ", set by "
      << timestep::limiter_name(c.limiter);
  if (c.particle != timestep::no_particle) msg << " at particle " << c.particle;
  return msg.str();
}

}  // namespace

RunResult run_simulation(const scene::Scene& scene, const domain::Communicator& comm,
                         const RunOptions& options) {
  return run_simulation(scene, scene::initial_particles(scene), comm, options);
}

RunResult run_simulation(const scene::Scene& scene,
                         const std::vector<scene::InitialParticle>& initial,
                         const domain::Communicator& comm, const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  double gas_mass = 0.0;
  for (const auto& p : initial) gas_mass += p.mass;
  integrate::Physics physics = integrate::Physics::from_scene(scene, gas_mass);
  const double end_time = scene.time.end;

  OutputFiles files;
  if (options.write_output) files = prepare_output(comm, scene, physics.absorb);
  io::TimeseriesWriter* timeseries = files.timeseries.get();
  io::AccretionLog* accretion_log = files.accretion.get();
  io::AccretionTotals accretion;
  accretion.mass_bh = physics.black_hole.mass;

  RunResult result;
  Particles& particles = result.particles;
  particles = initial_local_particles(initial, comm);
  domain::Decomposition decomposition;
  if (comm.size() > 1) {
    decomposition = domain::build_decomposition(
        comm, std::span<const Vec3>(particles.position.data(), particles.n_local), particles.work);
    domain::migrate_particles(comm, decomposition, particles);
  }
  integrate::settle_smoothing_lengths(comm, physics, particles, scene.kernel.initial_passes);

  Progress progress(end_time, scene.output.progress_every, options.show_progress && comm.is_root());
  integrate::Evaluation first;
  integrate::Evaluation scratch;
  double time = 0.0;
  std::uint64_t step = 0;
  timestep::StepChoice last_step;  // Limiter::start for the initial row
  double smallest_dt = std::numeric_limits<double>::infinity();

  while (true) {
    // The first evaluation at this state gives the row's diagnostics and the next step's dt.
    integrate::evaluate_forces(comm, physics, particles,
                               integrate::Extras::step_bounds_and_potential, first);
    ++result.evaluations;
    if (physics.absorb &&
        absorb_particles(comm, physics, particles, first, time, accretion, accretion_log,
                         result.absorbed) > 0)
      ++result.evaluations;
    const std::vector<double> u = specific_internal_energies(physics, particles);
    io::TimeseriesRow row;
    row.step = step;
    row.time = time;
    row.step_choice = last_step;
    row.totals = diagnostics::measure_totals(comm, particles, u, first.potential,
                                             first.external_potential);
    row.h_capped = comm.sum(static_cast<std::uint64_t>(first.h_capped));
    row.accretion = accretion;
    if (timeseries) timeseries->write(row);
    if (options.keep_history) result.history.push_back(row);
    if (options.on_row) options.on_row(time, particles);
    progress.update(step, time, last_step.dt, std::string(timestep::limiter_name(last_step.limiter)));
    if (last_step.limiter == timestep::Limiter::end) break;
    if (row.totals.n_gas == 0) {  // the point mass took everything: nothing left to integrate
      result.all_absorbed = true;
      break;
    }

    // After an evaluation the store holds local particles only.
    const timestep::Candidates mine = timestep::local_candidates(
        {particles.id, particles.density, particles.smoothing_length, first.sound_speed,
         first.approach_time, first.separation, first.external_step},
        physics.step, physics.gravitational_constant);
    const timestep::StepChoice choice =
        decide_step(comm, mine, physics.step, last_step.dt, time, end_time);
    if (choice.dt < scene.time.dt_min && choice.limiter != timestep::Limiter::end)
      throw NumericalError(describe_small_step(choice, scene.time.dt_min));

    integrate::rk4_step(comm, physics, particles, choice.dt, first, scratch);
    result.evaluations += 3;
    time = choice.limiter == timestep::Limiter::end ? end_time : time + choice.dt;
    ++step;
    if (choice.limiter != timestep::Limiter::end) smallest_dt = std::min(smallest_dt, choice.dt);
    last_step = choice;
    rebalance_and_migrate(comm, scene.domain.rebalance_threshold, decomposition, particles);
  }
  progress.finish();

  result.steps = step;
  result.time = time;
  result.smallest_dt = smallest_dt;
  result.particle_count = initial.size();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace tidesph::app
