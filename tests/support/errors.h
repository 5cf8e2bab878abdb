// The message of the error a call throws, for tests that compare messages exactly.
#pragma once

#include <string>

#include "sandref/core/error.h"

namespace sandref::test {

// The message of the InputError that f() throws ("" when it does not throw). Any other
// exception escapes, so the test fails loudly instead of comparing a wrong message.
template <typename F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// The same for any std::exception (RenderError included).
template <typename F>
std::string anyErrorOf(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

} // namespace sandref::test
