// Where the tests find the source tree and the built tools: SANDREF_SOURCE_DIR, SANDREF_CLI
// (sandref) and SANDREF_GL_CLI (sandref-gl), each a const char*.
//
// The absolute paths are compiled into one file, tests/support/paths.cpp, instead of every test
// file's command line, so that a clone in another folder compiles every other test file from the
// same command and ccache reuses its objects (docs/reliability.md, "Continuous integration").
// Every test file is compiled with this header included first (-include, CMakeLists.txt).
#pragma once

namespace sandref::test {

[[nodiscard]] const char* sourceDir() noexcept;
[[nodiscard]] const char* cliPath() noexcept;
[[nodiscard]] const char* glCliPath() noexcept;

} // namespace sandref::test

#define SANDREF_SOURCE_DIR (::sandref::test::sourceDir())
#define SANDREF_CLI (::sandref::test::cliPath())
#define SANDREF_GL_CLI (::sandref::test::glCliPath())
