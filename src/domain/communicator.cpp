#include "tidesph/domain/communicator.hpp"

#include <climits>
#include <cstdlib>
#include <string>

#include "tidesph/core/threads.hpp"

namespace tidesph::domain {

namespace {

int world_rank() {
  int rank = -1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

}  // namespace

void check_mpi(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char reason[MPI_MAX_ERROR_STRING] = {0};
  int length = 0;
  MPI_Error_string(code, reason, &length);
  throw MpiError(std::string(call) + " failed on rank " + std::to_string(world_rank()) + ": " +
                 std::string(reason, static_cast<std::size_t>(length)));
}

int mpi_count(std::size_t n, const char* call) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw MpiError(std::string(call) + " on rank " + std::to_string(world_rank()) + ": " +
                   std::to_string(n) +
                   " records in one call exceed MPI's count limit of 2^31 - 1 (run on more ranks)");
  return static_cast<int>(n);
}

void Communicator::inject_exchange_fault() const {
  static const int rank = [] {
    const char* text = std::getenv("TIDESPH_FAULT_THROW_IN_EXCHANGE");
    return text ? std::atoi(text) : -1;
  }();
  static bool thrown = false;
  if (rank == rank_ && !thrown) {
    thrown = true;
    throw MpiError("injected fault in an exchange (TIDESPH_FAULT_THROW_IN_EXCHANGE=" +
                   std::to_string(rank) + ") on rank " + std::to_string(rank_));
  }
}

RecordType::RecordType(std::size_t bytes) {
  check_mpi(MPI_Type_contiguous(mpi_count(bytes, "MPI_Type_contiguous"), MPI_BYTE, &type_),
            "MPI_Type_contiguous");
  check_mpi(MPI_Type_commit(&type_), "MPI_Type_commit");
}

RecordType::~RecordType() { MPI_Type_free(&type_); }

MpiSession::MpiSession(int& argc, char**& argv) {
  // Threads inside a rank (core/threads.hpp) never call MPI: only the main thread does.
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  core::use_default_thread_count();
  // Errors come back as codes, for check_mpi to report (the default aborts without a word).
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_set_errhandler(MPI_COMM_SELF, MPI_ERRORS_RETURN);
}
MpiSession::~MpiSession() { MPI_Finalize(); }
Communicator MpiSession::world() const { return Communicator::world(); }
void MpiSession::abort(int status) {
  MPI_Abort(MPI_COMM_WORLD, status);
  std::abort();  // MPI_Abort does not return; this tells the compiler so
}

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  check_mpi(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check_mpi(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
}
Communicator Communicator::world() { return Communicator(MPI_COMM_WORLD); }
Communicator Communicator::self() { return Communicator(MPI_COMM_SELF); }

void Communicator::sum(std::span<double> values) const {
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), mpi_count(values.size(), "MPI_Allreduce"),
                          MPI_DOUBLE, MPI_SUM, comm_),
            "MPI_Allreduce");
}
void Communicator::sum(std::span<std::uint64_t> values) const {
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), mpi_count(values.size(), "MPI_Allreduce"),
                          MPI_UINT64_T, MPI_SUM, comm_),
            "MPI_Allreduce");
}
void Communicator::min(std::span<double> values) const {
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), mpi_count(values.size(), "MPI_Allreduce"),
                          MPI_DOUBLE, MPI_MIN, comm_),
            "MPI_Allreduce");
}
void Communicator::max(std::span<double> values) const {
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), mpi_count(values.size(), "MPI_Allreduce"),
                          MPI_DOUBLE, MPI_MAX, comm_),
            "MPI_Allreduce");
}
double Communicator::sum(double value) const {
  sum(std::span<double>(&value, 1));
  return value;
}
std::uint64_t Communicator::sum(std::uint64_t value) const {
  sum(std::span<std::uint64_t>(&value, 1));
  return value;
}
double Communicator::max(double value) const {
  max(std::span<double>(&value, 1));
  return value;
}
double Communicator::min(double value) const {
  min(std::span<double>(&value, 1));
  return value;
}
bool Communicator::any(bool flag) const {
  int v = flag ? 1 : 0;
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce");
  return v != 0;
}

std::string Communicator::broadcast(const std::string& text, int root) const {
  unsigned long long length = text.size();
  check_mpi(MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, root, comm_), "MPI_Bcast");
  std::string out = rank_ == root ? text : std::string(length, '\0');
  check_mpi(MPI_Bcast(out.data(), mpi_count(length, "MPI_Bcast"), MPI_CHAR, root, comm_),
            "MPI_Bcast");
  return out;
}

std::string Communicator::first_message(const std::string& mine) const {
  int first = mine.empty() ? size_ : rank_;
  check_mpi(MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm_), "MPI_Allreduce");
  if (first == size_) return {};
  return broadcast(mine, first);
}

void Communicator::barrier() const { check_mpi(MPI_Barrier(comm_), "MPI_Barrier"); }

std::uint64_t Communicator::exclusive_sum(std::uint64_t value) const {
  std::uint64_t before = 0;
  check_mpi(MPI_Exscan(&value, &before, 1, MPI_UINT64_T, MPI_SUM, comm_), "MPI_Exscan");
  return rank_ == 0 ? 0 : before;  // MPI_Exscan leaves rank 0's result undefined
}

herr_t use_mpi_io(hid_t file_access, const Communicator& comm) {
  return H5Pset_fapl_mpio(file_access, comm.comm_, MPI_INFO_NULL);
}

std::vector<int> Communicator::allgather_counts(int mine) const {
  std::vector<int> counts(static_cast<std::size_t>(size_));
  check_mpi(MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_), "MPI_Allgather");
  return counts;
}

}  // namespace tidesph::domain
