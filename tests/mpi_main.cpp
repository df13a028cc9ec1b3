// GoogleTest main for MPI tests: every rank runs every test; rank 0 prints the usual report,
// other ranks print only their failures (prefixed with the rank), and the process fails if any
// rank failed.
#include <gtest/gtest.h>

#include <cstdio>

#include "tidesph/domain/communicator.hpp"

namespace {
class RankFailurePrinter : public ::testing::EmptyTestEventListener {
 public:
  explicit RankFailurePrinter(int rank) : rank_(rank) {}
  void OnTestPartResult(const ::testing::TestPartResult& result) override {
    if (result.failed())
      std::fprintf(stderr, "[rank %d] %s:%d: %s\n", rank_,
                   result.file_name() ? result.file_name() : "?", result.line_number(),
                   result.summary());
  }

 private:
  int rank_;
};
}  // namespace

int main(int argc, char** argv) {
  const tidesph::domain::MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  const tidesph::domain::Communicator world = mpi.world();
  const int rank = world.rank();
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(rank));
  }
  const bool failed = world.any(RUN_ALL_TESTS() != 0);
  return failed ? 1 : 0;
}
