#pragma once
// Which arithmetic this process runs. The force loops are compiled three times, for x86-64-v4
// (AVX-512), x86-64-v3 (AVX2) and the x86-64 baseline (src/core/clones.hpp), and where the CPU
// has AVX-512 some are also written with intrinsics. Each path rounds its own way (libmvec's exp
// and erf differ by vector width; the intrinsics use other approximations), so a run is
// bit-reproducible only on one path: the path is part of a run's record (snapshots' /Code,
// checkpoints: rank 0's), and TIDESPH_KERNELS chooses it:
//   auto (or unset)  the CPU's best: the intrinsics and the v4 clone with AVX-512, else v3 or
//                    the baseline
//   avx512           the same as auto, refused where the CPU lacks AVX-512
//   avx2             the v3 clone, no intrinsics (any CPU with AVX2 and FMA)
//   baseline         the baseline clone, no intrinsics (any x86-64 CPU)
//   portable         the CPU's best clone, no intrinsics
// so that a run on a cluster of mixed CPUs can take, on every node, a path that all of them
// have. The neighbour search keeps its own AVX-512 filter on any path: it finds the same
// neighbours as the compiled one, so no result depends on it.

#include <string>

namespace tidesph {

// The compiled loops' clones.
enum class Clone { baseline, avx2, avx512 };

// The clone that the compiled loops run: TIDESPH_KERNELS's, or the CPU's best (read once, at
// the first call).
Clone compiled_clone();
// Whether this CPU runs `clone`, and its architecture's name ("x86-64-v4").
bool cpu_runs(Clone clone);
const char* clone_name(Clone clone);
// Runs the compiled loops on `clone` from here on (the tests compare the clones); it must be
// one the CPU runs.
void use_compiled_clone(Clone clone);

struct CodePath {
  bool hand_written = false;  // the AVX-512 loops written with intrinsics
  std::string clones;         // the compiled loops' clone this process runs
  std::string compiler;

  // "hand-written AVX-512 loops, compiled clone x86-64-v4, GCC 12.2.0"
  std::string describe() const;
};

// This process's path: the CPU and TIDESPH_KERNELS. Throws InputError for another value of it,
// or for a path this CPU cannot run.
CodePath code_path();

}  // namespace tidesph
