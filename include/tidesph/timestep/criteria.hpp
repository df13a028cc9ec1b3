#pragma once
// The seed's global time step (docs/physics.md §6, thesis 3.4.1-5):
//   dT = min(dT1, dT2, dT3, dT4, DTGMAX * PDT)
// Each rank proposes candidates from its own particles; rank 0 takes the minimum and applies the
// growth cap (choose_step in integrate/step.cpp). Both halves are pure functions here.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "tidesph/core/particles.hpp"

namespace tidesph::timestep {

enum class Limiter : std::uint8_t { start, initial, dT1, dT2, dT3, dT4, ext, cap, end, fixed };
std::string_view limiter_name(Limiter limiter);

inline constexpr ParticleId no_particle = std::numeric_limits<ParticleId>::max();

struct Candidate {
  double dt = std::numeric_limits<double>::infinity();
  ParticleId particle = no_particle;  // the particle that set it, for diagnostics
};

// dT1..dT4, then ext (the external-force criterion, our addition), in that order.
using Candidates = std::array<Candidate, 5>;

// The minimum of two candidate sets, ties broken by the smaller id so the result does not
// depend on the order of the ranks.
Candidates combine(const Candidates& a, const Candidates& b);

struct Constants {
  double fffl = 0.3;
  double fhcc = 0.3;
  double frcv = 0.3;
  double fhcv = 0.3;
  double growth_cap = 1.05;  // DTGMAX
  double initial = 0.01;     // first step's bound in place of DTGMAX * PDT
  double fext = 0.0;         // ext = fext * external step bound; 0 turns it off
};

// Candidates from local particles. sound_speed all zero (N-body mode) gives dT2 and dT4 no
// bound; zero relative speed gives dT3 none (docs/physics.md §6 decisions). dT1 uses the local
// free-fall time sqrt(3 pi / (32 G rho)), which is sqrt(rho0 / rho_max) when G = 3 pi / 32.
struct LocalFields {
  std::span<const ParticleId> id;
  std::span<const double> density;
  std::span<const double> smoothing_length;
  std::span<const double> sound_speed;
  std::span<const double> approach_time;  // from sph::pair_step_bounds
  std::span<const double> separation;     // from sph::pair_step_bounds
  std::span<const double> external_step;  // external::PointMass::step_bound; empty when off
};
Candidates local_candidates(const LocalFields& fields, const Constants& constants,
                            double gravitational_constant);

// Particle i's own bound: the smallest of its dT1..dT4 and ext terms above (individual steps).
double particle_step(const LocalFields& fields, std::size_t i, const Constants& constants,
                     double gravitational_constant);

// Individual time steps on a power-of-two hierarchy (Springel 2005, section 3; Price et al.
// 2018, section 2.3.4): a base step is `ticks_per_base` integer ticks, and a particle of level k
// takes steps of ticks_per_base >> k ticks, base / 2^k in time.
inline constexpr int deepest_level = 40;
inline constexpr std::int64_t ticks_per_base = std::int64_t{1} << deepest_level;

// The shallowest level whose step base / 2^k is at most `bound`, and at least `shallowest`; a
// bound under base / 2^deepest_level gives deepest_level + 1 (no level fits).
int level_for(double base, double bound, int shallowest = 0);

// The level of a particle whose step ends at `tick` (0 <= tick < ticks_per_base), whose last
// level was `previous` and whose criteria now bound its step by `bound`: the level for the bound,
// at most one shallower than `previous` (a step at most doubles), and deeper still until `tick`
// is a multiple of its step (steps stay aligned, so every particle ends on the base's end).
int next_level(double base, double bound, int previous, std::int64_t tick);

struct StepChoice {
  double dt = 0.0;
  Limiter limiter = Limiter::start;
  ParticleId particle = no_particle;
  // The step the criteria chose before it was shortened to land on end_time (= dt otherwise):
  // the growth cap's base when a finished run is extended (--restart --set time.end=LATER),
  // so that the sliver of a landing step does not throttle the steps after it.
  double proposed = 0.0;
};

// previous_dt <= 0 marks the first step, bounded by `initial`. The last step is shortened to
// land exactly on end_time.
StepChoice choose_step(const Candidates& global, const Constants& constants, double previous_dt,
                       double time, double end_time);

// time.dt_fixed: every step dt, landing on end_time as choose_step does.
StepChoice fixed_step(double dt, double time, double end_time);

}  // namespace tidesph::timestep
