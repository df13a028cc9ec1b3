#include "tidesph/core/version.hpp"

#include "tidesph_version.h"  // generated at build time (cmake/version.cmake)

namespace tidesph {
const char* version() { return TIDESPH_VERSION; }
}  // namespace tidesph
