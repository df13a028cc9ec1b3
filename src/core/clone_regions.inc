// Compiles the header of loops TIDESPH_CLONED_LOOPS once per clone (core/clones.hpp), in the
// namespace where this is included. No include guard: included once per header of loops.
#ifdef TIDESPH_CLONES
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
namespace clone_avx512 {
#include TIDESPH_CLONED_LOOPS
}  // namespace clone_avx512
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v3")
namespace clone_avx2 {
#include TIDESPH_CLONED_LOOPS
}  // namespace clone_avx2
#pragma GCC pop_options
#endif
namespace clone_baseline {
#include TIDESPH_CLONED_LOOPS
}  // namespace clone_baseline
#undef TIDESPH_CLONED_LOOPS
