// Error types. Bad input (scene, mesh, texture, command line) raises InputError; the CLI prints
// its message as one line and exits with status 2. Failures while rendering or writing raise
// RenderError (exit status 1). Nothing throws inside per-tile or per-pixel loops.
#pragma once

#include <stdexcept>
#include <string>

namespace sandref {

// Message format: "<file>:<line>: <json path or place>: <what is wrong>" where those are known.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class RenderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Builds "file:line: where: what", leaving out the parts that are empty (line <= 0).
[[nodiscard]] std::string formatInputError(const std::string& file, int line,
                                           const std::string& where, const std::string& what);

} // namespace sandref
