// The one reader of scene JSON (and of --set values): nlohmann-json's SAX parser feeds a handler
// that builds the ordered_json DOM itself, iteratively through an explicit stack, and on the way
//   * records the 1-based line of every key and array element (SourceLines, looked up by the
//     dotted path the loader reports: "lights[0].direction"),
//   * rejects a key given twice in one object,
//   * rejects nesting deeper than a limit before it opens the container that would exceed it,
//   * turns nlohmann's parse errors, number overflow (1e999) included, into a position.
// So no other code walks the bytes again, and no DOM deeper than the limit ever exists (copying
// or dumping an ordered_json recurses once per level).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace sandref::detail {

using Json = nlohmann::ordered_json;

// Arrays and objects open at once, the top-level value included. A scene needs 5 (top level >
// materials > name > glitter > sampler); the rest leaves room for comment values.
inline constexpr int kMaxJsonDepth = 64;

// Where each value of a document starts. Stored as a tree mirroring the document (keys once,
// children as node ids), so memory stays proportional to the text however deep or wide it is;
// a table keyed by full dotted paths would repeat every ancestor's path for every element.
class SourceLines {
public:
    // The line of the key or array element named by the dotted path, or of its closest
    // ancestor that the text spells out ("" = the top-level value). 1 for an empty record.
    [[nodiscard]] int lineOf(std::string_view path) const;

private:
    friend class JsonHandler;
    enum class Kind : std::uint8_t { Scalar, Array, Object };
    struct Node {
        std::uint32_t line = 0;
        std::uint32_t keyOffset = 0; // member of an object: its key in keys_
        std::uint32_t keyLength = 0;
        std::uint32_t first = 0; // container: children are children_[first, first + count)
        std::uint32_t count = 0;
        Kind kind = Kind::Scalar;
    };
    [[nodiscard]] std::string_view keyOf(const Node& n) const {
        return std::string_view(keys_).substr(n.keyOffset, n.keyLength);
    }
    std::vector<Node> nodes_; // node 0 = the top-level value
    std::vector<std::uint32_t> children_;
    std::string keys_;
};

struct JsonError {
    enum class Kind : std::uint8_t { Syntax, NumberOverflow, DuplicateKey, TooDeep };
    Kind kind = Kind::Syntax;
    int line = 0;
    int column = 0;   // Syntax, TooDeep
    std::string path; // NumberOverflow, DuplicateKey: the value's / key's dotted path
    std::string what; // Syntax: nlohmann's description; NumberOverflow: the number as written
    int maxDepth = 0; // TooDeep: the limit
};

struct JsonDocument {
    Json root;
    SourceLines lines;
};

// Parses JSON with // and /* */ comments; the whole text must be one value. Returns false and
// fills `error` (leaving `doc` empty) on the first problem in text order. Never throws for any
// text (std::bad_alloc aside); no recursion.
[[nodiscard]] bool readJson(std::string_view text, JsonDocument& doc, JsonError& error,
                            int maxDepth = kMaxJsonDepth);

// The one-line message for an error in `fileName`:
//   Syntax          "<file>:<line>:<column>: <nlohmann's description>"
//   TooDeep         "<file>:<line>:<column>: nesting deeper than 64 levels"
//   NumberOverflow  "<file>:<line>: <path>: number out of range: 1e999"
//   DuplicateKey    "<file>:<line>: <path>: duplicate key"
[[nodiscard]] std::string describeJsonError(const JsonError& error, const std::string& fileName);

// Dotted path helpers shared by the reader, the loader and the overrides.
[[nodiscard]] std::string joinKey(const std::string& parent, std::string_view key);
[[nodiscard]] std::string joinIndex(const std::string& parent, std::size_t index);

} // namespace sandref::detail
