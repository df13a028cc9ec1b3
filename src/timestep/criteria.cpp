#include "tidesph/timestep/criteria.hpp"

#include <algorithm>
#include <cmath>

#include "tidesph/core/constants.hpp"

namespace tidesph::timestep {

std::string_view limiter_name(Limiter limiter) {
  switch (limiter) {
    case Limiter::start: return "start";
    case Limiter::initial: return "initial";
    case Limiter::dT1: return "dT1";
    case Limiter::dT2: return "dT2";
    case Limiter::dT3: return "dT3";
    case Limiter::dT4: return "dT4";
    case Limiter::ext: return "ext";
    case Limiter::cap: return "cap";
    case Limiter::end: return "end";
    case Limiter::fixed: return "fixed";
  }
  return "?";
}

namespace {
void lower(Candidate& c, double dt, ParticleId particle) {
  if (dt < c.dt || (dt == c.dt && particle < c.particle)) c = {dt, particle};
}
}  // namespace

Candidates combine(const Candidates& a, const Candidates& b) {
  Candidates out = a;
  for (std::size_t k = 0; k < out.size(); ++k) lower(out[k], b[k].dt, b[k].particle);
  return out;
}

namespace {
// Particle i's five terms, in Candidates' order; infinity where a term gives no bound.
std::array<double, 5> particle_terms(const LocalFields& f, std::size_t i, const Constants& c,
                                     double gravitational_constant) {
  constexpr double none = std::numeric_limits<double>::infinity();
  std::array<double, 5> t{c.fffl * free_fall_time(gravitational_constant, f.density[i]), none,
                          c.frcv * f.approach_time[i], none, none};
  const double cs = f.sound_speed[i];
  if (cs > 0.0) {
    t[1] = c.fhcc * f.smoothing_length[i] / cs;
    t[3] = c.fhcv * f.separation[i] / cs;
  }
  if (c.fext > 0.0 && !f.external_step.empty()) t[4] = c.fext * f.external_step[i];
  return t;
}
}  // namespace

Candidates local_candidates(const LocalFields& f, const Constants& c,
                            double gravitational_constant) {
  Candidates out;
  for (std::size_t i = 0; i < f.id.size(); ++i) {
    const std::array<double, 5> t = particle_terms(f, i, c, gravitational_constant);
    for (std::size_t k = 0; k < t.size(); ++k) lower(out[k], t[k], f.id[i]);
  }
  return out;
}

double particle_step(const LocalFields& f, std::size_t i, const Constants& c,
                     double gravitational_constant) {
  const std::array<double, 5> t = particle_terms(f, i, c, gravitational_constant);
  return *std::min_element(t.begin(), t.end());
}

int level_for(double base, double bound, int shallowest) {
  int k = std::max(shallowest, 0);
  // base / 2^k exactly (a power-of-two scaling), against the bound.
  while (k <= deepest_level && std::ldexp(base, -k) > bound) ++k;
  return k;
}

int next_level(double base, double bound, int previous, std::int64_t tick) {
  int k = level_for(base, bound, previous - 1);
  while (k <= deepest_level && tick % (ticks_per_base >> k) != 0) ++k;
  return k;
}

StepChoice choose_step(const Candidates& global, const Constants& c, double previous_dt,
                       double time, double end_time) {
  StepChoice choice;
  if (previous_dt > 0.0) {
    choice = {c.growth_cap * previous_dt, Limiter::cap, no_particle, 0.0};
  } else {
    choice = {c.initial, Limiter::initial, no_particle, 0.0};
  }
  constexpr Limiter names[5] = {Limiter::dT1, Limiter::dT2, Limiter::dT3, Limiter::dT4,
                                Limiter::ext};
  for (std::size_t k = 0; k < global.size(); ++k)
    if (global[k].dt < choice.dt) choice = {global[k].dt, names[k], global[k].particle, 0.0};
  // Land on end_time; a sliver of under 1e-9 of a step left over is folded into this one.
  const double remaining = end_time - time;
  choice.proposed = choice.dt;
  if (choice.dt >= remaining * (1.0 - 1e-9))
    choice = {remaining, Limiter::end, no_particle, choice.dt};
  return choice;
}

StepChoice fixed_step(double dt, double time, double end_time) {
  const double remaining = end_time - time;
  if (dt >= remaining * (1.0 - 1e-9)) return {remaining, Limiter::end, no_particle, dt};
  return {dt, Limiter::fixed, no_particle, dt};
}

}  // namespace tidesph::timestep
