#pragma once
// The run loop: initial conditions (or a checkpoint), then steps until time.end, with the
// time series, snapshots, checkpoints and progress. Run control lives here; particles,
// physics and the domain are separate types it holds.

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tidesph/app/run_state.hpp"
#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/integrate/forces.hpp"
#include "tidesph/io/timeseries.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::app {

struct RunOptions {
  bool write_output = true;   // output.dir: time series, scene, snapshots, checkpoints
  bool show_progress = true;  // rank 0's progress line on stderr
  bool keep_history = false;  // keep every time-series row in the result (tests)
  // Called on every rank after each row, with that rank's particles (tests follow orbits).
  std::function<void(double time, const Particles& particles)> on_row;
  // Stop with a checkpoint at the first step end at or after this time (a step is never cut
  // short for it, so the run goes on identically when restarted).
  double stop_at = std::numeric_limits<double>::infinity();
  // Poll app::stop_signal() once a step: on SIGTERM or SIGUSR1, checkpoint and stop.
  bool stop_on_signal = false;
  // Called on every rank after each row with the evaluation behind it (tests check snapshots).
  std::function<void(double time, const Particles& particles, const integrate::Evaluation& forces)>
      on_evaluation;

  // No files, no progress, every row kept: what tests want.
  static RunOptions in_memory() {
    RunOptions o;
    o.write_output = false;
    o.show_progress = false;
    o.keep_history = true;
    return o;
  }
};

enum class Ending {
  reached_end,     // time.end
  all_absorbed,    // the point mass took every particle
  stop_requested,  // a signal: checkpoint written
  stop_time,       // RunOptions::stop_at: checkpoint written
};

struct RunResult {
  std::uint64_t steps = 0;       // the step count reached (over every restart of the run)
  std::uint64_t first_step = 0;  // where this run began: 0, or the checkpoint's step
  std::uint64_t evaluations = 0;
  // Particles' force evaluations summed, in this process's part of the run (since a restart):
  // N per evaluation of every particle, only the active ones with individual time steps.
  std::uint64_t particle_updates = 0;
  double time = 0.0;
  double wall_seconds = 0.0;
  double smallest_dt = 0.0;
  std::uint64_t particle_count = 0;          // at the start
  std::vector<io::AccretionEvent> absorbed;  // every absorption, on every rank
  bool all_absorbed = false;                 // the run stopped early: no gas left
  Ending ending = Ending::reached_end;
  int stop_signal = 0;                // with Ending::stop_requested
  std::string last_checkpoint;        // the newest checkpoint written, "" if none
  std::uint64_t snapshots = 0;        // snapshots written by this run, over all its restarts
  Particles particles;                // this rank's particles at the end
  Vec3 hole_position = Vec3::Zero();  // the point mass's at the end (moves only when live)
  Vec3 hole_velocity = Vec3::Zero();
  std::vector<io::TimeseriesRow> history;  // with keep_history (identical on every rank)
};

// How the run is laid out, as its first line and run.log say it: "2 ranks x 1 thread" (the
// threads are rank 0's, core::thread_count()).
std::string run_layout(const domain::Communicator& comm);

// Throws InputError when the output directory cannot be made, NumericalError on a numerical
// failure and IoError when output cannot be written, on every rank alike.
RunResult run_simulation(const scene::Scene& scene, const domain::Communicator& comm,
                         const RunOptions& options);
// The same from given initial particles (every rank passes all of them) instead of the scene's.
RunResult run_simulation(const scene::Scene& scene,
                         const std::vector<scene::InitialParticle>& initial,
                         const domain::Communicator& comm, const RunOptions& options);
// Goes on from a checkpoint's state (app::read_checkpoint). The time series in output.dir is
// cut back to the checkpoint's step and the accretion log rewritten from the checkpoint.
RunResult resume_simulation(const scene::Scene& scene, RunState state,
                            const domain::Communicator& comm, const RunOptions& options);

}  // namespace tidesph::app
