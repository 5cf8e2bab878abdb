#include "value_readers.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "sandref/core/files.h"
#include "suggest.h"

namespace sandref::detail {

std::string formatNumber(double x) {
    if (std::isnan(x)) {
        return "nan";
    }
    if (std::isinf(x)) {
        return x > 0 ? "inf" : "-inf";
    }
    char buf[64];
    // Whole numbers as integers (100000, not 1e+05), others in their shortest exact form.
    const bool whole = x == std::floor(x) && std::abs(x) < 1e15;
    const auto r = whole ? std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed)
                         : std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

Json floatJson(float f) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, f);
    double d = 0.0;
    std::from_chars(buf, r.ptr, d);
    return d;
}

Json colorJson(const Vec3& c) {
    return Json::array({floatJson(c.x), floatJson(c.y), floatJson(c.z)});
}

std::string hexSeed(std::uint32_t s) {
    std::ostringstream o;
    o << "0x" << std::uppercase << std::hex << s;
    return o.str();
}

const char* typeName(const Json& j) {
    switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "boolean";
    case Json::value_t::string: return "string";
    case Json::value_t::array: return "array";
    case Json::value_t::object: return "object";
    case Json::value_t::binary: return "binary";
    case Json::value_t::discarded: return "discarded";
    default: return "number";
    }
}

bool isCommentKey(std::string_view key) {
    return key == "comment" || (!key.empty() && key[0] == '_');
}

std::string describe(const Range& r) {
    if (r.hi == kInf) {
        return std::string("must be ") + (r.loOpen ? "> " : ">= ") + formatNumber(r.lo);
    }
    if (r.lo == -kInf) {
        return std::string("must be ") + (r.hiOpen ? "< " : "<= ") + formatNumber(r.hi);
    }
    return std::string("must be in ") + (r.loOpen ? "(" : "[") + formatNumber(r.lo) + ", " +
           formatNumber(r.hi) + (r.hiOpen ? ")" : "]");
}

double readNumber(const Context& ctx, const Json& j, const std::string& path, const Range& r,
                  double magnitude) {
    if (!j.is_number()) {
        ctx.fail(path, std::string("expected a number, got ") + typeName(j));
    }
    const double x = j.get<double>();
    if (!std::isfinite(x)) {
        ctx.fail(path, "must be finite (got " + formatNumber(x) + ")");
    }
    const bool below = r.loOpen ? !(x > r.lo) : !(x >= r.lo);
    const bool above = r.hiOpen ? !(x < r.hi) : !(x <= r.hi);
    if (below || above) {
        ctx.fail(path, describe(r) + " (got " + formatNumber(x) + ")");
    }
    if (x > magnitude) {
        ctx.fail(path, "must be <= " + formatNumber(magnitude) + " (got " + formatNumber(x) + ")");
    }
    if (x < -magnitude) {
        ctx.fail(path, "must be >= " + formatNumber(-magnitude) + " (got " + formatNumber(x) + ")");
    }
    if (r.loOpen && r.lo == 0.0 && x < kMinPositive) {
        ctx.fail(path,
                 "must be >= " + formatNumber(kMinPositive) + " (got " + formatNumber(x) + ")");
    }
    return x;
}

int readInteger(const Context& ctx, const Json& j, const std::string& path, int lo, int hi) {
    if (!j.is_number()) {
        ctx.fail(path, std::string("expected an integer, got ") + typeName(j));
    }
    const double x = j.get<double>();
    if (!std::isfinite(x) || x != std::floor(x)) {
        ctx.fail(path, "expected an integer, got " + formatNumber(x));
    }
    if (x < lo || x > hi) {
        ctx.fail(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
                           formatNumber(x) + ")");
    }
    return static_cast<int>(x);
}

int readPowerOfTwo(const Context& ctx, const Json& j, const std::string& path, int hi) {
    const int v = readInteger(ctx, j, path, 1, hi);
    if ((v & (v - 1)) != 0) {
        ctx.fail(path, "must be a power of two (got " + std::to_string(v) + ")");
    }
    return v;
}

std::uint32_t readSeed(const Context& ctx, const Json& j, const std::string& path) {
    const char* const kWhat =
        "expected an integer in [0, 4294967295] or a hex string like \"0x6C17\"";
    if (j.is_number()) {
        const double x = j.get<double>();
        if (!std::isfinite(x) || x != std::floor(x) || x < 0.0 || x > 4294967295.0) {
            ctx.fail(path, std::string(kWhat) + " (got " + formatNumber(x) + ")");
        }
        return static_cast<std::uint32_t>(x);
    }
    if (j.is_string()) {
        const std::string s = j.get<std::string>();
        if (s.size() > 2 && s.size() <= 10 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
            std::uint32_t v = 0;
            const auto r = std::from_chars(s.data() + 2, s.data() + s.size(), v, 16);
            if (r.ec == std::errc() && r.ptr == s.data() + s.size()) {
                return v;
            }
        }
        ctx.fail(path, std::string(kWhat) + " (got \"" + s + "\")");
    }
    ctx.fail(path, std::string(kWhat) + ", got " + typeName(j));
}

std::string unknownEnumValue(const std::string& s, const std::vector<std::string_view>& names,
                             const std::string& list) {
    const std::string hint = suggestion(s, names);
    return "unknown value '" + s + "'" + (hint.empty() ? " (expected one of " + list + ")" : hint);
}

// Only the non-throwing std::filesystem calls: a path problem (a symlink loop, a name too
// long, a folder that cannot be searched) is an input error with its reason, not an exception
// text.
std::string readableFile(const Context& ctx, const std::string& key, const std::string& given) {
    const std::filesystem::path resolved = (ctx.baseDir / given).lexically_normal();
    const std::string problem = fileProblem(resolved.string(), /*regularOnly=*/true);
    if (!problem.empty()) {
        ctx.fail(key, "cannot read '" + given + "': " + problem);
    }
    return resolved.string();
}

} // namespace sandref::detail
