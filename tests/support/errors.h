// The message of the error a call throws, for tests that compare messages exactly.
#pragma once

#include <string>

#include "sandref/core/error.h"

namespace sandref::test {

// The message of the InputError that f() throws ("" when it does not throw). Any other
// exception escapes, so the test fails loudly instead of comparing a wrong message.
template <typename F> std::string errorOf(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// The same for any std::exception (RenderError included).
template <typename F> std::string anyErrorOf(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

// The smallest valid scene, one line, with `extra` members after "version".
inline std::string minimalScene(const std::string& extra = "") {
    return R"({ "format": "sandref-scene", "version": 1, )" + extra +
           R"( "materials": { "sand": {} }, )"
           R"("meshes": [ { "heightField": {}, "material": "sand" } ] })";
}

} // namespace sandref::test
