#include "tidesph/integrate/integrator.hpp"

namespace tidesph::integrate {

StepTaken take_step(const Integrator& integrator, const domain::Communicator& comm,
                    const Physics& physics, Particles& particles, external::PointMassState& hole,
                    const StepRequest& request, const Evaluation& first, Evaluation& scratch) {
  const double dt = request.choice.dt;
  return std::visit(
      [&](const auto& method) -> StepTaken {
        using Method = std::decay_t<decltype(method)>;
        StepTaken taken;
        taken.dt = dt;
        taken.smallest = dt;
        if constexpr (std::is_same_v<Method, RungeKutta4>) {
          rk4_step(comm, physics, particles, hole, dt, first, scratch);
          taken.evaluations = 3;
          taken.updates = 3 * request.particles;
        } else if constexpr (std::is_same_v<Method, Leapfrog>) {
          open_leapfrog_step(particles, hole, physics, dt, first);
          taken.closing_kick_pending = true;
        } else {
          const BlockStep block = block_leapfrog_step(
              comm, physics, particles, hole, request.choice, method.levels, request.previous_dt,
              request.time, request.end_time, method.dt_min, first, scratch);
          taken.dt = block.base;
          taken.smallest = block.smallest;
          taken.closing_kick_pending = true;
          taken.evaluations = block.evaluations;
          taken.updates = block.updates;
          if (block.base == request.end_time - request.time) {
            taken.lands_on_end = true;
            // A landing base's own sliver is no step of the criteria; its deeper levels are.
            taken.smallest_is_a_step = block.deepest > 0;
          }
        }
        return taken;
      },
      integrator);
}

}  // namespace tidesph::integrate
