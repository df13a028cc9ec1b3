#pragma once
// The run loop: initial conditions, then steps until time.end, with output and progress.
// Run control (time, dt history, output) lives here; particles, physics and the domain are
// separate types it holds.

#include <functional>
#include <vector>

#include "tidesph/core/particles.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/io/timeseries.hpp"
#include "tidesph/scene/initial_conditions.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::app {

struct RunOptions {
  bool write_output = true;   // output.dir with timeseries.csv and the resolved scene
  bool show_progress = true;  // rank 0's progress line on stderr
  bool keep_history = false;  // keep every time-series row in the result (tests)
  // Called on every rank after each row, with that rank's particles (tests follow orbits).
  std::function<void(double time, const Particles& particles)> on_row;
};

struct RunResult {
  std::uint64_t steps = 0;
  std::uint64_t evaluations = 0;
  double time = 0.0;
  double wall_seconds = 0.0;
  double smallest_dt = 0.0;
  std::uint64_t particle_count = 0;          // at the start
  std::vector<io::AccretionEvent> absorbed;  // every absorption, on every rank
  bool all_absorbed = false;                // the run stopped early: no gas left
  Particles particles;                      // this rank's particles at the end
  std::vector<io::TimeseriesRow> history;   // with keep_history (identical on every rank)
};

// Throws InputError when the output directory cannot be made and NumericalError on a numerical
// failure, on every rank alike.
RunResult run_simulation(const scene::Scene& scene, const domain::Communicator& comm,
                         const RunOptions& options);
// The same from given initial particles (every rank passes all of them) instead of the scene's.
RunResult run_simulation(const scene::Scene& scene,
                         const std::vector<scene::InitialParticle>& initial,
                         const domain::Communicator& comm, const RunOptions& options);

}  // namespace tidesph::app
