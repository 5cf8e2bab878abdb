// JsonFile (sandref/scene/json_file.h): the scene loader's reader and messages for other files.
#include "sandref/scene/json_file.h"

#include <algorithm>
#include <utility>

#include "context.h"
#include "json_reader.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "suggest.h"
#include "value_readers.h"

namespace sandref {

struct JsonFile::Impl {
    detail::Context ctx;
    Json root;
};

JsonFile JsonFile::load(const std::string& path, std::size_t maxBytes) {
    FileBytes f = readFileBounded(path, maxBytes, /*regularOnly=*/false);
    if (!f.problem.empty()) {
        throw InputError(formatInputError(path, 0, "", "cannot read: " + f.problem));
    }
    if (f.tooLarge) {
        throw InputError(formatInputError(
            path, 0, "", "file too large (more than " + std::to_string(maxBytes) + " bytes)"));
    }
    return parse(f.bytes, path);
}

JsonFile JsonFile::parse(std::string_view text, const std::string& fileName, int firstLine) {
    if (text.substr(0, 3) == "\xEF\xBB\xBF") {
        text.remove_prefix(3);
    }
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
        throw InputError(formatInputError(fileName, firstLine, "", "empty JSON text"));
    }
    detail::JsonDocument doc;
    detail::JsonError error;
    if (!detail::readJson(text, doc, error)) {
        error.line += firstLine - 1;
        throw InputError(detail::describeJsonError(error, fileName));
    }
    auto impl = std::make_shared<Impl>();
    impl->ctx.file = fileName;
    impl->ctx.firstLine = firstLine;
    impl->ctx.lines = std::move(doc.lines);
    impl->root = std::move(doc.root);
    JsonFile f;
    f.mImpl = std::move(impl);
    return f;
}

const JsonFile::Json& JsonFile::root() const noexcept {
    return mImpl->root;
}

const std::string& JsonFile::file() const noexcept {
    return mImpl->ctx.file;
}

int JsonFile::lineOf(std::string_view path) const {
    return mImpl->ctx.lines.lineOf(path) + mImpl->ctx.firstLine - 1;
}

void JsonFile::fail(const std::string& path, const std::string& what) const {
    mImpl->ctx.fail(path, what);
}

void JsonFile::checkKeys(const Json& j, const std::string& path,
                         const std::vector<std::string_view>& keys) const {
    object(j, path);
    for (const auto& item : j.items()) {
        const std::string& k = item.key();
        if (isComment(k) || std::find(keys.begin(), keys.end(), k) != keys.end()) {
            continue;
        }
        mImpl->ctx.unknownKey(key(path, k), detail::suggestion(k, keys));
    }
}

const JsonFile::Json& JsonFile::object(const Json& j, const std::string& path) const {
    if (!j.is_object()) {
        fail(path, std::string("expected an object, got ") + typeName(j));
    }
    return j;
}

const JsonFile::Json& JsonFile::array(const Json& j, const std::string& path) const {
    if (!j.is_array()) {
        fail(path, std::string("expected an array, got ") + typeName(j));
    }
    return j;
}

std::string JsonFile::string(const Json& j, const std::string& path) const {
    if (!j.is_string()) {
        fail(path, std::string("expected a string, got ") + typeName(j));
    }
    return j.get<std::string>();
}

int JsonFile::integer(const Json& j, const std::string& path, int lo, int hi) const {
    return detail::readInteger(mImpl->ctx, j, path, lo, hi);
}

double JsonFile::number(const Json& j, const std::string& path, double lo, double hi) const {
    return detail::readNumber(mImpl->ctx, j, path, detail::Range{lo, hi});
}

bool JsonFile::boolean(const Json& j, const std::string& path) const {
    if (!j.is_boolean()) {
        fail(path, std::string("expected true or false, got ") + typeName(j));
    }
    return j.get<bool>();
}

std::string JsonFile::oneOf(const Json& j, const std::string& path,
                            const std::vector<std::string_view>& names) const {
    std::string list;
    for (std::string_view n : names) {
        list += (list.empty() ? "" : ", ") + std::string(n);
    }
    if (!j.is_string()) {
        fail(path, "expected one of " + list + ", got " + typeName(j));
    }
    const std::string s = j.get<std::string>();
    if (std::find(names.begin(), names.end(), s) == names.end()) {
        fail(path, detail::unknownEnumValue(s, names, list));
    }
    return s;
}

std::string JsonFile::key(const std::string& parent, std::string_view k) {
    return detail::joinKey(parent, k);
}

std::string JsonFile::index(const std::string& parent, std::size_t i) {
    return detail::joinIndex(parent, i);
}

const char* JsonFile::typeName(const Json& j) {
    return detail::typeName(j);
}

bool JsonFile::isComment(std::string_view k) {
    return detail::isCommentKey(k);
}

std::string JsonFile::suggest(std::string_view word,
                              const std::vector<std::string_view>& candidates) {
    return detail::suggestion(word, candidates);
}

} // namespace sandref
