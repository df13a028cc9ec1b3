#include "tidesph/core/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tidesph/core/constants.hpp"

namespace tidesph {

double free_fall_time(double gravitational_constant, double density) {
  return std::sqrt(3.0 * pi / (32.0 * gravitational_constant * density));
}

void Particles::drop_ghosts() {
  id.resize(n_local);
  position.resize(n_local);
  velocity.resize(n_local);
  mass.resize(n_local);
  smoothing_length.resize(n_local);
  ghost_owner.clear();
}

void Particles::add_local(ParticleId pid, const Vec3& x, const Vec3& v, double m, double rho,
                          double w, double u, const Vec3& v_half, double u_half, double step) {
  if (evolves_internal_energy) internal_energy.push_back(u);
  if (carries_half_step) {
    half_step_velocity.push_back(v_half);
    half_step_internal_energy.push_back(u_half);
  }
  if (carries_step_length) step_length.push_back(step);
  id.push_back(pid);
  position.push_back(x);
  velocity.push_back(v);
  mass.push_back(m);
  smoothing_length.push_back(0.0);
  density.push_back(rho);
  work.push_back(w);
  ++n_local;
}

namespace {
template <class T>
void apply_order(std::vector<T>& field, const std::vector<std::size_t>& order) {
  std::vector<T> sorted;
  sorted.reserve(order.size());
  for (std::size_t k : order) sorted.push_back(field[k]);
  field.swap(sorted);
}
}  // namespace

void Particles::reorder_local(const std::vector<std::size_t>& order) {
  drop_ghosts();
  apply_order(id, order);
  apply_order(position, order);
  apply_order(velocity, order);
  apply_order(mass, order);
  apply_order(smoothing_length, order);
  apply_order(density, order);
  apply_order(work, order);
  if (evolves_internal_energy) apply_order(internal_energy, order);
  if (carries_half_step) {
    apply_order(half_step_velocity, order);
    apply_order(half_step_internal_energy, order);
  }
  if (carries_step_length) apply_order(step_length, order);
  n_local = order.size();
}

void Particles::keep_local(const std::vector<bool>& keep) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n_local; ++i)
    if (keep[i]) order.push_back(i);
  reorder_local(order);
}

void Particles::sort_local_by_id() {
  std::vector<std::size_t> order(n_local);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  reorder_local(order);
}

}  // namespace tidesph
