#include "tidesph/timestep/criteria.hpp"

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

Candidates local_candidates(const LocalFields& f, const Constants& c, double gravitational_constant) {
  Candidates out;
  for (std::size_t i = 0; i < f.id.size(); ++i) {
    const ParticleId pid = f.id[i];
    lower(out[0], c.fffl * free_fall_time(gravitational_constant, f.density[i]), pid);
    const double cs = f.sound_speed[i];
    if (cs > 0.0) {
      lower(out[1], c.fhcc * f.smoothing_length[i] / cs, pid);
      lower(out[3], c.fhcv * f.separation[i] / cs, pid);
    }
    lower(out[2], c.frcv * f.approach_time[i], pid);
    if (c.fext > 0.0 && !f.external_step.empty()) lower(out[4], c.fext * f.external_step[i], pid);
  }
  return out;
}

StepChoice choose_step(const Candidates& global, const Constants& c, double previous_dt,
                       double time, double end_time) {
  StepChoice choice;
  if (previous_dt > 0.0) {
    choice = {c.growth_cap * previous_dt, Limiter::cap, no_particle, 0.0};
  } else {
    choice = {c.initial, Limiter::initial, no_particle, 0.0};
  }
  constexpr Limiter names[5] = {Limiter::dT1, Limiter::dT2, Limiter::dT3, Limiter::dT4, Limiter::ext};
  for (std::size_t k = 0; k < global.size(); ++k)
    if (global[k].dt < choice.dt) choice = {global[k].dt, names[k], global[k].particle, 0.0};
  // Land on end_time; a sliver of under 1e-9 of a step left over is folded into this one.
  const double remaining = end_time - time;
  choice.proposed = choice.dt;
  if (choice.dt >= remaining * (1.0 - 1e-9)) choice = {remaining, Limiter::end, no_particle, choice.dt};
  return choice;
}

StepChoice fixed_step(double dt, double time, double end_time) {
  const double remaining = end_time - time;
  if (dt >= remaining * (1.0 - 1e-9)) return {remaining, Limiter::end, no_particle, dt};
  return {dt, Limiter::fixed, no_particle, dt};
}

}  // namespace tidesph::timestep
