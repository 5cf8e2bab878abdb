#include "context.h"

#include "sandref/core/error.h"

namespace sandref::detail {

std::string echoPath(const std::string& s) {
    if (s.size() <= kMaxEchoedPath) {
        return s;
    }
    std::size_t cut = kMaxEchoedPath;
    while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) {
        --cut; // s[cut] continues a UTF-8 sequence: cut before the sequence starts
    }
    return s.substr(0, cut) + "\u2026";
}

void Context::fail(const std::string& path, const std::string& what) const {
    const std::string* op = coveringOverride(path);
    if (op != nullptr) {
        const auto named = overrideOption.find(*op);
        const std::string place = named != overrideOption.end() ? named->second : "--set " + *op;
        throw InputError(formatInputError("", 0, place, path == *op ? what : path + ": " + what));
    }
    throw InputError(formatInputError(file, lines.lineOf(path) + firstLine - 1,
                                      path.empty() ? "top level" : path, what));
}

void Context::unknownKey(const std::string& path, const std::string& hint) const {
    const auto it = createdBy.find(path);
    if (it != createdBy.end()) {
        const std::string& op = it->second;
        const std::size_t cut = path.find_last_of(".]");
        const std::string key = path.substr(cut == std::string::npos ? 0 : cut + 1);
        const std::string named = path == op ? "" : " '" + echoPath(key) + "'";
        throw InputError(
            formatInputError("", 0, "--set", echoPath(op) + ": unknown key" + named + hint));
    }
    fail(path, "unknown key" + hint);
}

// The override whose path is `path` or an ancestor of it (the longest one).
const std::string* Context::coveringOverride(const std::string& path) const {
    const std::string* best = nullptr;
    for (const std::string& op : overridePaths) {
        const bool covers =
            path == op || (path.size() > op.size() && path.compare(0, op.size(), op) == 0 &&
                           (path[op.size()] == '.' || path[op.size()] == '['));
        if (covers && (best == nullptr || op.size() > best->size())) {
            best = &op;
        }
    }
    return best;
}

} // namespace sandref::detail
