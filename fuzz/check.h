// Invariant checks on what a reader returned. A reader that accepts an input must hand back
// data the renderer can use without further checks; a violation aborts, which libFuzzer and
// the replay report as a finding, with the message saying which rule failed.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace sandref::fuzz {

inline void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "fuzz harness: reader returned bad data: %s\n", what);
        std::abort();
    }
}

} // namespace sandref::fuzz
