// Fuzz target: a restart file. The input bytes are written to a file, which then goes through
// what `tidesph --restart FILE` does with it on one rank: the checks (locate_checkpoint), the
// stored scene (checkpoint_scene, parse_scene) and the state (read_checkpoint). Every input must
// end as a state or as an InputError or IoError (exit 2 with one line); anything else (a crash,
// another exception, a hang) is a finding.

#include <mpi.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "tidesph/app/checkpoint.hpp"
#include "tidesph/core/errors.hpp"
#include "tidesph/domain/communicator.hpp"
#include "tidesph/io/hdf5.hpp"
#include "tidesph/scene/scene.hpp"

namespace {

std::string scratch_file() {
  const char* dir = std::getenv("TIDESPH_FUZZ_SCRATCH");
  return std::string(dir ? dir : "/tmp") + "/tidesph_fuzz_" + std::to_string(getpid()) + ".h5";
}

void one_line_or_abort(const std::string& line) {
  if (line.empty() || line.find('\n') != std::string::npos) {
    std::fprintf(stderr, "finding: the error is not one line: '%s'\n", line.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_set_errhandler(MPI_COMM_SELF, MPI_ERRORS_RETURN);
  std::atexit([] {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_file();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  // TIDESPH_FUZZ_RESEAL=1: every input is sealed anew before the checks, so that the damage
  // reaches HDF5 and the code behind the seal (what the seal keeps out of a real restart).
  static const bool reseal = [] {
    const char* v = std::getenv("TIDESPH_FUZZ_RESEAL");
    return v && std::string(v) == "1";
  }();
  if (reseal && size > tidesph::io::h5::seal_bytes) tidesph::io::h5::seal_file(path, "checkpoint");
  try {
    std::vector<std::string> skipped;
    const std::string found = tidesph::app::locate_checkpoint(path, skipped);
    const std::string text = tidesph::app::checkpoint_scene(found);
    tidesph::scene::parse_scene(text, found + " (its scene)", {});
    const tidesph::domain::Communicator comm(MPI_COMM_WORLD);
    tidesph::app::read_checkpoint(comm, found);
  } catch (const tidesph::InputError& e) {
    one_line_or_abort(e.what());
  } catch (const tidesph::IoError& e) {
    one_line_or_abort(e.what());
  }
  std::remove(path.c_str());
  return 0;
}
