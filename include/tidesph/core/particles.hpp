#pragma once
// The particle store of one rank: local particles first, ghosts after (Cabana's layout).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tidesph {

using Vec3 = Eigen::Vector3d;
using ParticleId = std::uint64_t;

// What a particle carries between steps. Everything else (h, accelerations, sound speed) is
// derived at each force evaluation, so a checkpoint of these fields restarts a run exactly.
struct Particles {
  // Fields of local particles and, after a ghost exchange, of ghosts (indices >= n_local).
  std::vector<ParticleId> id;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<double> mass;
  std::vector<double> smoothing_length;

  // Of ghosts only (index g - n_local): the rank that owns each, for tests and diagnostics.
  std::vector<int> ghost_owner;

  // Fields of local particles only.
  // Density of the last force evaluation: SPEC 2 takes the next evaluation's h from it.
  std::vector<double> density;
  // Interactions counted at the last evaluation: the load-balance weight (never a timing).
  std::vector<double> work;
  // Specific internal energy, evolved (the adiabatic EOS); empty unless evolves_internal_energy.
  std::vector<double> internal_energy;
  bool evolves_internal_energy = false;
  // Leapfrog, between a step's drift and its closing kick: the half-step v and u, from which
  // the closing kick starts while velocity and u hold the predicted full-step values
  // (integrate/steppers.hpp). Meaningless otherwise; empty unless carries_half_step.
  std::vector<Vec3> half_step_velocity;
  std::vector<double> half_step_internal_energy;
  bool carries_half_step = false;
  // Individual time steps (time.step_levels > 0), between a base step's drift and its closing
  // kicks: each particle's own step, of which the closing kick is half. Empty unless
  // carries_step_length; without it every particle closes the run's one step.
  std::vector<double> step_length;
  bool carries_step_length = false;

  std::size_t n_local = 0;

  std::size_t n_total() const { return id.size(); }
  std::size_t n_ghost() const { return id.size() - n_local; }

  // Drops the ghosts, keeping the local particles.
  void drop_ghosts();
  // Appends one local particle (only valid while there are no ghosts); u is kept only when
  // evolves_internal_energy.
  void add_local(ParticleId pid, const Vec3& x, const Vec3& v, double m, double rho, double w,
                 double u = 0.0, const Vec3& v_half = Vec3::Zero(), double u_half = 0.0,
                 double step = 0.0);
  // Keeps the local particles for which keep[i] is true, in order.
  void keep_local(const std::vector<bool>& keep);
  // Orders local particles by id, so that rank-local reductions run in a reproducible order.
  void sort_local_by_id();

 private:
  // Local particles become those at `order` (indices of local particles), in that order.
  void reorder_local(const std::vector<std::size_t>& order);
};

}  // namespace tidesph
