// The visitor that reads a scene file: one ObjectReader per JSON object, driven by the visit
// functions of the parameter table (schema.h). Each call reads one member into a struct field
// (when the member is there), validates it, and writes the value finally used into the
// resolved JSON, so Scene::resolvedJson lists every default exactly as the renderer sees it.
//
// The keys an object allows are the keys its visit function asks for: before reading, the
// same function runs once with a KeyCollector, so unknown keys are reported (with a
// suggestion) before any value is read, and the key list is written nowhere else.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "context.h"
#include "json_reader.h"
#include "sandref/core/srgb.h"
#include "sandref/core/types.h"
#include "suggest.h"
#include "value_readers.h"

namespace sandref::detail {

// Marks an object that has a table of its own in docs/scene-format.md (the lister then
// writes one row that points there instead of repeating its keys).
struct Table {
    std::string_view name;
};

// Whether a file path key must be present.
enum class Need : std::uint8_t { Optional, Required };

// A key read by custom code, with the text the parameter tables show for it.
struct Spec {
    std::string_view key;
    std::string type, defaultValue, range;
    std::string_view doc;
};

// The keys a visit function asks for, in order (the order suggestions are searched in).
// Nested objects are not entered: their keys belong to their own object.
class KeyCollector {
public:
    std::vector<std::string_view> keys;

    template <typename... A>
    void boolean(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void integer(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void powerOfTwo(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void seed(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void number(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void color(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void srgbColor(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void vector(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void direction(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void enumeration(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void string(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void file(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void object(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void objectIfGiven(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename... A>
    void optional(std::string_view k, A&&...) {
        keys.push_back(k);
    }
    template <typename F>
    void custom(const Spec& s, F&&) {
        keys.push_back(s.key);
    }
    template <typename F>
    void rule(F&&) {}
};

class ObjectReader {
public:
    // Reads the object `j` at `path` through visit(reader), after checking its keys against
    // those visit(KeyCollector) asks for. `out` becomes the resolved object.
    template <typename F>
    static void read(const Context& ctx, const Json& j, std::string path, Json& out, F&& visit) {
        KeyCollector keys;
        visit(keys);
        ObjectReader o(ctx, j, std::move(path), out, std::move(keys.keys));
        visit(o);
    }

    [[nodiscard]] const Context& ctx() const { return ctx_; }
    [[nodiscard]] const std::string& path() const { return path_; }
    [[nodiscard]] std::string at(std::string_view key) const { return joinKey(path_, key); }
    [[nodiscard]] const Json* find(std::string_view key) const {
        const auto it = j_.find(key);
        return it == j_.end() ? nullptr : &*it;
    }
    [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
    Json& out(std::string_view key) { return out_[std::string(key)]; }
    [[noreturn]] void fail(std::string_view key, const std::string& what) const {
        ctx_.fail(at(key), what);
    }

    const Json& require(std::string_view key) const {
        const Json* v = find(key);
        if (v == nullptr) {
            ctx_.fail(path_, "missing required key '" + std::string(key) + "'");
        }
        return *v;
    }

    // ---- The visitor calls (the parameter table's vocabulary; schema.h). Documentation
    // arguments are for the lister; the reader ignores them.

    void boolean(std::string_view key, bool& v, std::string_view) {
        if (const Json* j = find(key)) {
            if (!j->is_boolean()) {
                fail(key, std::string("expected true or false, got ") + typeName(*j));
            }
            v = j->get<bool>();
        }
        out(key) = v;
    }

    void integer(std::string_view key, int& v, int lo, int hi, std::string_view) {
        if (const Json* j = find(key)) {
            v = readInteger(ctx_, *j, at(key), lo, hi);
        }
        out(key) = v;
    }

    void powerOfTwo(std::string_view key, int& v, int hi, std::string_view) {
        if (const Json* j = find(key)) {
            v = readPowerOfTwo(ctx_, *j, at(key), hi);
        }
        out(key) = v;
    }

    void seed(std::string_view key, std::uint32_t& v, std::string_view) {
        if (const Json* j = find(key)) {
            v = readSeed(ctx_, *j, at(key));
        }
        out(key) = hexSeed(v);
    }

    void number(std::string_view key, double& v, const Range& r, std::string_view) {
        if (const Json* j = find(key)) {
            v = readNumber(ctx_, *j, at(key), r);
        }
        out(key) = v;
    }

    void number(std::string_view key, float& v, const Range& r, std::string_view) {
        if (const Json* j = find(key)) {
            v = static_cast<float>(readNumber(ctx_, *j, at(key), r));
        }
        out(key) = floatJson(v);
    }

    // A linear colour: each component in r and at most kMaxColor.
    void color(std::string_view key, Vec3& v, const Range& r, std::string_view) {
        if (const Json* j = find(key)) {
            v = Vec3(readVector<3>(ctx_, *j, at(key), r, kMaxColor));
        }
        out(key) = colorJson(v);
    }

    void color(std::string_view key, Vec3& v, std::string_view doc) {
        color(key, v, kNonNegative, doc);
    }

    // An sRGB-encoded colour, stored decoded (exact EOTF in double, then rounded to float).
    // Nothing is written: the resolved scene holds the decoded value under the linear key.
    void srgbColor(std::string_view key, Vec3& v, const Range& r, std::string_view) {
        if (const Json* j = find(key)) {
            const DVec3 s = readVector<3>(ctx_, *j, at(key), r);
            v = Vec3(srgbEotf(s.x), srgbEotf(s.y), srgbEotf(s.z));
        }
    }

    void vector(std::string_view key, DVec3& v, std::string_view) {
        if (const Json* j = find(key)) {
            v = readVector<3>(ctx_, *j, at(key), kAny);
        }
        out(key) = Json::array({v.x, v.y, v.z});
    }

    // A float vector: read in double, rounded once.
    void vector(std::string_view key, Vec3& v, std::string_view) {
        if (const Json* j = find(key)) {
            v = Vec3(readVector<3>(ctx_, *j, at(key), kAny));
        }
        out(key) = colorJson(v);
    }

    void vector(std::string_view key, DVec2& v, std::string_view) {
        if (const Json* j = find(key)) {
            v = readVector<2>(ctx_, *j, at(key), kAny);
        }
        out(key) = Json::array({v.x, v.y});
    }

    // A direction: a non-zero vector, normalised in double, then rounded to float.
    void direction(std::string_view key, Vec3& v, std::string_view) {
        if (const Json* j = find(key)) {
            const DVec3 d = readVector<3>(ctx_, *j, at(key), kAny);
            const double len = glm::length(d);
            if (!(len > 0.0) || !std::isfinite(len)) {
                fail(key, "must be a non-zero vector");
            }
            v = Vec3(d / len);
        }
        out(key) = colorJson(v);
    }

    template <typename E>
    void enumeration(std::string_view key, E& v, const EnumTable<E>& table, std::string_view) {
        if (const Json* j = find(key)) {
            v = readEnum(ctx_, *j, at(key), table);
        }
        out(key) = enumName(table, v);
    }

    void string(std::string_view key, std::string& v, std::string_view) {
        if (const Json* j = find(key)) {
            if (!j->is_string()) {
                fail(key, std::string("expected a string, got ") + typeName(*j));
            }
            v = j->get<std::string>();
        }
        out(key) = v;
    }

    // A file named relative to the scene file's folder: `resolved` gets the resolved path,
    // the resolved scene the path as given.
    void file(std::string_view key, std::string& resolved, Need need, std::string_view) {
        const Json* p = need == Need::Required ? &require(key) : find(key);
        if (p == nullptr) {
            return;
        }
        if (!p->is_string() || p->get<std::string>().empty()) {
            fail(key, std::string("expected a non-empty string, got ") + typeName(*p));
        }
        const std::string given = p->get<std::string>();
        out(key) = given;
        resolved = readableFile(ctx_, at(key), given);
    }

    // A nested object (an empty one when absent, so every default is still written out).
    template <typename F>
    void object(std::string_view key, F&& visit, Table = {}) {
        const Json* v = find(key);
        read(ctx_, v != nullptr ? *v : emptyObject(), at(key), out(key), visit);
    }

    // A nested object read (and written) only when present.
    template <typename F>
    void objectIfGiven(std::string_view key, std::string_view, F&& visit, Table t = {}) {
        if (has(key)) {
            object(key, visit, t);
        }
    }

    // A nested object that, when present, sets `v` to `initial` and then reads into it.
    template <typename T, typename F>
    void optional(std::string_view key, std::optional<T>& v, const T& initial, std::string_view,
                  F&& visit) {
        if (has(key)) {
            v = initial;
            object(key, [&](auto& o) { visit(o, *v); });
        }
    }

    template <typename F>
    void custom(const Spec&, F&& read) {
        read(*this);
    }
    // A check across several keys, or a value derived from them, at its place in the order.
    template <typename F>
    void rule(F&& check) {
        check(*this);
    }

private:
    ObjectReader(const Context& ctx, const Json& j, std::string path, Json& out,
                 std::vector<std::string_view> keys)
        : ctx_(ctx), j_(j), path_(std::move(path)), out_(out), keys_(std::move(keys)) {
        if (!j_.is_object()) {
            ctx_.fail(path_, std::string("expected an object, got ") + typeName(j_));
        }
        out_ = Json::object();
        for (const auto& item : j_.items()) {
            const std::string& key = item.key();
            if (isCommentKey(key) || std::find(keys_.begin(), keys_.end(), key) != keys_.end()) {
                continue;
            }
            ctx_.unknownKey(joinKey(path_, key), suggestion(key, keys_));
        }
    }

    static const Json& emptyObject() {
        static const Json kEmpty = Json::object();
        return kEmpty;
    }

    const Context& ctx_;
    const Json& j_;
    std::string path_;
    Json& out_;
    std::vector<std::string_view> keys_;
};

} // namespace sandref::detail
