// Scene file loader: JSON with comments -> Scene (docs/scene-format.md). The bytes are read
// once, by detail::readJson (json_reader.h), which also records where every value starts; the
// --set overrides (overrides.h) edit that document; then the parameter table (schema.h) is
// walked with an ObjectReader (object_reader.h), which validates every value, reports errors
// as "<file>:<line>: <json path>: <what>" (context.h) and writes the resolved JSON. This file
// holds the driver and the keys the table leaves to custom code: the format and version, the
// output list, and the arrays and maps of lights, materials and meshes.
#include "sandref/scene/scene_loader.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>

#include "context.h"
#include "json_reader.h"
#include "object_reader.h"
#include "overrides.h"
#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "schema.h"
#include "sha256.h"
#include "suggest.h"
#include "value_readers.h"

namespace sandref {

namespace detail {

void readFormat(ObjectReader& o) {
    const Json& format = o.require("format");
    if (!format.is_string() || format.get<std::string>() != "sandref-scene") {
        o.fail("format", "must be \"sandref-scene\"");
    }
    o.out("format") = "sandref-scene";
}

void readVersion(ObjectReader& o, Scene& s) {
    s.version = readInteger(o.ctx(), o.require("version"), o.at("version"), 0,
                            std::numeric_limits<int>::max());
    if (s.version != 1) {
        o.fail("version", "unsupported version " + std::to_string(s.version) +
                              " (this build reads version 1)");
    }
    o.out("version") = s.version;
}

void readOutputs(ObjectReader& o, RenderSettings& r) {
    if (const Json* outs = o.find("outputs")) {
        const std::string path = o.at("outputs");
        if (!outs->is_array()) {
            o.fail("outputs",
                   std::string("expected an array of output names, got ") + typeName(*outs));
        }
        r.outputs.fill(false);
        for (std::size_t i = 0; i < outs->size(); ++i) {
            const Output e = readEnum(o.ctx(), (*outs)[i], joinIndex(path, i), kOutputs);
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
}

void readDebugViews(ObjectReader& o, RenderSettings& r) {
    const Json* views = o.find("debugViews");
    if (views == nullptr) {
        return; // nor in the resolved scene (the EXR's sandref:settings): as before views existed
    }
    const std::string path = o.at("debugViews");
    if (!views->is_array()) {
        o.fail("debugViews",
               std::string("expected an array of debug view names, got ") + typeName(*views));
    }
    r.debugViews.clear();
    Json out = Json::array();
    for (std::size_t i = 0; i < views->size(); ++i) {
        const Json& j = (*views)[i];
        const std::string at = joinIndex(path, i);
        if (!j.is_string()) {
            o.ctx().fail(at, std::string("expected a debug view name, got ") + typeName(j));
        }
        const std::string name = j.get<std::string>();
        const std::optional<DebugView> v = parseDebugView(name);
        if (!v) {
            o.ctx().fail(at,
                         "unknown debug view '" + name + "' (valid: " + debugViewNameList() + ")");
        }
        if (std::find(r.debugViews.begin(), r.debugViews.end(), *v) != r.debugViews.end()) {
            o.ctx().fail(at, "'" + debugViewName(*v) + "' listed twice");
        }
        r.debugViews.push_back(*v);
        out.push_back(debugViewName(*v));
    }
    if (!out.empty()) { // [] is the default: the resolved scene is as without the key
        o.out("debugViews") = std::move(out);
    }
}

namespace {

// One light: `type` is read first, because it decides which keys the object may have.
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
        ObjectReader::read(ctx, j, path, out, [&](auto& v) { visitDirectionalLight(v, l); });
    } else {
        ObjectReader::read(ctx, j, path, out, [&](auto& v) { visitPointLight(v, l); });
    }
}

} // namespace

void readLights(ObjectReader& o, Scene& s) {
    const Context& ctx = o.ctx();
    Json& lightsOut = o.out("lights");
    lightsOut = Json::array();
    if (const Json* lights = o.find("lights")) {
        if (!lights->is_array()) {
            o.fail("lights", std::string("expected an array, got ") + typeName(*lights));
        }
        for (std::size_t i = 0; i < lights->size(); ++i) {
            Light l;
            lightsOut.push_back(Json::object());
            readLight(ctx, (*lights)[i], joinIndex(o.at("lights"), i), lightsOut.back(), l);
            s.lights.push_back(l);
        }
    } else {
        // No "lights" key: the spec's default sun (an empty array means no lights at all).
        Light l;
        lightsOut.push_back(Json::object());
        readLight(ctx, Json{{"type", "directional"}}, joinIndex(o.at("lights"), 0),
                  lightsOut.back(), l);
        s.lights.push_back(l);
    }
}

// render.sampling (read before the materials): every map's sampler at once, through
// effectiveSampler (scene.h); the resolved JSON shows the samplers the frame uses.
void applySampling(Sampling sampling, Material& m, Json& out) {
    if (sampling == Sampling::PerMap) {
        return;
    }
    const auto set = [sampling](SamplerDesc& sd, MapRole role, Json& j) {
        sd = effectiveSampler(sampling, role, sd);
        j["filter"] = std::string(enumName(kFilters, sd.filter));
        j["maxAniso"] = sd.maxAniso;
        j["lodBias"] = floatJson(sd.lodBias);
    };
    set(m.glitter.sampler, MapRole::Glitter, out["glitter"]["sampler"]);
    set(m.sparkleMap.sampler, MapRole::Sparkle, out["sparkleMap"]["sampler"]);
    set(m.detail.sampler, MapRole::Detail, out["detail"]["sampler"]);
    if (m.albedoTexture) {
        set(m.albedoTexture->sampler, MapRole::Albedo, out["albedoTexture"]["sampler"]);
    }
}

void readMaterials(ObjectReader& o, Scene& s) {
    const Context& ctx = o.ctx();
    Json& matsOut = o.out("materials");
    matsOut = Json::object();
    const Json* mats = o.find("materials");
    if (mats == nullptr) {
        return;
    }
    if (!mats->is_object()) {
        o.fail("materials",
               std::string("expected an object keyed by material name, got ") + typeName(*mats));
    }
    std::size_t count = 0;
    for (const auto& item : mats->items()) {
        count += isCommentKey(item.key()) ? 0 : 1;
    }
    if (count > kMaxMaterials) {
        o.fail("materials", "too many materials (" + std::to_string(count) + " > " +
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
        const std::string path = joinKey(o.at("materials"), name);
        if (name.empty() || name.find_first_of(".[]") != std::string::npos) {
            ctx.fail(path, "material names must be non-empty and contain no '.', '[' or ']'");
        }
        Material m;
        m.name = name;
        matsMembers.emplace_back(name, Json());
        ObjectReader::read(ctx, item.value(), path, matsMembers.back().second,
                           [&](auto& v) { visitMaterial(v, m); });
        applySampling(s.render.sampling, m, matsMembers.back().second);
        s.materials.push_back(std::move(m));
    }
}

void readMaterialName(ObjectReader& o, const MaterialIndex& materials, MeshDesc& m) {
    const Json& mat = o.require("material");
    if (!mat.is_string()) {
        o.fail("material", std::string("expected a material name, got ") + typeName(mat));
    }
    const std::string name = mat.get<std::string>();
    const auto it = materials.byName.find(name);
    if (it == materials.byName.end()) {
        o.fail("material", "unknown material '" + name + "'" + suggestion(name, materials.names));
    }
    m.material = it->second;
    o.out("material") = name;
}

void readMeshes(ObjectReader& o, Scene& s) {
    MaterialIndex index;
    for (std::size_t i = 0; i < s.materials.size(); ++i) {
        index.byName.emplace(s.materials[i].name, static_cast<int>(i));
        index.names.push_back(s.materials[i].name);
    }
    const Json& meshes = o.require("meshes");
    if (!meshes.is_array()) {
        o.fail("meshes", std::string("expected an array, got ") + typeName(meshes));
    }
    Json& meshesOut = o.out("meshes");
    meshesOut = Json::array();
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        MeshDesc m;
        meshesOut.push_back(Json::object());
        ObjectReader::read(o.ctx(), meshes[i], joinIndex(o.at("meshes"), i), meshesOut.back(),
                           [&](auto& v) { visitMesh(v, m, &index); });
        s.meshes.push_back(std::move(m));
    }
}

namespace {

std::string tooLarge(const std::string& file, std::size_t maxBytes) {
    return formatInputError(
        file, 0, "", "scene file too large (more than " + std::to_string(maxBytes) + " bytes)");
}

} // namespace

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
    ctx.baseDir = std::filesystem::path(fileName).parent_path();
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
    ObjectReader::read(ctx, root, "", out, [&](auto& v) { visitScene(v, scene); });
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

std::string sha256Of(std::string_view bytes) {
    return detail::sha256Hex(bytes);
}

std::string renderKey(const Scene& scene) {
    return sha256Of(std::string(SANDREF_VERSION) + "\n" + scene.resolvedJson);
}

} // namespace sandref
