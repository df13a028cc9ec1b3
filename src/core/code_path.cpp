#include "tidesph/core/code_path.hpp"

#include <cstdlib>

#include "avx512.hpp"
#include "clones.hpp"
#include "tidesph/core/errors.hpp"

namespace tidesph {

namespace {

std::string kernels_choice() {
  const char* kernels = std::getenv("TIDESPH_KERNELS");
  return kernels ? kernels : "";
}

Clone best_clone() {
  if (cpu_runs(Clone::avx512)) return Clone::avx512;
  if (cpu_runs(Clone::avx2)) return Clone::avx2;
  return Clone::baseline;
}

// TIDESPH_KERNELS's clone where it names one this CPU runs, else the CPU's best (code_path()
// refuses the others before any force is computed).
Clone chosen_clone() {
  const std::string choice = kernels_choice();
  if (choice == "avx2" && cpu_runs(Clone::avx2)) return Clone::avx2;
  if (choice == "baseline") return Clone::baseline;
  return best_clone();
}

Clone& active_clone() {
  static Clone clone = chosen_clone();
  return clone;
}

}  // namespace

bool cpu_runs(Clone clone) {
#ifdef TIDESPH_CLONES
  switch (clone) {
    case Clone::baseline: return true;
    case Clone::avx2: return __builtin_cpu_supports("x86-64-v3");
    case Clone::avx512: return __builtin_cpu_supports("x86-64-v4");
  }
  return false;
#else
  return clone == Clone::baseline;  // the only one built
#endif
}

const char* clone_name(Clone clone) {
  switch (clone) {
    case Clone::baseline: return "x86-64";
    case Clone::avx2: return "x86-64-v3";
    case Clone::avx512: return "x86-64-v4";
  }
  return "?";
}

Clone compiled_clone() { return active_clone(); }

void use_compiled_clone(Clone clone) {
  if (!cpu_runs(clone))
    throw InputError(std::string("the ") + clone_name(clone) + " clone needs what this CPU lacks");
  active_clone() = clone;
}

std::string CodePath::describe() const {
  return std::string(hand_written ? "hand-written AVX-512 loops" : "compiled loops only") +
         ", compiled clone " + clones + ", " + compiler;
}

CodePath code_path() {
  CodePath path;
  const std::string choice = kernels_choice();
  if (!choice.empty() && choice != "auto" && choice != "avx512" && choice != "avx2" &&
      choice != "baseline" && choice != "portable")
    throw InputError("TIDESPH_KERNELS=" + choice +
                     ": expected auto, avx512, avx2, baseline or portable (docs/output.md)");
#ifdef TIDESPH_NATIVE_ARCH
  if (choice == "avx512" || choice == "avx2" || choice == "baseline")
    throw InputError("TIDESPH_KERNELS=" + choice +
                     ": this build has one path, its build machine's (-DTIDESPH_NATIVE=ON)");
#endif
  if ((choice == "avx512" && !cpu_runs(Clone::avx512)) ||
      (choice == "avx2" && !cpu_runs(Clone::avx2)))
    throw InputError("TIDESPH_KERNELS=" + choice + ": this CPU (or this build) does not run it");
#if defined(TIDESPH_AVX512) && defined(TIDESPH_LIBMVEC)
#ifdef TIDESPH_CLONES
  const bool v4_clone = compiled_clone() == Clone::avx512;  // the intrinsics go with it
#else
  const bool v4_clone = true;  // the one path, compiled for this machine
#endif
  path.hand_written =
      (choice.empty() || choice == "auto" || choice == "avx512") && avx512::available() && v4_clone;
#endif
#if defined(TIDESPH_CLONES)
  path.clones = clone_name(compiled_clone());
#elif defined(TIDESPH_NATIVE_ARCH)
  path.clones = "none (-march=native)";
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
