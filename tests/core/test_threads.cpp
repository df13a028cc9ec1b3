#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "tidesph/core/threads.hpp"

namespace tidesph::core {
namespace {

#ifdef _OPENMP
// Runs f with `threads` OpenMP threads, then restores the count.
template <class F>
void with_threads(int threads, F f) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  f();
  omp_set_num_threads(before);
}
#else
template <class F>
void with_threads(int, F f) {
  f();
}
#endif

// Every index once, whatever the thread count; at most one state per thread. A loop that
// skipped or repeated an index (a wrong schedule, a state shared between threads) fails here.
TEST(ParallelFor, VisitsEveryIndexOnceWithAStatePerThread) {
  for (int threads : {1, 2, 3, 5}) {
    with_threads(threads, [&] {
      constexpr std::size_t n = 1000;
      std::vector<std::atomic<int>> visits(n);
      std::atomic<int> states{0};
      struct State {
        int owner;
      };
      parallel_for(
          n, [&] { return State{states++}; },
          [&](State& s, std::size_t k) {
            EXPECT_GE(s.owner, 0);
            visits[k]++;
          });
      for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(visits[k].load(), 1) << k;
      EXPECT_GE(states.load(), 1);
      EXPECT_LE(states.load(), threads);
      EXPECT_EQ(thread_count(), threads);
    });
  }
}

// A body that throws on one index: the exception reaches the caller, once the threads have
// stopped, with its own message (an escaped exception would end the process instead).
TEST(ParallelFor, RethrowsWhatABodyThrows) {
  with_threads(2, [] {
    try {
      parallel_for(
          100, [] { return 0; },
          [](int&, std::size_t k) {
            if (k == 37) throw std::runtime_error("index 37");
          });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 37");
    }
  });
}

}  // namespace
}  // namespace tidesph::core
