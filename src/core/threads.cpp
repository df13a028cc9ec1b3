#include "tidesph/core/threads.hpp"

#include <sched.h>

#include <cstdlib>

namespace tidesph::core {

void use_default_thread_count() {
#ifdef _OPENMP
  if (std::getenv("OMP_NUM_THREADS") == nullptr) omp_set_num_threads(1);
#endif
}

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

int cores_available() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return CPU_COUNT(&set);
}

std::string thread_binding_note() {
  const int threads = thread_count(), cores = cores_available();
  if (threads <= cores) return "";
  return std::to_string(threads) + " threads a rank share " + std::to_string(cores) +
         (cores == 1 ? " core" : " cores") +
         " (mpirun binds each rank to one core by default); give each rank its own: mpirun "
         "--map-by slot:PE=" +
         std::to_string(threads) + " -x OMP_NUM_THREADS ...";
}

}  // namespace tidesph::core
