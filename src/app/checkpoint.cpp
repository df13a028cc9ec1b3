#include "tidesph/app/checkpoint.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <regex>
#include <thread>
#include <type_traits>

#include "tidesph/core/errors.hpp"
#include "tidesph/core/version.hpp"
#include "tidesph/io/hdf5.hpp"
#include "tidesph/scene/initial_conditions.hpp"

namespace tidesph::app {

namespace {

namespace fs = std::filesystem;
const char* const format_name = "tidesph checkpoint";
const char* const seal_kind = "checkpoint";

// Checkpoints before format 5 have no seal: read only when the user says so, since HDF5 itself
// may then meet a damaged file unchecked.
bool read_unsealed() {
  const char* value = std::getenv("TIDESPH_RESTART_UNSEALED");
  return value && std::string(value) == "1";
}

// The datasets of a checkpoint and the shape each must have: `rows_of` names the dataset whose
// length it shares ("" for none). An optional one is written only by runs that use it (a
// scene pays nothing for what it does not switch on) and reads as zeros where absent.
struct DatasetSpec {
  std::string name;
  hid_t (*type)();
  std::size_t element_bytes;
  int columns;
  std::string rows_of;
  bool optional = false;
};
hid_t f64() { return H5T_NATIVE_DOUBLE; }
hid_t u64() { return H5T_NATIVE_UINT64; }
hid_t i64() { return H5T_NATIVE_INT64; }

// The particles' datasets come from particle_fields; the optional ones are those held only
// while a flag says so. Format 3 kept leapfrog's half-step v and u in one dataset of 4 columns,
// still read (read_checkpoint).
const char* const legacy_half_step = "Particles/HalfStep";
std::vector<DatasetSpec> checkpoint_datasets() {
  std::vector<DatasetSpec> out;
  for_each_field([&](const FieldSpec& spec, auto column) {
    using T = typename std::remove_reference_t<decltype(Particles{}.*column)>::value_type;
    // Every particle dataset has as many rows as Particles/ID.
    if (!spec.checkpointed) return;
    out.push_back({std::string("Particles/") + spec.name, std::is_same_v<T, ParticleId> ? u64 : f64,
                   8, spec.components, std::string(spec.name) == "ID" ? "" : "Particles/ID",
                   spec.presence != Presence::always});
  });
  out.push_back({legacy_half_step, f64, 8, 4, "Particles/ID", true});
  out.push_back({"Accretion/ID", u64, 8, 1, ""});
  out.push_back({"Accretion/Rank", i64, 8, 1, "Accretion/ID"});
  out.push_back(
      {"Accretion/Values", f64, 8, 7, "Accretion/ID"});  // time, mass, energy, lz, x, y, z
  out.push_back({"Domain/Cuts", f64, 8, 5, ""});         // axis, position, lower, upper, rank
  out.push_back({"Domain/RankCounts", u64, 8, 1, ""});
  return out;
}

// Whether a checkpoint of `state` stores the fields of `presence`: leapfrog's half-step values
// and the particles' own steps only between a step's drift and its closing kick. Each flag is
// the same on every rank (the scene's EOS; the run's step), as collective writes need.
bool stored(const RunState& state, Presence presence) {
  const Particles& p = state.particles;
  switch (presence) {
    case Presence::always: return true;
    case Presence::internal_energy: return p.evolves_internal_energy;
    case Presence::half_step: return state.half_kick_pending;
    case Presence::step_length: return state.half_kick_pending && p.carries_step_length;
  }
  return false;
}

const double* values_of(const std::vector<Vec3>& column) {
  return reinterpret_cast<const double*>(column.data());
}
template <class T>
const T* values_of(const std::vector<T>& column) {
  return column.data();
}

// Rows [first, first + count) of a particle dataset into `column`.
template <class T>
void read_column(hid_t f, const std::string& name, std::uint64_t first, std::uint64_t count,
                 int components, std::vector<T>& column) {
  if constexpr (std::is_same_v<T, Vec3>) {
    const auto flat = io::h5::read_rows<double>(f, name, first, count, components, true);
    column.resize(count);
    for (std::uint64_t k = 0; k < count; ++k)
      column[k] = Vec3(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]);
  } else {
    column = io::h5::read_rows<T>(f, name, first, count, components, true);
  }
}

// The run state's scalars: attributes of the file's root, in this order, covered by one
// checksum ("StateChecksum") as each dataset is by its own.
const char* const double_names[] = {
    "Time",          "PreviousDt",     "PreviousProposedDt", "SmallestDt",    "InitialGasMass",
    "PointMassMass", "AbsorbedEnergy", "AbsorbedLz",         "SnapshotEvery", "CheckpointEvery"};
const char* const count_names[] = {
    "Step",          "PreviousLimitingParticle", "Evaluations",      "InitialParticleCount",
    "AccretedCount", "SnapshotsWritten",         "NextSnapshotSlot", "NextCheckpointSlot",
    "RandomDraws"};
const char* const signed_names[] = {"FormatVersion", "PreviousLimiter", "Ranks", "HalfKickPending"};
constexpr std::size_t n_doubles = std::size(double_names);
constexpr std::size_t n_counts = std::size(count_names);
constexpr std::size_t n_signed = std::size(signed_names);

struct Scalars {
  std::array<double, n_doubles> doubles{};
  std::array<std::uint64_t, n_counts> counts{};
  std::array<std::int64_t, n_signed> signed_values{};

  std::uint64_t checksum() const {
    std::vector<unsigned char> bytes(sizeof doubles + sizeof counts + sizeof signed_values);
    std::memcpy(bytes.data(), doubles.data(), sizeof doubles);
    std::memcpy(bytes.data() + sizeof doubles, counts.data(), sizeof counts);
    std::memcpy(bytes.data() + sizeof doubles + sizeof counts, signed_values.data(),
                sizeof signed_values);
    return io::h5::row_checksum(0, 1, bytes.size(), bytes.data());
  }
  void write(hid_t f) const {
    for (std::size_t k = 0; k < n_doubles; ++k)
      io::h5::write_attribute(f, double_names[k], doubles[k]);
    for (std::size_t k = 0; k < n_counts; ++k)
      io::h5::write_attribute(f, count_names[k], counts[k]);
    for (std::size_t k = 0; k < n_signed; ++k)
      io::h5::write_attribute(f, signed_names[k], signed_values[k]);
    io::h5::write_attribute(f, "StateChecksum", checksum());
  }
  static Scalars read(hid_t f) {
    Scalars s;
    for (std::size_t k = 0; k < n_doubles; ++k)
      s.doubles[k] = io::h5::read_double(f, double_names[k]);
    for (std::size_t k = 0; k < n_counts; ++k) s.counts[k] = io::h5::read_uint64(f, count_names[k]);
    for (std::size_t k = 0; k < n_signed; ++k)
      s.signed_values[k] = io::h5::read_int64(f, signed_names[k]);
    return s;
  }
};

// PointMassState is an attribute beside the scalars, with its own checksum (added after format
// 3 files with the state but no checksum were written: those are read unchecked).
std::uint64_t point_mass_checksum(const double* hole) {
  return io::h5::row_checksum(0, 1, 9 * sizeof(double), hole);
}

// EnergyGuardState likewise (added within format 3; a file without it restarts the guard's
// memory afresh): seen (0 or 1), the lowest E, its scale and time, the previous state's scale,
// the largest ratio so far.
constexpr std::size_t energy_guard_values = 6;
std::array<double, energy_guard_values> energy_guard_state(
    const diagnostics::EnergyGuardMemory& m) {
  return {m.seen ? 1.0 : 0.0, m.low_energy,     m.low_scale,
          m.low_time,         m.previous_scale, m.largest_ratio};
}
std::uint64_t energy_guard_checksum(const double* values) {
  return io::h5::row_checksum(0, 1, energy_guard_values * sizeof(double), values);
}

// Each scalar's slot in Scalars beside its field in RunState, once, in the order of the names
// above: writing and reading a checkpoint go through this one list, so they cannot disagree.
template <class State, class Visit>
void for_each_scalar(Scalars& out, State& s, Visit visit) {
  auto& d = out.doubles;
  auto& c = out.counts;
  visit(d[0], s.time);
  visit(d[1], s.last_step.dt);
  visit(d[2], s.last_step.proposed);
  visit(d[3], s.smallest_dt);
  visit(d[4], s.initial_gas_mass);
  visit(d[5], s.accretion.mass_bh);
  visit(d[6], s.accretion.e_absorbed);
  visit(d[7], s.accretion.lz_absorbed);
  visit(d[8], s.snapshot_every);
  visit(d[9], s.checkpoint_every);
  visit(c[0], s.step);
  visit(c[1], s.last_step.particle);
  visit(c[2], s.evaluations);
  visit(c[3], s.initial_particle_count);
  visit(c[4], s.accretion.n_accreted);
  visit(c[5], s.snapshots_written);
  visit(c[6], s.next_snapshot_slot);
  visit(c[7], s.next_checkpoint_slot);
  visit(c[8], s.random_draws);
}
static_assert(n_doubles == 10 && n_counts == 9 && n_signed == 4,
              "for_each_scalar lists every name");

Scalars scalars_of(const RunState& s, int ranks) {
  Scalars out;
  for_each_scalar(out, s, [](auto& slot, const auto& field) { slot = field; });
  out.signed_values = {checkpoint_format_version, static_cast<std::int64_t>(s.last_step.limiter),
                       ranks, s.half_kick_pending ? 1 : 0};
  return out;
}

void apply_scalars(Scalars in, RunState& s) {
  for_each_scalar(in, s, [](const auto& slot, auto& field) { field = slot; });
  s.last_step.limiter = static_cast<timestep::Limiter>(in.signed_values[1]);
  s.half_kick_pending = in.signed_values[3] != 0;
}

template <class T>
void write_checked(const domain::Communicator& comm, hid_t file, const std::string& name,
                   const io::h5::RowBlock& block, int columns, const T* values) {
  io::h5::write_rows(file, name, block, columns, io::h5::native_type<T>(), values);
  std::uint64_t sum = io::h5::row_checksum(block.first_row, block.rows,
                                           sizeof(T) * static_cast<std::size_t>(columns), values);
  comm.sum(std::span<std::uint64_t>(&sum, 1));
  io::h5::Handle dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (dataset.get() < 0) throw IoError("HDF5: cannot reopen dataset '" + name + "'");
  io::h5::write_attribute(dataset.get(), "Checksum", sum);
}

std::uint64_t text_checksum(const std::string& text) {
  return io::h5::row_checksum(0, 1, text.size(), text.data());
}

std::string checkpoint_name(const std::string& prefix, std::uint64_t step) {
  char number[32];
  std::snprintf(number, sizeof number, "_%010llu.h5", static_cast<unsigned long long>(step));
  return prefix + number;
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
  std::sort(older.begin(), older.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = static_cast<std::size_t>(keep); k < older.size(); ++k)
    fs::remove(older[k].second, ec);
}

// A fault-injection hook for the kill tests (python/tidesph/studies/faults.py): with
// TIDESPH_FAULT_CHECKPOINT_PAUSE set to S seconds, every checkpoint write holds for S seconds with
// its temporary file written but not yet closed and renamed, so that a SIGKILL can land inside the
// write.
void pause_inside_checkpoint_write() {
  static const double seconds = [] {
    const char* text = std::getenv("TIDESPH_FAULT_CHECKPOINT_PAUSE");
    return text ? std::atof(text) : 0.0;
  }();
  if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace

std::string write_checkpoint(const domain::Communicator& comm, const std::string& directory,
                             const std::string& scene_yaml, const RunState& state,
                             std::int64_t keep, const std::string& prefix) {
  namespace h5 = io::h5;
  const std::string path = (fs::path(directory) / checkpoint_name(prefix, state.step)).string();
  const std::string temporary = path + ".tmp";
  const Particles& p = state.particles;
  std::string problem;
  try {
    h5::Handle file = h5::create_parallel(temporary, comm, true);
    {  // every group and dataset handle is closed before the file (MPI-IO closes "semi")
      const hid_t f = file.get();
      h5::write_attribute(f, "Format", std::string(format_name));
      h5::write_attribute(f, "Version", std::string(version()));
      h5::write_attribute(f, "CodePaths", state.code_paths);
      scalars_of(state, comm.size()).write(f);
      // A live point mass's state (format 3 readers without it take the fixed one at the origin).
      const external::PointMassState& h = state.hole;
      const double hole[9] = {
          h.position.x(),           h.position.y(),           h.position.z(),
          h.velocity.x(),           h.velocity.y(),           h.velocity.z(),
          h.half_step_velocity.x(), h.half_step_velocity.y(), h.half_step_velocity.z()};
      io::h5::write_attribute(f, "PointMassState", std::span<const double>(hole, 9));
      io::h5::write_attribute(f, "PointMassChecksum", point_mass_checksum(hole));
      const auto guard = energy_guard_state(state.energy_guard);
      io::h5::write_attribute(f, "EnergyGuardState",
                              std::span<const double>(guard.data(), guard.size()));
      io::h5::write_attribute(f, "EnergyGuardChecksum", energy_guard_checksum(guard.data()));
      // The generator's state is its seed (in the scene) and RandomDraws; today only the initial
      // positions draw from it (scene/initial_conditions.cpp).
      h5::write_attribute(
          f, "RandomGenerator",
          std::string("GSL mt19937 seeded by particles.seed, advanced by RandomDraws numbers"));

      h5::Handle code = h5::create_group(f, "Code");
      h5::write_text(code.get(), "Scene", scene_yaml, comm);
      h5::Handle scene_text(H5Dopen2(code.get(), "Scene", H5P_DEFAULT), H5Dclose);
      h5::write_attribute(scene_text.get(), "Checksum", text_checksum(scene_yaml));

      h5::Handle particles = h5::create_group(f, "Particles");
      const h5::RowBlock block = h5::rank_block(comm, p.n_local);
      for_each_field([&](const FieldSpec& spec, auto column) {
        if (spec.checkpointed && stored(state, spec.presence))
          write_checked(comm, f, std::string("Particles/") + spec.name, block, spec.components,
                        values_of(p.*column));
      });

      // Global records: rank 0 writes them all, the others take part with no rows.
      h5::Handle accretion = h5::create_group(f, "Accretion");
      const std::size_t n_events = state.absorbed.size();
      std::vector<std::uint64_t> event_id;
      std::vector<std::int64_t> event_rank;
      std::vector<double> event_values;
      for (const auto& e : state.absorbed) {
        event_id.push_back(e.id);
        event_rank.push_back(e.rank);
        for (double v :
             {e.time, e.mass, e.energy, e.lz, e.position[0], e.position[1], e.position[2]})
          event_values.push_back(v);
      }
      const h5::RowBlock events{n_events, 0, comm.is_root() ? n_events : 0, &comm};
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
      write_checked(comm, f, "Domain/Cuts",
                    h5::RowBlock{n_cuts, 0, comm.is_root() ? n_cuts : 0, &comm}, 5, cuts.data());
      const std::uint64_t mine = p.n_local;
      write_checked(comm, f, "Domain/RankCounts",
                    h5::RowBlock{static_cast<std::uint64_t>(comm.size()),
                                 static_cast<std::uint64_t>(comm.rank()), 1, &comm},
                    1, &mine);
    }
    pause_inside_checkpoint_write();
    h5::close_file(file, temporary, comm);
    h5::agree(comm, comm.is_root() ? h5::seal_file(temporary, seal_kind) : "");
  } catch (const IoError& e) {
    problem = e.what();
  }
  h5::finish_or_discard(comm, problem, temporary, path);
  if (comm.is_root() && prefix == "checkpoint") remove_old_checkpoints(directory, state.step, keep);
  return path;
}

std::string check_checkpoint(const std::string& path) {
  namespace h5 = io::h5;
  h5::quiet_errors();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "not a file";
  // HDF5 reads nothing of a file whose seal is missing or does not match (io/hdf5.hpp).
  const h5::SealCheck seal = h5::check_seal(path, seal_kind);
  if (seal.sealed && !seal.problem.empty()) return seal.problem;
  // (H5Fis_hdf5 reads only the signature.)
  if (H5Fis_hdf5(path.c_str()) <= 0) return "not an HDF5 file (or truncated before its header)";
  if (!seal.sealed && !read_unsealed())
    return "an HDF5 file without a checkpoint's seal: a snapshot or another file, or a "
           "checkpoint of format 4 or older (TIDESPH_RESTART_UNSEALED=1 reads those unchecked)";
  try {
    h5::Handle file = h5::open_serial(path);
    const hid_t f = file.get();
    if (!h5::has_attribute(f, "Format")) {
      if (h5::has_link(f, "Header") && h5::has_link(f, "PartType0"))
        return "a snapshot, not a checkpoint (checkpoints are named checkpoint_*.h5)";
      return "an HDF5 file that is not a tidesph checkpoint";
    }
    if (h5::read_string(f, "Format") != format_name)
      return "an HDF5 file that is not a tidesph checkpoint";
    const std::int64_t format = h5::read_int64(f, "FormatVersion");
    // Version 2 differs only in lacking the optional datasets (and its leapfrog velocities between
    // the kicks are the half-step ones): read too, so a long run survives the upgrade.
    if (format < 2 || format > checkpoint_format_version)
      return "checkpoint format version " + std::to_string(format) +
             "; this build reads versions 2 to " + std::to_string(checkpoint_format_version);
    const Scalars scalars = Scalars::read(f);
    if (scalars.checksum() != h5::read_uint64(f, "StateChecksum"))
      return "the run state's attributes do not match their checksum: the file is damaged";
    if (h5::has_attribute(f, "PointMassState")) {
      const std::vector<double> hole = h5::read_doubles(f, "PointMassState", 9);
      if (h5::has_attribute(f, "PointMassChecksum") &&
          point_mass_checksum(hole.data()) != h5::read_uint64(f, "PointMassChecksum"))
        return "PointMassState does not match its checksum: the file is damaged";
      if (!std::all_of(hole.begin(), hole.end(), [](double v) { return std::isfinite(v); }))
        return "PointMassState is not finite: the file is damaged";
    }
    if (h5::has_attribute(f, "EnergyGuardState")) {
      const std::vector<double> guard =
          h5::read_doubles(f, "EnergyGuardState", energy_guard_values);
      if (!h5::has_attribute(f, "EnergyGuardChecksum") ||
          energy_guard_checksum(guard.data()) != h5::read_uint64(f, "EnergyGuardChecksum"))
        return "EnergyGuardState does not match its checksum: the file is damaged";
      if (!std::all_of(guard.begin(), guard.end(), [](double v) { return std::isfinite(v); }) ||
          (guard[0] != 0.0 && guard[0] != 1.0))
        return "EnergyGuardState is not finite, or its first value not 0 or 1: the file is damaged";
    }
    const std::int64_t limiter = scalars.signed_values[1];
    if (limiter < 0 || limiter > static_cast<std::int64_t>(timestep::Limiter::fixed))
      return "PreviousLimiter out of range";
    if (scalars.signed_values[3] != 0 && scalars.signed_values[3] != 1)
      return "HalfKickPending is not 0 or 1";
    const char* const half_step = format >= 4 ? "Particles/HalfStepVelocity" : legacy_half_step;
    if (format >= 3 && scalars.signed_values[3] == 1 && !h5::has_link(f, half_step))
      return std::string("HalfKickPending is 1 but ") + half_step +
             " is missing: the file is damaged";
    const std::int64_t ranks = scalars.signed_values[2];
    const std::uint64_t particles = scalars.counts[3];  // InitialParticleCount
    if (ranks < 1 || ranks > (std::int64_t{1} << 24)) return "Ranks out of range";

    const std::string scene = h5::read_text(f, "Code/Scene");
    h5::Handle scene_text(H5Dopen2(f, "Code/Scene", H5P_DEFAULT), H5Dclose);
    if (scene_text.get() < 0 ||
        h5::read_uint64(scene_text.get(), "Checksum") != text_checksum(scene))
      return "the stored scene does not match its checksum: the file is damaged";

    for (const DatasetSpec& d : checkpoint_datasets()) {
      if (d.optional && !h5::has_link(f, d.name)) continue;
      const h5::Shape shape = h5::dataset_shape(f, d.name);
      if (shape.columns != static_cast<std::uint64_t>(d.columns))
        return d.name + " has the wrong shape";
      // Bounds before anything is allocated: no array is longer than the particles at t = 0
      // (the decomposition's tree has 2 ranks - 1 nodes, the counts one per rank).
      const std::string& name = d.name;
      const std::uint64_t most = name == "Domain/Cuts" || name == "Domain/RankCounts"
                                     ? 2 * static_cast<std::uint64_t>(ranks)
                                     : particles;
      if (shape.rows > most) return name + " is longer than the run has particles or ranks";
      if (!d.rows_of.empty() && shape.rows != h5::dataset_shape(f, d.rows_of).rows)
        return d.name + " and " + d.rows_of + " differ in length";
      std::vector<unsigned char> bytes(shape.rows * shape.columns * d.element_bytes);
      h5::read_rows(f, d.name, 0, shape.rows, d.columns, d.type(), bytes.data(), false);
      h5::Handle dataset(H5Dopen2(f, d.name.c_str(), H5P_DEFAULT), H5Dclose);
      const std::uint64_t stored = h5::read_uint64(dataset.get(), "Checksum");
      if (h5::row_checksum(0, shape.rows, d.element_bytes * static_cast<std::size_t>(d.columns),
                           bytes.data()) != stored)
        return d.name + " does not match its checksum: the file is damaged";
    }
    const h5::Shape counts = h5::dataset_shape(f, "Domain/RankCounts");
    if (static_cast<std::int64_t>(counts.rows) != ranks)
      return "Domain/RankCounts does not have one entry per rank";
    const auto per_rank =
        h5::read_rows<std::uint64_t>(f, "Domain/RankCounts", 0, counts.rows, 1, false);
    std::uint64_t total = 0;
    for (auto c : per_rank) total += c;
    if (total != h5::dataset_shape(f, "Particles/ID").rows)
      return "Domain/RankCounts does not add up to the particles";
    // The decomposition's tree must lead every point to a rank: leaves name a rank, inner
    // nodes an axis and two later nodes (so a walk down it ends).
    const std::uint64_t n_cuts = h5::dataset_shape(f, "Domain/Cuts").rows;
    const auto cuts = h5::read_rows<double>(f, "Domain/Cuts", 0, n_cuts, 5, false);
    if (n_cuts == 0) return "Domain/Cuts is empty";
    for (std::uint64_t k = 0; k < n_cuts; ++k) {
      const double* c = &cuts[5 * k];
      const bool leaf = c[4] >= 0;
      const bool ok = leaf ? c[4] < static_cast<double>(ranks)
                           : (c[0] >= 0 && c[0] <= 2 && c[2] > static_cast<double>(k) &&
                              c[3] > static_cast<double>(k) && c[2] < static_cast<double>(n_cuts) &&
                              c[3] < static_cast<double>(n_cuts));
      if (!ok) return "Domain/Cuts is not a valid decomposition";
    }
  } catch (const IoError& e) {
    return std::string("truncated or damaged: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("cannot be read: ") + e.what();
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
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [step, file] : candidates) {
    const std::string problem = check_checkpoint(file);
    if (problem.empty()) return file;
    skipped.push_back(file + ": " + problem);
  }
  throw InputError(path + ": no valid checkpoint (checkpoint_*.h5) in it" +
                   (skipped.empty() ? std::string()
                                    : "; skipped " + std::to_string(skipped.size()) +
                                          " damaged: " + skipped.front()));
}

std::string checkpoint_scene(const std::string& path) {
  io::h5::Handle file = io::h5::open_serial(path);
  return io::h5::read_text(file.get(), "Code/Scene");
}

RunState read_checkpoint(const domain::Communicator& comm, const std::string& path) {
  namespace h5 = io::h5;
  RunState s;
  std::string problem;
  try {  // a failure on one rank is reported on all (h5::agree below), never left waiting
    h5::Handle file = h5::open_parallel(path, comm);
    const hid_t f = file.get();
    const Scalars scalars = Scalars::read(f);
    apply_scalars(scalars, s);
    s.hole.mass = s.accretion.mass_bh;
    if (h5::has_attribute(f, "CodePaths")) s.code_paths = h5::read_string(f, "CodePaths");
    if (h5::has_attribute(f, "PointMassState")) {
      const std::vector<double> hole = h5::read_doubles(f, "PointMassState", 9);
      s.hole.position = Vec3(hole[0], hole[1], hole[2]);
      s.hole.velocity = Vec3(hole[3], hole[4], hole[5]);
      s.hole.half_step_velocity = Vec3(hole[6], hole[7], hole[8]);
    }
    if (h5::has_attribute(f, "EnergyGuardState")) {
      const std::vector<double> g = h5::read_doubles(f, "EnergyGuardState", energy_guard_values);
      s.energy_guard = {g[0] == 1.0, g[1], g[2], g[3], g[4], g[5]};
    }
    const std::int64_t ranks = scalars.signed_values[2];

    const std::uint64_t n = h5::dataset_shape(f, "Particles/ID").rows;
    std::uint64_t first = 0, count = 0;
    if (ranks == comm.size()) {
      const auto per_rank = h5::read_rows<std::uint64_t>(
          f, "Domain/RankCounts", 0, static_cast<std::uint64_t>(ranks), 1, true);
      for (int r = 0; r < comm.rank(); ++r) first += per_rank[static_cast<std::size_t>(r)];
      count = per_rank[static_cast<std::size_t>(comm.rank())];
      const std::uint64_t n_cuts = h5::dataset_shape(f, "Domain/Cuts").rows;
      const auto cuts = h5::read_rows<double>(f, "Domain/Cuts", 0, n_cuts, 5, true);
      std::vector<domain::Cut> nodes;
      for (std::uint64_t k = 0; k < n_cuts; ++k) {
        const double* c = &cuts[5 * k];
        nodes.push_back({static_cast<int>(c[0]), c[1], static_cast<int>(c[2]),
                         static_cast<int>(c[3]), static_cast<int>(c[4])});
      }
      s.decomposition = domain::Decomposition(std::move(nodes));
      s.decomposition_valid = true;
    } else {
      const auto [a, b] = scene::initial_block(n, comm.rank(), comm.size());
      first = a;
      count = b - a;
    }
    // Every stored field; u and leapfrog's half-step values read as zeros where absent, and are
    // kept whatever the EOS and integrator (the run drops u when its EOS does not evolve it).
    Particles& p = s.particles;
    p.evolves_internal_energy = true;
    p.carries_half_step = true;
    p.carries_step_length = h5::has_link(f, "Particles/StepLength");  // each particle's own step
    s.internal_energy_stored = h5::has_link(f, "Particles/InternalEnergy");
    for_each_field([&](const FieldSpec& spec, auto column) {
      auto& values = p.*column;
      using T = typename std::remove_reference_t<decltype(values)>::value_type;
      const std::string name = std::string("Particles/") + spec.name;
      // A field every run stores is read even where absent, so that its absence is an error.
      if (spec.checkpointed && (spec.presence == Presence::always || h5::has_link(f, name)))
        read_column(f, name, first, count, spec.components, values);
      else if (p.holds(spec.presence))
        values.assign(count, zero_of<T>());
    });
    if (h5::has_link(f, legacy_half_step)) {  // format 3: v and u of the half step in 4 columns
      const auto half = h5::read_rows<double>(f, legacy_half_step, first, count, 4, true);
      for (std::uint64_t k = 0; k < count; ++k) {
        p.half_step_velocity[k] = Vec3(half[4 * k], half[4 * k + 1], half[4 * k + 2]);
        p.half_step_internal_energy[k] = half[4 * k + 3];
      }
    } else if (s.half_kick_pending && !h5::has_link(f, "Particles/HalfStepVelocity")) {
      // A version-2 file: its velocities are the half-step ones, and the next evaluation sees
      // them (as version 2's leapfrog did) in place of the predicted ones.
      p.half_step_velocity = p.velocity;
    }
    p.n_local = count;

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
  } catch (const IoError& e) {
    problem = e.what();
  }
  h5::agree(comm, problem);
  return s;
}

}  // namespace tidesph::app
