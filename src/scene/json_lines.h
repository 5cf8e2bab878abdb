// Source positions for a JSON document: nlohmann-json keeps none, so this small scanner walks
// the original text (with // and /* */ comments) and records the line on which every key or
// array element starts, keyed by its dotted JSON path ("lights[0].direction").
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>

namespace sandref::detail {

struct JsonLines {
    std::unordered_map<std::string, int> lines; // path -> 1-based line ("" = the top level)
    std::string duplicatePath;                  // first key given twice in one object, if any
    int duplicateLine = 0;
    std::string overflowPath; // first number too large for a double (e.g. 1e999), if any
    std::string overflowToken;
    int overflowLine = 0;
};

// Scans text that nlohmann-json has accepted (with comments allowed), or has rejected only
// for an overflowing number; the scan stops making records at anything it does not expect.
[[nodiscard]] JsonLines scanJsonLines(std::string_view text);

// Dotted path helpers shared by the scanner and the loader.
[[nodiscard]] std::string joinKey(const std::string& parent, std::string_view key);
[[nodiscard]] std::string joinIndex(const std::string& parent, std::size_t index);

} // namespace sandref::detail
