#include "tidesph/core/version.hpp"

#ifndef TIDESPH_VERSION
#define TIDESPH_VERSION "unknown"
#endif

namespace tidesph {
const char* version() { return TIDESPH_VERSION; }
}  // namespace tidesph
