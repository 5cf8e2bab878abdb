// Hostile scene input: every bad input is one InputError line, never a crash, an exception
// text from a library, or a run of minutes (docs/scene-format.md, section 2).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <unistd.h>

#include "sandref/core/error.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/texture/procedural.h"
#include "support/errors.h"
#include "support/scenes.h"

using namespace sandref;
namespace fs = std::filesystem;

using sandref::test::errorOf;

namespace {

using sandref::test::minimalScene;

std::string nestedArrays(std::size_t levels) {
    return std::string(levels, '[') + std::string(levels, ']');
}

// A fresh folder under the system temp folder, removed with everything in it.
class TempDir {
public:
    TempDir() {
        static int counter = 0;
        const std::string name =
            "sandref_scene_test_" + std::to_string(::getpid()) + "_" + std::to_string(++counter);
        path_ = fs::temp_directory_path() / name;
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    [[nodiscard]] const fs::path& path() const { return path_; }
    [[nodiscard]] std::string file(const std::string& name) const {
        return (path_ / name).string();
    }
    void write(const std::string& name, const std::string& text) const {
        std::ofstream(path_ / name, std::ios::binary) << text;
    }

private:
    fs::path path_;
};

} // namespace

TEST_CASE("parseScene: nesting is limited to 64 levels, comment keys included", "[scene]") {
    // The top-level object is level 1: 63 arrays inside a comment key make 64 levels.
    CHECK(errorOf([] {
              (void)parseScene(minimalScene(R"("comment": )" + nestedArrays(63) + ","), "mem.json");
          }) == "");
    CHECK(errorOf([] {
              (void)parseScene(minimalScene(R"("_x": )" + nestedArrays(63) + ","), "mem.json");
          }) == "");
    // One deeper: reported at the bracket that opens level 65, before anything is read.
    const std::string deep = minimalScene(R"("comment": )" + nestedArrays(64) + ",");
    const std::size_t col = deep.find('[') + 64; // 1-based column of the 64th '['
    CHECK(errorOf([&] { (void)parseScene(deep, "mem.json"); }) ==
          "mem.json:1:" + std::to_string(col) + ": nesting deeper than 64 levels");
    // Objects count the same way, on any line.
    std::string objects = "{\n\"format\": \"sandref-scene\",\n\"_deep\":\n";
    for (int i = 0; i < 64; ++i) {
        objects += "{\"a\":";
    }
    objects += "0" + std::string(64, '}') + "}";
    CHECK(errorOf([&] { (void)parseScene(objects, "mem.json"); }) ==
          "mem.json:4:" + std::to_string(5 * 63 + 1) + ": nesting deeper than 64 levels");
    // 100 000 levels (which used to overflow the stack): the same message, at once.
    const std::string hostile = minimalScene(R"("comment": )" + nestedArrays(100000) + ",");
    CHECK(errorOf([&] { (void)parseScene(hostile, "mem.json"); }) ==
          "mem.json:1:" + std::to_string(col) + ": nesting deeper than 64 levels");
    // An unterminated one too (the reader stops at level 65, not at the end of the text).
    CHECK(errorOf([] { (void)parseScene("{\"a\":" + std::string(100000, '['), "mem.json"); }) ==
          "mem.json:1:69: nesting deeper than 64 levels");
}

TEST_CASE("loadScene: --set values obey the same nesting limit as the file", "[scene]") {
    const std::string text = minimalScene();
    const auto err = [&](const std::string& path, const std::string& value) {
        return errorOf([&] { (void)parseScene(text, "mem.json", {{path, value}}); });
    };
    // "comment" sits at level 2, so its value may nest 63 levels more.
    CHECK(err("comment", nestedArrays(63)) == "");
    CHECK(err("comment", nestedArrays(64)) == "--set comment: nesting deeper than 64 levels");
    CHECK(err("camera._note", nestedArrays(62)) == "");
    CHECK(err("camera._note", nestedArrays(63)) ==
          "--set camera._note: nesting deeper than 64 levels");
    CHECK(err("comment", nestedArrays(100000)) == "--set comment: nesting deeper than 64 levels");
    // A value that is JSON but bad is an error, not a bare word.
    CHECK(err("camera", R"({"near": 1, "near": 2})") == "--set camera: camera.near: duplicate key");
    CHECK(err("camera.near", "1e999") == "--set camera.near: number out of range: 1e999");
    CHECK(err("camera.eye", "[0, -1e999, 0]") == "--set camera.eye: number out of range: -1e999");
}

TEST_CASE("loadScene: a scene file is at most 16 MiB", "[scene]") {
    TempDir dir;
    const std::string scene = minimalScene();
    // The limit as a parameter: a file of exactly the limit is read, one byte more is not.
    dir.write("fits.json", scene);
    CHECK(detail::readSceneFile(dir.file("fits.json"), scene.size()) == scene);
    CHECK(errorOf([&] { (void)detail::readSceneFile(dir.file("fits.json"), scene.size() - 1); }) ==
          dir.file("fits.json") + ": scene file too large (more than " +
              std::to_string(scene.size() - 1) + " bytes)");
    CHECK(errorOf([&] { (void)detail::parseScene(scene + " ", "mem.json", {}, scene.size()); }) ==
          "mem.json: scene file too large (more than " + std::to_string(scene.size()) + " bytes)");
    CHECK(errorOf([&] { (void)detail::parseScene(scene, "mem.json", {}, scene.size()); }) == "");

    // The real limit through loadScene: a valid scene padded with spaces to 16 MiB + 1 byte.
    {
        std::ofstream big(dir.file("big.json"), std::ios::binary);
        big << scene << std::string(kMaxSceneFileBytes + 1 - scene.size(), ' ');
    }
    REQUIRE(fs::file_size(dir.file("big.json")) == kMaxSceneFileBytes + 1);
    CHECK(errorOf([&] { (void)loadScene(dir.file("big.json")); }) ==
          dir.file("big.json") + ": scene file too large (more than 16777216 bytes)");
    fs::resize_file(dir.file("big.json"), kMaxSceneFileBytes);
    CHECK(errorOf([&] { (void)loadScene(dir.file("big.json")); }) == "");

    // Endless input stops at the limit instead of reading gigabytes.
    if (fs::exists("/dev/zero")) {
        CHECK(errorOf([] { (void)loadScene("/dev/zero"); }) ==
              "/dev/zero: scene file too large (more than 16777216 bytes)");
    }
}

TEST_CASE("parseScene: a UTF-8 byte-order mark is skipped once", "[scene]") {
    const std::string bom = "\xEF\xBB\xBF";
    // Lines still count from the file's first line, and duplicate keys are still found.
    const std::string dup = bom + "{\n\"format\": \"sandref-scene\",\n\"version\": 1,\n"
                                  "\"format\": \"x\"\n}";
    CHECK(errorOf([&] { (void)parseScene(dup, "mem.json"); }) ==
          "mem.json:4: format: duplicate key");
    const std::string version = bom + "{\n\"format\": \"sandref-scene\",\n\n\"version\": 2, "
                                      "\"meshes\": []}";
    CHECK(errorOf([&] { (void)parseScene(version, "mem.json"); }) ==
          "mem.json:4: version: unsupported version 2 (this build reads version 1)");
    CHECK(errorOf([&] { (void)parseScene(bom + "{\n  \"a\" 1 }", "mem.json"); }) ==
          "mem.json:2:7: syntax error while parsing object separator - unexpected number "
          "literal; expected ':'");
    CHECK(errorOf([&] { (void)parseScene(bom + " \n", "mem.json"); }) ==
          "mem.json: empty scene file");
    // The digest is of the file's bytes, mark included; the scene is the same.
    const Scene with = parseScene(bom + minimalScene(), "mem.json");
    const Scene without = parseScene(minimalScene(), "mem.json");
    CHECK(with.sha256 != without.sha256);
    CHECK(with.resolvedJson == without.resolvedJson);
}

TEST_CASE("parseScene: a number out of range is reported where it is, whatever follows",
          "[scene]") {
    const auto err = [](const std::string& text) {
        return errorOf([&] { (void)parseScene(text, "mem.json"); });
    };
    CHECK(err(R"({ "format": "sandref-scene", "ambient": [0, 1e999 "unterminated)") ==
          "mem.json:1: ambient[1]: number out of range: 1e999");
    CHECK(err("{\n\"camera\": {\"near\":\n-1e999}}}}} garbage \"\\u") ==
          "mem.json:3: camera.near: number out of range: -1e999");
    CHECK(err("{\"a\": [[0, [1, 2E+400\n") ==
          "mem.json:1: a[0][1][1]: number out of range: 2E+400");
    CHECK(err("1e999 xx") == "mem.json:1: top level: number out of range: 1e999");
    // A number too long for a 64-bit integer is still a finite double, then validated.
    CHECK(err(minimalScene(R"("ambient": [123456789012345678901234567890, 0, 0],)")) ==
          "mem.json:1: ambient[0]: must be <= 1000000 (got 1.2345678901234568e+29)");
}

TEST_CASE("loadScene: unreadable paths name the key and the reason", "[scene]") {
    // Not tested here: EACCES from a folder that cannot be searched, because the tests run as
    // root, which may search any folder. That error takes the same path (its reason is
    // "Permission denied").
    TempDir dir;
    fs::create_symlink("loop_b", dir.path() / "loop_a");
    fs::create_symlink("loop_a", dir.path() / "loop_b");
    const std::string longName(300, 'n'); // over NAME_MAX (255)
    fs::create_directory(dir.path() / "folder.obj");
    const auto meshScene = [](const std::string& obj) {
        return "{\n\"format\": \"sandref-scene\", \"version\": 1,\n\"materials\": {\"sand\": {}},\n"
               "\"meshes\": [ { \"material\": \"sand\",\n\"obj\": \"" +
               obj + "\" } ]\n}";
    };
    const auto textureScene = [](const std::string& png) {
        return "{\n\"format\": \"sandref-scene\", \"version\": 1,\n\"materials\": {\"stone\": {\n"
               "\"albedoTexture\": {\"path\": \"" +
               png + "\"} } },\n\"meshes\": []\n}";
    };
    const auto err = [&](const std::string& name, const std::string& text) {
        dir.write(name, text);
        return errorOf([&] { (void)loadScene(dir.file(name)); });
    };
    const std::string at = dir.file("s.json");
    CHECK(err("s.json", meshScene("loop_a")) ==
          at + ":5: meshes[0].obj: cannot read 'loop_a': Too many levels of symbolic links");
    CHECK(err("s.json", meshScene(longName + ".obj")) ==
          at + ":5: meshes[0].obj: cannot read '" + longName + ".obj': File name too long");
    CHECK(err("s.json", meshScene("folder.obj")) ==
          at + ":5: meshes[0].obj: cannot read 'folder.obj': is a directory");
    CHECK(err("s.json", meshScene("loop_a/x.obj")) ==
          at + ":5: meshes[0].obj: cannot read 'loop_a/x.obj': Too many levels of symbolic links");
    CHECK(err("s.json", textureScene("loop_b")) ==
          at + ":4: materials.stone.albedoTexture.path: cannot read 'loop_b': Too many levels of "
               "symbolic links");
    CHECK(err("s.json", textureScene(longName)) ==
          at + ":4: materials.stone.albedoTexture.path: cannot read '" + longName +
              "': File name too long");
    CHECK(err("s.json", textureScene(".")) ==
          at + ":4: materials.stone.albedoTexture.path: cannot read '.': is a directory");
    if (fs::exists("/dev/null")) {
        CHECK(err("s.json", textureScene("/dev/null")) ==
              at + ":4: materials.stone.albedoTexture.path: cannot read '/dev/null': not a "
                   "regular file");
    }

    // The scene file itself.
    CHECK(errorOf([&] { (void)loadScene(dir.path().string()); }) ==
          dir.path().string() + ": cannot read scene file: is a directory");
    CHECK(errorOf([&] { (void)loadScene(dir.file("loop_a")); }) ==
          dir.file("loop_a") + ": cannot read scene file: Too many levels of symbolic links");
    CHECK(errorOf([&] { (void)loadScene(dir.file(longName)); }) ==
          dir.file(longName) + ": cannot read scene file: File name too long");
    CHECK(errorOf([&] { (void)loadScene(dir.file("s.json/x")); }) ==
          dir.file("s.json/x") + ": cannot read scene file: Not a directory");
    CHECK(errorOf([] { (void)loadScene(""); }) ==
          "cannot read scene file: No such file or directory");
}

TEST_CASE("parseScene: colours and float fields stay within what float can carry", "[scene]") {
    const auto err = [](const std::string& extra) {
        return errorOf([&] { (void)parseScene(minimalScene(extra), "mem.json"); });
    };
    // Colours: at most 1e6 (1e39 is a finite double but infinite as a float).
    CHECK(err(R"("ambient": [1e39, 0, 0],)") ==
          "mem.json:1: ambient[0]: must be <= 1000000 (got 1e+39)");
    CHECK(err(R"("render": {"background": [0, 0, 1e39]},)") ==
          "mem.json:1: render.background[2]: must be <= 1000000 (got 1e+39)");
    CHECK(err(R"("lights": [{"type": "directional", "color": [1e39, 1, 1]}],)") ==
          "mem.json:1: lights[0].color[0]: must be <= 1000000 (got 1e+39)");
    CHECK(err(R"("render": {"compose": {"filter": [1, 1000001, 1]}},)") ==
          "mem.json:1: render.compose.filter[1]: must be <= 1000000 (got 1000001)");
    CHECK(err(R"("ambient": [-1, 0, 0],)") == "mem.json:1: ambient[0]: must be >= 0 (got -1)");
    // Other numbers that are open-ended in the table: within +-1e18, and >= 1e-18 when > 0.
    CHECK(err(R"("render": {"compose": {"bloom": {"threshold": 1e39}}},)") ==
          "mem.json:1: render.compose.bloom.threshold: must be <= 1e+18 (got 1e+39)");
    CHECK(err(R"("lights": [{"type": "point", "range": 3e38}],)") ==
          "mem.json:1: lights[0].range: must be <= 1e+18 (got 3e+38)");
    CHECK(err(R"("lights": [{"type": "point", "position": [0, -1e19, 0]}],)") ==
          "mem.json:1: lights[0].position[1]: must be >= -1e+18 (got -1e+19)");
    CHECK(err(R"("camera": {"near": 1e-300},)") ==
          "mem.json:1: camera.near: must be >= 1e-18 (got 1e-300)");
    CHECK(err(R"("camera": {"far": 1e300},)") ==
          "mem.json:1: camera.far: must be <= 1e+18 (got 1e+300)");
    CHECK(err(R"("lights": [{"type": "directional", "direction": [1e200, 1, 0]}],)") ==
          "mem.json:1: lights[0].direction[0]: must be <= 1e+18 (got 1e+200)");
    // The bounds themselves are accepted and stay finite in float.
    const Scene s = parseScene(
        minimalScene(R"("ambient": [1e6, 1e6, 1e6], "lights": [{"type": "point", "range": 1e18,)"
                     R"( "position": [1e18, -1e18, 0], "color": [1e6, 0, 0]}],)"),
        "mem.json");
    CHECK(std::isfinite(s.ambient.x));
    CHECK(std::isfinite(s.lights[0].range));
    CHECK(std::isfinite(s.lights[0].position.y));
    CHECK(std::isfinite(s.lights[0].color.x * s.lights[0].color.x));
}

TEST_CASE("loadScene: --set with a 100 KB path is answered at once", "[scene]") {
    const std::string text = minimalScene();
    const auto err = [&](const std::string& path, const std::string& value) {
        return errorOf([&] { (void)parseScene(text, "mem.json", {{path, value}}); });
    };
    // One 100 KB key: no suggestion is searched for a word that long, and the message names
    // the path by its first 200 bytes.
    const std::string key(100000, 'a');
    CHECK(err(key, "1") == "--set: " + key.substr(0, 200) + "\u2026: unknown key");
    CHECK(err("camera." + key, "1") ==
          "--set: camera." + key.substr(0, 193) + "\u2026: unknown key");
    // 50 000 steps: refused before any object is created.
    std::string dotted = "a";
    while (dotted.size() < 100000) {
        dotted += ".a";
    }
    CHECK(err(dotted, "1") == "--set: " + dotted + ": path deeper than 64 levels");
    std::string indexed;
    while (indexed.size() < 100000) {
        indexed += "[0]";
    }
    CHECK(err("meshes" + indexed, "1") ==
          "--set: meshes" + indexed + ": path deeper than 64 levels");
    // 64 steps is the deepest path; the override is then checked as usual.
    std::string deepest = "comment";
    for (int i = 1; i < 64; ++i) {
        deepest += ".a";
    }
    CHECK(err(deepest, "1") == "");
    CHECK(err(deepest + ".a", "1") == "--set: " + deepest + ".a: path deeper than 64 levels");
    // A 100 KB value of an enumeration: named, without a suggestion search.
    CHECK(err("render.derivatives", key) ==
          "--set render.derivatives: unknown value '" + key + "' (expected one of coarse, fine)");
}

TEST_CASE("loadScene: --set unknown-key messages repeat at most 200 bytes of a path", "[scene]") {
    const std::string text = minimalScene();
    const auto err = [&](const std::string& path, const std::string& value) {
        return errorOf([&] { (void)parseScene(text, "mem.json", {{path, value}}); });
    };
    // 200 bytes are repeated whole; one more and the path is cut there.
    const std::string fits(200, 'b');
    CHECK(err(fits, "1") == "--set: " + fits + ": unknown key");
    CHECK(err(fits + "c", "1") == "--set: " + fits + "\u2026: unknown key");
    // A missing object on the way: both the path and the unknown key are cut.
    const std::string longKey(300, 'k');
    CHECK(err(longKey + ".x", "1") == "--set: " + longKey.substr(0, 200) + "\u2026: unknown key '" +
                                          longKey.substr(0, 200) + "\u2026'");
    // Short paths as before, with the suggestion.
    CHECK(err("cmaera.fovYDeg", "50") ==
          "--set: cmaera.fovYDeg: unknown key 'cmaera' (did you mean 'camera'?)");
    // A cut never splits a UTF-8 sequence: "\u00e9" is the 200th and 201st bytes, so the cut
    // comes before it.
    const std::string accented = std::string(199, 'a') + "\u00e9" + std::string(100, 'z');
    CHECK(err(accented, "1") == "--set: " + std::string(199, 'a') + "\u2026: unknown key");
}

TEST_CASE("parseScene: material ids fit the G-buffer's 16 bits", "[scene]") {
    std::string mats;
    for (int i = 0; i < 65536; ++i) {
        mats += (i == 0 ? "" : ",") + ("\"m" + std::to_string(i) + "\": {}");
    }
    const std::string text = "{ \"format\": \"sandref-scene\", \"version\": 1,\n\"materials\": {" +
                             mats + R"(, "comment": "comment keys do not count"}, "meshes": [] })";
    CHECK(errorOf([&] { (void)parseScene(text, "mem.json"); }) ==
          "mem.json:2: materials: too many materials (65536 > 65535)");
}

TEST_CASE("parseScene: procedural map ranges are the generators' own (texture/params.h)",
          "[scene]") {
    // The loader refuses what the generator would refuse, with the file and JSON path, so a
    // scene that loads never fails later in texture generation.
    const auto withDetail = [](const std::string& amplitude) {
        return R"({ "format": "sandref-scene", "version": 1, "materials": { "sand": { "detail":
            { "enabled": true, "wavy": { "amplitude": )" +
               amplitude + R"( } } } }, "meshes": [ { "heightField": {}, "material": "sand" } ] })";
    };
    CHECK(errorOf([&] { (void)parseScene(withDetail("16"), "mem.json"); }) == "");
    CHECK(errorOf([&] { (void)parseScene(withDetail("16.5"), "mem.json"); }) ==
          "mem.json:2: materials.sand.detail.wavy.amplitude: must be in [0, 16] (got 16.5)");
    // Every bound the loader accepts (stored as float) is accepted by the generator too.
    const Scene s = parseScene(
        R"({ "format": "sandref-scene", "version": 1, "materials": { "sand": {
            "glitter": { "size": 4, "sigma": 0.02 },
            "sparkleMap": { "size": 4, "density": 0.05, "radius": 4 } } },
            "meshes": [ { "heightField": {}, "material": "sand" } ] })",
        "mem.json");
    CHECK(errorOf([&] { (void)makeGlitterMap(s.materials[0].glitter.map); }) == "");
    CHECK(errorOf([&] { (void)makeSparkleMap(s.materials[0].sparkleMap.map); }) == "");
    GlitterMapParams below = s.materials[0].glitter.map;
    below.sigma = std::nextafter(below.sigma, 0.0f);
    CHECK(errorOf([&] { (void)makeGlitterMap(below); }) != "");
}
