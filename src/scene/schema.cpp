// The parameter table as a list (sandref/scene/params.h): the ParamLister visits the table's
// functions (schema.h) over default-constructed structs and writes one row per key.
#include "schema.h"

#include "sandref/scene/params.h"
#include "sandref/scene/scene_loader.h"

namespace sandref {
namespace detail {
namespace {

// Full: every key with its whole path, nested objects expanded. Tables: the rows of one table
// of docs/scene-format.md, paths relative to it, objects with a table of their own as one row.
enum class ListMode : std::uint8_t { Full, Tables };

std::string floatText(float f) {
    return formatNumber(floatJson(f).get<double>());
}

template <int N, typename T>
std::string vectorText(const glm::vec<N, T>& v) {
    std::string s = "[";
    for (int i = 0; i < N; ++i) {
        const double x = static_cast<double>(v[i]);
        s += (i == 0 ? "" : ", ") +
             (std::is_same_v<T, float> ? floatText(static_cast<float>(x)) : formatNumber(x));
    }
    return s + "]";
}

// The interval a number may take, as the reader enforces it: an open-ended side is bounded by
// `magnitude` (a number that must be > 0 is also at least kMinPositive: the limits table).
std::string rangeText(const Range& r, double magnitude = kMaxMagnitude) {
    const bool loInf = r.lo == -kInf, hiInf = r.hi == kInf;
    const std::string lo = loInf ? formatNumber(-magnitude) : formatNumber(r.lo);
    const std::string hi = hiInf ? formatNumber(magnitude) : formatNumber(r.hi);
    return std::string(r.loOpen && !loInf ? "(" : "[") + lo + ", " + hi +
           (r.hiOpen && !hiInf ? ")" : "]");
}

// The rows of the table `name` of docs/scene-format.md: its keys with the defaults of its
// default-constructed struct (defined below, after the lister).
std::vector<SceneParam> tableRows(std::string_view name, ListMode mode);

class ParamLister {
public:
    ParamLister(ListMode mode, std::string prefix, std::vector<SceneParam>& rows)
        : mode_(mode), prefix_(std::move(prefix)), rows_(rows) {}

    void boolean(std::string_view key, bool& v, std::string_view doc) {
        row(key, "bool", v ? "true" : "false", "", doc);
    }
    void integer(std::string_view key, int& v, int lo, int hi, std::string_view doc) {
        row(key, "integer", std::to_string(v),
            "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", doc);
    }
    void powerOfTwo(std::string_view key, int& v, int hi, std::string_view doc) {
        row(key, "integer", std::to_string(v), "power of two in [1, " + std::to_string(hi) + "]",
            doc);
    }
    void seed(std::string_view key, std::uint32_t& v, std::string_view doc) {
        row(key, "seed", hexSeed(v), "[0, 4294967295] or hex \"0x...\"", doc);
    }
    void number(std::string_view key, double& v, const Range& r, std::string_view doc) {
        row(key, "number", formatNumber(v), rangeText(r), doc);
    }
    void number(std::string_view key, float& v, const Range& r, std::string_view doc) {
        row(key, "number", floatText(v), rangeText(r), doc);
    }
    void color(std::string_view key, Vec3& v, const Range& r, std::string_view doc) {
        row(key, "[r,g,b] linear", vectorText(v), "each in " + rangeText(r, kMaxColor), doc);
    }
    void color(std::string_view key, Vec3& v, std::string_view doc) {
        color(key, v, kNonNegative, doc);
    }
    void srgbColor(std::string_view key, Vec3&, const Range& r, std::string_view doc) {
        row(key, "[r,g,b] sRGB", "-", "each in " + rangeText(r), doc);
    }
    void vector(std::string_view key, DVec3& v, std::string_view doc) {
        row(key, "[x,y,z]", vectorText(v), "each in " + rangeText(kAny), doc);
    }
    void vector(std::string_view key, Vec3& v, std::string_view doc) {
        row(key, "[x,y,z]", vectorText(v), "each in " + rangeText(kAny), doc);
    }
    // The only two-component vectors of the format lie in the XZ plane.
    void vector(std::string_view key, DVec2& v, std::string_view doc) {
        row(key, "[x,z]", vectorText(v), "each in " + rangeText(kAny), doc);
    }
    void direction(std::string_view key, Vec3& v, std::string_view doc) {
        row(key, "[x,y,z]", vectorText(v), "non-zero; each in " + rangeText(kAny), doc);
    }
    template <typename E>
    void enumeration(std::string_view key, E& v, const EnumTable<E>& table, std::string_view doc) {
        row(key, "string", std::string(enumName(table, v)), enumList(table), doc);
    }
    void string(std::string_view key, std::string& v, std::string_view doc) {
        row(key, "string", "\"" + v + "\"", "", doc);
    }
    void file(std::string_view key, std::string&, Need need, std::string_view doc) {
        row(key, "string (path)", need == Need::Required ? "required" : "-",
            "a readable file, relative to the scene file's folder", doc);
    }

    template <typename F>
    void object(std::string_view key, F&& visit, Table t = {}) {
        if (mode_ == ListMode::Tables && !t.name.empty()) {
            row(key, "object", "", "",
                "the `" + std::string(t.name) + "` table" + ownDefaults(t.name, visit));
            return;
        }
        nested(key, visit);
    }
    template <typename F>
    void objectIfGiven(std::string_view key, std::string_view doc, F&& visit, Table t = {}) {
        if (mode_ == ListMode::Tables && !t.name.empty()) {
            row(key, "object", "absent", "",
                std::string(doc) + "; the `" + std::string(t.name) + "` table" +
                    ownDefaults(t.name, visit));
            return;
        }
        row(key, "object", "absent", "", doc);
        nested(key, visit);
    }
    template <typename T, typename F>
    void optional(std::string_view key, std::optional<T>&, const T& initial, std::string_view doc,
                  F&& visit) {
        row(key, "object", "absent", "", doc);
        T value = initial;
        nested(key, [&](auto& o) { visit(o, value); });
    }
    template <typename F>
    void custom(const Spec& s, F&&) {
        row(s.key, s.type, s.defaultValue, s.range, s.doc);
    }
    template <typename F>
    void rule(F&&) {}

private:
    // Where an object's defaults differ from those its table lists (the sparkle map's sampler,
    // spec §9.3), the row pointing to the table names them: ", with the default `key` = value".
    template <typename F>
    static std::string ownDefaults(std::string_view table, F&& visit) {
        std::vector<SceneParam> own;
        ParamLister lister(ListMode::Full, "", own);
        visit(lister);
        std::string text;
        int n = 0;
        for (const SceneParam& t : tableRows(table, ListMode::Full)) {
            for (const SceneParam& o : own) {
                if (o.path == t.path && o.defaultValue != t.defaultValue) {
                    text += (n++ == 0 ? "" : ", ") + ("`" + o.path + "` = " + o.defaultValue);
                }
            }
        }
        return n == 0 ? "" : (n == 1 ? ", with the default " : ", with the defaults ") + text;
    }
    void row(std::string_view key, std::string type, std::string def, std::string range,
             std::string_view doc) {
        rows_.push_back({prefix_ + std::string(key), std::move(type), std::move(def),
                         std::move(range), std::string(doc)});
    }
    template <typename F>
    void nested(std::string_view key, F&& visit) {
        ParamLister child(mode_, prefix_ + std::string(key) + ".", rows_);
        visit(child);
    }

    ListMode mode_;
    std::string prefix_;
    std::vector<SceneParam>& rows_;
};

// Lists visit(lister, T{}) for a default-constructed T.
template <typename T, typename F>
std::vector<SceneParam> list(ListMode mode, const std::string& prefix, F&& visit) {
    std::vector<SceneParam> rows;
    ParamLister lister(mode, prefix, rows);
    T value{};
    visit(lister, value);
    return rows;
}

std::vector<SceneParam> tableRows(std::string_view name, ListMode mode) {
    if (name == "sampler") {
        return list<SamplerDesc>(mode, "", [](auto& v, SamplerDesc& s) { visitSampler(v, s); });
    }
    if (name == "heightField") {
        return list<HeightFieldDesc>(mode, "",
                                     [](auto& v, HeightFieldDesc& h) { visitHeightField(v, h); });
    }
    if (name == "render") {
        return list<RenderSettings>(mode, "",
                                    [](auto& v, RenderSettings& r) { visitRender(v, r); });
    }
    if (name == "camera") {
        return list<Camera>(mode, "", [](auto& v, Camera& c) { visitCamera(v, c); });
    }
    return {};
}

std::vector<SceneParam> listScene(ListMode mode) {
    return list<Scene>(mode, "", [](auto& v, Scene& s) { visitScene(v, s); });
}
std::vector<SceneParam> listDirectional(ListMode mode, const std::string& prefix) {
    return list<Light>(mode, prefix, [](auto& v, Light& l) { visitDirectionalLight(v, l); });
}
std::vector<SceneParam> listPoint(ListMode mode, const std::string& prefix) {
    return list<Light>(mode, prefix, [](auto& v, Light& l) { visitPointLight(v, l); });
}
std::vector<SceneParam> listMaterial(ListMode mode, const std::string& prefix) {
    return list<Material>(mode, prefix, [](auto& v, Material& m) { visitMaterial(v, m); });
}
std::vector<SceneParam> listMesh(ListMode mode, const std::string& prefix) {
    return list<MeshDesc>(mode, prefix, [](auto& v, MeshDesc& m) { visitMesh(v, m, nullptr); });
}

// The limits every scene obeys: where a range above says "1e+18", "65535", ... it is one of
// these. A table, one row per limit: its rows look alike by design.
std::vector<SceneParam> limits() {
    const auto limit = [](std::string name, std::string value, std::string doc) {
        return SceneParam{std::move(name), "", std::move(value), "", std::move(doc)};
    };
    return {
        limit("kMaxSceneFileBytes", std::to_string(kMaxSceneFileBytes),
              "largest scene file in bytes (16 MiB)"),
        limit("kMaxJsonDepth", std::to_string(kMaxJsonDepth),
              "deepest nesting of arrays and objects, the top-level object included"),
        limit("kMaxMagnitude", formatNumber(kMaxMagnitude),
              "largest magnitude of a number whose range is open-ended"),
        limit("kMinPositive", formatNumber(kMinPositive),
              "smallest value of a number that must be > 0"),
        limit("kMaxColor", formatNumber(kMaxColor), "largest component of a linear colour"),
        limit("kMaxImageSide", std::to_string(kMaxImageSide), "largest image width and height"),
        limit("kMaxSamplesPerPixel", std::to_string(kMaxSamplesPerPixel),
              "most samples per pixel (render.samplesPerPixel)"),
        limit("kMaxMapSize", std::to_string(kMaxMapSize), "largest side of a procedural map"),
        limit("kMaxHeightFieldRes", std::to_string(kMaxHeightFieldRes),
              "most height-field cells along one axis"),
        limit("kMaxHeightFieldVerts", formatNumber(kMaxHeightFieldVerts),
              "most height-field vertices, (resX+1)*(resZ+1)"),
        limit("kParallelSinTol", formatNumber(kParallelSinTol),
              "sine of the angle between camera up and view below which they count as parallel"),
        limit("kMaxMaterials", std::to_string(kMaxMaterials),
              "most materials (G-buffer material ids are 16-bit; 0xFFFF = none)"),
        limit("kMaxLobeExponent", formatNumber(kMaxLobeExponent<double>),
              "largest lobe exponent (the shaders clamp every exponent to it)"),
        limit("kMaxSuggestLength", std::to_string(kMaxSuggestLength),
              "longest word that gets a \"did you mean\" suggestion"),
    };
}

std::string cell(const std::string& s) {
    std::string out;
    for (const char c : s) {
        if (c == '|') {
            out += '\\';
        }
        out += c;
    }
    return out;
}

std::string markdown(const std::vector<SceneParam>& rows) {
    std::string md = "| Key | Type | Default | Range | Description |\n|---|---|---|---|---|\n";
    for (const SceneParam& p : rows) {
        md += "| `" + cell(p.path) + "` | " + cell(p.type) + " | " + cell(p.defaultValue) + " | " +
              cell(p.range) + " | " + cell(p.doc) + " |\n";
    }
    return md;
}

std::string limitsMarkdown() {
    std::string md = "| Limit | Value | Meaning |\n|---|---|---|\n";
    for (const SceneParam& p : limits()) {
        md += "| `" + cell(p.path) + "` | " + cell(p.defaultValue) + " | " + cell(p.doc) + " |\n";
    }
    return md;
}

} // namespace
} // namespace detail

std::vector<SceneParamGroup> sceneParams() {
    using namespace detail;
    const ListMode f = ListMode::Full;
    return {
        {"scene", listScene(f)},
        {"directional light (lights[i] with type \"directional\")",
         listDirectional(f, "lights[i].")},
        {"point light (lights[i] with type \"point\")", listPoint(f, "lights[i].")},
        {"material", listMaterial(f, "materials.<name>.")},
        {"mesh", listMesh(f, "meshes[i].")},
        {"limits", limits()},
    };
}

std::vector<SceneParamTable> sceneParamTables() {
    using namespace detail;
    const ListMode t = ListMode::Tables;
    return {
        {"top", markdown(listScene(t))},
        {"render", markdown(tableRows("render", t))},
        {"camera", markdown(tableRows("camera", t))},
        {"light-directional", markdown(listDirectional(t, ""))},
        {"light-point", markdown(listPoint(t, ""))},
        {"material", markdown(listMaterial(t, ""))},
        {"sampler", markdown(tableRows("sampler", t))},
        {"mesh", markdown(listMesh(t, ""))},
        {"heightField", markdown(tableRows("heightField", t))},
        {"limits", limitsMarkdown()},
    };
}

} // namespace sandref
