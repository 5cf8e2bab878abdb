// Reading input files with every problem turned into a reason a user can act on
// (docs/reliability.md): only the non-throwing std::filesystem calls, and never more bytes than
// a stated limit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace sandref {

// Why `path` cannot be read, or "" when it can: the system's reason for a failed status()
// ("No such file or directory", "Too many levels of symbolic links", "File name too long",
// "Permission denied"), "is a directory", or, with `regularOnly`, "not a regular file".
[[nodiscard]] std::string fileProblem(const std::string& path, bool regularOnly);

struct FileBytes {
    std::string bytes;       // the file's bytes (empty on a problem or when too large)
    std::string problem;     // "" = read completely; otherwise why not (as fileProblem)
    bool tooLarge = false;   // more than maxBytes (only maxBytes + 1 bytes were read)
    std::uintmax_t size = 0; // the size a regular file reports, else the bytes read
};

// Reads `path` whole, but at most maxBytes + 1 bytes, so an endless input (/dev/zero, a pipe
// that never ends) stops at the limit. Pipes and other non-regular files are read unless
// `regularOnly`.
[[nodiscard]] FileBytes readFileBounded(const std::string& path, std::size_t maxBytes,
                                        bool regularOnly);

} // namespace sandref
