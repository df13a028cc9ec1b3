#pragma once
// Threads inside a rank (OpenMP). The force loops hand a rank's buckets of targets (or its
// targets) to the threads one at a time; each target's sums are computed by one thread, in the
// order they would be by one, so results are bit-identical whatever the thread count (asserted
// by tests/core/test_threads.cpp and tests/app/threads.sh).
//
// The thread count is OMP_NUM_THREADS where it is set, else 1: mpirun puts a rank on each core
// by default, and threads on top of that would only oversubscribe them (docs/getting-started.md).

#include <cstddef>
#include <exception>
#include <optional>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tidesph::core {

// OMP_NUM_THREADS where set, else 1. Called once at start (domain::MpiSession).
void use_default_thread_count();

// The threads the force loops run on (1 in a build without OpenMP).
int thread_count();

// The cores this process may run on (its CPU affinity: mpirun binds each rank to one core by
// default, where all of its threads would share that core).
int cores_available();

// A note for the run's start where the threads outnumber the cores they may use (empty
// otherwise): how to give each rank its cores.
std::string thread_binding_note();

// body(state, k) for every k in [0, n), on thread_count() threads, each with its own `state`
// from make_state() (scratch buffers); k is handed out one at a time, as the buckets' costs
// differ. The first exception a thread throws is rethrown here, once every thread has stopped.
template <class MakeState, class Body>
void parallel_for(std::size_t n, MakeState make_state, Body body) {
  if (n <= 1 || thread_count() == 1) {  // no parallel region at all: its cost shows at N = 400
    auto state = make_state();
    for (std::size_t k = 0; k < n; ++k) body(state, k);
    return;
  }
  std::exception_ptr failure;
  const auto keep_first = [&failure] {
#ifdef _OPENMP
#pragma omp critical(tidesph_parallel_for_failure)
#endif
    if (!failure) failure = std::current_exception();
  };
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    // Every thread reaches the loop below (a worksharing loop must be met by all of them), even
    // one whose state could not be made (out of memory): it then takes no k.
    std::optional<decltype(make_state())> state;
    try {
      state.emplace(make_state());
    } catch (...) {
      keep_first();
    }
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
    for (std::size_t k = 0; k < n; ++k) {
      if (!state) continue;
      try {
        body(*state, k);
      } catch (...) {
        keep_first();
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace tidesph::core
