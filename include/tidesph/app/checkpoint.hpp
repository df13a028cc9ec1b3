#pragma once
// Checkpoints: a run's whole state (app::RunState) and its resolved scene in one HDF5 file,
// written collectively into a temporary file, sealed, flushed and renamed into place, so a crash
// while writing never damages the checkpoint before it. The seal (a digest of the whole file)
// finds a truncated or damaged file before HDF5 reads it; every dataset carries a checksum of
// its own too, which does not depend on the rank count.

#include <cstdint>
#include <string>
#include <vector>

#include "tidesph/app/run_state.hpp"
#include "tidesph/domain/communicator.hpp"

namespace tidesph::app {

// 2: HalfKickPending (the leapfrog integrator). 3: Particles/InternalEnergy (the adiabatic
// EOS's u; zeros when the EOS is polytropic) and Particles/HalfStep (leapfrog's half-step v
// and u while HalfKickPending, the velocities then being the predicted ones; zeros otherwise).
// 4: every particle field under its own name from particle_fields (core/particles.hpp):
// HalfStep became HalfStepVelocity and HalfStepInternalEnergy. 5: the file is sealed
// (io::h5::seal_file), and checked whole before HDF5 opens it. Format 5 is read, and formats
// 2 to 4 with TIDESPH_RESTART_UNSEALED=1; 1 is refused.
inline constexpr std::int64_t checkpoint_format_version = 5;

// Writes DIR/<prefix>_<step>.h5; with the prefix "checkpoint" it then removes the oldest
// beyond `keep` (of those at or before this step). Collective; returns the path. Throws IoError.
std::string write_checkpoint(const domain::Communicator& comm, const std::string& directory,
                             const std::string& scene_yaml, const RunState& state,
                             std::int64_t keep, const std::string& prefix = "checkpoint");

// One process alone: "" if `path` is a complete checkpoint this build can read, else what is
// wrong with it (one line).
std::string check_checkpoint(const std::string& path);

// One process alone: `path` itself if it is a file, else the newest valid checkpoint_*.h5 in
// the directory `path`; each newer file that failed the check is added to `skipped` with why.
// Throws InputError when there is none.
std::string locate_checkpoint(const std::string& path, std::vector<std::string>& skipped);

// One process alone: the scene text stored in a checked checkpoint.
std::string checkpoint_scene(const std::string& path);

// Collective: the state in a checked checkpoint. On the rank count that wrote it every rank
// takes back its own particles and the decomposition; on another, an even share of them
// (decomposition_valid false: the caller rebuilds it).
RunState read_checkpoint(const domain::Communicator& comm, const std::string& path);

}  // namespace tidesph::app
