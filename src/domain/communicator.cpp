#include "tidesph/domain/communicator.hpp"

#include <cstdlib>

namespace tidesph::domain {

RecordType::RecordType(std::size_t bytes) {
  MPI_Type_contiguous(static_cast<int>(bytes), MPI_BYTE, &type_);
  MPI_Type_commit(&type_);
}

RecordType::~RecordType() { MPI_Type_free(&type_); }

MpiSession::MpiSession(int& argc, char**& argv) { MPI_Init(&argc, &argv); }
MpiSession::~MpiSession() { MPI_Finalize(); }
Communicator MpiSession::world() const { return Communicator::world(); }
void MpiSession::abort(int status) {
  MPI_Abort(MPI_COMM_WORLD, status);
  std::abort();  // MPI_Abort does not return; this tells the compiler so
}

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}
Communicator Communicator::world() { return Communicator(MPI_COMM_WORLD); }
Communicator Communicator::self() { return Communicator(MPI_COMM_SELF); }

void Communicator::sum(std::span<double> values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM,
                comm_);
}
void Communicator::sum(std::span<std::uint64_t> values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T, MPI_SUM,
                comm_);
}
void Communicator::min(std::span<double> values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MIN,
                comm_);
}
void Communicator::max(std::span<double> values) const {
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX,
                comm_);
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
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, comm_);
  return v != 0;
}

std::string Communicator::broadcast(const std::string& text, int root) const {
  unsigned long long length = text.size();
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, root, comm_);
  std::string out = rank_ == root ? text : std::string(length, '\0');
  MPI_Bcast(out.data(), static_cast<int>(length), MPI_CHAR, root, comm_);
  return out;
}

std::string Communicator::first_message(const std::string& mine) const {
  int first = mine.empty() ? size_ : rank_;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm_);
  if (first == size_) return {};
  return broadcast(mine, first);
}

void Communicator::barrier() const { MPI_Barrier(comm_); }

std::uint64_t Communicator::exclusive_sum(std::uint64_t value) const {
  std::uint64_t before = 0;
  MPI_Exscan(&value, &before, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : before;  // MPI_Exscan leaves rank 0's result undefined
}

herr_t use_mpi_io(hid_t file_access, const Communicator& comm) {
  return H5Pset_fapl_mpio(file_access, comm.comm_, MPI_INFO_NULL);
}

std::vector<int> Communicator::allgather_counts(int mine) const {
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  return counts;
}

}  // namespace tidesph::domain
