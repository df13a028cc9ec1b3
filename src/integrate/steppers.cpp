#include "tidesph/integrate/steppers.hpp"

namespace tidesph::integrate {

void rk4_step(const domain::Communicator& comm, const Physics& physics, Particles& particles,
              double dt, const Evaluation& first, Evaluation& scratch) {
  const std::size_t n = particles.n_local;
  const std::vector<Vec3> x0(particles.position.begin(), particles.position.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<Vec3> v0(particles.velocity.begin(), particles.velocity.begin() + static_cast<std::ptrdiff_t>(n));
  // Running sums of k1 + 2 k2 + 2 k3 + k4 for dx/dt = v and dv/dt = a.
  std::vector<Vec3> dx(v0);
  std::vector<Vec3> dv(first.acceleration);

  const double stage_fraction[3] = {0.5, 0.5, 1.0};
  const double weight[3] = {2.0, 2.0, 1.0};
  const std::vector<Vec3>* k_x = &v0;
  const std::vector<Vec3>* k_v = &first.acceleration;
  std::vector<Vec3> stage_velocity(n);
  for (int stage = 0; stage < 3; ++stage) {
    const double h = stage_fraction[stage] * dt;
    for (std::size_t i = 0; i < n; ++i) {
      particles.position[i] = x0[i] + h * (*k_x)[i];
      stage_velocity[i] = v0[i] + h * (*k_v)[i];
      particles.velocity[i] = stage_velocity[i];
    }
    evaluate_forces(comm, physics, particles, Extras::none, scratch);
    for (std::size_t i = 0; i < n; ++i) {
      dx[i] += weight[stage] * stage_velocity[i];
      dv[i] += weight[stage] * scratch.acceleration[i];
    }
    k_x = &stage_velocity;
    k_v = &scratch.acceleration;
  }
  for (std::size_t i = 0; i < n; ++i) {
    particles.position[i] = x0[i] + (dt / 6.0) * dx[i];
    particles.velocity[i] = v0[i] + (dt / 6.0) * dv[i];
  }
}

void open_leapfrog_step(Particles& particles, double dt, const Evaluation& first) {
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    particles.velocity[i] += (0.5 * dt) * first.acceleration[i];
    particles.position[i] += dt * particles.velocity[i];
  }
}

void close_leapfrog_step(Particles& particles, double dt, const Evaluation& first) {
  for (std::size_t i = 0; i < particles.n_local; ++i)
    particles.velocity[i] += (0.5 * dt) * first.acceleration[i];
}

}  // namespace tidesph::integrate
