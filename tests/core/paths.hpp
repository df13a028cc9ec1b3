#pragma once
// The code paths a kernel test runs (core/code_path.hpp): the default one (the hand-written
// AVX-512 loops where the CPU has them), then the compiled loops on each clone that this CPU
// runs. Each path leaves the process on the clone it names; the list ends on the CPU's best.

#include <cstdio>
#include <string>
#include <vector>

#include "tidesph/core/code_path.hpp"

namespace tidesph::testing {

struct KernelPath {
  bool portable;  // the compiled loops even where intrinsics exist
  Clone clone;    // the compiled loops' clone
  std::string name() const {
    return std::string(portable ? "compiled " : "default ") + clone_name(clone);
  }
};

inline std::vector<KernelPath> kernel_paths() {
  const Clone best = compiled_clone();
  std::vector<KernelPath> paths{{false, best}};
  for (Clone c : {Clone::baseline, Clone::avx2, Clone::avx512})
    if (cpu_runs(c)) paths.push_back({true, c});
  return paths;
}

// Runs `body(path)` on every path, each with its clone in use, and goes back to the best.
template <class Body>
void on_every_kernel_path(Body&& body) {
  const Clone best = compiled_clone();
  for (const KernelPath& path : kernel_paths()) {
    use_compiled_clone(path.clone);
    body(path);
  }
  use_compiled_clone(best);
}

}  // namespace tidesph::testing
