#include "tidesph/app/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>

#include "tidesph/app/checkpoint.hpp"
#include "tidesph/app/physics.hpp"
#include "tidesph/app/progress.hpp"
#include "tidesph/app/stop_request.hpp"
#include "tidesph/core/allocator.hpp"
#include "tidesph/core/code_path.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/core/threads.hpp"
#include "tidesph/core/version.hpp"
#include "tidesph/diagnostics/energy_guard.hpp"
#include "tidesph/diagnostics/totals.hpp"
#include "tidesph/domain/decomposition.hpp"
#include "tidesph/domain/exchange.hpp"
#include "tidesph/eos/polytropic.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/integrate/integrator.hpp"
#include "tidesph/integrate/steppers.hpp"
#include "tidesph/io/snapshot.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/timestep/criteria.hpp"

namespace tidesph::app {

namespace {

// Rank 0 creates the output directory and writes the resolved scene; every rank learns whether
// that worked, so a failure is the same InputError everywhere.
// Rank 0 also opens the time series, the run's log and, with absorption, the accretion log; a
// file that cannot be opened is reported on every rank before anything else is written. A
// resumed run keeps the time series' rows before its checkpoint's step, appends to the run's
// log, and rewrites the accretion log from the checkpoint's record.
struct OutputFiles {
  std::unique_ptr<io::TimeseriesWriter> timeseries;
  std::unique_ptr<io::AccretionLog> accretion;
  std::unique_ptr<io::RunLog> log;
  bool failed() const {
    return (timeseries && timeseries->failed()) || (accretion && accretion->failed()) ||
           (log && log->failed());
  }
};

// Snapshots and checkpoints that this run will not write but an earlier run in the same
// directory did: all of them for a fresh run; for a restart, those after its checkpoint (a
// future being rewritten). Left in place they would mix two runs, and --restart DIR, which
// takes the highest step, would go on from the wrong one. Returns how many were removed.
std::size_t remove_other_runs_files(const std::string& directory, const RunState* resumed) {
  namespace fs = std::filesystem;
  static const std::regex snapshot(R"(snapshot_([0-9]+)\.(h5|xmf))");
  static const std::regex checkpoint(R"(checkpoint_([0-9]{10})\.h5)");
  static const std::regex failed(R"(failed_checkpoint_([0-9]{10})\.h5)");
  static const std::regex temporary(
      R"((snapshot_.*|checkpoint_.*|failed_checkpoint_.*|timeseries\.csv)\.tmp)");
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    bool stale = std::regex_match(name, temporary);
    if (std::regex_match(name, m, snapshot))
      stale = !resumed || std::stoull(m[1].str()) >= resumed->snapshots_written;
    else if (std::regex_match(name, m, checkpoint) || std::regex_match(name, m, failed))
      stale = !resumed || std::stoull(m[1].str()) > resumed->step;
    if (stale && fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

OutputFiles prepare_output(const domain::Communicator& comm, const scene::Scene& scene,
                           bool with_accretion_log, const RunState* resumed) {
  OutputFiles files;
  std::string problem;
  if (comm.is_root()) {
    try {
      std::filesystem::create_directories(scene.output.dir);
      if (const std::size_t removed = remove_other_runs_files(scene.output.dir, resumed))
        std::printf("tidesph: removed %zu snapshot/checkpoint files of %s from %s\n", removed,
                    resumed ? "steps after the checkpoint" : "an earlier run",
                    scene.output.dir.c_str());
      std::optional<std::uint64_t> keep_before;
      if (resumed) keep_before = resumed->step;
      files.timeseries =
          std::make_unique<io::TimeseriesWriter>(scene.output.dir + "/timeseries.csv", keep_before);
      files.log = std::make_unique<io::RunLog>(scene.output.dir + "/run.log", resumed != nullptr);
      if (with_accretion_log) {
        files.accretion = std::make_unique<io::AccretionLog>(scene.output.dir + "/accretion.csv");
        if (resumed)
          for (const auto& e : resumed->absorbed) files.accretion->write(e);
      }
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
                                  const domain::Communicator& comm, bool adiabatic) {
  const auto [first, last] = scene::initial_block(all.size(), comm.rank(), comm.size());
  Particles p;
  p.evolves_internal_energy = adiabatic;
  for (std::size_t k = first; k < last; ++k)
    p.add_local(all[k].id, all[k].position, all[k].velocity, all[k].mass, all[k].density, 1.0,
                all[k].internal_energy);
  return p;
}

// diagnostics::EnergyGuard on the global totals, its memory kept in the run state. Rank 0's
// verdict is every rank's (the totals are reduced alike everywhere, but a stop must never rest
// on that); its diagnosis names the fastest particle, the one a runaway flings out.
void check_energy(const domain::Communicator& comm, const scene::Scene& scene, RunState& state,
                  const diagnostics::Totals& totals) {
  const double scale =
      totals.e_kin + std::abs(totals.e_int) + std::abs(totals.e_grav) + std::abs(totals.e_ext);
  diagnostics::EnergyGuard guard(scene.time.energy_guard, state.energy_guard);
  const std::string diagnosis = comm.broadcast(
      guard.observe(state.time, totals.e_tot() + state.accretion.e_absorbed, scale).value_or(""));
  state.energy_guard = guard.memory();
  if (diagnosis.empty()) return;
  const Particles& particles = state.particles;
  std::size_t fastest = particles.n_local;
  double speed = -1.0;
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const double v = particles.velocity[i].norm();
    if (v > speed) {
      speed = v;
      fastest = i;
    }
  }
  const double top = comm.max(speed);
  std::string mine;
  if (fastest < particles.n_local && speed == top) {
    std::ostringstream msg;
    msg.precision(6);
    const std::size_t i = fastest;
    msg << "; the fastest particle, " << particles.id[i] << ", moves at " << speed
        << " at position (" << particles.position[i].transpose() << ")";
    if (scene.hydro.model == scene::HydroModel::sph) msg << ", h " << particles.smoothing_length[i];
    msg << " (shorter steps";
    if (scene.hydro.model == scene::HydroModel::sph &&
        scene.hydro.viscosity == scene::Viscosity::seed)
      msg << ", or hydro.viscosity: monaghan: the seed's can switch on within a step, "
             "docs/accuracy.md";
    msg << ")";
    mine = msg.str();
  }
  throw NumericalError(diagnosis + comm.first_message(mine));
}

// The gas columns of a snapshot from the particles, the evaluation at their state and the
// specific internal energies the row already computed (empty without hydro: zeros).
void write_snapshot_of(const domain::Communicator& comm, const scene::Scene& scene,
                       const std::string& scene_yaml, const integrate::Physics& physics,
                       const RunState& state, const integrate::Evaluation& forces,
                       const std::vector<double>& specific_energy) {
  const Particles& p = state.particles;
  const std::size_t n = p.n_local;
  std::vector<double> u(n, 0.0), pressure(n, 0.0), potential(n, 0.0);
  if (physics.has_pressure()) {
    u = specific_energy;
    pressure = forces.pressure;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!forces.potential.empty()) potential[i] += forces.potential[i];
    if (!forces.external_potential.empty()) potential[i] += forces.external_potential[i];
  }
  io::SnapshotHeader header;
  header.time = state.time;
  header.step = state.step;
  header.model = snapshot_model_of(scene);
  header.scene_yaml = scene_yaml;
  header.code_paths = state.code_paths;
  header.point_mass = physics.black_hole.active();
  header.point_mass_mass = state.hole.mass;
  header.point_mass_position = state.hole.position;
  header.point_mass_velocity = state.hole.velocity;
  header.point_mass_id = state.initial_particle_count;  // one past the gas ids
  io::GasColumns gas;
  gas.id = std::span<const ParticleId>(p.id.data(), n);
  gas.position = std::span<const Vec3>(p.position.data(), n);
  gas.velocity = std::span<const Vec3>(p.velocity.data(), n);
  gas.acceleration = forces.acceleration;
  gas.mass = std::span<const double>(p.mass.data(), n);
  gas.density = std::span<const double>(p.density.data(), n);
  gas.smoothing_length = std::span<const double>(p.smoothing_length.data(), n);
  gas.internal_energy = u;
  gas.sound_speed = forces.sound_speed;
  gas.pressure = pressure;
  gas.potential = potential;
  io::write_snapshot(comm, io::snapshot_path(scene.output.dir, state.snapshots_written), header,
                     gas);
}

// The first slot k >= 1 with k * every > time: what comes due next once `time` has been served.
std::uint64_t next_slot(double time, double every) {
  if (time < 0.0) return 1;
  auto k = static_cast<std::uint64_t>(std::floor(time / every)) + 1;
  while (static_cast<double>(k) * every <= time) ++k;
  while (k > 1 && static_cast<double>(k - 1) * every > time) --k;
  return k;
}

bool slot_due(double time, double every, std::uint64_t slot) {
  return every > 0.0 && time >= static_cast<double>(slot) * every;
}

// Domains from the particles as they are, and each particle moved to its owner.
void decompose(const domain::Communicator& comm, RunState& state) {
  state.decomposition = domain::Decomposition();
  if (comm.size() > 1) {
    state.decomposition = domain::build_decomposition(
        comm, std::span<const Vec3>(state.particles.position.data(), state.particles.n_local),
        state.particles.work);
    domain::migrate_particles(comm, state.decomposition, state.particles);
  }
  state.decomposition_valid = true;
}

RunState fresh_state(const scene::Scene& scene, const std::vector<scene::InitialParticle>& initial,
                     const domain::Communicator& comm) {
  RunState state;
  state.code_paths = comm.broadcast(run_code_path(scene));  // rank 0's, as every record
  state.initial_particle_count = initial.size();
  for (const auto& p : initial) state.initial_gas_mass += p.mass;
  const integrate::Physics physics = physics_of(scene);
  state.hole = initial_point_mass(scene, state.initial_gas_mass);
  state.accretion.mass_bh = state.hole.mass;
  state.particles = initial_local_particles(initial, comm, physics.evolves_internal_energy());
  decompose(comm, state);
  integrate::settle_smoothing_lengths(comm, physics, state.particles, scene.kernel.initial_passes);
  // A body without its own u starts on the polytrope through c_s0 (the seed's isentropic gas).
  Particles& p = state.particles;
  if (p.evolves_internal_energy)
    for (std::size_t i = 0; i < p.n_local; ++i)
      if (std::isnan(p.internal_energy[i]))
        p.internal_energy[i] = physics.eos.specific_internal_energy(p.density[i]);
  return state;
}

// What every rank must agree on at a step's end: a stop signal, the wall-clock checkpoint
// interval run out, a failed time-series write (one reduction a step, for what rank 0 or any
// rank saw).
struct StepEndFlags {
  int stop_signal = 0;
  bool checkpoint_wall_due = false;
};
StepEndFlags agree_on_flags(const domain::Communicator& comm, const RunOptions& options,
                            const OutputFiles& files, const scene::OutputSection& out,
                            double seconds_since_checkpoint) {
  double flags[3] = {0.0, 0.0, 0.0};
  if (options.stop_on_signal) flags[0] = static_cast<double>(stop_signal());
  if (comm.is_root() && out.checkpoint_wall > 0.0 &&
      seconds_since_checkpoint >= out.checkpoint_wall)
    flags[1] = 1.0;
  if (files.failed()) flags[2] = 1.0;
  comm.max(std::span<double>(flags, 3));
  if (flags[2] > 0.0)
    throw IoError(out.dir + "/timeseries.csv or accretion.csv: cannot write (is the disk full?)");
  return {static_cast<int>(flags[0]), flags[1] > 0.0};
}

// A numerical failure: the last good state goes into a file of its own, never counted among the
// kept checkpoints nor found by --restart DIR, so no good checkpoint is pushed out; the
// diagnosis says where it is.
[[noreturn]] void fail_with_last_good(const domain::Communicator& comm, const std::string& dir,
                                      const std::string& scene_yaml,
                                      const std::optional<RunState>& last_good,
                                      const NumericalError& e) {
  std::ostringstream msg;
  msg << e.what();
  if (!last_good) {
    msg << "; no state before it to save (the run's first evaluation failed)";
    throw NumericalError(msg.str());
  }
  try {
    const std::string saved =
        write_checkpoint(comm, dir, scene_yaml, *last_good, -1, "failed_checkpoint");
    msg << "; the last good state (step " << last_good->step << ", t = " << last_good->time
        << ") is in " << saved << ": restart from it with other settings (--restart " << saved
        << " --set ...)";
  } catch (const IoError& io) {  // the diagnosis still comes first, and the exit stays 3
    msg << "; the last good state could not be written: " << io.what();
  }
  throw NumericalError(msg.str());
}

// The slots count in the intervals the run had; new intervals (a restart with --set) count
// from the step before this state, so an output due now is still written now.
void reschedule_outputs(RunState& state, const scene::OutputSection& out) {
  const double previous_time = state.step > 0 ? state.time - state.last_step.dt : -1.0;
  if (state.snapshot_every != out.snapshot_every) {
    if (out.snapshot_every > 0.0)
      state.next_snapshot_slot = next_slot(previous_time, out.snapshot_every);
    state.snapshot_every = out.snapshot_every;
  }
  if (state.checkpoint_every != out.checkpoint_every) {
    if (out.checkpoint_every > 0.0)
      state.next_checkpoint_slot = next_slot(previous_time, out.checkpoint_every);
    state.checkpoint_every = out.checkpoint_every;
  }
}

// The direct sum is the exact reference, and O(N^2): say so where it dominates a run.
void note_direct_sum_cost(const domain::Communicator& comm, const scene::Scene& scene,
                          const Particles& particles, bool show) {
  const std::uint64_t n_gas = comm.sum(static_cast<std::uint64_t>(particles.n_local));
  if (scene.gravity.self == scene::SelfGravity::direct && n_gas > 20000 && comm.is_root() && show)
    std::printf(
        "tidesph: note: gravity.self = direct at N = %llu costs O(N^2) (~%.0f s per force "
        "evaluation on one core); gravity.self = tree costs O(N log N) at a force error of "
        "~1e-3 (docs/scaling.md)\n",
        static_cast<unsigned long long>(n_gas),
        // measured: 343 us per particle per evaluation at N = 3e4 (docs/scaling.md)
        1.14e-8 * static_cast<double>(n_gas) * static_cast<double>(n_gas));
}

// The run's end in its result: counts, the particles and the point mass.
void record_final_state(RunState state, RunResult& result) {
  result.steps = state.step;
  result.evaluations = state.evaluations;
  result.time = state.time;
  result.smallest_dt = state.smallest_dt;
  result.particle_count = state.initial_particle_count;
  result.absorbed = std::move(state.absorbed);
  result.particles = std::move(state.particles);
  result.hole_position = state.hole.position;
  result.hole_velocity = state.hole.velocity;
}

// The absorption events a state added, into accretion.csv.
void log_absorptions(const OutputFiles& files, const RunState& state,
                     const integrate::Observation& seen) {
  if (!files.accretion) return;
  for (std::size_t k = state.absorbed.size() - seen.new_events; k < state.absorbed.size(); ++k)
    files.accretion->write(state.absorbed[k]);
}

// "t = 0.25 (step 38)", as run.log says when.
std::string when(const RunState& state) {
  char text[80];
  std::snprintf(text, sizeof text, "t = %.9g (step %llu)", state.time,
                static_cast<unsigned long long>(state.step));
  return text;
}

// run.log's last line of a run: "end at t = 5 (step 812): time.end reached".
std::string ending_line(Ending ending, const RunState& state) {
  switch (ending) {
    case Ending::reached_end: return "end at " + when(state) + ": time.end reached";
    case Ending::all_absorbed:
      return "end at " + when(state) + ": the point mass took every particle";
    case Ending::stop_requested: return "stopped at " + when(state) + " by a signal";
    case Ending::stop_time: return "stopped at " + when(state) + " by --stop-at";
  }
  return "end at " + when(state);
}

// A restart on another code path than the run's last (another CPU, another build, or
// TIDESPH_KERNELS) goes on, and says once that the run is no longer bit-reproducible from its
// start: returns that note ("" on the same path). The path joins the run's record.
// The last of the paths a run's record lists: the one its latest part took.
std::string latest_path(const std::string& code_paths) {
  const std::size_t last = code_paths.rfind(" | ");
  return last == std::string::npos ? code_paths : code_paths.substr(last + 3);
}

std::string note_code_path(const domain::Communicator& comm, const scene::Scene& scene,
                           RunState& state) {
  const std::string now = comm.broadcast(run_code_path(scene));
  const std::string before = latest_path(state.code_paths);
  if (before == now) return "";
  if (state.code_paths.empty()) {
    state.code_paths = "unrecorded | " + now;  // a checkpoint older than the record
    return "";
  }
  state.code_paths += " | " + now;
  return "the checkpoint was written on another code path (" + before + "); this run takes " + now +
         ", so from here on it is no longer bit-reproducible from its start (snapshots' "
         "/Code/CodePaths lists the paths)";
}

// A run from its state to its end: the scheduling around integrate::step(), each part a
// method: what the loop does at a step's end before the new state is evaluated (at_step_end),
// with an observed state (keep_observed), and the loop itself (run).
class RunLoop {
  using Clock = std::chrono::steady_clock;

 public:
  RunLoop(const scene::Scene& scene, RunState state, const domain::Communicator& comm,
          const RunOptions& options, bool resumed)
      : wall_start_(Clock::now()),
        scene_(scene),
        out_(scene.output),
        comm_(comm),
        options_(options),
        physics_(physics_of(scene)),
        integrator_(integrator_of(scene)),
        limits_{scene.time.end, scene.time.dt_fixed, scene.time.dt_min,
                scene.domain.rebalance_threshold},
        scene_yaml_(scene::to_yaml(scene)),
        state_(std::move(state)),
        progress_(scene.time.end, out_.progress_every, options.show_progress && comm.is_root()) {
    if (!state_.decomposition_valid) decompose(comm_, state_);  // another rank count
    reschedule_outputs(state_, out_);
    note_direct_sum_cost(comm_, scene_, state_.particles, options_.show_progress);
    const std::string path_note = resumed ? note_code_path(comm_, scene_, state_) : "";
    if (options_.write_output)
      files_ = prepare_output(comm_, scene_, physics_.absorb, resumed ? &state_ : nullptr);
    log(std::string(resumed ? "restart" : "start") + " at " + when(state_) + " on " +
        run_layout(comm_) + ": tidesph " + version() + ", " +
        latest_path(state_.code_paths));  // as fresh_state or note_code_path set it
    if (const std::string binding = core::thread_binding_note(); !binding.empty()) {
      if (comm_.is_root()) std::fprintf(stderr, "tidesph: note: %s\n", binding.c_str());
      log("note: " + binding);
    }
    if (!path_note.empty()) {
      if (comm_.is_root()) std::fprintf(stderr, "tidesph: note: %s\n", path_note.c_str());
      log("note: " + path_note);
    }
    result_.first_step = state_.step;
    last_checkpoint_wall_ = Clock::now();
  }

  RunResult run() {
    try {
      keep_candidate();
      integrate::Observation seen = integrate::observe(comm_, physics_, state_, first_);
      while (seen.observed && !keep_observed(seen)) {
        seen = integrate::step(comm_, physics_, integrator_, limits_, state_, seen, first_,
                               scratch_, [this] { return at_step_end(); });
        result_.particle_updates += seen.taken.updates;
      }
    } catch (const NumericalError& e) {
      if (!options_.write_output) throw;
      try {
        fail_with_last_good(comm_, out_.dir, scene_yaml_, last_good_, e);
      } catch (const NumericalError& failure) {
        log(std::string("numerical failure at ") + when(state_) + ": " + failure.what());
        throw;
      }
    }
    log(ending_line(result_.ending, state_));
    progress_.finish();
    record_final_state(std::move(state_), result_);
    result_.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start_).count();
    return std::move(result_);
  }

 private:
  // What a failure (a NumericalError, thrown on every rank alike) falls back to: a state, once
  // its first evaluation has succeeded; until then the one before. The candidate is the state
  // as it was before that evaluation (a checkpoint holds those bytes).
  void keep_candidate() {
    if (options_.write_output) candidate_ = state_;
  }

  void log(const std::string& event) {
    if (files_.log) files_.log->write(event);
  }

  void checkpoint(const RunState& state) {
    result_.last_checkpoint =
        write_checkpoint(comm_, out_.dir, scene_yaml_, state, out_.checkpoint_keep);
    log("checkpoint " + std::filesystem::path(result_.last_checkpoint).filename().string() +
        " at " + when(state));
  }

  // At a step's end, before the new state is evaluated: the flags every rank agrees on, a stop
  // (a signal or --stop-at: the state as it is, checkpointed), and whether a checkpoint is due at
  // this state. False: stop here.
  bool at_step_end() {
    const bool at_end = state_.time >= limits_.end_time;
    const StepEndFlags flags =
        agree_on_flags(comm_, options_, files_, out_,
                       std::chrono::duration<double>(Clock::now() - last_checkpoint_wall_).count());
    const bool by_time = slot_due(state_.time, out_.checkpoint_every, state_.next_checkpoint_slot);
    if (by_time) state_.next_checkpoint_slot = next_slot(state_.time, out_.checkpoint_every);
    checkpoint_due_ = options_.write_output && (by_time || flags.checkpoint_wall_due || at_end);
    const bool stop_time = !at_end && state_.time >= options_.stop_at;
    if (!at_end && (flags.stop_signal != 0 || stop_time)) {
      if (options_.write_output) checkpoint(state_);
      result_.ending = flags.stop_signal != 0 ? Ending::stop_requested : Ending::stop_time;
      result_.stop_signal = flags.stop_signal;
      return false;
    }
    keep_candidate();
    return true;
  }

  // An observed state: the energy guard, then (the state now good) its checkpoint if due, its
  // row, the callers' hooks and progress, and its snapshot if due. True: the run ends here.
  bool keep_observed(const integrate::Observation& seen) {
    log_absorptions(files_, state_, seen);
    result_.particle_updates += seen.particles;
    // Before this state counts as good, and before its row and snapshot are written: the
    // failed checkpoint then holds the last state the guard passed.
    check_energy(comm_, scene_, state_, seen.row.totals);
    if (options_.write_output) last_good_ = std::move(candidate_);
    // A checkpoint due at this state holds it as it was before the evaluation (the same bytes
    // as when it was written first thing), but only once the evaluation and the energy guard
    // have passed it: a kept checkpoint is never of a state that failed.
    if (checkpoint_due_) {
      checkpoint(*last_good_);
      last_checkpoint_wall_ = Clock::now();
    }
    if (files_.timeseries) files_.timeseries->write(seen.row);
    if (options_.keep_history) result_.history.push_back(seen.row);
    if (options_.on_row) options_.on_row(state_.time, state_.particles);
    if (options_.on_evaluation) options_.on_evaluation(state_.time, state_.particles, first_);
    progress_.update(state_.step, state_.time, state_.last_step.dt,
                     std::string(timestep::limiter_name(state_.last_step.limiter)));
    const bool at_end = state_.time >= limits_.end_time;
    const bool none_left = seen.row.totals.n_gas == 0;  // the point mass took everything
    if (options_.write_output &&
        (state_.snapshots_written == 0 || at_end || none_left ||
         slot_due(state_.time, out_.snapshot_every, state_.next_snapshot_slot))) {
      write_snapshot_of(comm_, scene_, scene_yaml_, physics_, state_, first_, seen.specific_energy);
      ++state_.snapshots_written;
      ++result_.snapshots;
      if (out_.snapshot_every > 0.0)
        state_.next_snapshot_slot = next_slot(state_.time, out_.snapshot_every);
    }
    if (none_left && !at_end) {
      result_.all_absorbed = true;
      result_.ending = Ending::all_absorbed;
    }
    return at_end || none_left;
  }

  const Clock::time_point wall_start_;  // the run's wall time counts its set-up too
  const scene::Scene& scene_;
  const scene::OutputSection& out_;
  const domain::Communicator& comm_;
  const RunOptions& options_;
  const integrate::Physics physics_;
  const integrate::Integrator integrator_;
  const integrate::StepLimits limits_;
  const std::string scene_yaml_;
  RunState state_;
  Progress progress_;
  OutputFiles files_;
  RunResult result_;
  integrate::Evaluation first_, scratch_;
  Clock::time_point last_checkpoint_wall_ = Clock::now();
  RunState candidate_;
  std::optional<RunState> last_good_;
  bool checkpoint_due_ = false;  // the observed state's, written once the guard has passed it
};

RunResult advance(const scene::Scene& scene, RunState state, const domain::Communicator& comm,
                  const RunOptions& options, bool resumed) {
  return RunLoop(scene, std::move(state), comm, options, resumed).run();
}

}  // namespace

std::string run_layout(const domain::Communicator& comm) {
  const int threads = core::thread_count();
  return std::to_string(comm.size()) + (comm.size() == 1 ? " rank x " : " ranks x ") +
         std::to_string(threads) + (threads == 1 ? " thread" : " threads");
}

RunResult run_simulation(const scene::Scene& scene, const domain::Communicator& comm,
                         const RunOptions& options) {
  // Every rank draws the whole initial set (the generator's draws are sequential) and keeps its
  // block: the set is freed, and its memory given back, before the run, not held through it.
  RunState state = [&] {
    std::uint64_t draws = 0;
    const auto initial = scene::initial_particles(scene, &draws);
    RunState fresh = fresh_state(scene, initial, comm);
    fresh.random_draws = draws;
    return fresh;
  }();
  release_freed_memory();
  return advance(scene, std::move(state), comm, options, false);
}

RunResult run_simulation(const scene::Scene& scene,
                         const std::vector<scene::InitialParticle>& initial,
                         const domain::Communicator& comm, const RunOptions& options) {
  return advance(scene, fresh_state(scene, initial, comm), comm, options, false);
}

RunResult resume_simulation(const scene::Scene& scene, RunState state,
                            const domain::Communicator& comm, const RunOptions& options) {
  // u reads as zeros from a checkpoint that has none (a polytropic or pure N-body run's).
  state.particles.evolves_internal_energy = scene.hydro.model == scene::HydroModel::sph &&
                                            scene.hydro.eos == scene::EquationOfState::adiabatic;
  if (state.particles.evolves_internal_energy && !state.internal_energy_stored)
    throw InputError(
        "the checkpoint holds no Particles/InternalEnergy (its run did not evolve u), so it "
        "cannot go on with hydro.model = sph and hydro.eos = adiabatic");
  if (!state.particles.evolves_internal_energy) state.particles.internal_energy.clear();
  return advance(scene, std::move(state), comm, options, true);
}

}  // namespace tidesph::app
