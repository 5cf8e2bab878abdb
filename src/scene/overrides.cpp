#include "overrides.h"

#include <charconv>
#include <variant>

#include "sandref/core/error.h"

namespace sandref::detail {

namespace {

using PathStep = std::variant<std::string, std::size_t>;

[[noreturn]] void failPath(const std::string& path, const std::string& what) {
    throw InputError(formatInputError("", 0, "--set", path + ": " + what));
}

// "a.b[2].c" -> a, b, 2, c. One pass; at most kMaxJsonDepth steps (a deeper path could only
// name something nested deeper than the reader accepts).
std::vector<PathStep> parseOverridePath(const std::string& path) {
    std::vector<PathStep> steps;
    std::size_t i = 0;
    while (i < path.size()) {
        if (steps.size() == static_cast<std::size_t>(kMaxJsonDepth)) {
            failPath(path, "path deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        }
        if (path[i] == '[') {
            const std::size_t close = path.find(']', i);
            if (close == std::string::npos || close == i + 1) {
                failPath(path, "malformed path");
            }
            std::size_t index = 0;
            const auto r = std::from_chars(path.data() + i + 1, path.data() + close, index);
            if (r.ec != std::errc() || r.ptr != path.data() + close) {
                failPath(path, "malformed path");
            }
            steps.emplace_back(index);
            i = close + 1;
        } else {
            const std::size_t end = path.find_first_of(".[", i);
            const std::size_t stop = end == std::string::npos ? path.size() : end;
            if (stop == i) {
                failPath(path, "malformed path");
            }
            steps.emplace_back(path.substr(i, stop - i));
            i = stop;
        }
        if (i < path.size() && path[i] == '.') {
            ++i;
            if (i == path.size()) {
                failPath(path, "malformed path");
            }
        }
    }
    if (steps.empty()) {
        failPath(path, "malformed path");
    }
    return steps;
}

// The override's value: JSON through the one reader, nested at most as deep as the limit
// leaves below the path; text that is not JSON at all is a string.
Json parseValue(const Override& ov, std::size_t steps) {
    JsonDocument doc;
    JsonError err;
    if (readJson(ov.value, doc, err, kMaxJsonDepth - static_cast<int>(steps))) {
        return std::move(doc.root);
    }
    const std::string place = ov.option.empty() ? "--set " + ov.path : ov.option;
    switch (err.kind) {
    case JsonError::Kind::Syntax: return Json(ov.value); // a bare word is a string
    case JsonError::Kind::NumberOverflow:
        throw InputError(formatInputError("", 0, place, "number out of range: " + err.what));
    case JsonError::Kind::DuplicateKey: {
        // The key's path inside the value, prefixed by the override's: "camera.near".
        const std::string full = err.path[0] == '[' ? ov.path + err.path : ov.path + "." + err.path;
        throw InputError(formatInputError("", 0, place, full + ": duplicate key"));
    }
    case JsonError::Kind::TooDeep:
        throw InputError(formatInputError(
            "", 0, place, "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels"));
    }
    return Json(ov.value);
}

} // namespace

void applyOverride(Json& root, const Override& ov, Context& ctx) {
    const std::vector<PathStep> steps = parseOverridePath(ov.path);
    Json value = parseValue(ov, steps.size());
    Json* node = &root;
    std::string path;
    for (std::size_t s = 0; s < steps.size(); ++s) {
        const bool last = s + 1 == steps.size();
        if (const auto* key = std::get_if<std::string>(&steps[s])) {
            if (!node->is_object()) {
                failPath(ov.path, "'" + (path.empty() ? std::string("top level") : path) +
                                      "' is not an object");
            }
            path = joinKey(path, *key);
            auto it = node->find(*key);
            if (it == node->end()) {
                ctx.createdBy.emplace(path, ov.path);
                it = node->emplace(*key, last ? Json() : Json::object()).first;
            }
            node = &*it;
        } else {
            const std::size_t index = std::get<std::size_t>(steps[s]);
            if (!node->is_array()) {
                failPath(ov.path, "'" + path + "' is not an array");
            }
            if (index >= node->size()) {
                failPath(ov.path, "index " + std::to_string(index) + " out of range (" +
                                      std::to_string(node->size()) + " elements)");
            }
            path = joinIndex(path, index);
            node = &(*node)[index];
        }
    }
    *node = std::move(value);
    ctx.overridePaths.push_back(path);
    if (!ov.option.empty()) {
        ctx.overrideOption[path] = ov.option;
    }
}

} // namespace sandref::detail
