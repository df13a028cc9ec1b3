#pragma once
// The run-time choices of physics a scene makes, as typed values: the scene parses them
// (scene/scene.cpp), the physics dispatches on them (integrate/forces.cpp), and nothing in
// between turns them into flags. docs/physics.md describes each model.

namespace tidesph {

// sph: pressure and the continuity equation; none: pure N-body.
enum class HydroModel { sph, none };
// seed: the seed's form; monaghan: Monaghan (1992) with the Balsara (1995) switch (sph/sums.hpp).
enum class Viscosity { seed, monaghan, none };
// seed: the seed's non-symmetric forms; conservative: pairwise antisymmetric forms with the
// symmetrised kernel (sph/sums.hpp), conserving momentum to round-off with direct gravity.
enum class Formulation { seed, conservative };
// polytropic: the seed's barotropic P = K rho^gamma; adiabatic: each particle evolves its
// specific internal energy u by the SPH energy equation, P = (gamma - 1) rho u.
enum class EquationOfState { polytropic, adiabatic };
// direct: the erf-softened pair sum; tree: Barnes-Hut (gravity/tree.hpp); none: no self-gravity.
enum class SelfGravity { direct, tree, none };

}  // namespace tidesph
