#pragma once
// The version of this build: `git describe --always --dirty --tags` of the tree it was built from.

namespace tidesph {
const char* version();
}
