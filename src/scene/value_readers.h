// Reading and validating one JSON value of a scene file (docs/scene-format.md, sections 2 and
// 4), and writing values back in the resolved scene's spelling. Every failure goes through
// Context::fail, so the message is "<file>:<line>: <json path>: <what>".
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "context.h"
#include "json_reader.h"
#include "sandref/core/types.h"

namespace sandref::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// What float arithmetic can carry (docs/scene-format.md, "Number ranges"). Every number the
// loader stores lies within +-kMaxMagnitude, so squares, lengths and dot products of such
// values (<= 3e36) stay finite in float (max 3.4e38); a number that must be > 0 is at least
// kMinPositive, so it does not round to 0 in float and its reciprocal obeys the same bound.
inline constexpr double kMaxMagnitude = 1e18;
inline constexpr double kMinPositive = 1e-18;
// Colours (every linear [r, g, b]) are multiplied by intensities (<= 1e6), point-light
// attenuation (<= 1e4), layer strengths (<= 100) and exposure (<= 64), and summed over lights
// and bloom: at 1e6 that product is ~6e23, far below float's 3.4e38.
inline constexpr double kMaxColor = 1e6;

// An interval of allowed numbers; an infinite side is bounded by kMaxMagnitude instead.
struct Range {
    double lo = -kInf, hi = kInf;
    bool loOpen = false, hiOpen = false;
};
inline constexpr Range kAny{};
inline constexpr Range kNonNegative{0.0, kInf};
inline constexpr Range kPositive{0.0, kInf, true, false};
inline constexpr Range kUnit{0.0, 1.0};

// "100000" for whole numbers, the shortest exact form otherwise, "inf", "nan".
[[nodiscard]] std::string formatNumber(double x);
// The JSON value of a float field: the float's shortest decimal form, so the resolved file
// reads "0.3" rather than the float's exact binary expansion and re-parses to the same float.
[[nodiscard]] Json floatJson(float f);
[[nodiscard]] Json colorJson(const Vec3& c);
[[nodiscard]] std::string hexSeed(std::uint32_t s);
// "number", "string", ... as error messages name a JSON value's type.
[[nodiscard]] const char* typeName(const Json& j);
// Keys starting with '_', and "comment", are comments: allowed anywhere, never read.
[[nodiscard]] bool isCommentKey(std::string_view key);

// "must be in [0, 1]", "must be > 0", "must be <= 16".
[[nodiscard]] std::string describe(const Range& r);

// A number in the range r, and within what float arithmetic can carry: |x| <= `magnitude`
// where r leaves that side open, and x >= kMinPositive where r only says > 0.
[[nodiscard]] double readNumber(const Context& ctx, const Json& j, const std::string& path,
                                const Range& r, double magnitude = kMaxMagnitude);
[[nodiscard]] int readInteger(const Context& ctx, const Json& j, const std::string& path, int lo,
                              int hi);
[[nodiscard]] int readPowerOfTwo(const Context& ctx, const Json& j, const std::string& path,
                                 int hi);
// An integer in [0, 2^32 - 1] or a hex string "0x6C17".
[[nodiscard]] std::uint32_t readSeed(const Context& ctx, const Json& j, const std::string& path);

template <int N>
[[nodiscard]] glm::vec<N, double> readVector(const Context& ctx, const Json& j,
                                             const std::string& path, const Range& r,
                                             double magnitude = kMaxMagnitude) {
    if (!j.is_array() || j.size() != N) {
        ctx.fail(path, "expected an array of " + std::to_string(N) + " numbers, got " +
                           (j.is_array() ? "an array of " + std::to_string(j.size())
                                         : std::string(typeName(j))));
    }
    glm::vec<N, double> v(0.0);
    for (int i = 0; i < N; ++i) {
        v[i] = readNumber(ctx, j[static_cast<std::size_t>(i)],
                          joinIndex(path, static_cast<std::size_t>(i)), r, magnitude);
    }
    return v;
}

// An enumeration as spelled in the file: names in the order error messages list them.
template <typename E>
using EnumTable = std::vector<std::pair<std::string_view, E>>;

template <typename E>
[[nodiscard]] std::string_view enumName(const EnumTable<E>& table, E v) {
    for (const auto& [name, value] : table) {
        if (value == v) {
            return name;
        }
    }
    return table.front().first;
}

// "a, b, c": the names of an enumeration, for messages and the parameter tables.
template <typename E>
[[nodiscard]] std::string enumList(const EnumTable<E>& table) {
    std::string list;
    for (const auto& entry : table) {
        list += (list.empty() ? "" : ", ") + std::string(entry.first);
    }
    return list;
}

// One of the names of `table`; an unknown name fails with a suggestion or the list.
[[nodiscard]] std::string unknownEnumValue(const std::string& s,
                                           const std::vector<std::string_view>& names,
                                           const std::string& list);

template <typename E>
[[nodiscard]] E readEnum(const Context& ctx, const Json& j, const std::string& path,
                         const EnumTable<E>& table) {
    const std::string list = enumList(table);
    if (!j.is_string()) {
        ctx.fail(path, "expected one of " + list + ", got " + typeName(j));
    }
    const std::string s = j.get<std::string>();
    for (const auto& [name, value] : table) {
        if (name == s) {
            return value;
        }
    }
    std::vector<std::string_view> names;
    for (const auto& entry : table) {
        names.push_back(entry.first);
    }
    ctx.fail(path, unknownEnumValue(s, names, list));
}

// The path, relative to the scene file's folder, of a file that exists and opens for reading,
// resolved; otherwise fails at `key` with "cannot read '<given>': <reason>".
[[nodiscard]] std::string readableFile(const Context& ctx, const std::string& key,
                                       const std::string& given);

} // namespace sandref::detail
