#pragma once
// The one wrapper over MPI that the rest of the code sees. Physics modules receive a
// Communicator when they need a global number; they never name MPI_COMM_WORLD.

#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace tidesph::domain {

// MPI calls return their error codes (MpiSession sets MPI_ERRORS_RETURN) and every one is
// checked: a failed call throws MpiError naming the call, the rank and MPI's reason. It is not
// collective (the other ranks may be waiting in the call), so the program ends every rank
// (MpiSession::abort) with one line.
class MpiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
void check_mpi(int code, const char* call);
// A count for an MPI call: counts are ints, so more than 2^31 - 1 records in one call is refused
// (MpiError naming the call and the count) rather than wrapped.
int mpi_count(std::size_t n, const char* call);

// An MPI datatype of one record of `bytes` bytes, freed on destruction: counts then go in
// records, not bytes, so 10^7 particles do not overflow an int.
class RecordType {
 public:
  explicit RecordType(std::size_t bytes);
  ~RecordType();
  RecordType(const RecordType&) = delete;
  RecordType& operator=(const RecordType&) = delete;
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_;
};

// Bytes this rank sent and received through exchange and allgather, for the benchmarks.
struct Traffic {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
};

class Communicator;

// MPI for the life of the program: MPI_Init on construction, MPI_Finalize on destruction (after
// every Communicator of it is gone). abort() ends every rank at once, from one rank alone.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  // Every rank of the job.
  Communicator world() const;
  [[noreturn]] static void abort(int status);
};

class Communicator {
 public:
  explicit Communicator(MPI_Comm comm);
  // Every rank of the job, and this rank alone.
  static Communicator world();
  static Communicator self();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  // In-place element-wise reductions over all ranks.
  void sum(std::span<double> values) const;
  void sum(std::span<std::uint64_t> values) const;
  void min(std::span<double> values) const;
  void max(std::span<double> values) const;
  double sum(double value) const;
  std::uint64_t sum(std::uint64_t value) const;
  double max(double value) const;
  double min(double value) const;
  bool any(bool flag) const;
  // The sum of `value` over the ranks below this one (0 on rank 0).
  std::uint64_t exclusive_sum(std::uint64_t value) const;

  // The string of rank `root`, on every rank.
  std::string broadcast(const std::string& text, int root = 0) const;
  // The non-empty message of the lowest rank that has one, on every rank ("" if none has).
  std::string first_message(const std::string& mine) const;
  void barrier() const;

  const Traffic& traffic() const { return traffic_; }
  void reset_traffic() const { traffic_ = Traffic{}; }

  // Sends outgoing[r] to rank r and returns what arrived, grouped by source rank in ascending
  // order. Counts go by MPI_Alltoall; the payload point to point, only between ranks that have
  // something for each other.
  // With `sources`, also the rank each record came from.
  template <class Record>
  std::vector<Record> exchange(const std::vector<std::vector<Record>>& outgoing,
                               std::vector<int>* sources = nullptr) const {
    static_assert(std::is_trivially_copyable_v<Record>);
    RecordType type(sizeof(Record));
    return exchange_raw(outgoing, 1, type.get(), sources);
  }
  // The same for records of `width` values each, laid end to end (records whose fields are
  // chosen at run time: domain/exchange.cpp's migration).
  template <class Value>
  std::vector<Value> exchange_rows(const std::vector<std::vector<Value>>& outgoing,
                                   std::size_t width) const {
    static_assert(std::is_trivially_copyable_v<Value>);
    RecordType type(sizeof(Value) * width);
    return exchange_raw(outgoing, width, type.get(), nullptr);
  }

  // Every rank's records, concatenated in rank order; with `counts`, also how many each sent.
  template <class Record>
  std::vector<Record> allgather(const std::vector<Record>& mine,
                                std::vector<int>* counts_out = nullptr) const {
    static_assert(std::is_trivially_copyable_v<Record>);
    RecordType type(sizeof(Record));
    std::vector<int> counts = allgather_counts(mpi_count(mine.size(), "MPI_Allgatherv"));
    if (counts_out) *counts_out = counts;
    std::vector<int> offsets(counts.size(), 0);
    std::size_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      offsets[r] = mpi_count(total, "MPI_Allgatherv");  // displacements are ints too
      total += static_cast<std::size_t>(counts[r]);
    }
    std::vector<Record> all(total);
    traffic_.sent += sizeof(Record) * mine.size() * static_cast<std::size_t>(size_ - 1);
    traffic_.received += sizeof(Record) * (total - mine.size());
    check_mpi(MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), type.get(), all.data(),
                             counts.data(), offsets.data(), type.get(), comm_),
              "MPI_Allgatherv");
    return all;
  }

  // Rank 0 receives every rank's record in rank order; other ranks get an empty vector.
  template <class Record>
  std::vector<Record> gather_to_root(const Record& mine) const {
    static_assert(std::is_trivially_copyable_v<Record>);
    RecordType type(sizeof(Record));
    std::vector<Record> all(is_root() ? static_cast<std::size_t>(size_) : 0);
    check_mpi(MPI_Gather(&mine, 1, type.get(), all.data(), 1, type.get(), 0, comm_), "MPI_Gather");
    return all;
  }

  // Rank 0's record, on every rank.
  template <class Record>
  void broadcast_record(Record& record) const {
    static_assert(std::is_trivially_copyable_v<Record>);
    check_mpi(MPI_Bcast(&record, static_cast<int>(sizeof(Record)), MPI_BYTE, 0, comm_),
              "MPI_Bcast");
  }

 private:
  friend herr_t use_mpi_io(hid_t file_access, const Communicator& comm);
  // A fault-injection hook for the tests: with TIDESPH_FAULT_THROW_IN_EXCHANGE=R, rank R throws
  // at the start of its first exchange, while the others wait in it.
  void inject_exchange_fault() const;
  std::vector<int> allgather_counts(int mine) const;

  template <class Record>
  std::vector<Record> exchange_raw(const std::vector<std::vector<Record>>& outgoing,
                                   std::size_t width, MPI_Datatype type,
                                   std::vector<int>* sources) const {
    std::vector<int> send_counts(static_cast<std::size_t>(size_)), recv_counts(send_counts.size());
    for (int r = 0; r < size_; ++r)
      send_counts[static_cast<std::size_t>(r)] =
          mpi_count(outgoing[static_cast<std::size_t>(r)].size() / width, "MPI_Isend");
    inject_exchange_fault();
    check_mpi(MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_),
              "MPI_Alltoall");
    std::vector<std::size_t> offsets(recv_counts.size() + 1, 0);
    for (std::size_t r = 0; r < recv_counts.size(); ++r)
      offsets[r + 1] = offsets[r] + static_cast<std::size_t>(recv_counts[r]);
    std::vector<Record> incoming(offsets.back() * width);
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      traffic_.sent += sizeof(Record) * outgoing[static_cast<std::size_t>(r)].size();
      traffic_.received += sizeof(Record) * width *
                           static_cast<std::size_t>(recv_counts[static_cast<std::size_t>(r)]);
    }
    std::vector<MPI_Request> requests;
    for (int r = 0; r < size_; ++r) {
      const auto ur = static_cast<std::size_t>(r);
      if (recv_counts[ur] > 0) {
        requests.emplace_back();
        check_mpi(MPI_Irecv(incoming.data() + offsets[ur] * width, recv_counts[ur], type, r,
                            exchange_tag, comm_, &requests.back()),
                  "MPI_Irecv");
      }
    }
    for (int r = 0; r < size_; ++r) {
      const auto ur = static_cast<std::size_t>(r);
      if (send_counts[ur] > 0) {
        requests.emplace_back();
        check_mpi(MPI_Isend(outgoing[ur].data(), send_counts[ur], type, r, exchange_tag, comm_,
                            &requests.back()),
                  "MPI_Isend");
      }
    }
    check_mpi(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE),
              "MPI_Waitall");
    if (sources) {
      sources->resize(offsets.back());
      for (std::size_t r = 0; r < recv_counts.size(); ++r)
        std::fill(sources->begin() + static_cast<std::ptrdiff_t>(offsets[r]),
                  sources->begin() + static_cast<std::ptrdiff_t>(offsets[r + 1]),
                  static_cast<int>(r));
    }
    return incoming;
  }

  static constexpr int exchange_tag = 7001;
  MPI_Comm comm_;
  mutable Traffic traffic_;
  int rank_ = 0;
  int size_ = 1;
};

// Sets HDF5's MPI-IO driver over `comm`'s ranks on a file-access property list (io/hdf5.cpp's
// parallel files): the one place where MPI's communicator is handed to another library.
herr_t use_mpi_io(hid_t file_access, const Communicator& comm);

}  // namespace tidesph::domain
