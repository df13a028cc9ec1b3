#pragma once
// The version of this build: `git describe --always --dirty` when CMake configured it.

namespace tidesph {
const char* version();
}
