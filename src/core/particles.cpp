#include "tidesph/core/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

#include "tidesph/core/constants.hpp"

namespace tidesph {

double free_fall_time(double gravitational_constant, double density) {
  return std::sqrt(3.0 * pi / (32.0 * gravitational_constant * density));
}

void Particles::drop_ghosts() {
  for_each_field([&](const FieldSpec& spec, auto column) {
    if (spec.ghost) (this->*column).resize(n_local);
  });
  ghost_owner.clear();
}

void Particles::add_local(ParticleId pid, const Vec3& x, const Vec3& v, double m, double rho,
                          double w, double u) {
  for_each_field([&](const FieldSpec& spec, auto column) {
    auto& values = this->*column;
    if (holds(spec.presence))
      values.push_back(zero_of<typename std::remove_reference_t<decltype(values)>::value_type>());
  });
  id.back() = pid;
  position.back() = x;
  velocity.back() = v;
  mass.back() = m;
  smoothing_length.back() = 0.0;
  density.back() = rho;
  work.back() = w;
  if (evolves_internal_energy) internal_energy.back() = u;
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
  for_each_field([&](const FieldSpec& spec, auto column) {
    if (holds(spec.presence)) apply_order(this->*column, order);
  });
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
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  reorder_local(order);
}

}  // namespace tidesph
