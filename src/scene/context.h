// Where a scene error is reported: the file and line (from the reader's SourceLines), or the
// --set override that supplied the value.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "json_reader.h"

namespace sandref::detail {

// The longest override path (in bytes) an unknown-key message repeats: a 100 KB path is named
// by its first 200 bytes and "…", so the message stays one readable line.
inline constexpr std::size_t kMaxEchoedPath = 200;

// `s`, or its first kMaxEchoedPath bytes (never splitting a UTF-8 sequence) and "…".
[[nodiscard]] std::string echoPath(const std::string& s);

class Context {
public:
    std::string file;
    std::filesystem::path baseDir;
    SourceLines lines;
    int firstLine = 1; // the line of the file where the text read into `lines` starts
    std::vector<std::string> overridePaths;            // resolved paths that overrides set
    std::map<std::string, std::string> overrideOption; // resolved path -> option ("--width")
    std::map<std::string, std::string> createdBy;      // object key created by an override -> it

    // Throws InputError "<file>:<line>: <path>: <what>", or "--set <override>: ..." when an
    // override supplied the value at `path` or one of its ancestors.
    [[noreturn]] void fail(const std::string& path, const std::string& what) const;
    // An unknown key; `hint` is a suggestion() or "".
    [[noreturn]] void unknownKey(const std::string& path, const std::string& hint) const;

private:
    [[nodiscard]] const std::string* coveringOverride(const std::string& path) const;
};

} // namespace sandref::detail
