#include "tidesph/app/checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "tidesph/core/errors.hpp"
#include "tidesph/core/version.hpp"
#include "tidesph/io/hdf5.hpp"
#include "tidesph/scene/initial_conditions.hpp"

namespace tidesph::app {

namespace {

namespace fs = std::filesystem;
const char* const format_name = "tidesph checkpoint";

// The datasets of a checkpoint and the shape each must have: `rows_of` names the dataset whose
// length it shares ("" for none).
struct DatasetSpec {
  const char* name;
  hid_t (*type)();
  std::size_t element_bytes;
  int columns;
  const char* rows_of;
};
hid_t f64() { return H5T_NATIVE_DOUBLE; }
hid_t u64() { return H5T_NATIVE_UINT64; }
hid_t i64() { return H5T_NATIVE_INT64; }
const DatasetSpec datasets[] = {
    {"Particles/ID", u64, 8, 1, ""},
    {"Particles/Position", f64, 8, 3, "Particles/ID"},
    {"Particles/Velocity", f64, 8, 3, "Particles/ID"},
    {"Particles/Mass", f64, 8, 1, "Particles/ID"},
    {"Particles/SmoothingLength", f64, 8, 1, "Particles/ID"},
    {"Particles/Density", f64, 8, 1, "Particles/ID"},
    {"Particles/Work", f64, 8, 1, "Particles/ID"},
    {"Accretion/ID", u64, 8, 1, ""},
    {"Accretion/Rank", i64, 8, 1, "Accretion/ID"},
    {"Accretion/Values", f64, 8, 7, "Accretion/ID"},  // time, mass, energy, lz, x, y, z
    {"Domain/Cuts", f64, 8, 5, ""},                     // axis, position, lower, upper, rank
    {"Domain/RankCounts", u64, 8, 1, ""},
};

template <class T>
void write_checked(const domain::Communicator& comm, hid_t file, const std::string& name,
                   const io::h5::RowBlock& block, int columns, const T* values) {
  io::h5::write_rows(file, name, block, columns, io::h5::native_type<T>(), values);
  std::uint64_t sum = io::h5::row_checksum(block.first_row, block.rows, sizeof(T) * static_cast<std::size_t>(columns), values);
  comm.sum(std::span<std::uint64_t>(&sum, 1));
  io::h5::Handle dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (dataset.get() < 0) throw IoError("HDF5: cannot reopen dataset '" + name + "'");
  io::h5::write_attribute(dataset.get(), "Checksum", sum);
}

std::uint64_t text_checksum(const std::string& text) {
  return io::h5::row_checksum(0, 1, text.size(), text.data());
}

std::string checkpoint_name(std::uint64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "checkpoint_%010llu.h5", static_cast<unsigned long long>(step));
  return name;
}

// The step of a file named like a checkpoint, or -1.
long long checkpoint_step(const fs::path& file) {
  static const std::regex pattern("checkpoint_([0-9]{10})\\.h5");
  std::smatch m;
  const std::string name = file.filename().string();
  if (!std::regex_match(name, m, pattern)) return -1;
  return std::stoll(m[1].str());
}

void remove_old_checkpoints(const std::string& directory, std::uint64_t step, std::int64_t keep) {
  std::vector<std::pair<long long, fs::path>> older;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const long long s = checkpoint_step(entry.path());
    if (s >= 0 && static_cast<std::uint64_t>(s) <= step) older.emplace_back(s, entry.path());
  }
  std::sort(older.begin(), older.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = static_cast<std::size_t>(keep); k < older.size(); ++k) fs::remove(older[k].second, ec);
}

}  // namespace

std::string write_checkpoint(const domain::Communicator& comm, const std::string& directory,
                             const std::string& scene_yaml, const RunState& state,
                             std::int64_t keep) {
  namespace h5 = io::h5;
  const std::string path = (fs::path(directory) / checkpoint_name(state.step)).string();
  const std::string temporary = path + ".tmp";
  const Particles& p = state.particles;
  std::string problem;
  try {
    h5::Handle file = h5::create_parallel(temporary, comm.raw());
    {  // every group and dataset handle is closed before the file (MPI-IO closes "semi")
    const hid_t f = file.get();
    h5::write_attribute(f, "Format", std::string(format_name));
    h5::write_attribute(f, "FormatVersion", checkpoint_format_version);
    h5::write_attribute(f, "Version", std::string(version()));
    h5::write_attribute(f, "Time", state.time);
    h5::write_attribute(f, "Step", state.step);
    h5::write_attribute(f, "PreviousDt", state.last_step.dt);
    h5::write_attribute(f, "PreviousLimiter", static_cast<std::int64_t>(state.last_step.limiter));
    h5::write_attribute(f, "PreviousLimitingParticle", state.last_step.particle);
    h5::write_attribute(f, "SmallestDt", state.smallest_dt);
    h5::write_attribute(f, "Evaluations", state.evaluations);
    h5::write_attribute(f, "InitialParticleCount", state.initial_particle_count);
    h5::write_attribute(f, "InitialGasMass", state.initial_gas_mass);
    h5::write_attribute(f, "PointMassMass", state.accretion.mass_bh);
    h5::write_attribute(f, "AccretedCount", state.accretion.n_accreted);
    h5::write_attribute(f, "AbsorbedEnergy", state.accretion.e_absorbed);
    h5::write_attribute(f, "AbsorbedLz", state.accretion.lz_absorbed);
    h5::write_attribute(f, "SnapshotsWritten", state.snapshots_written);
    h5::write_attribute(f, "NextSnapshotSlot", state.next_snapshot_slot);
    h5::write_attribute(f, "NextCheckpointSlot", state.next_checkpoint_slot);
    h5::write_attribute(f, "Ranks", static_cast<std::int64_t>(comm.size()));
    // The generator draws only the initial positions (scene/initial_conditions.cpp); its seed
    // is in the scene and nothing after t = 0 is random.
    h5::write_attribute(f, "RandomGenerator",
                        std::string("GSL mt19937, seeded by particles.seed; used only for t = 0"));

    h5::Handle code = h5::create_group(f, "Code");
    h5::write_text(code.get(), "Scene", scene_yaml);
    h5::Handle scene_text(H5Dopen2(code.get(), "Scene", H5P_DEFAULT), H5Dclose);
    h5::write_attribute(scene_text.get(), "Checksum", text_checksum(scene_yaml));

    h5::Handle particles = h5::create_group(f, "Particles");
    const h5::RowBlock block = h5::rank_block(comm.raw(), p.n_local);
    write_checked(comm, f, "Particles/ID", block, 1, p.id.data());
    write_checked(comm, f, "Particles/Position", block, 3, reinterpret_cast<const double*>(p.position.data()));
    write_checked(comm, f, "Particles/Velocity", block, 3, reinterpret_cast<const double*>(p.velocity.data()));
    write_checked(comm, f, "Particles/Mass", block, 1, p.mass.data());
    write_checked(comm, f, "Particles/SmoothingLength", block, 1, p.smoothing_length.data());
    write_checked(comm, f, "Particles/Density", block, 1, p.density.data());
    write_checked(comm, f, "Particles/Work", block, 1, p.work.data());

    // Global records: rank 0 writes them all, the others take part with no rows.
    h5::Handle accretion = h5::create_group(f, "Accretion");
    const std::size_t n_events = state.absorbed.size();
    std::vector<std::uint64_t> event_id;
    std::vector<std::int64_t> event_rank;
    std::vector<double> event_values;
    for (const auto& e : state.absorbed) {
      event_id.push_back(e.id);
      event_rank.push_back(e.rank);
      for (double v : {e.time, e.mass, e.energy, e.lz, e.position[0], e.position[1], e.position[2]})
        event_values.push_back(v);
    }
    const h5::RowBlock events{n_events, 0, comm.is_root() ? n_events : 0};
    write_checked(comm, f, "Accretion/ID", events, 1, event_id.data());
    write_checked(comm, f, "Accretion/Rank", events, 1, event_rank.data());
    write_checked(comm, f, "Accretion/Values", events, 7, event_values.data());

    h5::Handle domain = h5::create_group(f, "Domain");
    std::vector<double> cuts;
    for (const auto& c : state.decomposition.nodes())
      for (double v : {static_cast<double>(c.axis), c.position, static_cast<double>(c.lower),
                       static_cast<double>(c.upper), static_cast<double>(c.rank)})
        cuts.push_back(v);
    const std::size_t n_cuts = state.decomposition.nodes().size();
    write_checked(comm, f, "Domain/Cuts", h5::RowBlock{n_cuts, 0, comm.is_root() ? n_cuts : 0}, 5, cuts.data());
    const std::uint64_t mine = p.n_local;
    write_checked(comm, f, "Domain/RankCounts",
                  h5::RowBlock{static_cast<std::uint64_t>(comm.size()), static_cast<std::uint64_t>(comm.rank()), 1},
                  1, &mine);
    }
    h5::close_file(file, temporary);
  } catch (const IoError& e) {
    problem = e.what();
  }
  problem = comm.first_message(problem);
  if (!problem.empty()) {
    if (comm.is_root()) std::remove(temporary.c_str());
    throw IoError(path + ": " + problem);
  }
  h5::publish(comm.raw(), temporary, path);
  if (comm.is_root()) remove_old_checkpoints(directory, state.step, keep);
  return path;
}

std::string check_checkpoint(const std::string& path) {
  namespace h5 = io::h5;
  h5::quiet_errors();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "not a file";
  if (H5Fis_hdf5(path.c_str()) <= 0) return "not an HDF5 file (or truncated before its header)";
  try {
    h5::Handle file = h5::open_serial(path);
    const hid_t f = file.get();
    if (!h5::has_attribute(f, "Format")) {
      if (h5::has_link(f, "Header") && h5::has_link(f, "PartType0"))
        return "a snapshot, not a checkpoint (checkpoints are named checkpoint_*.h5)";
      return "an HDF5 file that is not a tidesph checkpoint";
    }
    if (h5::read_string(f, "Format") != format_name) return "an HDF5 file that is not a tidesph checkpoint";
    const std::int64_t format = h5::read_int64(f, "FormatVersion");
    if (format != checkpoint_format_version)
      return "checkpoint format version " + std::to_string(format) + "; this build reads version " +
             std::to_string(checkpoint_format_version);
    for (const char* a : {"Time", "PreviousDt", "SmallestDt", "InitialGasMass", "PointMassMass",
                          "AbsorbedEnergy", "AbsorbedLz"})
      h5::read_double(f, a);
    for (const char* a : {"Step", "PreviousLimitingParticle", "Evaluations", "InitialParticleCount",
                          "AccretedCount", "SnapshotsWritten", "NextSnapshotSlot", "NextCheckpointSlot"})
      h5::read_uint64(f, a);
    const std::int64_t limiter = h5::read_int64(f, "PreviousLimiter");
    if (limiter < 0 || limiter > static_cast<std::int64_t>(timestep::Limiter::end)) return "PreviousLimiter out of range";
    const std::int64_t ranks = h5::read_int64(f, "Ranks");

    const std::string scene = h5::read_text(f, "Code/Scene");
    h5::Handle scene_text(H5Dopen2(f, "Code/Scene", H5P_DEFAULT), H5Dclose);
    if (scene_text.get() < 0 || h5::read_uint64(scene_text.get(), "Checksum") != text_checksum(scene))
      return "the stored scene does not match its checksum: the file is damaged";

    for (const DatasetSpec& d : datasets) {
      const h5::Shape shape = h5::dataset_shape(f, d.name);
      if (shape.columns != static_cast<std::uint64_t>(d.columns)) return std::string(d.name) + " has the wrong shape";
      if (*d.rows_of && shape.rows != h5::dataset_shape(f, d.rows_of).rows)
        return std::string(d.name) + " and " + d.rows_of + " differ in length";
      std::vector<unsigned char> bytes(shape.rows * shape.columns * d.element_bytes);
      h5::read_rows(f, d.name, 0, shape.rows, d.columns, d.type(), bytes.data(), false);
      h5::Handle dataset(H5Dopen2(f, d.name, H5P_DEFAULT), H5Dclose);
      const std::uint64_t stored = h5::read_uint64(dataset.get(), "Checksum");
      if (h5::row_checksum(0, shape.rows, d.element_bytes * static_cast<std::size_t>(d.columns), bytes.data()) != stored)
        return std::string(d.name) + " does not match its checksum: the file is damaged";
    }
    const h5::Shape counts = h5::dataset_shape(f, "Domain/RankCounts");
    if (static_cast<std::int64_t>(counts.rows) != ranks) return "Domain/RankCounts does not have one entry per rank";
    const auto per_rank = h5::read_rows<std::uint64_t>(f, "Domain/RankCounts", 0, counts.rows, 1, false);
    std::uint64_t total = 0;
    for (auto c : per_rank) total += c;
    if (total != h5::dataset_shape(f, "Particles/ID").rows) return "Domain/RankCounts does not add up to the particles";
  } catch (const IoError& e) {
    return std::string("truncated or damaged: ") + e.what();
  }
  return "";
}

std::string locate_checkpoint(const std::string& path, std::vector<std::string>& skipped) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file or directory");
  if (!fs::is_directory(path, ec)) {
    const std::string problem = check_checkpoint(path);
    if (!problem.empty()) throw InputError(path + ": cannot restart from it: " + problem);
    return path;
  }
  std::vector<std::pair<long long, std::string>> candidates;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const long long s = checkpoint_step(entry.path());
    if (s >= 0) candidates.emplace_back(s, entry.path().string());
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [step, file] : candidates) {
    const std::string problem = check_checkpoint(file);
    if (problem.empty()) return file;
    skipped.push_back(file + ": " + problem);
  }
  throw InputError(path + ": no valid checkpoint (checkpoint_*.h5) in it" +
                   (skipped.empty() ? std::string() : "; skipped " + std::to_string(skipped.size()) +
                                                          " damaged: " + skipped.front()));
}

std::string checkpoint_scene(const std::string& path) {
  io::h5::Handle file = io::h5::open_serial(path);
  return io::h5::read_text(file.get(), "Code/Scene");
}

RunState read_checkpoint(const domain::Communicator& comm, const std::string& path) {
  namespace h5 = io::h5;
  RunState s;
  h5::Handle file = h5::open_parallel(path, comm.raw());
  const hid_t f = file.get();
  s.time = h5::read_double(f, "Time");
  s.step = h5::read_uint64(f, "Step");
  s.last_step.dt = h5::read_double(f, "PreviousDt");
  s.last_step.limiter = static_cast<timestep::Limiter>(h5::read_int64(f, "PreviousLimiter"));
  s.last_step.particle = h5::read_uint64(f, "PreviousLimitingParticle");
  s.smallest_dt = h5::read_double(f, "SmallestDt");
  s.evaluations = h5::read_uint64(f, "Evaluations");
  s.initial_particle_count = h5::read_uint64(f, "InitialParticleCount");
  s.initial_gas_mass = h5::read_double(f, "InitialGasMass");
  s.accretion.mass_bh = h5::read_double(f, "PointMassMass");
  s.accretion.n_accreted = h5::read_uint64(f, "AccretedCount");
  s.accretion.e_absorbed = h5::read_double(f, "AbsorbedEnergy");
  s.accretion.lz_absorbed = h5::read_double(f, "AbsorbedLz");
  s.snapshots_written = h5::read_uint64(f, "SnapshotsWritten");
  s.next_snapshot_slot = h5::read_uint64(f, "NextSnapshotSlot");
  s.next_checkpoint_slot = h5::read_uint64(f, "NextCheckpointSlot");
  const std::int64_t ranks = h5::read_int64(f, "Ranks");

  const std::uint64_t n = h5::dataset_shape(f, "Particles/ID").rows;
  std::uint64_t first = 0, count = 0;
  if (ranks == comm.size()) {
    const auto per_rank = h5::read_rows<std::uint64_t>(f, "Domain/RankCounts", 0, static_cast<std::uint64_t>(ranks), 1, true);
    for (int r = 0; r < comm.rank(); ++r) first += per_rank[static_cast<std::size_t>(r)];
    count = per_rank[static_cast<std::size_t>(comm.rank())];
    const std::uint64_t n_cuts = h5::dataset_shape(f, "Domain/Cuts").rows;
    const auto cuts = h5::read_rows<double>(f, "Domain/Cuts", 0, n_cuts, 5, true);
    std::vector<domain::Cut> nodes;
    for (std::uint64_t k = 0; k < n_cuts; ++k) {
      const double* c = &cuts[5 * k];
      nodes.push_back({static_cast<int>(c[0]), c[1], static_cast<int>(c[2]), static_cast<int>(c[3]),
                       static_cast<int>(c[4])});
    }
    s.decomposition = domain::Decomposition(std::move(nodes));
    s.decomposition_valid = true;
  } else {
    const auto [a, b] = scene::initial_block(n, comm.rank(), comm.size());
    first = a;
    count = b - a;
  }
  const auto id = h5::read_rows<std::uint64_t>(f, "Particles/ID", first, count, 1, true);
  const auto x = h5::read_rows<double>(f, "Particles/Position", first, count, 3, true);
  const auto v = h5::read_rows<double>(f, "Particles/Velocity", first, count, 3, true);
  const auto m = h5::read_rows<double>(f, "Particles/Mass", first, count, 1, true);
  const auto h = h5::read_rows<double>(f, "Particles/SmoothingLength", first, count, 1, true);
  const auto rho = h5::read_rows<double>(f, "Particles/Density", first, count, 1, true);
  const auto w = h5::read_rows<double>(f, "Particles/Work", first, count, 1, true);
  for (std::uint64_t k = 0; k < count; ++k) {
    s.particles.add_local(id[k], Vec3(x[3 * k], x[3 * k + 1], x[3 * k + 2]),
                          Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]), m[k], rho[k], w[k]);
    s.particles.smoothing_length[k] = h[k];
  }

  const std::uint64_t n_events = h5::dataset_shape(f, "Accretion/ID").rows;
  const auto event_id = h5::read_rows<std::uint64_t>(f, "Accretion/ID", 0, n_events, 1, true);
  const auto event_rank = h5::read_rows<std::int64_t>(f, "Accretion/Rank", 0, n_events, 1, true);
  const auto values = h5::read_rows<double>(f, "Accretion/Values", 0, n_events, 7, true);
  for (std::uint64_t k = 0; k < n_events; ++k) {
    const double* e = &values[7 * k];
    io::AccretionEvent event{};
    event.id = event_id[k];
    event.rank = static_cast<int>(event_rank[k]);
    event.time = e[0];
    event.mass = e[1];
    event.energy = e[2];
    event.lz = e[3];
    for (int d = 0; d < 3; ++d) event.position[d] = e[4 + d];
    s.absorbed.push_back(event);
  }
  return s;
}

}  // namespace tidesph::app
