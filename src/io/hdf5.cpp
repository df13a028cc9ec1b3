#include "tidesph/io/hdf5.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

namespace tidesph::io::h5 {

namespace {

bool failed_close = false;

[[noreturn]] void fail(const std::string& what) { throw IoError(what); }

hid_t checked(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}

void checked_status(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

Handle property_list(hid_t cls) {
  return Handle(checked(H5Pcreate(cls), "HDF5: property list"), H5Pclose);
}

Handle scalar_space() {
  return Handle(checked(H5Screate(H5S_SCALAR), "HDF5: dataspace"), H5Sclose);
}

Handle simple_space(std::initializer_list<hsize_t> dims) {
  std::vector<hsize_t> d(dims);
  return Handle(
      checked(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), "HDF5: dataspace"),
      H5Sclose);
}

Handle string_type(std::size_t length) {
  Handle type(checked(H5Tcopy(H5T_C_S1), "HDF5: string type"), H5Tclose);
  checked_status(H5Tset_size(type.get(), std::max<std::size_t>(length, 1)), "HDF5: string type");
  checked_status(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "HDF5: string type");
  checked_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "HDF5: string type");
  return type;
}

void write_attribute_raw(hid_t location, const std::string& name, hid_t file_type,
                         hid_t memory_type, const Handle& space, const void* data) {
  const std::string what = "HDF5: cannot write attribute '" + name + "'";
  if (H5Aexists(location, name.c_str()) > 0)
    checked_status(H5Adelete(location, name.c_str()), what);
  Handle attribute(
      checked(H5Acreate2(location, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              what),
      H5Aclose);
  checked_status(H5Awrite(attribute.get(), memory_type, data), what);
}

template <class T>
void write_scalar(hid_t location, const std::string& name, hid_t type, T value) {
  write_attribute_raw(location, name, type, type, scalar_space(), &value);
}

template <class T>
void write_array(hid_t location, const std::string& name, hid_t type, std::span<const T> values) {
  write_attribute_raw(location, name, type, type, simple_space({values.size()}), values.data());
}

template <class T>
T read_scalar(hid_t location, const std::string& name, hid_t type) {
  const std::string what = "attribute '" + name + "' is missing or not a number";
  Handle attribute(checked(H5Aopen(location, name.c_str(), H5P_DEFAULT), what), H5Aclose);
  Handle space(checked(H5Aget_space(attribute.get()), what), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) fail(what);
  T value{};
  checked_status(H5Aread(attribute.get(), type, &value), what);
  return value;
}

std::string read_fixed_string(hid_t object, bool is_dataset, const std::string& name) {
  const std::string what = "'" + name + "' is missing or not a string";
  Handle type(checked(is_dataset ? H5Dget_type(object) : H5Aget_type(object), what), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0) fail(what);
  const std::size_t size = H5Tget_size(type.get());
  std::string text(size, '\0');
  Handle memory = string_type(size);
  if (is_dataset)
    checked_status(H5Dread(object, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), what);
  else
    checked_status(H5Aread(object, memory.get(), text.data()), what);
  const auto end = text.find('\0');
  if (end != std::string::npos) text.resize(end);
  return text;
}

// splitmix64's finaliser: a strong, cheap mix of 64 bits.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    close_ = other.close_;
    other.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_ && close_(id_) < 0 && close_ == &H5Fclose) failed_close = true;
  id_ = -1;
}

bool a_file_failed_to_close() { return failed_close; }

void agree(const domain::Communicator& comm, const std::string& problem) {
  const std::string first = comm.first_message(problem);
  if (!first.empty()) throw IoError(first);
}

void quiet_errors() {
  // TIDESPH_HDF5_ERRORS=1 keeps HDF5's error stack printing, to debug a file system problem.
  const char* keep = std::getenv("TIDESPH_HDF5_ERRORS");
  if (!keep || std::string(keep) != "1") H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Handle create_parallel(const std::string& path, const domain::Communicator& comm, bool sealed) {
  quiet_errors();
  Handle access = property_list(H5P_FILE_ACCESS);
  checked_status(domain::use_mpi_io(access.get(), comm), path + ": HDF5 MPI-IO driver");
  Handle creation = property_list(H5P_FILE_CREATE);
  if (sealed)
    checked_status(H5Pset_userblock(creation.get(), seal_bytes), path + ": HDF5 user block");
  return Handle(checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()),
                        path + ": cannot create the file"),
                H5Fclose);
}

Handle open_parallel(const std::string& path, const domain::Communicator& comm) {
  quiet_errors();
  Handle access = property_list(H5P_FILE_ACCESS);
  checked_status(domain::use_mpi_io(access.get(), comm), path + ": HDF5 MPI-IO driver");
  return Handle(
      checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, access.get()), path + ": cannot open the file"),
      H5Fclose);
}

Handle open_serial(const std::string& path) {
  quiet_errors();
  return Handle(checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                        path + ": not a readable HDF5 file"),
                H5Fclose);
}

void close_file(Handle& file, const std::string& path, const domain::Communicator& comm) {
  // H5F_SCOPE_GLOBAL syncs the MPI-IO file on every rank, so what each rank wrote is on
  // storage before rank 0 renames the file into place (publish).
  agree(comm, H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0 ? path + ": cannot flush the file" : "");
  const hid_t id = file.release();  // closed here, once, with its status
  const bool closed = H5Fclose(id) >= 0;
  if (!closed) failed_close = true;
  agree(comm, closed ? "" : path + ": cannot finish writing the file");
}

Handle create_group(hid_t location, const std::string& name) {
  return Handle(checked(H5Gcreate2(location, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        "HDF5: cannot create group '" + name + "'"),
                H5Gclose);
}

Handle open_group(hid_t location, const std::string& name) {
  return Handle(
      checked(H5Gopen2(location, name.c_str(), H5P_DEFAULT), "group '" + name + "' is missing"),
      H5Gclose);
}

bool has_link(hid_t location, const std::string& name) {
  return H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0;
}

void write_attribute(hid_t location, const std::string& name, double value) {
  write_scalar(location, name, H5T_NATIVE_DOUBLE, value);
}
void write_attribute(hid_t location, const std::string& name, std::int64_t value) {
  write_scalar(location, name, H5T_NATIVE_INT64, value);
}
void write_attribute(hid_t location, const std::string& name, std::uint64_t value) {
  write_scalar(location, name, H5T_NATIVE_UINT64, value);
}
void write_attribute(hid_t location, const std::string& name, std::int32_t value) {
  write_scalar(location, name, H5T_NATIVE_INT32, value);
}
void write_attribute(hid_t location, const std::string& name, const std::string& value) {
  Handle type = string_type(value.size());
  std::string padded = value;
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  write_attribute_raw(location, name, type.get(), type.get(), scalar_space(), padded.data());
}
void write_attribute(hid_t location, const std::string& name, std::span<const double> values) {
  write_array(location, name, H5T_NATIVE_DOUBLE, values);
}
void write_attribute(hid_t location, const std::string& name,
                     std::span<const std::int32_t> values) {
  write_array(location, name, H5T_NATIVE_INT32, values);
}
void write_attribute(hid_t location, const std::string& name,
                     std::span<const std::uint32_t> values) {
  write_array(location, name, H5T_NATIVE_UINT32, values);
}
void write_attribute(hid_t location, const std::string& name,
                     std::span<const std::uint64_t> values) {
  write_array(location, name, H5T_NATIVE_UINT64, values);
}

bool has_attribute(hid_t location, const std::string& name) {
  return H5Aexists(location, name.c_str()) > 0;
}
double read_double(hid_t location, const std::string& name) {
  return read_scalar<double>(location, name, H5T_NATIVE_DOUBLE);
}
std::vector<double> read_doubles(hid_t location, const std::string& name, std::size_t count) {
  const std::string what =
      "attribute '" + name + "' is missing or not " + std::to_string(count) + " numbers";
  Handle attribute(checked(H5Aopen(location, name.c_str(), H5P_DEFAULT), what), H5Aclose);
  Handle space(checked(H5Aget_space(attribute.get()), what), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(count)) fail(what);
  std::vector<double> values(count);
  checked_status(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, values.data()), what);
  return values;
}
std::int64_t read_int64(hid_t location, const std::string& name) {
  return read_scalar<std::int64_t>(location, name, H5T_NATIVE_INT64);
}
std::uint64_t read_uint64(hid_t location, const std::string& name) {
  return read_scalar<std::uint64_t>(location, name, H5T_NATIVE_UINT64);
}
std::string read_string(hid_t location, const std::string& name) {
  Handle attribute(
      checked(H5Aopen(location, name.c_str(), H5P_DEFAULT), "attribute '" + name + "' is missing"),
      H5Aclose);
  return read_fixed_string(attribute.get(), false, name);
}

void write_text(hid_t location, const std::string& name, const std::string& text,
                const domain::Communicator& comm) {
  const std::string what = "HDF5: cannot write dataset '" + name + "'";
  Handle type = string_type(text.size());
  Handle space = scalar_space();
  const hid_t id = H5Dcreate2(location, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT);
  agree(comm, id < 0 ? what : "");
  Handle dataset(id, H5Dclose);
  std::string padded = text;
  padded.resize(std::max<std::size_t>(text.size(), 1), '\0');
  // Every rank writes the same bytes (independent I/O to the same place).
  agree(comm, H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()) < 0
                  ? what
                  : "");
}

std::string read_text(hid_t location, const std::string& name) {
  Handle dataset(
      checked(H5Dopen2(location, name.c_str(), H5P_DEFAULT), "dataset '" + name + "' is missing"),
      H5Dclose);
  return read_fixed_string(dataset.get(), true, name);
}

RowBlock rank_block(const domain::Communicator& comm, std::uint64_t local_rows) {
  RowBlock block;
  block.rows = local_rows;
  block.first_row = comm.exclusive_sum(local_rows);
  block.total_rows = comm.sum(local_rows);
  block.comm = &comm;
  return block;
}

void write_rows(hid_t location, const std::string& name, const RowBlock& block, int columns,
                hid_t memory_type, const void* values) {
  const std::string what = "HDF5: cannot write dataset '" + name + "'";
  const auto cols = static_cast<hsize_t>(columns);
  Handle file_space =
      columns == 1 ? simple_space({block.total_rows}) : simple_space({block.total_rows, cols});
  const hid_t id = H5Dcreate2(location, name.c_str(), memory_type, file_space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT);
  agree(*block.comm, id < 0 ? what : "");
  Handle dataset(id, H5Dclose);
  // An empty dataset has no storage: a collective write to it fails at an undefined address.
  // total_rows is the same on every rank, so all skip together.
  if (block.total_rows == 0) return;
  Handle memory_space = simple_space({block.rows * cols});
  if (block.rows == 0) {
    checked_status(H5Sselect_none(file_space.get()), what);
    checked_status(H5Sselect_none(memory_space.get()), what);
  } else {
    const hsize_t start[2] = {block.first_row, 0};
    const hsize_t count[2] = {block.rows, cols};
    checked_status(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
        what);
  }
  Handle transfer = property_list(H5P_DATASET_XFER);
  checked_status(H5Pset_dxpl_mpio(transfer.get(), H5FD_MPIO_COLLECTIVE), what);
  static const double nothing[3] = {0, 0, 0};  // HDF5 wants a buffer even for no rows
  const herr_t written = H5Dwrite(dataset.get(), memory_type, memory_space.get(), file_space.get(),
                                  transfer.get(), values ? values : nothing);
  agree(*block.comm, written < 0 ? what : "");
}

Shape dataset_shape(hid_t location, const std::string& name) {
  const std::string what = "dataset '" + name + "' is missing or malformed";
  Handle dataset(checked(H5Dopen2(location, name.c_str(), H5P_DEFAULT), what), H5Dclose);
  Handle space(checked(H5Dget_space(dataset.get()), what), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 2) fail(what);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return {dims[0], rank == 2 ? dims[1] : 1};
}

void read_rows(hid_t location, const std::string& name, std::uint64_t first_row, std::uint64_t rows,
               int columns, hid_t memory_type, void* values, bool collective) {
  const std::string what = "dataset '" + name + "' cannot be read";
  Handle dataset(checked(H5Dopen2(location, name.c_str(), H5P_DEFAULT), what), H5Dclose);
  Handle file_space(checked(H5Dget_space(dataset.get()), what), H5Sclose);
  if (H5Sget_simple_extent_npoints(file_space.get()) == 0) {  // no storage to read (see write_rows)
    if (rows != 0) fail(what + " (it is empty)");
    return;
  }
  const auto cols = static_cast<hsize_t>(columns);
  Handle memory_space = simple_space({rows * cols});
  if (rows == 0) {
    checked_status(H5Sselect_none(file_space.get()), what);
    checked_status(H5Sselect_none(memory_space.get()), what);
  } else {
    const int rank = H5Sget_simple_extent_ndims(file_space.get());
    const hsize_t start[2] = {first_row, 0};
    const hsize_t count[2] = {rows, cols};
    if (rank != (columns == 1 ? 1 : 2)) fail(what + " (wrong shape)");
    checked_status(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
        what);
  }
  Handle transfer = property_list(H5P_DATASET_XFER);
  if (collective) checked_status(H5Pset_dxpl_mpio(transfer.get(), H5FD_MPIO_COLLECTIVE), what);
  double nothing[3];
  checked_status(H5Dread(dataset.get(), memory_type, memory_space.get(), file_space.get(),
                         transfer.get(), values ? values : nothing),
                 what);
}

std::uint64_t row_checksum(std::uint64_t first_row, std::uint64_t rows, std::size_t row_bytes,
                           const void* values) {
  const auto* bytes = static_cast<const unsigned char*>(values);
  std::uint64_t sum = 0;
  for (std::uint64_t r = 0; r < rows; ++r) {
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the row's bytes
    for (std::size_t b = 0; b < row_bytes; ++b) {
      h ^= bytes[r * row_bytes + b];
      h *= 1099511628211ULL;
    }
    sum += mix(h ^ mix(first_row + r));
  }
  return sum;
}

namespace {

// 64-bit words, each xor-ed in, multiplied by FNV's odd prime and its high bits folded down:
// every step is a bijection of the running value, so one damaged word always changes the
// digest, and the fold carries a change in the high bits into the low ones, which the next
// multiplication spreads again (without it two flips of bit 63 would cancel). The tail is
// zero-padded.
struct Digest {
  std::uint64_t value = 1469598103934665603ULL;
  void add(const unsigned char* bytes, std::size_t n) {
    for (std::size_t k = 0; k < n; k += 8) {
      std::uint64_t word = 0;
      std::memcpy(&word, bytes + k, std::min<std::size_t>(8, n - k));
      value = (value ^ word) * 1099511628211ULL;
      value ^= value >> 29;
    }
  }
};

// The digest of the bytes after the seal and their count; false if the file cannot be read.
bool digest_after_seal(const std::string& path, std::uint64_t& digest, std::uint64_t& length) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  std::vector<unsigned char> chunk(1 << 20);  // a multiple of 8: words never straddle chunks
  Digest d;
  length = 0;
  bool ok = std::fseek(file, static_cast<long>(seal_bytes), SEEK_SET) == 0;
  while (ok) {
    const std::size_t got = std::fread(chunk.data(), 1, chunk.size(), file);
    d.add(chunk.data(), got);
    length += got;
    if (got < chunk.size()) {
      ok = std::ferror(file) == 0;
      break;
    }
  }
  std::fclose(file);
  digest = d.value;
  return ok;
}

std::string seal_line(const std::string& kind, std::uint64_t length, std::uint64_t digest) {
  char line[160];
  std::snprintf(line, sizeof line, "tidesph %s seal 1: %llu bytes after %zu, digest %016llx\n",
                kind.c_str(), static_cast<unsigned long long>(length), seal_bytes,
                static_cast<unsigned long long>(digest));
  return line;
}

}  // namespace

std::string seal_file(const std::string& path, const std::string& kind) {
  std::uint64_t digest = 0, length = 0;
  if (!digest_after_seal(path, digest, length)) return path + ": cannot read it back to seal it";
  std::string block = seal_line(kind, length, digest);
  block.resize(seal_bytes, '\0');
  const int fd = ::open(path.c_str(), O_WRONLY);
  const bool ok =
      fd >= 0 && ::pwrite(fd, block.data(), block.size(), 0) == static_cast<ssize_t>(block.size());
  const std::string why = ok ? "" : std::strerror(errno);  // before close() can change errno
  const bool closed = fd < 0 || ::close(fd) == 0;
  if (!ok) return path + ": cannot write its seal (" + why + ")";
  return closed ? "" : path + ": cannot write its seal (" + std::strerror(errno) + ")";
}

SealCheck check_seal(const std::string& path, const std::string& kind) {
  SealCheck out;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    out.problem = "cannot be read";
    return out;
  }
  char block[seal_bytes] = {0};
  const std::size_t got = std::fread(block, 1, seal_bytes, file);
  std::fclose(file);
  const std::string head(block, strnlen(block, got));
  const std::string prefix = "tidesph " + kind + " seal 1: ";
  if (head.rfind(prefix, 0) != 0) {
    // A file made with room for a seal has HDF5's signature right after it: its seal is damaged
    // (never read as an unsealed file, which has the signature at its start).
    static const unsigned char hdf5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    unsigned char after_block[8] = {0};
    std::FILE* again = std::fopen(path.c_str(), "rb");
    const bool room = again && std::fseek(again, static_cast<long>(seal_bytes), SEEK_SET) == 0 &&
                      std::fread(after_block, 1, 8, again) == 8 &&
                      std::memcmp(after_block, hdf5_signature, 8) == 0;
    if (again) std::fclose(again);
    out.sealed = room;
    out.problem =
        room ? "its seal is damaged"
             : "no tidesph " + kind + " seal in its first " + std::to_string(seal_bytes) + " bytes";
    return out;
  }
  out.sealed = true;
  unsigned long long length = 0, digest = 0;
  std::size_t after = 0;
  char end = 0;
  if (std::sscanf(head.c_str() + prefix.size(), "%llu bytes after %zu, digest %16llx%c", &length,
                  &after, &digest, &end) != 4 ||
      after != seal_bytes || end != '\n' || head != seal_line(kind, length, digest)) {
    out.problem = "its seal is damaged";
    return out;
  }
  std::uint64_t actual_digest = 0, actual_length = 0;
  if (!digest_after_seal(path, actual_digest, actual_length))
    out.problem = "cannot be read";
  else if (actual_length != length)
    out.problem = std::to_string(actual_length) + " bytes after its seal, which says " +
                  std::to_string(length) + ": truncated, or changed after it was written";
  else if (actual_digest != digest)
    out.problem =
        "its bytes do not match its seal's digest: damaged, or changed after it was "
        "written";
  return out;
}

void finish_or_discard(const domain::Communicator& comm, const std::string& problem,
                       const std::string& temporary, const std::string& final_path) {
  try {
    agree(comm, problem);
  } catch (const IoError& e) {
    if (comm.is_root()) std::remove(temporary.c_str());
    throw IoError(final_path + ": " + e.what());
  }
  publish(comm, temporary, final_path);
}

void publish(const domain::Communicator& comm, const std::string& temporary,
             const std::string& final_path) {
  // Every rank has closed the file before this: the data is in the file system.
  comm.barrier();
  char problem[512] = {0};
  if (comm.is_root()) {
    auto report = [&](const char* step, const std::string& path) {
      std::snprintf(problem, sizeof problem, "%s: cannot %s (%s)", path.c_str(), step,
                    std::strerror(errno));
    };
    const int fd = ::open(temporary.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
      report("flush to disk", temporary);
    } else if (std::rename(temporary.c_str(), final_path.c_str()) != 0) {
      report("rename into place", final_path);
    } else {
      // The rename itself is durable once the directory is flushed.
      const std::string directory = std::filesystem::path(final_path).parent_path().string();
      const int dfd = ::open(directory.empty() ? "." : directory.c_str(), O_RDONLY);
      if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
      }
    }
    if (fd >= 0) ::close(fd);
    if (problem[0]) std::remove(temporary.c_str());
  }
  const std::string outcome = comm.broadcast(problem);
  if (!outcome.empty()) fail(outcome);
}

}  // namespace tidesph::io::h5
