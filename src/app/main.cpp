// tidesph: mpirun -np P tidesph SCENE.yaml [--set key=value ...]
// Exit status: 0 done, 2 bad input, 3 numerical failure, 1 anything else (see core/errors.hpp).

#include <mpi.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "tidesph/app/simulation.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/scene/scene.hpp"

namespace {

struct CommandLine {
  std::string scene_path;
  std::vector<std::string> overrides;
  bool quiet = false;
  bool print_scene = false;
};

constexpr const char* description =
    "tidesph: SPH with self-gravity for stellar collisions and tidal disruptions.\n"
    "Runs SCENE.yaml (see run/scenes/ and docs/scene-keys.md) and writes output.dir.\n"
    "Exit status: 0 done, 2 bad input, 3 numerical failure.";

// Rank 0 reads the file and every rank parses the same text, so every rank reaches the same
// verdict on bad input.
tidesph::scene::Scene load_scene(const tidesph::domain::Communicator& comm,
                                 const CommandLine& cl) {
  std::string text;
  std::string problem;
  if (comm.is_root()) {
    try {
      text = tidesph::scene::read_scene_file(cl.scene_path);
    } catch (const tidesph::InputError& e) {
      problem = e.what();
    }
  }
  problem = comm.broadcast(problem);
  if (!problem.empty()) throw tidesph::InputError(problem);
  text = comm.broadcast(text);
  return tidesph::scene::parse_scene(text, cl.scene_path, cl.overrides);
}

int run(const tidesph::domain::Communicator& comm, const CommandLine& cl) {
  const tidesph::scene::Scene scene = load_scene(comm, cl);
  if (cl.print_scene) {
    if (comm.is_root()) std::cout << tidesph::scene::to_yaml(scene);
    return tidesph::exit_ok;
  }
  if (comm.is_root())
    std::printf("tidesph: %s, %lld particles on %d rank%s, to t = %g; output in %s\n",
                scene.name.c_str(), static_cast<long long>(scene.particle_count()), comm.size(),
                comm.size() == 1 ? "" : "s", scene.time.end, scene.output.dir.c_str());
  std::fflush(stdout);
  const tidesph::app::RunResult r =
      tidesph::app::run_simulation(scene, comm, {true, !cl.quiet, false, {}});
  if (comm.is_root() && r.all_absorbed)
    std::printf("tidesph: the point mass absorbed all the gas at t = %g; the run stops there\n", r.time);
  if (comm.is_root()) {
    const double per_step = r.steps ? r.wall_seconds / static_cast<double>(r.steps) : 0.0;
    const double per_particle_step =
        r.particle_count ? per_step / static_cast<double>(r.particle_count) : 0.0;
    std::printf(
        "tidesph: done, t = %g in %llu steps (%llu force evaluations), smallest dt %.3e, "
        "wall %.3f s, %.4g ms/step, %.4g us/particle-step; output in %s\n",
        r.time, static_cast<unsigned long long>(r.steps),
        static_cast<unsigned long long>(r.evaluations), r.smallest_dt, r.wall_seconds,
        per_step * 1e3, per_particle_step * 1e6, scene.output.dir.c_str());
  }
  return tidesph::exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = tidesph::exit_ok;
  {
    const tidesph::domain::Communicator comm(MPI_COMM_WORLD);
    CLI::App cli(description, "tidesph");
    CommandLine cl;
    cli.add_option("scene", cl.scene_path, "scene file (YAML)")->required();
    cli.add_option("--set", cl.overrides, "override a scene key, e.g. --set time.end=2.5 (repeatable)")
        ->take_all();
    cli.add_flag("-q,--quiet", cl.quiet, "no progress line");
    cli.add_flag("--print-scene", cl.print_scene,
                 "print the scene with every default filled in, and exit");
    try {
      cli.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      if (comm.is_root()) std::cout << cli.help();
      MPI_Finalize();
      return tidesph::exit_ok;
    } catch (const CLI::ParseError& e) {
      if (comm.is_root()) std::cerr << "tidesph: error: " << e.what() << " (see tidesph --help)\n";
      MPI_Finalize();
      return tidesph::exit_bad_input;
    }
    try {
      status = run(comm, cl);
    } catch (const tidesph::InputError& e) {
      if (comm.is_root()) std::cerr << "tidesph: error: " << e.what() << "\n";
      status = tidesph::exit_bad_input;
    } catch (const tidesph::NumericalError& e) {
      if (comm.is_root()) std::cerr << "tidesph: numerical failure: " << e.what() << "\n";
      status = tidesph::exit_numerical;
    } catch (const std::exception& e) {
      // Not collective: one rank alone may be here, so stop them all.
      std::cerr << "tidesph: internal error on rank " << comm.rank() << ": " << e.what() << "\n";
      MPI_Abort(MPI_COMM_WORLD, tidesph::exit_internal);
    }
  }
  MPI_Finalize();
  return status;
}
