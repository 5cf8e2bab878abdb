// Where a scene error is reported: the file and line (from the reader's SourceLines), or the
// --set override that supplied the value.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "json_reader.h"

namespace sandref::detail {

class Context {
public:
    std::string file;
    std::filesystem::path baseDir;
    SourceLines lines;
    std::vector<std::string> overridePaths;       // resolved paths that overrides set
    std::map<std::string, std::string> overrideOption; // resolved path -> option ("--width")
    std::map<std::string, std::string> createdBy; // object key created by an override -> it

    // Throws InputError "<file>:<line>: <path>: <what>", or "--set <override>: ..." when an
    // override supplied the value at `path` or one of its ancestors.
    [[noreturn]] void fail(const std::string& path, const std::string& what) const;
    // An unknown key; `hint` is a suggestion() or "".
    [[noreturn]] void unknownKey(const std::string& path, const std::string& hint) const;

private:
    [[nodiscard]] const std::string* coveringOverride(const std::string& path) const;
};

} // namespace sandref::detail
