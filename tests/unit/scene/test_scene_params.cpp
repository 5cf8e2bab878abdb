// The parameter table as a list (sandref/scene/params.h): docs/scene-format.md's tables are the
// generated ones, and every listed default is the value the loader uses.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "sandref/scene/params.h"
#include "sandref/scene/scene_loader.h"
#include "support/errors.h"
#include "support/scenes.h"

using namespace sandref;

using sandref::test::errorOf;

namespace {

// name -> what lies between <!-- params:begin name --> and <!-- params:end -->, in file order;
// a name given twice or a block without its end is a failed check.
std::vector<std::pair<std::string, std::string>> docTables(const std::string& text) {
    std::vector<std::pair<std::string, std::string>> tables;
    const std::string begin = "<!-- params:begin ", end = "<!-- params:end -->";
    std::size_t at = text.find(begin);
    while (at != std::string::npos) {
        const std::size_t nameEnd = text.find(" -->\n", at);
        REQUIRE(nameEnd != std::string::npos);
        const std::string name = text.substr(at + begin.size(), nameEnd - at - begin.size());
        const std::size_t body = nameEnd + 5;
        const std::size_t stop = text.find(end, body);
        REQUIRE(stop != std::string::npos);
        tables.emplace_back(name, text.substr(body, stop - body));
        at = text.find(begin, stop);
    }
    return tables;
}

const SceneParam* findParam(const std::vector<SceneParamGroup>& groups, const std::string& title,
                            const std::string& path) {
    for (const SceneParamGroup& g : groups) {
        if (g.title.rfind(title, 0) != 0) {
            continue;
        }
        for (const SceneParam& p : g.params) {
            if (p.path == path) {
                return &p;
            }
        }
    }
    return nullptr;
}

} // namespace

TEST_CASE("docs/scene-format.md: the parameter tables are the generated ones", "[scene][docs]") {
    std::ifstream f(std::string(SANDREF_SOURCE_DIR) + "/docs/scene-format.md", std::ios::binary);
    REQUIRE(f);
    std::stringstream ss;
    ss << f.rdbuf();
    const auto tables = docTables(ss.str());
    const std::map<std::string, std::string> inDoc(tables.begin(), tables.end());
    CHECK(inDoc.size() == tables.size()); // no table twice
    // The same tables; run tools/update-scene-docs after changing the parameter table.
    const std::vector<SceneParamTable> generated = sceneParamTables();
    CHECK(inDoc.size() == generated.size());
    for (const SceneParamTable& t : generated) {
        INFO("table '" << t.name << "' (run tools/update-scene-docs)");
        const auto it = inDoc.find(t.name);
        REQUIRE(it != inDoc.end());
        CHECK(it->second == t.markdown);
    }
}

TEST_CASE("sceneParams: ranges and defaults come from the table, per context", "[scene]") {
    const std::vector<SceneParamGroup> groups = sceneParams();
    REQUIRE(groups.size() == 6);
    const auto check = [&](const std::string& group, const std::string& path,
                           const std::string& type, const std::string& def,
                           const std::string& range) {
        INFO(path);
        const SceneParam* p = findParam(groups, group, path);
        REQUIRE(p != nullptr);
        CHECK(p->type == type);
        CHECK(p->defaultValue == def);
        CHECK(p->range == range);
        CHECK_FALSE(p->doc.empty());
    };
    // The three lobes share their keys, not their ranges or defaults.
    check("material", "materials.<name>.glint.exponent", "number", "512", "[0, 16384]");
    check("material", "materials.<name>.ocean.exponent", "number", "32", "[0, 1024]");
    check("material", "materials.<name>.sparkle.enabled", "bool", "false", "");
    // Detail maps: wavy and small differ in defaults; map files are linear, the albedo sRGB.
    check("material", "materials.<name>.detail.wavy.tile", "number", "8", "(0, 1e+18]");
    check("material", "materials.<name>.detail.small.seed", "seed", "0x5111",
          "[0, 4294967295] or hex \"0x...\"");
    check("material", "materials.<name>.glitter.file.colorSpace", "string", "linear",
          "srgb, linear");
    check("material", "materials.<name>.albedoTexture.colorSpace", "string", "srgb",
          "srgb, linear");
    check("material", "materials.<name>.glitter.sampler.filter", "string", "trilinear",
          "nearest, bilinear, trilinear, nearestLod0");
    check("material", "materials.<name>.albedoLinear", "[r,g,b] linear", "[0.86, 0.64, 0.42]",
          "each in [0, 1]");
    // The light types differ in their intensity range.
    check("directional", "lights[i].intensity", "number", "1", "[0, 100]");
    check("point", "lights[i].intensity", "number", "1", "[0, 1000000]");
    check("scene", "render.width", "integer", "1280", "[1, 16384]");
    check("scene", "render.samplesPerPixel", "integer", "1", "power of two in [1, 1024]");
    check("scene", "render.pixelFilter.type", "string", "box", "box, gaussian");
    check("scene", "render.pixelFilter.radius", "number", "1", "[0.5, 4]");
    check("scene", "camera.fovYDeg", "number", "45", "(0, 180)");
    check("scene", "ambient", "[r,g,b] linear", "[0, 0, 0]", "each in [0, 1000000]");
    check("mesh", "meshes[i].heightField.resX", "integer", "256", "[1, 4096]");
    check("mesh", "meshes[i].heightField.wind", "[x,z]", "[1, 0.3]", "each in [-1e+18, 1e+18]");
    // Every key of a material, nested ones included, and every limit.
    CHECK(groups[3].title == "material");
    CHECK(groups[3].params.size() == 96);
    CHECK(groups[5].title == "limits");
    CHECK(groups[5].params.size() == 14);
}

TEST_CASE("sceneParams: every listed default is what the loader uses", "[scene]") {
    // A scene with one key of each kind at its default; setting a key to its listed default
    // must leave the resolved scene as it is, so each listed path exists and each listed
    // default is the loader's.
    const std::string directional =
        sandref::test::minimalScene(R"("lights": [{"type": "directional"}],)");
    const std::string point = sandref::test::minimalScene(R"("lights": [{"type": "point"}],)");
    const auto resolved = [](const std::string& text, const std::vector<Override>& ov) {
        return parseScene(text, "mem.json", ov).resolvedJson;
    };
    int checked = 0;
    for (const SceneParamGroup& g : sceneParams()) {
        if (g.title == "limits") {
            continue;
        }
        const std::string& text = g.title.rfind("point", 0) == 0 ? point : directional;
        const std::string base = resolved(text, {});
        std::vector<std::string> absentObjects;
        for (const SceneParam& p : g.params) {
            const std::string& d = p.defaultValue;
            // The keys of an object that is absent by default need the object given (the
            // scenes give a height field, nothing else).
            if (d == "absent" && p.path != "meshes[i].heightField") {
                absentObjects.push_back(p.path + ".");
            }
            bool inAbsent = false;
            for (const std::string& a : absentObjects) {
                inAbsent = inAbsent || p.path.rfind(a, 0) == 0;
            }
            // Keys whose default is not a value: required, none, or a description. A given
            // light direction is normalised, and the default (the float nearest to 25 degrees)
            // is not exactly of unit length, so giving it rounds to a neighbouring float.
            if (inAbsent || p.type == "object" || d == "required" || d == "-" || d == "absent" ||
                p.path == "render.outputs" || p.path == "lights" || p.path == "materials" ||
                p.path == "lights[i].direction") {
                continue;
            }
            std::string path = p.path;
            for (const auto& [from, to] : {std::pair<std::string, std::string>{"<name>", "sand"},
                                           {"lights[i]", "lights[0]"},
                                           {"meshes[i]", "meshes[0]"}}) {
                const std::size_t at = path.find(from);
                if (at != std::string::npos) {
                    path.replace(at, from.size(), to);
                }
            }
            INFO(path << " = " << d);
            CHECK(errorOf([&] { (void)resolved(text, {{path, d}}); }) == "");
            CHECK(resolved(text, {{path, d}}) == base);
            ++checked;
        }
    }
    CHECK(checked == 129);
}
