#include "tidesph/core/code_path.hpp"

#include <cstdlib>

#include "avx512.hpp"
#include "tidesph/core/errors.hpp"

namespace tidesph {

std::string CodePath::describe() const {
  return std::string(hand_written ? "hand-written AVX-512 loops" : "compiled loops only") +
         ", compiled clones " + clones + ", " + compiler;
}

CodePath code_path() {
  CodePath path;
  const char* kernels = std::getenv("TIDESPH_KERNELS");
  const std::string choice = kernels ? kernels : "";
  if (!choice.empty() && choice != "auto" && choice != "portable")
    throw InputError("TIDESPH_KERNELS=" + choice +
                     ": expected auto (the intrinsics where the CPU has AVX-512) or portable");
#if defined(TIDESPH_AVX512) && defined(TIDESPH_LIBMVEC)
  path.hand_written = choice != "portable" && avx512::available();
#endif
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(TIDESPH_LIBMVEC)
  // the order in which the target_clones resolver tries them (core/vector_math.hpp)
  path.clones = __builtin_cpu_supports("x86-64-v4")   ? "x86-64-v4"
                : __builtin_cpu_supports("x86-64-v3") ? "x86-64-v3"
                                                      : "default";
#else
  path.clones = "none (not multi-versioned)";
#endif
#if defined(__clang__)
  path.compiler = std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  path.compiler = std::string("GCC ") + __VERSION__;
#else
  path.compiler = "unknown compiler";
#endif
  return path;
}

}  // namespace tidesph
