// The paths of support/paths.h, from the definitions CMakeLists.txt gives this file alone.
#include "support/paths.h"

namespace sandref::test {

const char* sourceDir() noexcept {
    return SANDREF_PATH_SOURCE_DIR;
}
const char* cliPath() noexcept {
    return SANDREF_PATH_CLI;
}
const char* glCliPath() noexcept {
    return SANDREF_PATH_GL_CLI;
}

} // namespace sandref::test
