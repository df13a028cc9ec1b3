#pragma once
// The particle store of one rank: local particles first, ghosts after (Cabana's layout).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <vector>

namespace tidesph {

using Vec3 = Eigen::Vector3d;
using ParticleId = std::uint64_t;

// Which particles' fields a store holds: every field always, or only while a flag of Particles
// says so (a scene pays nothing for what it does not switch on).
enum class Presence { always, internal_energy, half_step, step_length };

// What a particle carries between steps. Everything else (accelerations, sound speed) is
// derived at each force evaluation, so a checkpoint of these fields restarts a run exactly.
// particle_fields below lists them, and every operation on whole particles goes through it.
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
  // Density of the last force evaluation: docs/physics.md §2 takes the next evaluation's h from it.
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

  bool holds(Presence presence) const {
    switch (presence) {
      case Presence::always: return true;
      case Presence::internal_energy: return evolves_internal_energy;
      case Presence::half_step: return carries_half_step;
      case Presence::step_length: return carries_step_length;
    }
    return false;
  }

  std::size_t n_total() const { return id.size(); }
  std::size_t n_ghost() const { return id.size() - n_local; }

  // Drops the ghosts, keeping the local particles.
  void drop_ghosts();
  // Appends one local particle (only valid while there are no ghosts), its other fields 0; u is
  // kept only when evolves_internal_energy.
  void add_local(ParticleId pid, const Vec3& x, const Vec3& v, double m, double rho, double w,
                 double u = 0.0);
  // Keeps the local particles for which keep[i] is true, in order.
  void keep_local(const std::vector<bool>& keep);
  // Orders local particles by id, so that rank-local reductions run in a reproducible order.
  void sort_local_by_id();

 private:
  // Local particles become those at `order` (indices of local particles), in that order.
  void reorder_local(const std::vector<std::size_t>& order);
};

// One row per field of Particles: the one place that says what each field is and where it goes.
// Particles' reordering, migration between ranks and the checkpoint all go through it, so a field
// added here travels and restarts with no other change (docs/architecture.md shows one added).
struct FieldSpec {
  const char* name;  // its dataset under the checkpoint's Particles/ group
  int components;    // 1, or 3 for a vector
  const char* unit;  // in code units
  const char* meaning;
  Presence presence;
  bool ghost;         // ghosts carry it (domain/exchange.cpp's GhostRecord)
  bool migrates;      // travels with a particle that changes rank
  bool checkpointed;  // stored in checkpoints
};
template <class T>
struct Field {
  FieldSpec spec;
  std::vector<T> Particles::*column;
};
inline const auto particle_fields = std::make_tuple(
    Field<ParticleId>{{"ID", 1, "", "unique, 0 to N - 1 in the order of the scene's bodies",
                       Presence::always, true, true, true},
                      &Particles::id},
    Field<Vec3>{{"Position", 3, "length", "position", Presence::always, true, true, true},
                &Particles::position},
    Field<Vec3>{{"Velocity", 3, "length / time", "velocity (leapfrog: the predicted full-step one)",
                 Presence::always, true, true, true},
                &Particles::velocity},
    Field<double>{{"Mass", 1, "mass", "mass", Presence::always, true, true, true},
                  &Particles::mass},
    Field<double>{{"SmoothingLength", 1, "length", "h of the last force evaluation",
                   Presence::always, true, false, true},
                  &Particles::smoothing_length},
    Field<double>{{"Density", 1, "mass / length^3",
                   "density of the last force evaluation; the next h follows from it",
                   Presence::always, false, true, true},
                  &Particles::density},
    Field<double>{
        {"Work", 1, "", "interactions counted at the last evaluation: the load-balance weight",
         Presence::always, false, true, true},
        &Particles::work},
    Field<double>{
        {"InternalEnergy", 1, "length^2 / time^2", "specific internal energy u (the adiabatic EOS)",
         Presence::internal_energy, false, true, true},
        &Particles::internal_energy},
    Field<Vec3>{{"HalfStepVelocity", 3, "length / time",
                 "leapfrog's half-step velocity, between drift and kick", Presence::half_step,
                 false, true, true},
                &Particles::half_step_velocity},
    Field<double>{
        {"HalfStepInternalEnergy", 1, "length^2 / time^2",
         "leapfrog's half-step u, between drift and kick", Presence::half_step, false, true, true},
        &Particles::half_step_internal_energy},
    Field<double>{{"StepLength", 1, "time",
                   "the particle's own step (individual time steps), between drift and kick",
                   Presence::step_length, false, true, true},
                  &Particles::step_length});

// The zero of a field's values (Eigen's vectors are not zeroed by their default constructor).
template <class T>
T zero_of() {
  if constexpr (std::is_same_v<T, Vec3>)
    return Vec3::Zero();
  else
    return T{};
}

// Calls visit(spec, column) for every row of particle_fields, column a pointer to member.
template <class Visit>
void for_each_field(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field.spec, field.column), ...); },
             particle_fields);
}

}  // namespace tidesph
