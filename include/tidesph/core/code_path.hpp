#pragma once
// Which arithmetic this process runs. The force loops exist twice where the CPU has AVX-512:
// written with intrinsics, and compiled from portable C++ in clones for x86-64-v4 (AVX-512),
// x86-64-v3 (AVX2) and the baseline, one of which the CPU picks at load time. Each path rounds
// its own way, so a run is bit-reproducible only on one path: the path is part of a run's
// record (snapshots' /Code, checkpoints: rank 0's path), and TIDESPH_KERNELS=portable takes the
// compiled force loops even where the CPU has AVX-512 (TIDESPH_KERNELS=auto, or unset: the
// intrinsics where they run). The neighbour search keeps its AVX-512 filter either way: it finds
// the same neighbours as the compiled one, so no result depends on it.

#include <string>

namespace tidesph {

struct CodePath {
  bool hand_written = false;  // the AVX-512 loops written with intrinsics
  std::string clones;         // the compiled loops' clone this CPU takes
  std::string compiler;

  // "hand-written AVX-512 loops, compiled clones x86-64-v4, GCC 12.2.0"
  std::string describe() const;
};

// This process's path: the CPU and TIDESPH_KERNELS. Throws InputError for another value of it.
CodePath code_path();

}  // namespace tidesph
