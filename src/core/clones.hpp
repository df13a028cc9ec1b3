#pragma once
// The compiled force loops, three times: for x86-64-v4 (AVX-512), x86-64-v3 (AVX2 and FMA)
// and the x86-64 baseline, in the namespaces clone_avx512, clone_avx2 and clone_baseline, so
// that the process picks one at run time (core/code_path.hpp: the CPU's best, or the one that
// TIDESPH_KERNELS names) and a user can run the same arithmetic on every node of a cluster.
//
// A header of loops (no include guard) is compiled once per clone by defining
// TIDESPH_CLONED_LOOPS to its path from src/core/ and including core/clone_regions.inc where the
// namespace should hold the three; TIDESPH_CLONE_OF(f) is the clone of f that the process runs.
// Only the functions defined in the header take the clone's target: the inline functions and
// templates defined before it (the standard library's, lanes.hpp's) keep the baseline, so no
// definition that the linker may merge holds instructions that another CPU lacks. The formulas they
// use are always_inline, and so compiled into each clone. Each header of loops is included by one
// translation unit only. Where GCC cannot make clones (another compiler or CPU, or no libmvec),
// and in a build for its own machine (-DTIDESPH_NATIVE=ON), only clone_baseline exists,
// compiled with the build's flags.

#include "tidesph/core/code_path.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(TIDESPH_LIBMVEC) && \
    !defined(TIDESPH_NATIVE_ARCH)
#define TIDESPH_CLONES 1
#define TIDESPH_CLONE_OF(f)                                                  \
  (::tidesph::compiled_clone() == ::tidesph::Clone::avx512 ? clone_avx512::f \
   : ::tidesph::compiled_clone() == ::tidesph::Clone::avx2 ? clone_avx2::f   \
                                                           : clone_baseline::f)
#else
#define TIDESPH_CLONE_OF(f) clone_baseline::f
#endif
