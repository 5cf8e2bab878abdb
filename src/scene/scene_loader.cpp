// Scene file loader: JSON with comments -> Scene (docs/scene-format.md). The bytes are read
// once, by detail::readJson (json_reader.h), which also records where every value starts; the
// --set overrides (overrides.h) edit that document; then every value is read through the small
// ObjectReader below, which validates it, reports errors as "<file>:<line>: <json path>:
// <what>" (context.h), and writes the value finally used into the resolved JSON, so
// Scene::resolvedJson lists every default exactly as the renderer sees it.
#include "sandref/scene/scene_loader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_map>

#include "context.h"
#include "json_reader.h"
#include "overrides.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sha256.h"
#include "suggest.h"

namespace sandref {
namespace {

namespace fs = std::filesystem;
using detail::Context;
using detail::joinIndex;
using detail::joinKey;
using detail::Json;
using detail::suggestion;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxImageSide = 16384;            // largest render width / height
constexpr int kMaxMapSize = 8192;               // largest procedural map side
constexpr int kMaxHeightFieldRes = 4096;        // cells per axis
constexpr double kMaxHeightFieldVerts = 16.8e6; // keeps vertex indices and memory sane
constexpr double kParallelSinTol = 1e-6;        // |sin| below which camera up counts as parallel
constexpr std::size_t kMaxMaterials = 0xFFFF;   // G-buffer ids are 16-bit; 0xFFFF = no material

// What float arithmetic can carry (docs/scene-format.md, "Number ranges"). Every number the
// loader stores lies within +-kMaxMagnitude, so squares, lengths and dot products of such
// values (<= 3e36) stay finite in float (max 3.4e38); a number that must be > 0 is at least
// kMinPositive, so it does not round to 0 in float and its reciprocal obeys the same bound.
constexpr double kMaxMagnitude = 1e18;
constexpr double kMinPositive = 1e-18;
// Colours (every linear [r, g, b]) are multiplied by intensities (<= 1e6), point-light
// attenuation (<= 1e4), layer strengths (<= 100) and exposure (<= 64), and summed over lights
// and bloom: at 1e6 that product is ~6e23, far below float's 3.4e38.
constexpr double kMaxColor = 1e6;

// ----------------------------------------------------------------------------------------
// Small text helpers.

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

// The JSON value of a float field: the float's shortest decimal form, so the resolved file
// reads "0.3" rather than the float's exact binary expansion and re-parses to the same float.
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

// ----------------------------------------------------------------------------------------
// Files. Only the non-throwing std::filesystem calls: a path problem (a symlink loop, a name
// too long, a folder that cannot be searched) is an input error with its reason, not an
// exception text.

std::string tooLarge(const std::string& file, std::size_t maxBytes) {
    return formatInputError(file, 0, "",
                            "scene file too large (more than " + std::to_string(maxBytes) +
                                " bytes)");
}

// The path, relative to the scene file's folder, of a file that exists and opens for reading,
// resolved; otherwise fails at `key` with "cannot read '<given>': <reason>".
std::string readableFile(const Context& ctx, const std::string& key, const std::string& given) {
    const fs::path resolved = (ctx.baseDir / given).lexically_normal();
    const std::string problem = fileProblem(resolved.string(), /*regularOnly=*/true);
    if (!problem.empty()) {
        ctx.fail(key, "cannot read '" + given + "': " + problem);
    }
    return resolved.string();
}

// ----------------------------------------------------------------------------------------
// Value readers.

struct Range {
    double lo = -kInf, hi = kInf;
    bool loOpen = false, hiOpen = false;
};
constexpr Range kAny{};
constexpr Range kNonNegative{0.0, kInf};
constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kUnit{0.0, 1.0};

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

// A number in the range r, and within what float arithmetic can carry: |x| <= `magnitude`
// where r leaves that side open, and x >= kMinPositive where r only says > 0.
double readNumber(const Context& ctx, const Json& j, const std::string& path, const Range& r,
                  double magnitude = kMaxMagnitude) {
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

template <int N>
glm::vec<N, double> readVector(const Context& ctx, const Json& j, const std::string& path,
                               const Range& r, double magnitude = kMaxMagnitude) {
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

template <typename E> using EnumTable = std::vector<std::pair<std::string_view, E>>;

template <typename E> std::string_view enumName(const EnumTable<E>& table, E v) {
    for (const auto& [name, value] : table) {
        if (value == v) {
            return name;
        }
    }
    return table.front().first;
}

template <typename E>
E readEnum(const Context& ctx, const Json& j, const std::string& path, const EnumTable<E>& table) {
    std::vector<std::string_view> names;
    for (const auto& entry : table) {
        names.push_back(entry.first);
    }
    std::string list;
    for (const std::string_view n : names) {
        list += (list.empty() ? "" : ", ") + std::string(n);
    }
    if (!j.is_string()) {
        ctx.fail(path, "expected one of " + list + ", got " + typeName(j));
    }
    const std::string s = j.get<std::string>();
    for (const auto& [name, value] : table) {
        if (name == s) {
            return value;
        }
    }
    const std::string hint = suggestion(s, names);
    ctx.fail(path, "unknown value '" + s + "'" +
                       (hint.empty() ? " (expected one of " + list + ")" : hint));
}

// ----------------------------------------------------------------------------------------
// One JSON object: checks its keys against the allowed list on construction, then reads
// optional members into struct fields, recording the resolved values in `out`.

class ObjectReader {
public:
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

    [[nodiscard]] const Context& ctx() const { return ctx_; }
    [[nodiscard]] const std::string& path() const { return path_; }
    [[nodiscard]] std::string at(std::string_view key) const { return joinKey(path_, key); }
    [[nodiscard]] const Json* find(std::string_view key) const {
        const auto it = j_.find(key);
        return it == j_.end() ? nullptr : &*it;
    }
    [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
    Json& out(std::string_view key) { return out_[std::string(key)]; }

    const Json& require(std::string_view key) const {
        const Json* v = find(key);
        if (v == nullptr) {
            ctx_.fail(path_, "missing required key '" + std::string(key) + "'");
        }
        return *v;
    }

    // A nested object (an empty one when absent, so every default is still written out).
    ObjectReader child(std::string_view key, std::vector<std::string_view> keys) {
        const Json* v = find(key);
        return ObjectReader(ctx_, v != nullptr ? *v : emptyObject(), at(key), out(key),
                            std::move(keys));
    }

    void boolean(std::string_view key, bool& v) {
        if (const Json* j = find(key)) {
            if (!j->is_boolean()) {
                ctx_.fail(at(key), std::string("expected true or false, got ") + typeName(*j));
            }
            v = j->get<bool>();
        }
        out(key) = v;
    }

    void integer(std::string_view key, int& v, int lo, int hi) {
        if (const Json* j = find(key)) {
            v = readInteger(ctx_, *j, at(key), lo, hi);
        }
        out(key) = v;
    }

    void powerOfTwo(std::string_view key, int& v, int hi) {
        if (const Json* j = find(key)) {
            v = readPowerOfTwo(ctx_, *j, at(key), hi);
        }
        out(key) = v;
    }

    void seed(std::string_view key, std::uint32_t& v) {
        if (const Json* j = find(key)) {
            v = readSeed(ctx_, *j, at(key));
        }
        out(key) = hexSeed(v);
    }

    void number(std::string_view key, double& v, const Range& r) {
        if (const Json* j = find(key)) {
            v = readNumber(ctx_, *j, at(key), r);
        }
        out(key) = v;
    }

    void number(std::string_view key, float& v, const Range& r) {
        if (const Json* j = find(key)) {
            v = static_cast<float>(readNumber(ctx_, *j, at(key), r));
        }
        out(key) = floatJson(v);
    }

    void color(std::string_view key, Vec3& v) {
        if (const Json* j = find(key)) {
            v = Vec3(readVector<3>(ctx_, *j, at(key), kNonNegative, kMaxColor));
        }
        out(key) = colorJson(v);
    }

    void vector(std::string_view key, DVec3& v, const Range& r = kAny) {
        if (const Json* j = find(key)) {
            v = readVector<3>(ctx_, *j, at(key), r);
        }
        out(key) = Json::array({v.x, v.y, v.z});
    }

    void vector(std::string_view key, DVec2& v) {
        if (const Json* j = find(key)) {
            v = readVector<2>(ctx_, *j, at(key), kAny);
        }
        out(key) = Json::array({v.x, v.y});
    }

    template <typename E> void enumeration(std::string_view key, E& v, const EnumTable<E>& table) {
        if (const Json* j = find(key)) {
            v = readEnum(ctx_, *j, at(key), table);
        }
        out(key) = enumName(table, v);
    }

    void string(std::string_view key, std::string& v) {
        if (const Json* j = find(key)) {
            if (!j->is_string()) {
                ctx_.fail(at(key), std::string("expected a string, got ") + typeName(*j));
            }
            v = j->get<std::string>();
        }
        out(key) = v;
    }

private:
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

// ----------------------------------------------------------------------------------------
// Enumerations as spelled in the file.

const EnumTable<Wrap> kWraps{{"repeat", Wrap::Repeat},
                             {"clampToEdge", Wrap::ClampToEdge},
                             {"mirroredRepeat", Wrap::MirroredRepeat}};
const EnumTable<Filter> kFilters{{"nearest", Filter::Nearest},
                                 {"bilinear", Filter::Bilinear},
                                 {"trilinear", Filter::Trilinear},
                                 {"nearestLod0", Filter::NearestLod0}};
const EnumTable<ColorSpace> kColorSpaces{{"srgb", ColorSpace::SRGB},
                                         {"linear", ColorSpace::Linear}};
const EnumTable<Mapping> kMappings{{"worldXZ", Mapping::WorldXZ}, {"meshUV", Mapping::MeshUV}};
const EnumTable<DiffuseModel> kDiffuseModels{
    {"contrast", DiffuseModel::Contrast},
    {"lambert", DiffuseModel::Lambert},
    {"orenNayar", DiffuseModel::OrenNayar},
    {"orenNayarContrast", DiffuseModel::OrenNayarContrast}};
const EnumTable<LightType> kLightTypes{{"directional", LightType::Directional},
                                       {"point", LightType::Point}};
const EnumTable<Falloff> kFalloffs{{"inverseSquare", Falloff::InverseSquare},
                                   {"none", Falloff::None}};
const EnumTable<Derivatives> kDerivatives{{"coarse", Derivatives::Coarse},
                                          {"fine", Derivatives::Fine}};
const EnumTable<EOutput> kOutputs{{"beauty", EOutput::Beauty},
                                  {"depth", EOutput::Depth},
                                  {"normal", EOutput::Normal},
                                  {"albedo", EOutput::Albedo},
                                  {"roughness", EOutput::Roughness},
                                  {"metalness", EOutput::Metalness},
                                  {"uv", EOutput::UV},
                                  {"layers", EOutput::Layers},
                                  {"shadingNormal", EOutput::ShadingNormal}};

// ----------------------------------------------------------------------------------------
// Sections.

// Exact sRGB EOTF (IEC 61966-2-1), evaluated in double.
double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

void readSampler(ObjectReader& parent, SamplerDesc& s) {
    ObjectReader o = parent.child("sampler", {"wrapU", "wrapV", "filter", "maxAniso", "lodBias",
                                              "subTexelBits", "mipFractionBits"});
    o.enumeration("wrapU", s.wrapU, kWraps);
    o.enumeration("wrapV", s.wrapV, kWraps);
    o.enumeration("filter", s.filter, kFilters);
    o.integer("maxAniso", s.maxAniso, 1, 16);
    o.number("lodBias", s.lodBias, Range{-16.0, 16.0}); // beyond +-16 every chain is clamped anyway
    // GPU-like weight quantisation; 0 = off. 16 bits is already finer than any GPU (8 typical).
    o.integer("subTexelBits", s.subTexelBits, 0, 16);
    o.integer("mipFractionBits", s.mipFractionBits, 0, 16);
}

void readRender(ObjectReader& top, RenderSettings& r) {
    ObjectReader o = top.child("render", {"width", "height", "tileSize", "layers", "outputs",
                                          "derivatives", "background", "compose"});
    o.integer("width", r.width, 1, kMaxImageSide);
    o.integer("height", r.height, 1, kMaxImageSide);
    o.integer("tileSize", r.tileSize, 8, 256);
    {
        ObjectReader l = o.child("layers", {"diffuse", "ocean", "glint", "sparkle", "rim"});
        l.boolean("diffuse", r.layers[static_cast<int>(ELayer::Diffuse)]);
        l.boolean("ocean", r.layers[static_cast<int>(ELayer::Ocean)]);
        l.boolean("glint", r.layers[static_cast<int>(ELayer::Glint)]);
        l.boolean("sparkle", r.layers[static_cast<int>(ELayer::Sparkle)]);
        l.boolean("rim", r.layers[static_cast<int>(ELayer::Rim)]);
    }
    if (const Json* outs = o.find("outputs")) {
        const std::string path = o.at("outputs");
        if (!outs->is_array()) {
            o.ctx().fail(path,
                         std::string("expected an array of output names, got ") + typeName(*outs));
        }
        r.outputs.fill(false);
        for (std::size_t i = 0; i < outs->size(); ++i) {
            const EOutput e = readEnum(o.ctx(), (*outs)[i], joinIndex(path, i), kOutputs);
            if (r.outputs[static_cast<int>(e)]) {
                o.ctx().fail(joinIndex(path, i),
                             "'" + std::string(enumName(kOutputs, e)) + "' listed twice");
            }
            r.outputs[static_cast<int>(e)] = true;
        }
    }
    Json& outs = o.out("outputs");
    outs = Json::array();
    for (const auto& [name, e] : kOutputs) {
        if (r.outputs[static_cast<int>(e)]) {
            outs.push_back(name);
        }
    }
    o.enumeration("derivatives", r.derivatives, kDerivatives);
    o.color("background", r.background);

    ObjectReader c = o.child("compose", {"enabled", "exposure", "contrast", "hueShift",
                                         "saturation", "filter", "bloom"});
    ComposeParams& p = r.compose;
    c.boolean("enabled", p.enabled);
    c.number("exposure", p.exposure, Range{0.0, 64.0, true, false});
    c.number("contrast", p.contrast, Range{0.0, 4.0});
    c.number("hueShift", p.hueShift, Range{-1.0, 1.0});
    c.number("saturation", p.saturation, Range{0.0, 4.0});
    c.color("filter", p.filter);
    ObjectReader b = c.child("bloom", {"enabled", "threshold", "strength", "radius"});
    b.boolean("enabled", p.bloom.enabled);
    b.number("threshold", p.bloom.threshold, kNonNegative);
    b.number("strength", p.bloom.strength, Range{0.0, 10.0});
    b.number("radius", p.bloom.radius, Range{0.0, 256.0, true, false}); // sigma in pixels
}

void readCamera(ObjectReader& top, Camera& cam) {
    ObjectReader o = top.child("camera", {"eye", "target", "up", "fovYDeg", "near", "far"});
    o.vector("eye", cam.eye);
    o.vector("target", cam.target);
    o.vector("up", cam.up);
    o.number("fovYDeg", cam.fovYDeg, Range{0.0, 180.0, true, true});
    o.number("near", cam.near, kPositive);
    o.number("far", cam.far, kPositive);
    if (!(cam.far > cam.near)) {
        o.ctx().fail(o.at("far"), "must be greater than near (" + formatNumber(cam.near) + ")");
    }
    const DVec3 view = cam.target - cam.eye;
    if (glm::length(view) == 0.0) {
        o.ctx().fail(o.at("target"), "must differ from eye");
    }
    if (glm::length(cam.up) == 0.0) {
        o.ctx().fail(o.at("up"), "must not be zero");
    }
    if (glm::length(glm::cross(glm::normalize(cam.up), glm::normalize(view))) < kParallelSinTol) {
        o.ctx().fail(o.at("up"), "must not be parallel to the view direction");
    }
}

void readLight(const Context& ctx, const Json& j, const std::string& path, Json& out, Light& l) {
    if (!j.is_object()) {
        ctx.fail(path, std::string("expected an object, got ") + typeName(j));
    }
    const auto typeIt = j.find("type");
    if (typeIt == j.end()) {
        ctx.fail(path, "missing required key 'type'");
    }
    l.type = readEnum(ctx, *typeIt, joinKey(path, "type"), kLightTypes);
    if (l.type == LightType::Directional) {
        ObjectReader o(ctx, j, path, out, {"type", "direction", "color", "intensity"});
        o.out("type") = "directional";
        if (const Json* d = o.find("direction")) {
            const DVec3 v = readVector<3>(ctx, *d, o.at("direction"), kAny);
            const double len = glm::length(v);
            if (!(len > 0.0) || !std::isfinite(len)) {
                ctx.fail(o.at("direction"), "must be a non-zero vector");
            }
            l.direction = Vec3(v / len); // normalised in double, then rounded (spec 3)
        }
        o.out("direction") = colorJson(l.direction);
        o.color("color", l.color);
        o.number("intensity", l.intensity, Range{0.0, 100.0});
    } else {
        ObjectReader o(ctx, j, path, out,
                       {"type", "position", "color", "intensity", "falloff", "range"});
        o.out("type") = "point";
        DVec3 p(l.position);
        o.vector("position", p);
        l.position = Vec3(p);
        o.out("position") = colorJson(l.position);
        o.color("color", l.color);
        o.number("intensity", l.intensity, Range{0.0, 1e6}); // W/sr; far beyond any sane scene
        o.enumeration("falloff", l.falloff, kFalloffs);
        o.number("range", l.range, kNonNegative);
    }
}

void readLobe(ObjectReader& parent, std::string_view key, LobeParams& p, double maxExponent,
              double maxStrength) {
    ObjectReader o = parent.child(key, {"enabled", "exponent", "strength", "color"});
    o.boolean("enabled", p.enabled);
    o.number("exponent", p.exponent, Range{0.0, maxExponent});
    o.number("strength", p.strength, Range{0.0, maxStrength});
    o.color("color", p.color);
}

void readDetailMap(ObjectReader& parent, std::string_view key, DetailMapParams& p) {
    ObjectReader o = parent.child(key, {"size", "seed", "tile", "amplitude"});
    o.powerOfTwo("size", p.size, kMaxMapSize);
    o.seed("seed", p.seed);
    o.number("tile", p.tile, kPositive);
    o.number("amplitude", p.amplitude, kNonNegative);
}

void readTextureFile(const Context& ctx, ObjectReader& parent, std::string_view key,
                     TextureFile& t, bool withSampler) {
    ObjectReader o = withSampler ? parent.child(key, {"path", "colorSpace", "sampler"})
                                 : parent.child(key, {"path", "colorSpace"});
    const Json& p = o.require("path");
    if (!p.is_string() || p.get<std::string>().empty()) {
        ctx.fail(o.at("path"), std::string("expected a non-empty string, got ") + typeName(p));
    }
    const std::string given = p.get<std::string>();
    o.out("path") = given;
    t.path = readableFile(ctx, o.at("path"), given);
    o.enumeration("colorSpace", t.colorSpace, kColorSpaces);
    if (withSampler) {
        readSampler(o, t.sampler);
    }
}

// A data map read from a file ("file": {"path", "colorSpace"}); linear unless stated.
void readMapFile(const Context& ctx, ObjectReader& parent, std::string_view key,
                 std::optional<TextureFile>& f) {
    if (parent.has(key)) {
        f.emplace();
        f->colorSpace = ColorSpace::Linear;
        readTextureFile(ctx, parent, key, *f, false);
    }
}

void readMaterial(const Context& ctx, const Json& j, const std::string& path, Json& out,
                  Material& m) {
    ObjectReader o(ctx, j, path, out,
                   {"albedo", "albedoLinear", "albedoTexture", "roughness", "metalness", "twoSided",
                    "sand", "mapping", "uvScale", "diffuse", "glint", "rim", "ocean", "sparkle",
                    "maskSpecByNdotL", "glitter", "sparkleMap", "detail"});
    if (o.has("albedo") && o.has("albedoLinear")) {
        ctx.fail(o.at("albedoLinear"), "give either 'albedo' (sRGB) or 'albedoLinear', not both");
    }
    if (const Json* a = o.find("albedo")) {
        const DVec3 s = readVector<3>(ctx, *a, o.at("albedo"), kUnit);
        m.albedo = Vec3(srgbToLinear(s.x), srgbToLinear(s.y), srgbToLinear(s.z));
    } else if (const Json* al = o.find("albedoLinear")) {
        m.albedo = Vec3(readVector<3>(ctx, *al, o.at("albedoLinear"), kUnit));
    }
    o.out("albedoLinear") = colorJson(m.albedo);
    if (o.has("albedoTexture")) {
        m.albedoTexture.emplace();
        readTextureFile(ctx, o, "albedoTexture", *m.albedoTexture, true);
    }
    o.number("roughness", m.roughness, kUnit);
    o.number("metalness", m.metalness, kUnit);
    o.boolean("twoSided", m.twoSided);
    ShadingParams& s = m.shading;
    o.boolean("sand", s.sand);
    o.enumeration("mapping", m.mapping, kMappings);
    o.number("uvScale", m.uvScale, kPositive);
    {
        ObjectReader d = o.child("diffuse", {"enabled", "model", "ys", "gain", "sigmaMax"});
        d.boolean("enabled", s.diffuse.enabled);
        d.enumeration("model", s.diffuse.model, kDiffuseModels);
        d.number("ys", s.diffuse.ys, kUnit);
        d.number("gain", s.diffuse.gain, Range{0.0, 16.0});
        d.number("sigmaMax", s.diffuse.sigmaMax, Range{0.0, std::numbers::pi / 2.0});
    }
    readLobe(o, "glint", s.glint, 16384.0, 100.0);
    {
        ObjectReader r = o.child("rim", {"enabled", "power", "strength", "color"});
        r.boolean("enabled", s.rim.enabled);
        r.number("power", s.rim.power, Range{0.0, 64.0});
        r.number("strength", s.rim.strength, Range{0.0, 10.0});
        r.color("color", s.rim.color);
    }
    readLobe(o, "ocean", s.ocean, 1024.0, 10.0);
    readLobe(o, "sparkle", s.sparkle, 4096.0, 100.0);
    o.boolean("maskSpecByNdotL", s.maskSpecByNdotL);
    {
        ObjectReader g = o.child("glitter", {"enabled", "strength", "size", "seed", "tile", "sigma",
                                             "sharpMips", "file", "sampler"});
        readMapFile(ctx, g, "file", m.glitter.file);
        g.boolean("enabled", m.glitter.enabled);
        g.number("strength", m.glitter.strength, kUnit);
        g.powerOfTwo("size", m.glitter.map.size, kMaxMapSize);
        g.seed("seed", m.glitter.map.seed);
        g.number("tile", m.glitter.map.tile, kPositive);
        g.number("sigma", m.glitter.map.sigma, Range{0.02, 1.0});
        g.boolean("sharpMips", m.glitter.map.sharpMips);
        readSampler(g, m.glitter.sampler);
    }
    {
        ObjectReader sp =
            o.child("sparkleMap", {"size", "seed", "tile", "density", "radius", "file", "sampler"});
        readMapFile(ctx, sp, "file", m.sparkleMap.file);
        sp.powerOfTwo("size", m.sparkleMap.map.size, kMaxMapSize);
        sp.seed("seed", m.sparkleMap.map.seed);
        sp.number("tile", m.sparkleMap.map.tile, kPositive);
        sp.number("density", m.sparkleMap.map.density, Range{0.0, 0.05});
        sp.number("radius", m.sparkleMap.map.radius, Range{0.0, 4.0});
        readSampler(sp, m.sparkleMap.sampler);
    }
    {
        ObjectReader d = o.child(
            "detail", {"enabled", "strength", "steepnessPower", "wavy", "small", "wavyFile",
                       "smallFile", "sampler"});
        readMapFile(ctx, d, "wavyFile", m.detail.wavyFile);
        readMapFile(ctx, d, "smallFile", m.detail.smallFile);
        d.boolean("enabled", m.detail.enabled);
        d.number("strength", m.detail.strength, kUnit);
        d.number("steepnessPower", m.detail.steepnessPower, Range{0.1, 16.0});
        readDetailMap(d, "wavy", m.detail.wavy);
        readDetailMap(d, "small", m.detail.small);
        readSampler(d, m.detail.sampler);
    }
}

void readHeightField(ObjectReader& parent, HeightFieldDesc& h) {
    ObjectReader o =
        parent.child("heightField", {"sizeX", "sizeZ", "resX", "resZ", "seed", "duneHeight",
                                     "duneWavelength", "wind", "ripple"});
    o.number("sizeX", h.sizeX,
             Range{0.0, 1e6, true, false}); // 1000 km: keeps float positions usable
    o.number("sizeZ", h.sizeZ, Range{0.0, 1e6, true, false});
    o.integer("resX", h.resX, 1, kMaxHeightFieldRes);
    o.integer("resZ", h.resZ, 1, kMaxHeightFieldRes);
    const double verts = (h.resX + 1.0) * (h.resZ + 1.0);
    if (verts > kMaxHeightFieldVerts) {
        o.ctx().fail(o.path(), "too many vertices (" + formatNumber(verts) + " > 16.8 million)");
    }
    o.seed("seed", h.seed);
    o.number("duneHeight", h.duneHeight, Range{0.0, 1000.0});
    // 10 cm .. 100 km: keeps the noise lattice coordinates far inside integer range.
    o.number("duneWavelength", h.duneWavelength, Range{0.1, 1e5});
    o.vector("wind", h.wind);
    if (glm::length(h.wind) == 0.0) {
        o.ctx().fail(o.at("wind"), "must be a non-zero vector");
    }
    o.number("ripple", h.ripple, Range{0.0, 10.0}); // metres; larger is no longer a ripple
}

void readTransform(ObjectReader& parent, Transform& t) {
    ObjectReader o = parent.child("transform", {"translate", "rotateDeg", "scale"});
    o.vector("translate", t.translate);
    o.vector("rotateDeg", t.rotateDeg);
    o.vector("scale", t.scale);
    for (int i = 0; i < 3; ++i) {
        if (t.scale[i] == 0.0) {
            o.ctx().fail(joinIndex(o.at("scale"), static_cast<std::size_t>(i)), "must not be zero");
        }
    }
}

// Material names -> index, and the names in file order (for suggestions).
struct MaterialIndex {
    std::unordered_map<std::string_view, int> byName;
    std::vector<std::string_view> names;
};

void readMesh(const Context& ctx, const Json& j, const std::string& path, Json& out,
              const MaterialIndex& materials, MeshDesc& m) {
    ObjectReader o(ctx, j, path, out, {"name", "obj", "heightField", "transform", "material"});
    o.string("name", m.name);
    if (o.has("obj") && o.has("heightField")) {
        ctx.fail(o.at("heightField"), "give either 'obj' or 'heightField', not both");
    }
    if (const Json* obj = o.find("obj")) {
        if (!obj->is_string() || obj->get<std::string>().empty()) {
            ctx.fail(o.at("obj"),
                     std::string("expected a non-empty string, got ") + typeName(*obj));
        }
        m.kind = MeshKind::Obj;
        const std::string given = obj->get<std::string>();
        m.objPath = readableFile(ctx, o.at("obj"), given);
        o.out("obj") = given;
    } else if (o.has("heightField")) {
        m.kind = MeshKind::HeightField;
        readHeightField(o, m.heightField);
    } else {
        ctx.fail(path, "missing required key 'obj' or 'heightField'");
    }
    readTransform(o, m.transform);
    const Json& mat = o.require("material");
    if (!mat.is_string()) {
        ctx.fail(o.at("material"), std::string("expected a material name, got ") + typeName(mat));
    }
    const std::string name = mat.get<std::string>();
    const auto it = materials.byName.find(name);
    if (it == materials.byName.end()) {
        ctx.fail(o.at("material"),
                 "unknown material '" + name + "'" + suggestion(name, materials.names));
    }
    m.material = it->second;
    o.out("material") = name;
}

void readScene(const Context& ctx, const Json& root, Scene& scene, Json& out) {
    ObjectReader top(
        ctx, root, "", out,
        {"format", "version", "render", "camera", "ambient", "lights", "materials", "meshes"});
    const Json& format = top.require("format");
    if (!format.is_string() || format.get<std::string>() != "sandref-scene") {
        ctx.fail("format", "must be \"sandref-scene\"");
    }
    top.out("format") = "sandref-scene";
    scene.version =
        readInteger(ctx, top.require("version"), "version", 0, std::numeric_limits<int>::max());
    if (scene.version != 1) {
        ctx.fail("version", "unsupported version " + std::to_string(scene.version) +
                                " (this build reads version 1)");
    }
    top.out("version") = scene.version;

    readRender(top, scene.render);
    readCamera(top, scene.camera);
    top.color("ambient", scene.ambient);

    Json& lightsOut = top.out("lights");
    lightsOut = Json::array();
    if (const Json* lights = top.find("lights")) {
        if (!lights->is_array()) {
            ctx.fail("lights", std::string("expected an array, got ") + typeName(*lights));
        }
        for (std::size_t i = 0; i < lights->size(); ++i) {
            Light l;
            lightsOut.push_back(Json::object());
            readLight(ctx, (*lights)[i], joinIndex("lights", i), lightsOut.back(), l);
            scene.lights.push_back(l);
        }
    } else {
        // No "lights" key: the spec's default sun (an empty array means no lights at all).
        Light l;
        lightsOut.push_back(Json::object());
        readLight(ctx, Json{{"type", "directional"}}, "lights[0]", lightsOut.back(), l);
        scene.lights.push_back(l);
    }

    Json& matsOut = top.out("materials");
    matsOut = Json::object();
    if (const Json* mats = top.find("materials")) {
        if (!mats->is_object()) {
            ctx.fail("materials", std::string("expected an object keyed by material name, got ") +
                                      typeName(*mats));
        }
        std::size_t count = 0;
        for (const auto& item : mats->items()) {
            count += isCommentKey(item.key()) ? 0 : 1;
        }
        if (count > kMaxMaterials) {
            ctx.fail("materials", "too many materials (" + std::to_string(count) + " > " +
                                      std::to_string(kMaxMaterials) + ")");
        }
        // Keys are unique (the reader rejects duplicates; overrides edit existing keys), so
        // members are appended directly: ordered_json's operator[] would search them each time.
        auto& matsMembers = matsOut.get_ref<Json::object_t&>();
        for (const auto& item : mats->items()) {
            const std::string& name = item.key();
            if (isCommentKey(name)) {
                continue;
            }
            const std::string path = joinKey("materials", name);
            if (name.empty() || name.find_first_of(".[]") != std::string::npos) {
                ctx.fail(path, "material names must be non-empty and contain no '.', '[' or ']'");
            }
            Material m;
            m.name = name;
            matsMembers.emplace_back(name, Json());
            readMaterial(ctx, item.value(), path, matsMembers.back().second, m);
            scene.materials.push_back(std::move(m));
        }
    }
    MaterialIndex materialIndex;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        materialIndex.byName.emplace(scene.materials[i].name, static_cast<int>(i));
        materialIndex.names.push_back(scene.materials[i].name);
    }

    const Json& meshes = top.require("meshes");
    if (!meshes.is_array()) {
        ctx.fail("meshes", std::string("expected an array, got ") + typeName(meshes));
    }
    Json& meshesOut = top.out("meshes");
    meshesOut = Json::array();
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        MeshDesc m;
        meshesOut.push_back(Json::object());
        readMesh(ctx, meshes[i], joinIndex("meshes", i), meshesOut.back(), materialIndex, m);
        scene.meshes.push_back(std::move(m));
    }
}

} // namespace

namespace detail {

std::string readSceneFile(const std::string& path, std::size_t maxBytes) {
    // Not only regular files: a pipe (`<(...)`) is a fine scene file; /dev/zero stops at the
    // limit like any other endless input.
    FileBytes f = readFileBounded(path, maxBytes, /*regularOnly=*/false);
    if (!f.problem.empty()) {
        throw InputError(formatInputError(path, 0, "", "cannot read scene file: " + f.problem));
    }
    if (f.tooLarge) {
        throw InputError(tooLarge(path, maxBytes));
    }
    return std::move(f.bytes);
}

Scene parseScene(const std::string& text, const std::string& fileName,
                 const std::vector<Override>& overrides, std::size_t maxBytes) {
    if (text.size() > maxBytes) {
        throw InputError(tooLarge(fileName, maxBytes));
    }
    // One view of the bytes: a UTF-8 byte-order mark is not part of the JSON text.
    std::string_view json(text);
    if (json.substr(0, 3) == "\xEF\xBB\xBF") {
        json.remove_prefix(3);
    }
    if (json.find_first_not_of(" \t\r\n") == std::string_view::npos) {
        throw InputError(formatInputError(fileName, 0, "", "empty scene file"));
    }
    JsonDocument doc;
    JsonError error;
    if (!readJson(json, doc, error)) {
        throw InputError(describeJsonError(error, fileName));
    }
    Context ctx;
    ctx.file = fileName;
    ctx.baseDir = fs::path(fileName).parent_path();
    ctx.lines = std::move(doc.lines);
    Json& root = doc.root;
    if (!root.is_object()) {
        ctx.fail("", std::string("expected an object, got ") + typeName(root));
    }
    for (const Override& ov : overrides) {
        applyOverride(root, ov, ctx);
    }

    Scene scene;
    Json out;
    readScene(ctx, root, scene, out);
    scene.file = fileName;
    scene.sha256 = sha256Hex(text); // the file's bytes, byte-order mark included
    scene.resolvedJson = out.dump();
    return scene;
}

} // namespace detail

Scene parseScene(const std::string& text, const std::string& fileName,
                 const std::vector<Override>& overrides) {
    return detail::parseScene(text, fileName, overrides, kMaxSceneFileBytes);
}

Scene loadScene(const std::string& path, const std::vector<Override>& overrides) {
    return parseScene(detail::readSceneFile(path, kMaxSceneFileBytes), path, overrides);
}

} // namespace sandref
