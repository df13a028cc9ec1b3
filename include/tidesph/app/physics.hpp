#pragma once
// The physics of a run, built once from its scene: the one place where scene sections become
// integrate::Physics, and the model that snapshots describe.

#include "tidesph/integrate/forces.hpp"
#include "tidesph/integrate/integrator.hpp"
#include "tidesph/io/snapshot.hpp"
#include "tidesph/scene/scene.hpp"

namespace tidesph::app {

integrate::Physics physics_of(const scene::Scene& scene);

// The point mass at the start: mass_ratio times `gas_mass` (the gas mass at the start), at the
// scene's position and velocity (mass 0 without one).
external::PointMassState initial_point_mass(const scene::Scene& scene, double gas_mass);

// The scene's integrator: RK4, leapfrog, or leapfrog with individual time steps.
integrate::Integrator integrator_of(const scene::Scene& scene);

// The code path this process runs the scene on, as the run's record holds it (snapshots'
// /Code/CodePaths, checkpoints): core/code_path.hpp's, and with tree gravity the precision its
// far field takes ("single" only on the hand-written AVX-512 path, gravity.far_field: single).
std::string run_code_path(const scene::Scene& scene);

// What a snapshot's Header says of the scene's model and units.
io::SnapshotModel snapshot_model_of(const scene::Scene& scene);

}  // namespace tidesph::app
