#pragma once
// A thin layer over the HDF5 C API for snapshots and checkpoints: handles that close
// themselves, attributes, and blocks of rows that every rank writes or reads collectively
// through the MPI-IO driver, each rank its own hyperslab of one dataset (no gather to a root).
// Every failure is an IoError naming the file and the object.

#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tidesph/core/errors.hpp"
#include "tidesph/domain/communicator.hpp"

namespace tidesph::io::h5 {

// An HDF5 identifier and the function that releases it.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  void reset();
  // Gives up the identifier without closing it.
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Silences HDF5's own printing of its error stack (our messages say what failed).
void quiet_errors();

// Collective over `comm`: creates (truncating) or opens read-only one file with the MPI-IO
// driver. `path` names the file in errors. `sealed`: the file starts with room for a seal.
Handle create_parallel(const std::string& path, const domain::Communicator& comm,
                       bool sealed = false);
Handle open_parallel(const std::string& path, const domain::Communicator& comm);
// One process alone, read-only (rank 0 checks a checkpoint before the others open it).
Handle open_serial(const std::string& path);
// Collective: flushes a parallel file's data to storage on every rank (MPI_File_sync), then
// closes it; every rank learns of a failure on any.
void close_file(Handle& file, const std::string& path, const domain::Communicator& comm);
// True once closing a file has failed: HDF5 then keeps it half open, and its shutdown in
// MPI_Finalize would crash, so the program must end with MPI_Abort instead.
bool a_file_failed_to_close();

// Collective: throws IoError on every rank if `problem` is not empty on any (the first rank's
// message where it has one). Every collective step of a write ends with it, so a failure on one
// rank never leaves the others waiting in the next collective call.
void agree(const domain::Communicator& comm, const std::string& problem);

Handle create_group(hid_t location, const std::string& name);
Handle open_group(hid_t location, const std::string& name);
bool has_link(hid_t location, const std::string& name);

// Attributes: written with the same value by every rank that holds the file (HDF5 metadata
// writes are collective in parallel).
void write_attribute(hid_t location, const std::string& name, double value);
void write_attribute(hid_t location, const std::string& name, std::int64_t value);
void write_attribute(hid_t location, const std::string& name, std::uint64_t value);
void write_attribute(hid_t location, const std::string& name, std::int32_t value);
void write_attribute(hid_t location, const std::string& name, const std::string& value);
void write_attribute(hid_t location, const std::string& name, std::span<const double> values);
void write_attribute(hid_t location, const std::string& name, std::span<const std::int32_t> values);
void write_attribute(hid_t location, const std::string& name,
                     std::span<const std::uint32_t> values);
void write_attribute(hid_t location, const std::string& name,
                     std::span<const std::uint64_t> values);

bool has_attribute(hid_t location, const std::string& name);
double read_double(hid_t location, const std::string& name);
std::int64_t read_int64(hid_t location, const std::string& name);
std::uint64_t read_uint64(hid_t location, const std::string& name);
std::string read_string(hid_t location, const std::string& name);
// An attribute of exactly `count` doubles.
std::vector<double> read_doubles(hid_t location, const std::string& name, std::size_t count);

// A one-element string dataset (for text longer than an attribute should hold: the scene).
// Collective over comm.
void write_text(hid_t location, const std::string& name, const std::string& text,
                const domain::Communicator& comm);
std::string read_text(hid_t location, const std::string& name);

// Element types of row datasets.
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

// Where this rank's rows go in a dataset of `total_rows` rows.
struct RowBlock {
  std::uint64_t total_rows = 0;
  std::uint64_t first_row = 0;
  std::uint64_t rows = 0;
  const domain::Communicator* comm = nullptr;  // the ranks writing together
};
// Collective: every rank's block of `local_rows`, in rank order (an exclusive prefix sum).
RowBlock rank_block(const domain::Communicator& comm, std::uint64_t local_rows);

// Collective write of one dataset of total_rows x columns elements (1-D when columns == 1),
// this rank's rows at block.first_row. `values` holds block.rows * columns elements.
void write_rows(hid_t location, const std::string& name, const RowBlock& block, int columns,
                hid_t memory_type, const void* values);
template <class T>
void write_rows(hid_t location, const std::string& name, const RowBlock& block, int columns,
                std::span<const T> values) {
  write_rows(location, name, block, columns, native_type<T>(), values.data());
}

// Rows and columns of a dataset (columns 1 for a 1-D one).
struct Shape {
  std::uint64_t rows = 0;
  std::uint64_t columns = 0;
};
Shape dataset_shape(hid_t location, const std::string& name);

// Reads rows [first_row, first_row + rows) of a dataset; collective when the file is parallel.
void read_rows(hid_t location, const std::string& name, std::uint64_t first_row, std::uint64_t rows,
               int columns, hid_t memory_type, void* values, bool collective);
template <class T>
std::vector<T> read_rows(hid_t location, const std::string& name, std::uint64_t first_row,
                         std::uint64_t rows, int columns, bool collective) {
  std::vector<T> out(rows * static_cast<std::uint64_t>(columns));
  read_rows(location, name, first_row, rows, columns, native_type<T>(), out.data(), collective);
  return out;
}

// A checksum of rows that does not depend on how they are split among ranks: the sum, modulo
// 2^64, of a hash of each row's global index and bytes. Ranks add their parts.
std::uint64_t row_checksum(std::uint64_t first_row, std::uint64_t rows, std::size_t row_bytes,
                           const void* values);

// A file's seal: its first seal_bytes (an HDF5 user block, which the library skips) hold a line
// naming the file's kind, its length and a digest of every byte after the block. HDF5 1.10's own
// reader can fail on a damaged file in ways it cannot report (reads of freed memory, found by
// fuzzing its object headers), so a sealed file is checked whole before HDF5 reads any of it.
inline constexpr std::size_t seal_bytes = 512;

// One process alone, on a closed file made with room for a seal: writes it. "" or the problem.
std::string seal_file(const std::string& path, const std::string& kind);

struct SealCheck {
  bool sealed = false;  // the file has a seal of `kind`, or room for one (then damaged)
  std::string problem;  // "" when sealed and intact; else what is wrong (one line)
};
// One process alone: whether `path` is a sealed file of `kind` whose bytes match the seal.
SealCheck check_seal(const std::string& path, const std::string& kind);

// Makes a finished file durable and visible: rank 0 flushes `temporary` to disk, renames it
// over `final_path` (atomic on POSIX file systems) and flushes the directory. Collective; an
// IoError on every rank if it fails.
void publish(const domain::Communicator& comm, const std::string& temporary,
             const std::string& final_path);

// The end of writing a file through a temporary: if `problem` (what writing it threw, "" if
// nothing) is set on any rank, removes the temporary and throws IoError naming `final_path` on
// every rank; otherwise publishes it. Collective.
void finish_or_discard(const domain::Communicator& comm, const std::string& problem,
                       const std::string& temporary, const std::string& final_path);

}  // namespace tidesph::io::h5
