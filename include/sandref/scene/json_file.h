// A JSON file checked the way a scene file is (docs/scene-format.md, section 2), for the
// project's other input formats (suite files and their task manifests, docs/suites.md): read by
// the scene loader's one reader (comments allowed, duplicate keys and overflowing numbers
// rejected, the line of every value recorded), and every problem reported as one line
// "<file>:<line>: <json path>: <what>", unknown keys with the loader's suggestion.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace sandref {

class JsonFile {
public:
    using Json = nlohmann::ordered_json;

    // Reads `path` (at most `maxBytes` bytes). Throws InputError "<path>: cannot read ...",
    // "<path>:<line>:<column>: <syntax error>", "<path>:<line>: <json path>: duplicate key".
    [[nodiscard]] static JsonFile load(const std::string& path, std::size_t maxBytes);
    // The same for `text`, named `fileName` in messages; its first line is line `firstLine` of
    // that file (one line of a JSON-lines file).
    [[nodiscard]] static JsonFile parse(std::string_view text, const std::string& fileName,
                                        int firstLine = 1);

    [[nodiscard]] const Json& root() const noexcept;
    [[nodiscard]] const std::string& file() const noexcept;
    // The line of the value at the dotted path ("cases[2].scene"), or of its closest ancestor.
    [[nodiscard]] int lineOf(std::string_view path) const;

    // Throws InputError "<file>:<line>: <path>: <what>" ("top level" for the path "").
    [[noreturn]] void fail(const std::string& path, const std::string& what) const;
    // Fails at the first key of object `j` (at `path`) that is not in `keys` and not a comment
    // key ('_...' or "comment"), suggesting the closest key: "unknown key (did you mean 'x'?)".
    void checkKeys(const Json& j, const std::string& path,
                   const std::vector<std::string_view>& keys) const;

    // Typed values at `path`: each fails with "expected ..., got <type>" like the scene loader.
    const Json& object(const Json& j, const std::string& path) const;
    const Json& array(const Json& j, const std::string& path) const;
    [[nodiscard]] std::string string(const Json& j, const std::string& path) const;
    [[nodiscard]] int integer(const Json& j, const std::string& path, int lo, int hi) const;
    [[nodiscard]] double number(const Json& j, const std::string& path, double lo, double hi) const;
    [[nodiscard]] bool boolean(const Json& j, const std::string& path) const;
    // One of `names`, else "unknown value 'x' (did you mean 'y'?)" or the list of names.
    [[nodiscard]] std::string oneOf(const Json& j, const std::string& path,
                                    const std::vector<std::string_view>& names) const;

    // "a.b", "a[3]": the dotted paths of messages.
    [[nodiscard]] static std::string key(const std::string& parent, std::string_view k);
    [[nodiscard]] static std::string index(const std::string& parent, std::size_t i);
    // "number", "string", ... as messages name a value's type.
    [[nodiscard]] static const char* typeName(const Json& j);
    // Comment keys: '_...' and "comment".
    [[nodiscard]] static bool isComment(std::string_view k);
    // " (did you mean 'x'?)" or "".
    [[nodiscard]] static std::string suggest(std::string_view word,
                                             const std::vector<std::string_view>& candidates);

private:
    struct Impl;
    std::shared_ptr<const Impl> mImpl;
};

} // namespace sandref
